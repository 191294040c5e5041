// Box: adds, erases or paints a box. In a slice, drag a rectangle (it covers the box depth's
// layers from the slice upwards); in 3D, click two corners (adding starts on the empty side
// of the face, erasing and painting on the voxel).
#include "boxgesture.h"
#include "edittool.h"
#include "tooloptionsbar.h"

#include <glm/common.hpp>

namespace voxsmith {

namespace {
class Box : public BoxGestureTool
{
public:
    using BoxGestureTool::BoxGestureTool;

    void press(const ToolEvent &e) override { pressBox(e); }

    std::optional<glm::ivec3> aim(const ToolEvent &e) const override { return aimAt(e, state()->boxMode() == EditorState::Mode::Add); }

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
    void boxMade(const BoxGesture::Box &box, const ToolEvent &) override
    {
        document()->editBox(state()->boxMode(), box.first, box.second, state()->colour());
    }
};
} // namespace

ToolInfo boxTool()
{
    return {QStringLiteral("box"), QT_TRANSLATE_NOOP("Tools", "&Box"),
            QT_TRANSLATE_NOOP("Tools", "Add, erase or paint a box: drag a rectangle in a slice, or click two corners in 3D"),
            QKeySequence(Qt::Key_R), [](Document *d, EditorState *s) { return std::make_unique<Box>(d, s); }};
}

} // namespace voxsmith
