// Select: inspects voxels, or selects them. In Pick mode a click selects the voxel under the
// mouse for the inspector; in a slice it also moves the other two slices there, in 3D the
// slices go to the voxel picked, and the left button otherwise navigates (it pans a slice and
// orbits the 3D view). In Box mode a rectangle dragged in a slice (over the depth's layers) or
// two corners clicked in 3D select the voxels in the box; Magic Wand selects the connected
// voxels of the clicked one's colour; Colour selects every voxel of it. Shift adds to the
// selection, Ctrl takes from it. Brush selects the voxels a brush is dragged over (in a slice,
// flat in it; in 3D, about the voxels hit), as one step. In the other modes a drag in a slice
// that starts on the selection moves it (shown where it would land until the button is
// released).
#include "boxgesture.h"
#include "edittool.h"
#include "tooloptionsbar.h"

#include <QApplication>

#include <glm/common.hpp>

namespace voxsmith {

namespace {
class Select : public BoxGestureTool
{
public:
    using BoxGestureTool::BoxGestureTool;
    using Mode = EditorState::SelectMode;

    bool takesLeftButton() const override { return state()->selectMode() != Mode::Pick; }
    bool takesShift() const override { return state()->selectMode() != Mode::Pick; } // Shift adds to the selection
    bool editsVoxels() const override { return false; }
    Qt::CursorShape cursor() const override { return state()->selectMode() == Mode::Pick ? Qt::ArrowCursor : Qt::CrossCursor; }

    void click(const ToolEvent &e) override
    {
        if (state()->selectMode() == Mode::Pick)
            pick(e);
    }

    void press(const ToolEvent &e) override
    {
        Document *d = document();
        if (!d->hasGrid())
            return;
        const Mode mode = state()->selectMode();
        if (mode != Mode::Pick && mode != Mode::Brush && e.inSlice() && op(e) == Document::SelectOp::Replace && d->selectedCells().contains(e.cell)) {
            // On the selection: a drag moves it; a click without one selects as any click does.
            m_moveFrom = e.cell;
            m_pressed = e;
            m_moveAxis = e.axis;
            m_moveBy = glm::ivec3(0);
            setBusy(true);
            return;
        }
        select(e);
    }

    /// What a press does in each mode (away from the selection, or a click on it).
    void select(const ToolEvent &e)
    {
        Document *d = document();
        switch (state()->selectMode()) {
        case Mode::Pick: return;
        case Mode::Box:
            m_op = op(e); // a box dragged in a slice takes the press's modifiers
            pressBox(e);
            return;
        case Mode::Wand:
        case Mode::Colour:
            if (const std::optional<glm::ivec3> v = voxelAt(e)) {
                const int t = state()->selectTolerance();
                if (state()->selectMode() == Mode::Wand)
                    d->changeSelection(d->connectedTo(*v, edit::FloodOptions{state()->selectConnectivity(), t, -1}), op(e), tr("Magic Wand"));
                else
                    d->changeSelection(d->withColour(d->grid().voxel(*v)->colour, t), op(e), tr("Select Colour"));
            }
            return;
        case Mode::Brush: // a stroke, one step: the first stamp as the modifiers say, the rest add (or take)
            m_brushOp = op(e);
            m_lastCell = e.cell;
            d->beginStroke();
            m_brushing = true;
            setBusy(true);
            stamp(e, {e.cell});
            m_brushOp = m_brushOp == Document::SelectOp::Subtract ? m_brushOp : Document::SelectOp::Add;
            return;
        }
    }

    void move(const ToolEvent &e) override
    {
        if (m_brushing && !e.inSlice())
            stamp(e, {});
    }

