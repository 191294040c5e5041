// Paint: recolours the occupied voxels under the brush, keeping their normals.
#include "brushtool.h"

namespace voxsmith {

namespace {
class Paint : public BrushTool
{
public:
    using BrushTool::BrushTool;

protected:
    void apply(const std::vector<glm::ivec3> &voxels) override { document()->paintVoxels(voxels, state()->colour()); }
};
} // namespace

ToolInfo paintTool()
{
    return {QStringLiteral("paint"), QT_TRANSLATE_NOOP("Tools", "P&aint"), QT_TRANSLATE_NOOP("Tools", "Recolour existing voxels"),
            QKeySequence(Qt::Key_B), [](Document *d, EditorState *s) { return std::make_unique<Paint>(d, s); }};
}

} // namespace voxsmith
