// Voxelize settings: resolution with a live preview, raster mode, voxel definition, fill, colour.
#pragma once

#include "document.h"
#include "glcapabilities.h"
#include "voxelizeoptions.h"

#include <QDockWidget>

class QCheckBox;
class QComboBox;
class QLabel;
class QPushButton;
class QSpinBox;

namespace voxsmith {

class VoxelizeDock : public QDockWidget
{
    Q_OBJECT
public:
    explicit VoxelizeDock(Document *document, QWidget *parent = nullptr);

    VoxelizeOptions options() const;
    void setOptions(const VoxelizeOptions &o);
    /// @brief Enables the raster modes the GPU offers; explains the rest in tooltips.
    void setGpu(const GLCapabilities *caps, const QString &unavailableReason);

    QSpinBox *resolution() const { return m_resolution; }
    QComboBox *raster() const { return m_raster; }
    QCheckBox *normals() const { return m_normals; }
    QComboBox *backend() const { return m_backend; }
    QPushButton *voxelizeButton() const { return m_button; }
    QLabel *preview() const { return m_preview; }

Q_SIGNALS:
    void voxelizeRequested();

private:
    void updatePreview();
    Document *m_document;
    QSpinBox *m_resolution;
    QLabel *m_preview;
    QComboBox *m_backend, *m_raster, *m_voxels, *m_fill;
    QCheckBox *m_colour, *m_normals;
    QPushButton *m_button;
    double m_area = -1.0; // surface area of the document's mesh, -1 until measured
};

} // namespace voxsmith
