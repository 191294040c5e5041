// Eyedropper: makes the colour of the voxel under the mouse the current colour.
#include "edittool.h"

namespace voxsmith {

namespace {
class Eyedropper : public EditTool
{
public:
    using EditTool::EditTool;

    bool editsVoxels() const override { return false; }

    void press(const ToolEvent &e) override
    {
        if (!document()->hasGrid())
            return;
        const std::optional<glm::ivec3> at = e.inSlice() ? std::optional<glm::ivec3>(e.cell) : aim(e);
        if (at)
            if (const auto a = document()->grid().voxel(*at))
                state()->setColour(a->colour);
    }
};
} // namespace

ToolInfo eyedropperTool()
{
    return {QStringLiteral("eyedropper"), QT_TRANSLATE_NOOP("Tools", "E&yedropper"), QT_TRANSLATE_NOOP("Tools", "Take the colour of the voxel under the mouse"),
            QKeySequence(Qt::Key_I), [](Document *d, EditorState *s) { return std::make_unique<Eyedropper>(d, s); }};
}

} // namespace voxsmith
