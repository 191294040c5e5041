// Pencil: adds voxels in the current colour, on the face under the mouse in 3D, at the cell in a slice.
#include "brushtool.h"

namespace voxsmith {

namespace {
class Pencil : public BrushTool
{
public:
    using BrushTool::BrushTool;

protected:
    bool addsOnTop() const override { return true; }
    void apply(const std::vector<glm::ivec3> &voxels) override { document()->addVoxels(voxels, state()->colour()); }
};
} // namespace

ToolInfo pencilTool()
{
    return {QStringLiteral("pencil"), QT_TRANSLATE_NOOP("Tools", "&Pencil"),
            QT_TRANSLATE_NOOP("Tools", "Add voxels in the current colour: on the face under the mouse in 3D, at the cell in a slice"),
            QKeySequence(Qt::Key_P), [](Document *d, EditorState *s) { return std::make_unique<Pencil>(d, s); }};
}

} // namespace voxsmith
