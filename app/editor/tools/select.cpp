// Select: a click selects the voxel under the mouse (the inspector shows it); in a slice it also
// moves the other two slices there, in 3D the slices go to the voxel picked. The left button
// otherwise navigates: it pans a slice and orbits the 3D view.
#include "edittool.h"

namespace voxsmith {

namespace {
class Select : public EditTool
{
public:
    using EditTool::EditTool;

    bool takesLeftButton() const override { return false; }
    bool editsVoxels() const override { return false; }
    Qt::CursorShape cursor() const override { return Qt::ArrowCursor; }

    void click(const ToolEvent &e) override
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
        } else if (e.hit) {
            v = e.hit->voxel;
        }
        d->select(v && d->grid().isOn(*v) ? v : std::nullopt);
        if (!e.inSlice() && d->selection())
            d->setCursor(*v); // the slices go to the voxel picked in 3D
    }
};
} // namespace

ToolInfo selectTool()
{
    return {QStringLiteral("select"), QT_TRANSLATE_NOOP("Tools", "&Select"),
            QT_TRANSLATE_NOOP("Tools", "Select and inspect voxels; click a slice to move the other two there"), QKeySequence(Qt::Key_V),
            [](Document *d, EditorState *s) { return std::make_unique<Select>(d, s); }};
}

} // namespace voxsmith
