// Erase: removes the voxels under the brush.
#include "brushtool.h"

namespace voxsmith {

namespace {
class Erase : public BrushTool
{
public:
    using BrushTool::BrushTool;

protected:
    void apply(const std::vector<glm::ivec3> &voxels) override { document()->eraseVoxels(voxels); }
};
} // namespace

ToolInfo eraseTool()
{
    return {QStringLiteral("erase"), QT_TRANSLATE_NOOP("Tools", "&Erase"), QT_TRANSLATE_NOOP("Tools", "Remove voxels"),
            QKeySequence(Qt::Key_E), [](Document *d, EditorState *s) { return std::make_unique<Erase>(d, s); }};
}

} // namespace voxsmith
