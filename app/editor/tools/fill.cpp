// Fill: paints or erases the occupied voxels connected to the one under the mouse.
#include "edittool.h"
#include "tooloptionsbar.h"

#include <glm/common.hpp>

namespace voxsmith {

namespace {
class Fill : public EditTool
{
public:
    using EditTool::EditTool;

    void press(const ToolEvent &e) override
    {
        if (!document()->hasGrid())
            return;
        const std::optional<glm::ivec3> seed = e.inSlice() ? std::optional<glm::ivec3>(e.cell) : aim(e);
        if (!seed || !document()->grid().isOn(*seed))
            return;
        const int plane = e.inSlice() && state()->fillInPlane() ? e.axis : -1;
        document()->floodFill(*seed, edit::FloodOptions{state()->fillConnectivity(), state()->fillTolerance(), plane}, state()->fillMode(),
                              state()->colour());
    }

    QList<QAction *> options(ToolOptionsBar &bar) override
    {
        EditorState *s = state();
        return {bar.label(tr(" Fill ")),
                bar.modeBox(QStringLiteral("FillMode"), false, [s] { return s->fillMode(); }, [s](EditorState::Mode m) { s->setFillMode(m); }),
                bar.comboBox(QStringLiteral("FillConnectivity"), {{tr("Faces (6)"), 6}, {tr("Faces, edges, corners (26)"), 26}},
                             tr("Which neighbours the fill spreads to"), [s] { return s->fillConnectivity(); }, [s](int n) { s->setFillConnectivity(n); }),
                bar.label(tr(" Tolerance ")),
                bar.spinBox(QStringLiteral("FillTolerance"), -1, 255, QString(),
                            tr("How far a voxel's colour may be from the clicked one's (per channel, 0 to 255)"), [s] { return s->fillTolerance(); },
                            [s](int t) { s->setFillTolerance(t); }, tr("any colour")),
                bar.checkBox(QStringLiteral("FillInPlane"), tr("In slice only"), tr("In a slice view, fill only within the slice"),
                             [s] { return s->fillInPlane(); }, [s](bool on) { s->setFillInPlane(on); })};
    }
};
} // namespace

ToolInfo fillTool()
{
    return {QStringLiteral("fill"), QT_TRANSLATE_NOOP("Tools", "&Fill"), QT_TRANSLATE_NOOP("Tools", "Paint or erase the connected voxels under the mouse"),
            QKeySequence(Qt::Key_G), [](Document *d, EditorState *s) { return std::make_unique<Fill>(d, s); }};
}

} // namespace voxsmith
