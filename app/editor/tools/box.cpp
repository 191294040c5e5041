// Box: adds, erases or paints a box. In a slice, drag a rectangle (it covers the box depth's
// layers from the slice upwards); in 3D, click two corners (adding starts on the empty side
// of the face, erasing and painting on the voxel).
#include "edittool.h"
#include "tooloptionsbar.h"

#include <glm/common.hpp>

namespace voxsmith {

namespace {
class Box : public EditTool
{
public:
    using EditTool::EditTool;

    void press(const ToolEvent &e) override
    {
        if (!document()->hasGrid())
            return;
        if (e.inSlice()) {
            setBusy(true);
            m_axis = e.axis;
            m_start = m_end = e.cell;
        } else if (const auto corner = aim(e)) {
            if (!m_corner) {
                m_corner = corner;
            } else {
                const glm::ivec3 a = *m_corner;
                m_corner.reset();
                document()->editBox(state()->boxMode(), a, *corner, state()->colour());
            }
        }
        Q_EMIT previewChanged();
    }

    void cellChanged(const ToolEvent &e) override
    {
        if (isBusy() && m_end != e.cell) {
            m_end = e.cell;
            Q_EMIT previewChanged();
        }
    }

    void release(const ToolEvent &e) override
    {
        if (!isBusy())
            return;
        setBusy(false);
        glm::ivec3 lo = glm::min(m_start, e.cell), hi = glm::max(m_start, e.cell);
        lo[m_axis] = m_start[m_axis];
        hi[m_axis] = m_start[m_axis] + state()->boxDepth() - 1;
        document()->editBox(state()->boxMode(), lo, hi, state()->colour());
        Q_EMIT previewChanged();
    }

    void cancel() override
    {
        if (!isBusy() && !m_corner)
            return;
        setBusy(false);
        m_corner.reset();
        Q_EMIT previewChanged();
    }

    std::optional<glm::ivec3> aim(const ToolEvent &e) const override { return aimAt(e, state()->boxMode() == EditorState::Mode::Add); }

    ToolPreview preview() const override
    {
        ToolPreview p;
        if (isBusy()) {
            p.box = {glm::min(m_start, m_end), glm::max(m_start, m_end)};
            p.boxAxis = m_axis;
        }
        p.corner = m_corner;
        return p;
    }

    QList<QAction *> options(ToolOptionsBar &bar) override
    {
        EditorState *s = state();
        return {bar.label(tr(" Box ")),
                bar.modeBox(QStringLiteral("BoxMode"), true, [s] { return s->boxMode(); }, [s](EditorState::Mode m) { s->setBoxMode(m); }),
                bar.label(tr(" Depth ")),
                bar.spinBox(QStringLiteral("BoxDepth"), 1, 4096, tr(" layers"), tr("Layers a box dragged in a slice covers, from the slice upwards"),
                            [s] { return s->boxDepth(); }, [s](int n) { s->setBoxDepth(n); }, QString(), tr(" layer"))};
    }

private:
    int m_axis = 2;
    glm::ivec3 m_start{0}, m_end{0};
    std::optional<glm::ivec3> m_corner;
};
} // namespace

ToolInfo boxTool()
{
    return {QStringLiteral("box"), QT_TRANSLATE_NOOP("Tools", "&Box"),
            QT_TRANSLATE_NOOP("Tools", "Add, erase or paint a box: drag a rectangle in a slice, or click two corners in 3D"),
            QKeySequence(Qt::Key_R), [](Document *d, EditorState *s) { return std::make_unique<Box>(d, s); }};
}

} // namespace voxsmith
