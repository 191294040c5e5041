// Shape: a line, an ellipsoid or a cylinder, filled or hollow, in the current colour and
// mirrored as the brush is. In a slice, drag: a line from the press to the release, or a
// shape filling the rectangle over the depth's layers (a cylinder stands across the slice);
// in 3D, click two corners (on the model or the floor): the line between them, or the shape
// filling their box (a cylinder stands on the up axis).
#include "boxgesture.h"
#include "edittool.h"
#include "tooloptionsbar.h"

namespace voxsmith {

namespace {
class Shape : public BoxGestureTool
{
public:
    using BoxGestureTool::BoxGestureTool;
    using Kind = EditorState::ShapeKind;

    void press(const ToolEvent &e) override { pressBox(e); }

    std::optional<glm::ivec3> aim(const ToolEvent &e) const override { return aimAt(e, true); }
    QList<QAction *> options(ToolOptionsBar &bar) override
    {
        EditorState *s = state();
        return {bar.label(tr(" Shape ")),
                bar.comboBox(QStringLiteral("ShapeKind"), {{tr("Line"), int(Kind::Line)}, {tr("Ellipsoid"), int(Kind::Ellipsoid)}, {tr("Cylinder"), int(Kind::Cylinder)}},
                             tr("What to draw between the two corners"), [s] { return int(s->shapeKind()); },
                             [s](int k) { s->setShapeKind(Kind(k)); }),
                bar.checkBox(QStringLiteral("ShapeHollow"), tr("Hollow"), tr("An ellipsoid or cylinder as a shell one voxel thick"),
                             [s] { return s->shapeHollow(); }, [s](bool on) { s->setShapeHollow(on); }),
                bar.label(tr(" Depth ")),
                bar.spinBox(QStringLiteral("ShapeDepth"), 1, 4096, tr(" layers"), tr("Layers a shape dragged in a slice covers, from the slice upwards"),
                            [s] { return s->boxDepth(); }, [s](int n) { s->setBoxDepth(n); }, QString(), tr(" layer"))};
    }

private:
    void boxMade(const BoxGesture::Box &box, const ToolEvent &e) override
    {
        if (e.inSlice()) // a line in a slice goes from the press to the release, in the slice
            draw(box.first, box.second, gesture().axis(), {gesture().start(), e.cell});
        else
            draw(box.first, box.second, document()->upAxis(), box);
    }

    /// The shape in the box from @p lo to @p hi (a cylinder along @p axis), or the line
    /// between @p ends; mirrored, added in the current colour as one step.
    void draw(const glm::ivec3 &lo, const glm::ivec3 &hi, int axis, const BoxGesture::Box &ends)
    {
        std::vector<glm::ivec3> voxels;
        QString name;
        switch (state()->shapeKind()) {
        case Kind::Line:
            voxels = edit::line(ends.first, ends.second);
            name = tr("Line");
            break;
        case Kind::Ellipsoid:
            voxels = edit::ellipsoid(lo, hi, state()->shapeHollow());
            name = tr("Ellipsoid");
            break;
        case Kind::Cylinder:
            voxels = edit::cylinder(lo, hi, axis < 0 ? document()->upAxis() : axis, state()->shapeHollow());
            name = tr("Cylinder");
            break;
        }
        document()->addShape(edit::mirrored(voxels, state()->mirror(), document()->grid().spec().dims), state()->colour(), name);
    }

};
} // namespace

ToolInfo shapeTool()
{
    return {QStringLiteral("shape"), QT_TRANSLATE_NOOP("Tools", "S&hape"),
            QT_TRANSLATE_NOOP("Tools", "Draw a line, an ellipsoid or a cylinder: drag in a slice, or click two corners in 3D"),
            QKeySequence(Qt::Key_L), [](Document *d, EditorState *s) { return std::make_unique<Shape>(d, s); }};
}

} // namespace voxsmith
