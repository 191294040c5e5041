#include "brushtool.h"
#include "tooloptionsbar.h"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>

namespace voxsmith {

int BrushTool::spacing() const { return std::max(1, state()->brushSize() / 4); }

void BrushTool::press(const ToolEvent &e)
{
    if (!document()->hasGrid())
        return;
    setBusy(true);
    m_added.clear();
    m_haveStamp = false;
    document()->beginStroke();
    if (e.inSlice()) {
        m_lastCell = e.cell;
        stampLine(e.cell, e.cell, e.axis);
    } else {
        stampPath(e, e.pos, e.pos);
    }
}

void BrushTool::move(const ToolEvent &e)
{
    if (isBusy() && !e.inSlice())
        stampPath(e, e.lastPos, e.pos);
}

void BrushTool::cellChanged(const ToolEvent &e)
{
    if (!isBusy())
        return;
    stampLine(m_lastCell, e.cell, e.axis); // the line between the two events: no gaps
    m_lastCell = e.cell;
}

void BrushTool::release(const ToolEvent &)
{
    if (!isBusy())
        return;
    setBusy(false);
    m_added.clear();
    document()->endStroke();
}

void BrushTool::deactivate()
{
    if (isBusy())
        release(ToolEvent{});
}

std::optional<glm::ivec3> BrushTool::aim(const ToolEvent &e) const { return aimAt(e, addsOnTop()); }

void BrushTool::stampLine(const glm::ivec3 &from, const glm::ivec3 &to, int flatAxis)
{
    // Stamps a spacing apart cover the line without gaps; closer ones would only repeat
    // voxels (a 64-voxel brush over a long jump would list millions).
    const std::vector<glm::ivec3> path = edit::line(from, to);
    std::vector<glm::ivec3> stamps;
    for (std::size_t i = 0; i < path.size(); ++i)
        if (i % std::size_t(spacing()) == 0 || i + 1 == path.size())
            stamps.push_back(path[i]);
    std::vector<glm::ivec3> voxels;
    for (const glm::ivec3 &c : stamps) {
        const std::vector<glm::ivec3> b = edit::brush(c, state()->brushSize(), state()->brushShape(), flatAxis);
        voxels.insert(voxels.end(), b.begin(), b.end());
    }
    finish(voxels);
}

void BrushTool::stampPath(const ToolEvent &e, QPointF from, QPointF to)
{
    if (!e.rayAt)
        return;
    // Sample the mouse path every pixel or two: a fast stroke leaves no gaps.
    const QPointF d = to - from;
    const int n = std::max(1, int(std::max(std::abs(d.x()), std::abs(d.y()))) / 2);
    std::vector<glm::ivec3> voxels;
    std::unordered_set<std::uint64_t> centres;
    for (int i = (from == to ? n : 1); i <= n; ++i) {
        const auto ray = e.rayAt(from + d * double(i) / double(n));
        if (!ray)
            continue;
        const auto hit = edit::castRayOrFloor(document()->grid(), *ray, document()->upAxis(), &m_added, e.planes);
        if (!hit || (!addsOnTop() && hit->surface))
            continue; // nothing there, or only the floor or a slice plane, which only adding tools draw on
        const glm::ivec3 c = addsOnTop() ? hit->voxel + hit->normal : hit->voxel;
        const glm::ivec3 step = glm::abs(c - m_lastStamp);
        if (m_haveStamp && std::max({step.x, step.y, step.z}) < spacing())
            continue;
        if (!centres.insert(edit::key(c)).second)
            continue;
        m_lastStamp = c;
        m_haveStamp = true;
        const std::vector<glm::ivec3> b = edit::brush(c, state()->brushSize(), state()->brushShape());
        voxels.insert(voxels.end(), b.begin(), b.end());
    }
    finish(voxels);
}

void BrushTool::finish(const std::vector<glm::ivec3> &stamps)
{
    if (stamps.empty())
        return;
    const std::vector<glm::ivec3> voxels = edit::mirrored(stamps, state()->mirror(), document()->grid().spec().dims);
    if (addsOnTop())
        for (const glm::ivec3 &v : voxels)
            if (!document()->grid().isOn(v))
                m_added.insert(edit::key(v));
    apply(voxels);
}

QList<QAction *> BrushTool::options(ToolOptionsBar &bar)
{
    return bar.shared(QStringLiteral("brush"), [&bar] {
        EditorState *s = bar.state();
        QList<QAction *> items;
        items << bar.label(tr(" Brush "));
        items << bar.spinBox(QStringLiteral("BrushSize"), 1, EditorState::MaxBrush, tr(" voxels"), tr("Brush size ([ and ] change it)"),
                             [s] { return s->brushSize(); }, [s](int n) { s->setBrushSize(n); }, QString(), tr(" voxel"));
        items << bar.comboBox(QStringLiteral("BrushShape"), {{tr("Cube"), int(EditorState::Shape::Cube)}, {tr("Sphere"), int(EditorState::Shape::Sphere)}},
                              tr("Brush shape; in a slice it is a square or a disc"), [s] { return int(s->brushShape()); },
                              [s](int v) { s->setBrushShape(EditorState::Shape(v)); });
        items << bar.label(tr(" Mirror "));
        for (int k = 0; k < 3; ++k) {
            const QChar axis = QLatin1Char("XYZ"[k]);
            items << bar.toggle(QStringLiteral("Mirror%1").arg(axis), QString(axis), tr("Mirror edits across the grid's middle %1 plane").arg(axis),
                                [s, k] { return (s->mirror() & (1 << k)) != 0; },
                                [s, k](bool on) { s->setMirror(on ? s->mirror() | (1 << k) : s->mirror() & ~(1 << k)); });
        }
        return items;
    });
}

} // namespace voxsmith
