// The slice view: one axis-aligned layer of voxels, crisp at any zoom, with hover and click.
#pragma once

#include "document/document.h"
#include "tools/edittool.h"

#include <QImage>
#include <QWidget>

class QCheckBox;
class QPainter;
class QLabel;
class QSlider;

namespace voxsmith {

/// @brief Paints slice @p index along @p axis (0 = X, 1 = Y, 2 = Z): the slice through the
/// document's cursor, so that the three slice views stay linked. The wheel and Page Up /
/// Page Down step through slices, Ctrl+wheel zooms, the middle or right button pans (the left
/// button too with the Select tool). The left button applies the current tool (ToolBox: the view turns the mouse into ToolEvents). Grid lines
/// appear once voxels are large on screen; lines show where the other two slices cross.
class SliceView : public QWidget
{
    Q_OBJECT
public:
    SliceView(Document *document, ToolBox *tools, int axis, QWidget *parent = nullptr);

    int axis() const { return m_axis; }
    int index() const { return m_index; }
    int sliceCount() const;
    void setAxis(int axis);
    void setIndex(int index);
    /// @brief The voxel under widget position @p pos, if it is inside the grid.
    std::optional<glm::ivec3> voxelAt(const QPointF &pos) const;
    /// @brief The cell of this slice under @p pos, inside the grid or not.
    glm::ivec3 cellAt(const QPointF &pos) const;
    /// @brief Widget position of the centre of voxel (u, v) of the current slice.
    QPointF centreOf(const glm::ivec3 &voxel) const;
    /// @brief Fits the slice to the widget.
    void resetZoom();
    /// @brief The zoom and pan with the slice's size they are for, as text for the settings.
    /// A new grid of the same slice size (voxelizing again) keeps them; another size fits.
    QString zoomState() const;
    /// @brief Applies a zoomState(): now if the slice has its size, or to the next grid that has.
    void restoreZoomState(const QString &state);
    double zoom() const { return m_zoom; }
    QPointF pan() const { return m_pan; }
    /// @brief Draws where the mesh crosses the slice's centre plane.
    void setShowMeshOutline(bool on);
    bool showMeshOutline() const { return m_showOutline; }
    /// @brief The outline's segments, in slice-plane voxel units (u, v), for tests.
    const std::vector<QLineF> &meshOutline();
    /// @brief The slice's picture, one pixel per voxel, brought up to date with the edits
    /// since it was last drawn (only the region they touched is drawn again).
    const QImage &image();
    /// @brief The picture of slice @p index along @p axis drawn from scratch, for a model whose
    /// up axis is @p up (1 Y, 2 Z): the X slice of a Y-up model shows Z across and Y up.
    static QImage render(const VoxelGrid &grid, int axis, int index, int up = 2);
    /// @brief Reduces @p image by @p k into @p pooled (sized to match) over its cells @p cells.
    static void pool(const QImage &image, QImage &pooled, int k, QRect cells);
    /// @brief The zoomed-out picture last drawn (each pixel: the last occupied voxel of its
    /// cell of @p factor x @p factor), or a null image when zoomed in.
    const QImage &pooledImage(int *factor = nullptr) const
    {
        if (factor)
            *factor = m_pooledFactor;
        return m_pooled;
    }

Q_SIGNALS:
    void sliceChanged(int axis, int index);
    void voxelHovered(glm::ivec3 voxel, bool valid);

protected:
    void paintEvent(QPaintEvent *) override;
    void wheelEvent(QWheelEvent *e) override;
    void mousePressEvent(QMouseEvent *e) override;
    void mouseMoveEvent(QMouseEvent *e) override;
    void mouseReleaseEvent(QMouseEvent *e) override;
    void keyPressEvent(QKeyEvent *e) override;
    void resizeEvent(QResizeEvent *) override;
    void leaveEvent(QEvent *) override;
    void enterEvent(QEnterEvent *) override;
    void focusInEvent(QFocusEvent *) override { update(); } // the focus frame
    void focusOutEvent(QFocusEvent *) override { update(); }

private:
    void documentChanged(Document::Change what, glm::ivec3 lo, glm::ivec3 hi);
    void rebuildImage();
    static void drawRegion(QImage &image, const VoxelGrid &grid, int axis, int index, glm::ivec2 lo, glm::ivec2 hi, int up = 2);
    /// @brief The mouse event as the tools take it.
    ToolEvent toolEvent(QMouseEvent *e) const;
    glm::ivec2 planeDims() const;
    double pixelsPerVoxel() const;
    QPointF origin() const;
    /// @brief paintEvent()'s layers: the slice's voxels (pooled when zoomed out past one
    /// voxel a pixel, with a grid when zoomed in), the mesh's outline, the marks (the other
    /// slices' lines, the tool's box, hover and selection) and the caption.
    void paintVoxels(QPainter &p);
    void paintMeshOutline(QPainter &p);
    void paintMarks(QPainter &p) const;
    /// @brief The selected cells of this slice: tinted, and outlined where they meet cells
    /// that are not selected.
    void paintSelection(QPainter &p);
    void paintCaption(QPainter &p) const;

    Document *m_document;
    ToolBox *m_tools;
    int m_axis = 2, m_index = 0;
    glm::ivec2 m_dirtyLo{1 << 30}, m_dirtyHi{-1}; // the part of m_image edits made stale (u, v)
    bool m_tooling = false;      // the left button is applying a tool
    QImage m_image;
    QImage m_selectionImage;    // the slice's selected cells, a pixel each
    QImage m_selectedVoxels;    // the colours of the selected voxels, a pixel each
    std::vector<QLineF> m_selectionEdges; // their outline, in plane units (u, v up)
    bool m_selectionDirty = true;
    QImage m_pooled;       // m_image reduced by m_pooledFactor, for zoomed-out views
    int m_pooledFactor = 0;
    bool m_dirty = true;
    double m_zoom = 1.0;   // multiplier over the fitted size
    glm::ivec2 m_zoomDims{0, 0}; // the slice size m_zoom and m_pan are for
    QString m_pendingZoom; // restoreZoomState() for a grid not here yet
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
    SlicePanel(Document *document, ToolBox *tools, int axis, QWidget *parent = nullptr);
    SliceView *view() const { return m_view; }
    QSlider *slider() const { return m_slider; }
    QCheckBox *outlineBox() const { return m_outlineBox; }

private:
    void sync();
    SliceView *m_view;
    QSlider *m_slider;
    QLabel *m_label;
    QCheckBox *m_outlineBox;
};

} // namespace voxsmith