    void cellChanged(const ToolEvent &e) override
    {
        if (m_brushing) {
            stamp(e, edit::line(m_lastCell, e.cell)); // no gaps between two mouse positions
            m_lastCell = e.cell;
            return;
        }
        if (m_moveFrom) {
            glm::ivec3 by = e.cell - *m_moveFrom;
            by[m_moveAxis] = 0; // in the slice's plane
            if (by != m_moveBy) {
                m_moveBy = by;
                m_dragged = true; // (back where it started is still a drag: no click)
                Q_EMIT previewChanged();
            }
            return;
        }
        BoxGestureTool::cellChanged(e);
    }

    void release(const ToolEvent &e) override
    {
        if (m_brushing) {
            endBrush();
            return;
        }
        if (m_moveFrom) {
            setBusy(false);
            const bool dragged = m_moveBy != glm::ivec3(0) || m_dragged;
            m_moveFrom.reset();
            m_dragged = false;
            if (!dragged) {
                select(m_pressed); // a click: as anywhere else (a box then ends below)
            } else {
                if (m_moveBy != glm::ivec3(0) && !document()->moveSelection(m_moveBy))
                    QApplication::beep(); // it would leave the grid
                Q_EMIT previewChanged();
                return;
            }
        }
        BoxGestureTool::release(e);
    }

    void cancel() override
    {
        if (m_brushing)
            endBrush(); // (what it selected stays, as a brush stroke's voxels do)
        if (m_moveFrom) {
            m_moveFrom.reset();
            Q_EMIT previewChanged();
        }
        BoxGestureTool::cancel();
    }

    std::optional<glm::ivec3> aim(const ToolEvent &e) const override
    {
        return state()->selectMode() == Mode::Pick ? std::nullopt : aimAt(e, false);
    }

    ToolPreview preview() const override
    {
        ToolPreview p = BoxGestureTool::preview();
        if (m_moveFrom) {
            p.moveOffset = m_moveBy;
            p.moveAxis = m_moveAxis;
        }
        return p;
    }

    QList<QAction *> options(ToolOptionsBar &bar) override
    {
        EditorState *s = state();
        return {bar.label(tr(" Select ")),
                bar.comboBox(QStringLiteral("SelectMode"),
                             {{tr("Pick and inspect"), int(Mode::Pick)}, {tr("Box"), int(Mode::Box)}, {tr("Magic wand"), int(Mode::Wand)},
                              {tr("By colour"), int(Mode::Colour)}, {tr("Brush"), int(Mode::Brush)}},
                             tr("What a click does: inspect a voxel, or select a box, the connected voxels of a colour, every voxel of a "
                                "colour, or the voxels a brush is dragged over (Shift adds to the selection, Ctrl takes from it)"),
                             [s] { return int(s->selectMode()); }, [s](int m) { s->setSelectMode(Mode(m)); }),
                bar.label(tr(" Depth ")),
                bar.spinBox(QStringLiteral("SelectDepth"), 1, 4096, tr(" layers"), tr("Layers a box dragged in a slice covers, from the slice upwards"),
                            [s] { return s->boxDepth(); }, [s](int n) { s->setBoxDepth(n); }, QString(), tr(" layer")),
                bar.comboBox(QStringLiteral("SelectConnectivity"), {{tr("Faces (6)"), 6}, {tr("Faces, edges, corners (26)"), 26}},
                             tr("Which neighbours the magic wand spreads to"), [s] { return s->selectConnectivity(); },
                             [s](int n) { s->setSelectConnectivity(n); }),
                bar.label(tr(" Tolerance ")),
                bar.spinBox(QStringLiteral("SelectTolerance"), -1, 255, QString(),
                            tr("How far a voxel's colour may be from the clicked one's (per channel, 0 to 255)"), [s] { return s->selectTolerance(); },
                            [s](int t) { s->setSelectTolerance(t); }, tr("any colour")),
                bar.label(tr(" Brush ")),
                bar.spinBox(QStringLiteral("SelectBrushSize"), 1, EditorState::MaxBrush, tr(" voxels"),
                            tr("The brush's size in Brush mode ([ and ] change it); its shape is the brush tools'"),
                            [s] { return s->brushSize(); }, [s](int n) { s->setBrushSize(n); }, QString(), tr(" voxel"))};
    }

private:
    static Document::SelectOp op(const ToolEvent &e)
    {
        if (e.modifiers & Qt::ShiftModifier)
            return Document::SelectOp::Add;
        if (e.modifiers & Qt::ControlModifier)
            return Document::SelectOp::Subtract;
        return Document::SelectOp::Replace;
    }

