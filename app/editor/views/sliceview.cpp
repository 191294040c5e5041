#include "views/sliceview.h"

#include "document/editops.h"
#include "tools/edittool.h"
#include "views/viewfocus.h"

#include <QApplication>
#include <QCheckBox>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QLabel>
#include <QMouseEvent>
#include <QPainter>
#include <QSlider>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <cmath>
#include <utility>

namespace voxsmith {

namespace {
// The plane's horizontal and vertical axes for a slice axis: X -> (Y, Z), Y -> (X, Z), Z -> (X, Y).
/// The slice's screen axes: u to the right, v up. The model's up axis points up wherever the
/// slice contains it: Z up, the X slice shows Y across; Y up, it shows Z across and Y up.
void planeAxes(int axis, int up, int &u, int &v)
{
    if (up == 1 && axis == 0) {
        u = 2, v = 1;
        return;
    }
    u = axis == 0 ? 1 : 0;
    v = axis == 2 ? 1 : 2;
}
} // namespace

SliceView::SliceView(Document *document, ToolBox *tools, int axis, QWidget *parent)
    : QWidget(parent), m_document(document), m_tools(tools), m_axis(std::clamp(axis, 0, 2))
{
    m_index = document->cursor()[m_axis];
    connect(tools, &ToolBox::currentChanged, this, [this](EditTool *t) { setCursor(t->cursor()); });
    setCursor(tools->current()->cursor());
    connect(tools, &ToolBox::previewChanged, this, qOverload<>(&QWidget::update));
    setMouseTracking(true);
    setFocusPolicy(Qt::StrongFocus);
    setMinimumSize(160, 160);
    setAttribute(Qt::WA_OpaquePaintEvent);
    connect(document, &Document::changed, this, &SliceView::documentChanged);
    // The X slice turns with the up axis: draw it again, fitted.
    connect(document, &Document::upAxisChanged, this, [this] {
        resetZoom();
        m_dirty = m_outlineDirty = true;
        update();
    });
}

int SliceView::sliceCount() const { return m_document->hasGrid() ? m_document->grid().spec().dims[m_axis] : 0; }

glm::ivec2 SliceView::planeDims() const
{
    if (!m_document->hasGrid())
        return {1, 1};
    int u, v;
    planeAxes(m_axis, m_document->upAxis(), u, v);
    const glm::ivec3 d = m_document->grid().spec().dims;
    return {d[u], d[v]};
}

void SliceView::setAxis(int axis)
{
    axis = std::clamp(axis, 0, 2);
    if (axis == m_axis)
        return;
    m_axis = axis;
    m_index = m_document->cursor()[m_axis];
    m_dirty = m_outlineDirty = true;
    resetZoom();
    Q_EMIT sliceChanged(m_axis, m_index);
}

void SliceView::setIndex(int index)
{
    index = std::clamp(index, 0, std::max(0, sliceCount() - 1));
    if (index == m_index)
        return;
    m_index = index;
    m_dirty = m_outlineDirty = m_selectionDirty = true;
    // The mouse is over another voxel now (the header names it): hover again.
    if (m_hover) {
        const auto v = voxelAt(QPointF(m_lastPos)); // where the mouse last was over this view
        m_hover = v;
        m_document->setHovered(v);
        Q_EMIT voxelHovered(v.value_or(glm::ivec3(0)), v.has_value());
    }
    update();
    // The slice is the cursor's: moving it moves the cursor, which the other views follow.
    glm::ivec3 c = m_document->cursor();
    c[m_axis] = index;
    m_document->setCursor(c);
    Q_EMIT sliceChanged(m_axis, m_index);
}

void SliceView::setShowMeshOutline(bool on)
{
    m_showOutline = on;
    update();
}

const std::vector<QLineF> &SliceView::meshOutline()
{
    if (!m_outlineDirty)
        return m_outline;
    m_outlineDirty = false;
    m_outline.clear();
    const TriangleMesh *mesh = m_document->mesh();
    if (!mesh || !m_document->hasGrid())
        return m_outline;
    int u, v;
    planeAxes(m_axis, m_document->upAxis(), u, v);
    const GridSpec &spec = m_document->grid().spec();
    const double at = m_index + 0.5; // the slice's centre plane, in index space
    for (std::size_t t = 0; t < mesh->triangleCount(); ++t) {
        glm::dvec3 p[3];
        for (int k = 0; k < 3; ++k)
            p[k] = spec.worldToIndex(glm::dvec3(mesh->positions()[mesh->indices()[3 * t + std::size_t(k)]]));
        // The points where the triangle's edges cross the plane: zero or two for a triangle
        // not lying in it.
        QPointF hits[3];
        int n = 0;
        for (int e = 0; e < 3 && n < 3; ++e) {
            const glm::dvec3 &a = p[e], &b = p[(e + 1) % 3];
            const double da = a[m_axis] - at, db = b[m_axis] - at;
            if ((da < 0.0) == (db < 0.0) || da == db)
                continue;
            const glm::dvec3 q = a + (b - a) * (da / (da - db));
            hits[n++] = QPointF(q[u], q[v]);
        }
        if (n >= 2)
            m_outline.emplace_back(hits[0], hits[1]);
    }
    return m_outline;
}

QString SliceView::zoomState() const
{
    return QStringLiteral("%1 %2 %3 %4 %5").arg(m_zoom, 0, 'g', 17).arg(m_pan.x(), 0, 'g', 17).arg(m_pan.y(), 0, 'g', 17).arg(m_zoomDims.x).arg(m_zoomDims.y);
}

void SliceView::restoreZoomState(const QString &state)
{
    const QStringList f = state.split(QLatin1Char(' '), Qt::SkipEmptyParts);
    bool ok = f.size() == 5;
    double v[5] = {};
    for (int i = 0; ok && i < 5; ++i)
        v[i] = f[i].toDouble(&ok);
    if (!ok || !(v[0] >= 0.1 && v[0] <= 400.0) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        return; // not ours, or damaged: keep the fitted view
    const glm::ivec2 dims{int(v[3]), int(v[4])};
    if (!m_document->hasGrid() || planeDims() != dims) {
        m_pendingZoom = state;
        return;
    }
    m_pendingZoom.clear();
    m_zoom = v[0];
    m_pan = QPointF(v[1], v[2]);
    m_zoomDims = dims;
    update();
}

void SliceView::resetZoom()
{
    m_zoom = 1.0;
    m_pan = QPointF(0, 0);
    m_zoomDims = planeDims(); // fitted to this slice size
    update();
}

void SliceView::documentChanged(Document::Change what, glm::ivec3 lo, glm::ivec3 hi)
{
    switch (what) {
    case Document::Change::Selection:
        m_selectionDirty = true;
        update();
        return;
    case Document::Change::Hover: {
        // The hovered voxel of another view is outlined here when it lies in this slice.
        const auto &h = m_document->hovered();
        if ((h && (*h)[m_axis] == m_index) || m_hover)
            update();
        return;
    }
    case Document::Change::Cursor:
        if (lo[m_axis] != m_index) {
            m_index = std::clamp(lo[m_axis], 0, std::max(0, sliceCount() - 1));
            m_dirty = m_outlineDirty = m_selectionDirty = true;
            Q_EMIT sliceChanged(m_axis, m_index);
        }
        update(); // the crossing lines move
        return;
    case Document::Change::Voxels: {
        if (m_index < lo[m_axis] || m_index > hi[m_axis])
            return; // the edit is elsewhere
        m_selectedVoxels = QImage(); // a drag shows the voxels' colours as they are now
        int u, v;
        planeAxes(m_axis, m_document->upAxis(), u, v);
        m_dirtyLo = glm::min(m_dirtyLo, glm::ivec2(lo[u], lo[v]));
        m_dirtyHi = glm::max(m_dirtyHi, glm::ivec2(hi[u], hi[v]));
        update();
        return;
    }
    case Document::Change::Mesh:
    case Document::Change::Grid:
        m_index = std::clamp(m_document->cursor()[m_axis], 0, std::max(0, sliceCount() - 1));
        m_tooling = false;
        m_selectionDirty = true;
        if (!m_pendingZoom.isEmpty()) {
            resetZoom();
            restoreZoomState(std::exchange(m_pendingZoom, QString())); // pending again if not for this size
            if (what == Document::Change::Grid)
                m_pendingZoom.clear(); // a grid of another size: the saved zoom is not for it
        } else if (planeDims() != m_zoomDims) {
            resetZoom(); // another size: fit it; the same size (voxelized again) keeps the view
        }
        Q_EMIT sliceChanged(m_axis, m_index);
        m_dirty = m_outlineDirty = true;
        update();
        return;
    }
}

namespace {
const QRgb Background = qRgb(38, 40, 46);
}

void SliceView::drawRegion(QImage &image, const VoxelGrid &grid, int axis, int index, glm::ivec2 lo, glm::ivec2 hi, int up)
{
    int u, v;
    planeAxes(axis, up, u, v);
    const int w = image.width(), h = image.height();
    lo = glm::max(lo, glm::ivec2(0));
    hi = glm::min(hi, glm::ivec2(w - 1, h - 1));
    if (lo.x > hi.x || lo.y > hi.y)
        return;
    for (int j = lo.y; j <= hi.y; ++j) {
        QRgb *row = reinterpret_cast<QRgb *>(image.scanLine(h - 1 - j)); // v grows upwards
        std::fill(row + lo.x, row + hi.x + 1, Background);
    }
    // Only the blocks that the slice cuts within the region: whatever the grid's size.
    const int b = index & ~7;
    for (int bu = lo.x & ~7; bu <= hi.x; bu += 8)
        for (int bv = lo.y & ~7; bv <= hi.y; bv += 8) {
            glm::ivec3 o;
            o[axis] = b, o[u] = bu, o[v] = bv;
            const VoxelBlock *block = grid.findBlock(o);
            if (!block)
                continue;
            for (int i = std::max(0, lo.x - bu); i < 8 && bu + i <= hi.x; ++i)
                for (int j = std::max(0, lo.y - bv); j < 8 && bv + j <= hi.y; ++j) {
                    glm::ivec3 p = o;
                    p[axis] = index, p[u] = bu + i, p[v] = bv + j;
                    const VoxelAttributes *a = block->find(VoxelBlock::offsetOf(p));
                    if (!a)
                        continue;
                    const QRgb c = grid.hasColour() ? qRgb(a->colour.r, a->colour.g, a->colour.b) : qRgb(200, 200, 200);
                    reinterpret_cast<QRgb *>(image.scanLine(h - 1 - p[v]))[p[u]] = c;
                }
        }
}

void SliceView::pool(const QImage &image, QImage &pooled, int k, QRect cells)
{
    // Each cell of k x k pixels shows the last occupied pixel of it in scan order.
    cells &= QRect(0, 0, pooled.width(), pooled.height());
    for (int cy = cells.top(); cy <= cells.bottom(); ++cy) {
        QRgb *out = reinterpret_cast<QRgb *>(pooled.scanLine(cy));
        std::fill(out + cells.left(), out + cells.right() + 1, Background);
        for (int y = cy * k; y < std::min(image.height(), (cy + 1) * k); ++y) {
            const QRgb *row = reinterpret_cast<const QRgb *>(image.constScanLine(y));
            for (int x = cells.left() * k; x < std::min(image.width(), (cells.right() + 1) * k); ++x)
                if (row[x] != Background)
                    out[x / k] = row[x];
        }
    }
}

QImage SliceView::render(const VoxelGrid &grid, int axis, int index, int up)
{
    int u, v;
    planeAxes(axis, up, u, v);
    const glm::ivec3 d = grid.spec().isValid() ? grid.spec().dims : glm::ivec3(1);
    QImage image(d[u], d[v], QImage::Format_ARGB32);
    image.fill(Background);
    if (grid.spec().isValid())
        drawRegion(image, grid, axis, index, {0, 0}, {d[u] - 1, d[v] - 1}, up);
    return image;
}

void SliceView::rebuildImage()
{
    m_dirty = false;
    m_dirtyLo = glm::ivec2(1 << 30), m_dirtyHi = glm::ivec2(-1);
    m_pooled = QImage();
    m_outlineDirty = true;
    m_image = render(m_document->viewGrid(), m_axis, m_index, m_document->upAxis());
}

const QImage &SliceView::image()
{
    if (m_dirty) {
        rebuildImage();
    } else if (m_dirtyHi.x >= 0) {
        drawRegion(m_image, m_document->viewGrid(), m_axis, m_index, m_dirtyLo, m_dirtyHi, m_document->upAxis());
        if (!m_pooled.isNull()) {
            // The zoomed-out picture's cells over the region, in image rows (v grows upwards).
            const int k = m_pooledFactor, h = m_image.height();
            const QRect px(QPoint(m_dirtyLo.x, h - 1 - m_dirtyHi.y), QPoint(m_dirtyHi.x, h - 1 - m_dirtyLo.y));
            pool(m_image, m_pooled, k, QRect(QPoint(px.left() / k, px.top() / k), QPoint(px.right() / k, px.bottom() / k)));
        }
        m_dirtyLo = glm::ivec2(1 << 30), m_dirtyHi = glm::ivec2(-1);
    }
    return m_image;
}

double SliceView::pixelsPerVoxel() const
{
    const glm::ivec2 pd = planeDims();
    const double fit = std::min(double(width()) / pd.x, double(height()) / pd.y);
    return std::max(1e-3, fit * 0.95 * m_zoom);
}

QPointF SliceView::origin() const
{
    const glm::ivec2 pd = planeDims();
    const double s = pixelsPerVoxel();
    return QPointF((width() - pd.x * s) / 2.0, (height() - pd.y * s) / 2.0) + m_pan;
}

std::optional<glm::ivec3> SliceView::voxelAt(const QPointF &pos) const
{
    if (!m_document->hasGrid())
        return std::nullopt;
    const glm::ivec3 p = cellAt(pos);
    if (!m_document->grid().spec().contains(p))
        return std::nullopt;
    return p;
}

glm::ivec3 SliceView::cellAt(const QPointF &pos) const
{
    const glm::ivec2 pd = planeDims();
    const double s = pixelsPerVoxel();
    const QPointF q = (pos - origin()) / s;
    const double fu = std::clamp(std::floor(q.x()), -1e6, 1e6), fv = std::clamp(std::floor(q.y()), -1e6, 1e6);
    int u, v;
    planeAxes(m_axis, m_document->upAxis(), u, v);
    glm::ivec3 p;
    p[m_axis] = m_index, p[u] = int(fu), p[v] = pd.y - 1 - int(fv);
    return p;
}

QPointF SliceView::centreOf(const glm::ivec3 &voxel) const
{
    int u, v;
    planeAxes(m_axis, m_document->upAxis(), u, v);
    const double s = pixelsPerVoxel();
    const glm::ivec2 pd = planeDims();
    return origin() + QPointF((voxel[u] + 0.5) * s, (pd.y - 1 - voxel[v] + 0.5) * s);
}

void SliceView::paintEvent(QPaintEvent *)
{
    image(); // up to date
    QPainter p(this);
    p.fillRect(rect(), QColor(28, 29, 33));
    paintVoxels(p);
    if (m_showOutline)
        paintMeshOutline(p);
    paintSelection(p);
    paintMarks(p);
    paintCaption(p);
    if (hasFocus()) { // the keys go here: say so
        p.setPen(QPen(palette().color(QPalette::Highlight), 2));
        p.setBrush(Qt::NoBrush);
        p.drawRect(QRectF(rect()).adjusted(1, 1, -1, -1));
    }
}

void SliceView::paintSelection(QPainter &p)
{
    const glm::ivec2 pd = planeDims();
    if (m_selectionDirty) {
        m_selectionDirty = false;
        m_selectionEdges.clear();
        m_selectionImage = m_selectedVoxels = QImage();
        const VoxelMask &cells = m_document->selectedCells();
        if (!cells.empty() && pd.x > 0 && pd.y > 0) {
            int u, v;
            planeAxes(m_axis, m_document->upAxis(), u, v);
            m_selectionImage = QImage(pd.x, pd.y, QImage::Format_ARGB32_Premultiplied);
            m_selectionImage.fill(Qt::transparent);
            const QRgb tint = qRgba(90, 70, 20, 110); // premultiplied amber
            cells.forEachInSlice(m_axis, m_index, [&](const glm::ivec3 &c) {
                if (c[u] < 0 || c[u] >= pd.x || c[v] < 0 || c[v] >= pd.y)
                    return;
                m_selectionImage.setPixel(c[u], pd.y - 1 - c[v], tint);
                // An edge on each side whose neighbour in the slice is not selected.
                for (int side = 0; side < 4; ++side) {
                    glm::ivec3 n = c;
                    const int along = side < 2 ? u : v, step = side % 2 ? 1 : -1;
                    n[along] += step;
                    if (cells.contains(n))
                        continue;
                    const double x0 = c[u] + (side == 1 ? 1 : 0), y0 = c[v] + (side == 3 ? 1 : 0);
                    m_selectionEdges.push_back(side < 2 ? QLineF(x0, c[v], x0, c[v] + 1) : QLineF(c[u], y0, c[u] + 1, y0));
                }
            });
        }
    }
    if (m_selectionImage.isNull())
        return;
    const double s = pixelsPerVoxel();
    QPointF o = origin();
    // A drag of the selection in this view: its voxels where they would land.
    const ToolPreview preview = m_tools->current()->preview();
    if (preview.moveOffset && preview.moveAxis == m_axis) {
        int u, v;
        planeAxes(m_axis, m_document->upAxis(), u, v);
        o += QPointF((*preview.moveOffset)[u] * s, -(*preview.moveOffset)[v] * s);
        if (m_selectedVoxels.isNull()) { // their colours, made when a drag first needs them
            const VoxelGrid &grid = m_document->viewGrid();
            m_selectedVoxels = QImage(pd.x, pd.y, QImage::Format_ARGB32_Premultiplied);
            m_selectedVoxels.fill(Qt::transparent);
            m_document->selectedCells().forEachInSlice(m_axis, m_index, [&](const glm::ivec3 &c) {
                const auto a = c[u] >= 0 && c[u] < pd.x && c[v] >= 0 && c[v] < pd.y ? grid.voxel(c) : std::nullopt;
                if (a)
                    m_selectedVoxels.setPixel(c[u], pd.y - 1 - c[v], grid.hasColour() ? qRgb(a->colour.r, a->colour.g, a->colour.b) : qRgb(200, 200, 200));
            });
        }
        p.setRenderHint(QPainter::SmoothPixmapTransform, false);
        p.drawImage(QRectF(o, QSizeF(pd.x * s, pd.y * s)), m_selectedVoxels);
    }
    p.drawImage(QRectF(o, QSizeF(pd.x * s, pd.y * s)), m_selectionImage);
    QVector<QLineF> mapped;
    mapped.reserve(qsizetype(m_selectionEdges.size()));
    for (const QLineF &l : m_selectionEdges)
        mapped.append(QLineF(o.x() + l.x1() * s, o.y() + (pd.y - l.y1()) * s, o.x() + l.x2() * s, o.y() + (pd.y - l.y2()) * s));
    p.setPen(QPen(QColor(255, 200, 40), 1.5, Qt::DashLine));
    p.drawLines(mapped);
}

void SliceView::paintVoxels(QPainter &p)
{
    const glm::ivec2 pd = planeDims();
    const double s = pixelsPerVoxel();
    const QPointF o = origin();
    const QRectF target(o, QSizeF(pd.x * s, pd.y * s));
    p.setRenderHint(QPainter::SmoothPixmapTransform, false); // crisp voxels
    if (s >= 1.0) {
        p.drawImage(target, m_image);
    } else {
        // Zoomed out past one voxel per pixel: each pixel shows an occupied voxel of its
        // footprint if there is one, so thin surfaces do not vanish.
        const int k = int(std::ceil(1.0 / s));
        if (m_pooled.isNull() || m_pooledFactor != k) {
            m_pooledFactor = k;
            m_pooled = QImage((m_image.width() + k - 1) / k, (m_image.height() + k - 1) / k, QImage::Format_ARGB32);
            pool(m_image, m_pooled, k, QRect(0, 0, m_pooled.width(), m_pooled.height()));
        }
        p.drawImage(QRectF(o, QSizeF(m_pooled.width() * k * s, m_pooled.height() * k * s)), m_pooled);
    }
    if (s >= 8.0) {
        p.setPen(QColor(255, 255, 255, 28));
        const int u0 = std::max(0, int(-o.x() / s)), u1 = std::min(pd.x, int((width() - o.x()) / s) + 1);
        const int v0 = std::max(0, int(-o.y() / s)), v1 = std::min(pd.y, int((height() - o.y()) / s) + 1);
        for (int i = u0; i <= u1; ++i)
            p.drawLine(QPointF(o.x() + i * s, std::max(0.0, o.y())), QPointF(o.x() + i * s, std::min(double(height()), o.y() + pd.y * s)));
        for (int j = v0; j <= v1; ++j)
            p.drawLine(QPointF(std::max(0.0, o.x()), o.y() + j * s), QPointF(std::min(double(width()), o.x() + pd.x * s), o.y() + j * s));
    }
    p.setPen(QColor(160, 160, 170));
    p.drawRect(target);
}

void SliceView::paintMeshOutline(QPainter &p)
{
    const glm::ivec2 pd = planeDims();
    const double s = pixelsPerVoxel();
    const QPointF o = origin();
    // Plane (u, v) to widget: v grows upwards.
    const std::vector<QLineF> &lines = meshOutline();
    QVector<QLineF> mapped;
    mapped.reserve(qsizetype(lines.size()));
    for (const QLineF &l : lines)
        mapped.append(QLineF(o.x() + l.x1() * s, o.y() + (pd.y - l.y1()) * s, o.x() + l.x2() * s, o.y() + (pd.y - l.y2()) * s));
    p.setRenderHint(QPainter::Antialiasing, true);
    p.setPen(QPen(QColor(80, 230, 255), 1.5));
    p.drawLines(mapped);
    p.setRenderHint(QPainter::Antialiasing, false);
}

void SliceView::paintMarks(QPainter &p) const
{
    const glm::ivec2 pd = planeDims();
    const double s = pixelsPerVoxel();
    const QPointF o = origin();
    int u, v;
    planeAxes(m_axis, m_document->upAxis(), u, v);
    auto outline = [&](const glm::ivec3 &vox, const QColor &c) {
        if (vox[m_axis] != m_index)
            return;
        const QPointF centre = centreOf(vox);
        p.setPen(QPen(c, 2));
        p.setBrush(Qt::NoBrush);
        p.drawRect(QRectF(centre - QPointF(s / 2, s / 2), QSizeF(s, s)).adjusted(-1, -1, 1, 1));
    };
    // Where the other two slices cross this one (the cursor), in their axes' colours.
    if (m_document->hasGrid()) {
        static const QColor axisColours[3] = {QColor(240, 80, 64, 150), QColor(90, 230, 90, 150), QColor(90, 140, 255, 150)};
        const glm::ivec3 c = m_document->cursor();
        p.setPen(QPen(axisColours[u], 1));
        const double x = o.x() + (c[u] + 0.5) * s;
        p.drawLine(QPointF(x, o.y()), QPointF(x, o.y() + pd.y * s));
        p.setPen(QPen(axisColours[v], 1));
        const double y = o.y() + (pd.y - 1 - c[v] + 0.5) * s;
        p.drawLine(QPointF(o.x(), y), QPointF(o.x() + pd.x * s, y));
    }
    if (const ToolPreview preview = m_tools->current()->preview();
        preview.box && preview.boxAxis == m_axis && preview.box->first[m_axis] == m_index) {
        const auto [lo, hi] = *preview.box;
        const QPointF a = o + QPointF(lo[u] * s, (pd.y - 1 - hi[v]) * s), b = o + QPointF((hi[u] + 1) * s, (pd.y - lo[v]) * s);
        p.setPen(QPen(QColor(60, 255, 230), 2, Qt::DashLine));
        p.setBrush(QColor(60, 255, 230, 40));
        p.drawRect(QRectF(a, b));
        p.setBrush(Qt::NoBrush);
    }
    if (m_hover)
        outline(*m_hover, QColor(255, 255, 255, 200));
    else if (const auto &h = m_document->hovered())
        outline(*h, QColor(255, 255, 255, 120));
    if (const auto &sel = m_document->selection())
        outline(*sel, QColor(255, 220, 30));
}

void SliceView::paintCaption(QPainter &p) const
{
    int u, v;
    planeAxes(m_axis, m_document->upAxis(), u, v);
    static const char *names = "XYZ";
    QString text = QStringLiteral("%1 = %2 / %3").arg(QLatin1Char(names[m_axis])).arg(m_index).arg(std::max(0, sliceCount() - 1));
    text += QStringLiteral("    %1 \u2192  %2 \u2191").arg(QChar::fromLatin1(names[u])).arg(QChar::fromLatin1(names[v]));
    if (m_hover)
        text += QStringLiteral("    voxel (%1, %2, %3)").arg(m_hover->x).arg(m_hover->y).arg(m_hover->z);
    // On a dark plate, so that it reads over voxels of any colour.
    const QRectF plate(4, 4, std::min(p.fontMetrics().boundingRect(text).width() + 12.0, width() - 8.0), 20);
    p.setPen(Qt::NoPen);
    p.setBrush(QColor(20, 22, 26, 200));
    p.drawRoundedRect(plate, 4, 4);
    p.setBrush(Qt::NoBrush);
    p.setPen(QColor(230, 230, 235));
    p.drawText(plate.adjusted(6, 0, -6, 0), Qt::AlignLeft | Qt::AlignVCenter, text);
}

void SliceView::wheelEvent(QWheelEvent *e)
{
    const int steps = e->angleDelta().y() / 120;
    if (e->modifiers() & Qt::ControlModifier) {
        // Zoom about the point under the mouse: it stays where it is.
        const QPointF at = e->position();
        const double before = pixelsPerVoxel();
        const QPointF originBefore = origin();
        m_zoom = std::clamp(m_zoom * std::pow(1.25, steps), 0.1, 400.0);
        const double k = pixelsPerVoxel() / before;
        const QPointF centred = origin() - m_pan;
        m_pan = at - (at - originBefore) * k - centred;
        update();
    } else if (steps != 0) {
        setIndex(m_index + steps);
    }
}

ToolEvent SliceView::toolEvent(QMouseEvent *e) const
{
    ToolEvent t;
    t.view = ToolEvent::View::Slice;
    t.axis = m_axis;
    t.slice = m_index;
    t.cell = cellAt(e->position());
    t.pos = e->position();
    t.lastPos = m_lastPos;
    t.button = e->button();
    t.modifiers = e->modifiers();
    return t;
}

void SliceView::mousePressEvent(QMouseEvent *e)
{
    m_lastPos = m_pressPos = e->position().toPoint();
    if (e->button() == Qt::LeftButton && m_tools->current()->takesLeftButton()) {
        m_tooling = true;
        m_tools->press(toolEvent(e));
        return;
    }
    m_dragging = true;
}

void SliceView::mouseMoveEvent(QMouseEvent *e)
{
    const QPoint pos = e->position().toPoint();
    if (m_tooling)
        m_tools->move(toolEvent(e));
    else if (m_dragging && (pos - m_pressPos).manhattanLength() >= 4) {
        m_pan += pos - m_lastPos;
        update();
    }
    m_lastPos = pos;
    const auto v = voxelAt(e->position());
    if (v != m_hover) {
        m_hover = v;
        update();
        m_document->setHovered(v);
        Q_EMIT voxelHovered(v.value_or(glm::ivec3(0)), v.has_value());
    }
}

void SliceView::mouseReleaseEvent(QMouseEvent *e)
{
    m_dragging = false;
    if (m_tooling && e->button() == Qt::LeftButton) {
        m_tooling = false;
        m_tools->release(toolEvent(e));
        return;
    }
    if ((e->position().toPoint() - m_pressPos).manhattanLength() < 4 && e->button() == Qt::LeftButton) {
        m_tools->click(toolEvent(e));
    }
}

void SliceView::enterEvent(QEnterEvent *)
{
    // The keys (Page Up/Down, Home, End, 0) work over the slice without a click first,
    // unless the user is typing in a field.
    takeFocusOnHover(this);
}

void SliceView::leaveEvent(QEvent *)
{
    if (m_hover) {
        m_hover.reset();
        m_document->setHovered(std::nullopt);
        update();
    }
}

void SliceView::keyPressEvent(QKeyEvent *e)
{
    // The arrow keys move the selection in the slice's plane: one voxel, or 8 with Shift.
    const bool arrow = e->key() == Qt::Key_Left || e->key() == Qt::Key_Right || e->key() == Qt::Key_Up || e->key() == Qt::Key_Down;
    if (arrow && !m_document->selectedCells().empty() && !m_document->isLocked()) {
        int u, v;
        planeAxes(m_axis, m_document->upAxis(), u, v);
        const int step = (e->modifiers() & Qt::ShiftModifier) ? 8 : 1;
        glm::ivec3 offset(0);
        offset[u] = e->key() == Qt::Key_Left ? -step : e->key() == Qt::Key_Right ? step : 0;
        offset[v] = e->key() == Qt::Key_Down ? -step : e->key() == Qt::Key_Up ? step : 0;
        if (!m_document->moveSelection(offset))
            QApplication::beep(); // it would leave the grid
        return;
    }
    switch (e->key()) {
    case Qt::Key_PageUp: setIndex(m_index + 1); break;
    case Qt::Key_PageDown: setIndex(m_index - 1); break;
    case Qt::Key_Home: setIndex(0); break;
    case Qt::Key_End: setIndex(sliceCount() - 1); break;
    case Qt::Key_0: resetZoom(); break;
    default: QWidget::keyPressEvent(e);
    }
}

void SliceView::resizeEvent(QResizeEvent *) { update(); }

SlicePanel::SlicePanel(Document *document, ToolBox *tools, int axis, QWidget *parent) : QWidget(parent)
{
    static const char *const names[3] = {QT_TR_NOOP("X slice"), QT_TR_NOOP("Y slice"), QT_TR_NOOP("Z slice")};
    m_view = new SliceView(document, tools, axis, this);
    m_view->setObjectName(QStringLiteral("SliceView%1").arg(QLatin1Char("XYZ"[m_view->axis()])));
    m_slider = new QSlider(Qt::Horizontal, this);
    m_slider->setToolTip(tr("Slice (mouse wheel or Page Up / Page Down over the slice)"));
    m_slider->setFocusPolicy(Qt::NoFocus); // the keys stay with the slice after a drag
    m_label = new QLabel(this);
    m_label->setMinimumWidth(70);
    m_outlineBox = new QCheckBox(tr("Mesh outline"), this);
    m_outlineBox->setToolTip(tr("Draw where the mesh crosses the middle of the slice"));
    auto *top = new QHBoxLayout;
    top->addWidget(new QLabel(tr(names[m_view->axis()]), this));
    top->addWidget(m_slider, 1);
    top->addWidget(m_label);
    top->addWidget(m_outlineBox);
    auto *layout = new QVBoxLayout(this);
    layout->setContentsMargins(0, 0, 0, 0);
    layout->addLayout(top);
    layout->addWidget(m_view, 1);
    connect(m_slider, &QSlider::valueChanged, m_view, &SliceView::setIndex);
    connect(m_view, &SliceView::sliceChanged, this, &SlicePanel::sync);
    connect(m_outlineBox, &QCheckBox::toggled, m_view, &SliceView::setShowMeshOutline);
    sync();
}

void SlicePanel::sync()
{
    const QSignalBlocker block(m_slider);
    m_slider->setRange(0, std::max(0, m_view->sliceCount() - 1));
    m_slider->setValue(m_view->index());
    m_label->setText(QStringLiteral("%1 / %2").arg(m_view->index()).arg(std::max(0, m_view->sliceCount() - 1)));
}

} // namespace voxsmith
