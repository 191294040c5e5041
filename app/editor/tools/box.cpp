// Box: adds, erases or paints a box. In a slice, drag a rectangle (it covers the box depth's
// layers from the slice upwards); in 3D, click two corners (adding starts on the empty side
// of the face, erasing and painting on the voxel).
#include "boxgesture.h"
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
        if (const auto box = m_gesture.press(e, aim(e)))
            document()->editBox(state()->boxMode(), box->first, box->second, state()->colour());
        setBusy(m_gesture.dragging());
        Q_EMIT previewChanged();
    }

    void cellChanged(const ToolEvent &e) override
    {
        if (m_gesture.cellChanged(e))
            Q_EMIT previewChanged();
    }

    void release(const ToolEvent &e) override
    {
        setBusy(false);
        if (const auto box = m_gesture.release(e, state()->boxDepth())) {
            document()->editBox(state()->boxMode(), box->first, box->second, state()->colour());
            Q_EMIT previewChanged();
        }
    }

    void cancel() override
    {
        setBusy(false);
        if (m_gesture.cancel())
            Q_EMIT previewChanged();
    }

    std::optional<glm::ivec3> aim(const ToolEvent &e) const override { return aimAt(e, state()->boxMode() == EditorState::Mode::Add); }

    ToolPreview preview() const override { return m_gesture.preview(); }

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
    BoxGesture m_gesture;
};
} // namespace

ToolInfo boxTool()
{
    return {QStringLiteral("box"), QT_TRANSLATE_NOOP("Tools", "&Box"),
            QT_TRANSLATE_NOOP("Tools", "Add, erase or paint a box: drag a rectangle in a slice, or click two corners in 3D"),
            QKeySequence(Qt::Key_R), [](Document *d, EditorState *s) { return std::make_unique<Box>(d, s); }};
}

} // namespace voxsmith