    /// The occupied voxel clicked: the slice's cell, or the voxel hit in 3D.
    std::optional<glm::ivec3> voxelAt(const ToolEvent &e) const
    {
        const std::optional<glm::ivec3> v = e.inSlice() ? std::optional<glm::ivec3>(e.cell) : aimAt(e, false);
        return v && document()->grid().isOn(*v) ? v : std::nullopt;
    }

    void pick(const ToolEvent &e)
    {
        Document *d = document();
        if (!d->hasGrid())
            return;
        std::optional<glm::ivec3> v;
        if (e.inSlice()) {
            if (d->grid().spec().contains(e.cell)) {
                d->setCursor(e.cell); // the other two slices go through the clicked voxel
                v = e.cell;
            }
        } else if (e.hitsVoxel()) {
            v = e.hit->voxel;
        }
        d->select(v && d->grid().isOn(*v) ? v : std::nullopt);
        if (!e.inSlice() && d->selection())
            d->setCursor(*v); // the slices go to the voxel picked in 3D
    }

    /// Selects (or takes away) the voxels under the brush at @p centres (a slice's cells, flat
    /// in it), or in 3D at the voxel hit.
    void stamp(const ToolEvent &e, const std::vector<glm::ivec3> &centres)
    {
        Document *d = document();
        std::vector<glm::ivec3> at = centres;
        if (!e.inSlice()) {
            at.clear();
            if (e.hitsVoxel())
                at.push_back(e.hit->voxel);
        }
        VoxelMask cells;
        for (const glm::ivec3 &c : at)
            for (const glm::ivec3 &p : edit::brush(c, state()->brushSize(), state()->brushShape(), e.inSlice() ? e.axis : -1))
                if (d->grid().spec().contains(p) && d->grid().isOn(p))
                    cells.insert(p);
        if (!cells.empty() || m_brushOp == Document::SelectOp::Replace)
            d->changeSelection(std::move(cells), m_brushOp, tr("Brush Select"));
    }

    void endBrush()
    {
        m_brushing = false;
        setBusy(false);
        document()->endStroke();
    }

    void boxMade(const BoxGesture::Box &box, const ToolEvent &e) override
    {
        // Two corners in 3D take the second click's modifiers; a rectangle, the press's.
        document()->changeSelection(document()->occupiedInBox(box.first, box.second), e.inSlice() ? m_op : op(e), tr("Select Box"));
    }

    Document::SelectOp m_op = Document::SelectOp::Replace;
    std::optional<glm::ivec3> m_moveFrom; // the cell a drag of the selection started on
    ToolEvent m_pressed;                   // its press, for a click that does not drag
    bool m_dragged = false;
    bool m_brushing = false;               // a brush stroke (Brush mode) is under way
    Document::SelectOp m_brushOp = Document::SelectOp::Add;
    glm::ivec3 m_lastCell{0};
    glm::ivec3 m_moveBy{0};
    int m_moveAxis = 2;
};
} // namespace

ToolInfo selectTool()
{
    return {QStringLiteral("select"), QT_TRANSLATE_NOOP("Tools", "&Select"),
            QT_TRANSLATE_NOOP("Tools", "Inspect voxels, or select them by box, magic wand or colour (Shift adds, Ctrl takes away)"),
            QKeySequence(Qt::Key_V), [](Document *d, EditorState *s) { return std::make_unique<Select>(d, s); }};
}

} // namespace voxsmith
