// Voxelize settings: resolution with a live preview, raster mode, voxel definition, fill, colour.
#pragma once

#include "document/document.h"
#include "gl/glcapabilities.h"
#include "voxelize/voxelizeoptions.h"

#include <QDockWidget>

#include <optional>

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
    QComboBox *voxels() const { return m_voxels; }
    QComboBox *fill() const { return m_fill; }
    QComboBox *colourMode() const { return m_colourMode; }
    QComboBox *inside() const { return m_inside; }
    /// @brief "Mean of the surface" or a chosen colour for a solid's interior.
    QComboBox *interiorColour() const { return m_interior; }
    /// @brief Sets the chosen interior colour (nothing: the surface's mean).
    void setInteriorColour(std::optional<Rgba8> colour);
    /// @brief What the preview says a voxelization with the current settings gives.
    struct Estimate
    {
        double voxels = 0.0;      ///< occupied voxels
        double memoryBytes = 0.0; ///< the grid in memory
        double fileBytes = 0.0;   ///< an exported .vdb
    };
    /// @brief Nothing without a mesh.
    std::optional<Estimate> estimate() const;
    QPushButton *voxelizeButton() const { return m_button; }
    QLabel *preview() const { return m_preview; }
    /// @brief What the last load or voxelization had to say (choices made for the user,
    /// warnings), shown under the button until the next one; empty hides it.
    void setNote(const QString &text);
    QLabel *note() const { return m_note; }

Q_SIGNALS:
    void voxelizeRequested();

private:
    void updatePreview();
    void updateRaster();
    Document *m_document;
    QSpinBox *m_resolution;
    QLabel *m_preview;
    QLabel *m_note;
    void updateFill();
    /// @brief The constructor's stages: the fields of the grid (resolution, backend, raster,
    /// voxels), of the fill (fill, inside, interior) and of the colours, then their signals.
    void createGridFields(QWidget *w);
    void createFillFields(QWidget *w);
    void createColourFields(QWidget *w);
    void connectFields();
    void chooseInteriorColour();
    QComboBox *m_backend, *m_raster, *m_voxels, *m_fill, *m_inside, *m_interior, *m_colourMode;
    std::optional<Rgba8> m_interiorColour;
    QCheckBox *m_colour, *m_normals;
    QPushButton *m_button;
    mutable double m_area = -1.0; // surface area of the document's mesh, -1 until measured
    mutable double m_volume = 0.0; // its enclosed volume (signed tetrahedra, absolute)
    bool m_autoUsesGpu = false;
};

} // namespace voxsmith
