// The slice view: one axis-aligned layer of voxels, crisp at any zoom, with hover and click.
#pragma once

#include "document.h"

#include <QImage>
#include <QWidget>

class QCheckBox;
class QComboBox;
class QLabel;
class QSlider;

namespace voxsmith {

/// @brief Paints slice @p index along @p axis (0 = X, 1 = Y, 2 = Z). The wheel and Page Up /
/// Page Down step through slices, Ctrl+wheel zooms, dragging pans. Grid lines appear once
/// voxels are large on screen.
class SliceView : public QWidget
{
    Q_OBJECT
public:
    explicit SliceView(Document *document, QWidget *parent = nullptr);

    int axis() const { return m_axis; }
    int index() const { return m_index; }
    int sliceCount() const;
    void setAxis(int axis);
    void setIndex(int index);
    /// @brief The voxel under widget position @p pos (inside the grid or not).
    std::optional<glm::ivec3> voxelAt(const QPointF &pos) const;
    /// @brief Widget position of the centre of voxel (u, v) of the current slice.
    QPointF centreOf(const glm::ivec3 &voxel) const;
    /// @brief Fits the slice to the widget.
    void resetZoom();
    /// @brief Draws where the mesh crosses the slice's centre plane.
    void setShowMeshOutline(bool on);
    bool showMeshOutline() const { return m_showOutline; }
    /// @brief The outline's segments, in slice-plane voxel units (u, v), for tests.
    const std::vector<QLineF> &meshOutline();

Q_SIGNALS:
    void sliceChanged(int axis, int index);
    void voxelHovered(glm::ivec3 voxel, bool valid);
    void voxelClicked(glm::ivec3 voxel, bool valid);

protected:
    void paintEvent(QPaintEvent *) override;
    void wheelEvent(QWheelEvent *e) override;
    void mousePressEvent(QMouseEvent *e) override;
    void mouseMoveEvent(QMouseEvent *e) override;
    void mouseReleaseEvent(QMouseEvent *e) override;
    void keyPressEvent(QKeyEvent *e) override;
    void resizeEvent(QResizeEvent *) override;

private:
    void documentChanged(Document::Change what, glm::ivec3 lo, glm::ivec3 hi);
    void rebuildImage();
    glm::ivec2 planeDims() const;
    double pixelsPerVoxel() const;
    QPointF origin() const;

    Document *m_document;
    int m_axis = 2, m_index = 0;
    QImage m_image;
    QImage m_pooled;       // m_image reduced by m_pooledFactor, for zoomed-out views
    int m_pooledFactor = 0;
    bool m_dirty = true;
    double m_zoom = 1.0;   // multiplier over the fitted size
    QPointF m_pan{0, 0};
    QPoint m_lastPos, m_pressPos;
    bool m_dragging = false;
    std::optional<glm::ivec3> m_hover;
    bool m_showOutline = false;
    bool m_outlineDirty = true;
    std::vector<QLineF> m_outline;
};

/// @brief A slice view with its axis picker, slider and position readout.
class SlicePanel : public QWidget
{
    Q_OBJECT
public:
    explicit SlicePanel(Document *document, QWidget *parent = nullptr);
    SliceView *view() const { return m_view; }
    QSlider *slider() const { return m_slider; }
    QComboBox *axisBox() const { return m_axisBox; }
    QCheckBox *outlineBox() const { return m_outlineBox; }

private:
    void sync();
    SliceView *m_view;
    QComboBox *m_axisBox;
    QSlider *m_slider;
    QLabel *m_label;
    QCheckBox *m_outlineBox;
};

} // namespace voxsmith
