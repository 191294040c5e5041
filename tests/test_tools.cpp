// The editing tools without a window: each tool driven by synthetic ToolEvents, as the slice
// views and the 3D view make them, against a Document; strokes, brush sizes, mirror, boxes in
// a slice and in 3D, fill, eyedropper, select, and the undo step of each.
#include "testutil.h"

#include "document/document.h"
#include "document/editops.h"
#include "tools/brushtool.h"
#include "tools/edittool.h"

#include <QSignalSpy>
#include <QTest>

#include <set>

using namespace voxsmith;

namespace {

constexpr Rgba8 Red{220, 30, 30, 255};
constexpr Rgba8 Blue{30, 30, 220, 255};

/// A grid of @p n voxels a side with its bottom layer (z = 0) filled in red.
VoxelGrid floorGrid(int n = 32)
{
    GridSpec spec;
    spec.dims = glm::ivec3(n);
    VoxelGrid g(spec);
    g.setHasColour(true);
    for (int x = 0; x < n; ++x)
        for (int y = 0; y < n; ++y)
            g.setVoxel({x, y, 0}, VoxelAttributes{Red});
    return g;
}

/// A document, its editor state and its tools, as one window has them.
struct Editor
{
    Document doc;
    EditorState state;
    ToolBox tools{&doc, &state};

    explicit Editor(VoxelGrid grid = floorGrid())
    {
        doc.setGrid(std::move(grid), QStringLiteral("test"));
        state.setColour(Blue);
    }
    EditTool *use(const char *id)
    {
        state.setTool(QString::fromLatin1(id));
        return tools.current();
    }
};

/// A slice view's event at @p cell in the slice across @p axis.
ToolEvent sliceEvent(const glm::ivec3 &cell, int axis = 2)
{
    ToolEvent e;
    e.view = ToolEvent::View::Slice;
    e.axis = axis;
    e.slice = cell[axis];
    e.cell = cell;
    e.button = Qt::LeftButton;
    return e;
}

/// The 3D view looking straight down -Z at the grid, a voxel 4 pixels wide: the mouse over
/// voxel column (x, y) is at pixel (4x + 2, 4y + 2), so a stroke's path is a path over the floor.
/// @p at and @p last are voxel columns.
constexpr double Pixels = 4.0;
ToolEvent topEvent(const Document &doc, QPointF at, QPointF last)
{
    ToolEvent e;
    e.view = ToolEvent::View::Volume;
    e.pos = at * Pixels + QPointF(2, 2);
    e.lastPos = last * Pixels + QPointF(2, 2);
    e.rayAt = [](QPointF p) { return std::optional<edit::Ray>(edit::Ray{{p.x() / Pixels, p.y() / Pixels, 1000.0}, {0.0, 0.0, -1.0}, 2000.0}); };
    e.hit = edit::castRayOrFloor(doc.grid(), *e.rayAt(e.pos), doc.upAxis());
    e.button = Qt::LeftButton;
    return e;
}

/// A slice stroke through @p cells: press on the first, the cell changing to each next, release.
void sliceStroke(ToolBox &tools, const std::vector<glm::ivec3> &cells, int axis = 2)
{
    tools.press(sliceEvent(cells.front(), axis));
    for (std::size_t i = 1; i < cells.size(); ++i)
        tools.move(sliceEvent(cells[i], axis));
    tools.release(sliceEvent(cells.back(), axis));
}

std::set<std::tuple<int, int, int>> voxelsAbove(const VoxelGrid &g, int z)
{
    std::set<std::tuple<int, int, int>> out;
    g.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        if (p.z >= z)
            out.insert({p.x, p.y, p.z});
    });
    return out;
}

} // namespace

class TestTools : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void registryListsEveryToolOnce();
    void toolBoxFollowsTheState();
    void pencilStrokeInASliceHasNoGaps();
    void brushSizeAndMirrorInASlice();
    void wideBrushStrokeCoversItsBand();
    void eraseAndPaintStrokes();
    void pencilIn3dBuildsOnTheSurfaceItStartedOn();
    void paintIn3dRecoloursTheHitVoxels();
    void boxInASliceCoversItsDepth();
    void boxIn3dTakesTwoCorners();
    void halfMadeBoxIsDroppedOnEscToolChangeAndNewGrid();
    void fillInASliceAndIn3d();
    void eyedropperTakesTheColour();
    void selectMovesTheCursorAndSelects();
    void toolsAimWhereTheyAct();
    void fillTakesTheClickedColourAtFirst();
    void selectBoxInASliceWithShiftAndCtrl();
    void selectBoxIn3dWandAndColour();
    void drawingOnTheFloorOfAnEmptyGrid();
    void shapesLineEllipsoidAndCylinder();
    void extrudePullsAFaceOutAndPushesItIn();
    void brushSelectionIsOneStep();
};

void TestTools::registryListsEveryToolOnce()
{
    const std::vector<ToolInfo> &all = toolRegistry();
    QCOMPARE(int(all.size()), 9);
    std::set<QString> ids, keys;
    Document doc;
    EditorState state;
    for (const ToolInfo &t : all) {
        QVERIFY2(ids.insert(t.id).second, qPrintable(t.id));
        QVERIFY2(keys.insert(t.shortcut.toString()).second, qPrintable(t.shortcut.toString()));
        QVERIFY(!t.title().isEmpty() && !t.title().contains(QLatin1Char('&')));
        QVERIFY2(t.toolTip().contains(QStringLiteral("(%1)").arg(t.shortcut.toString(QKeySequence::NativeText))), qPrintable(t.toolTip()));
        QVERIFY(t.make(&doc, &state) != nullptr);
    }
    QCOMPARE(all.front().id, QStringLiteral("select")); // the state's default tool
}

void TestTools::toolBoxFollowsTheState()
{
    Editor ed;
    QCOMPARE(ed.tools.current()->objectName(), QStringLiteral("select"));
    QSignalSpy changed(&ed.tools, &ToolBox::currentChanged);
    ed.state.setTool(QStringLiteral("fill"));
    QCOMPARE(ed.tools.current(), ed.tools.tool(QStringLiteral("fill")));
    QCOMPARE(changed.size(), 1);
    ed.state.setBrushSize(5); // not a tool change
    QCOMPARE(changed.size(), 1);
    ed.state.setTool(QStringLiteral("no-such-tool")); // old settings: the first tool
    QCOMPARE(ed.tools.current()->objectName(), QStringLiteral("select"));
    QVERIFY(!ed.tools.tool(QStringLiteral("select"))->takesLeftButton());
    QVERIFY(ed.tools.tool(QStringLiteral("pencil"))->takesLeftButton());
    QVERIFY(!ed.tools.tool(QStringLiteral("eyedropper"))->editsVoxels());
}

void TestTools::pencilStrokeInASliceHasNoGaps()
{
    Editor ed;
    ed.use("pencil");
    const std::uint64_t before = ed.doc.grid().voxelCount();
    // The mouse jumps from x = 2 to x = 10 between two events: the cells between are drawn too.
    sliceStroke(ed.tools, {{2, 4, 5}, {3, 4, 5}, {10, 4, 5}});
    QCOMPARE(ed.doc.grid().voxelCount(), before + 9);
    for (int x = 2; x <= 10; ++x) {
        QVERIFY(ed.doc.grid().isOn({x, 4, 5}));
        QCOMPARE(ed.doc.grid().voxel({x, 4, 5})->colour, Blue);
    }
    QCOMPARE(ed.doc.undoStack()->count(), 1); // one stroke, one step
    QVERIFY(!ed.doc.inStroke());
    ed.doc.undoStack()->undo();
    QCOMPARE(ed.doc.grid().voxelCount(), before);
}

void TestTools::brushSizeAndMirrorInASlice()
{
    Editor ed;
    ed.use("pencil");
    ed.state.setBrushSize(3);
    ed.state.setMirror(1); // across the middle X plane
    sliceStroke(ed.tools, {{5, 10, 7}});
    // A flat 3 x 3 square in the Z slice, and its mirror image at x = 31 - x.
    const auto added = voxelsAbove(ed.doc.grid(), 1);
    QCOMPARE(int(added.size()), 18);
    for (int x : {4, 5, 6, 25, 26, 27})
        for (int y : {9, 10, 11})
            QVERIFY2(added.count({x, y, 7}), qPrintable(QStringLiteral("(%1, %2, 7)").arg(x).arg(y)));
    // A sphere brush in a slice is a disc.
    ed.doc.undoStack()->undo();
    ed.state.setMirror(0);
    ed.state.setBrushSize(5);
    ed.state.setBrushShape(EditorState::Shape::Sphere);
    sliceStroke(ed.tools, {{15, 15, 9}});
    QCOMPARE(voxelsAbove(ed.doc.grid(), 1).size(), edit::brush({15, 15, 9}, 5, EditorState::Shape::Sphere, 2).size());
    QVERIFY(voxelsAbove(ed.doc.grid(), 1).size() < 25);
}

void TestTools::wideBrushStrokeCoversItsBand()
{
    // Stamps are a quarter of the brush apart (not one per cell), and still leave no gap.
    Editor ed(floorGrid(64));
    ed.use("pencil");
    ed.state.setBrushSize(8);
    auto *brush = qobject_cast<BrushTool *>(ed.tools.current());
    QVERIFY(brush);
    QCOMPARE(brush->spacing(), 2);
    sliceStroke(ed.tools, {{10, 20, 30}, {40, 20, 30}});
    // Brush of 8 centred on c covers c-3 .. c+4.
    const auto added = voxelsAbove(ed.doc.grid(), 1);
    QCOMPARE(int(added.size()), (40 + 4 - (10 - 3) + 1) * 8);
    for (int x = 7; x <= 44; ++x)
        for (int y = 17; y <= 24; ++y)
            QVERIFY(added.count({x, y, 30}));
}

void TestTools::eraseAndPaintStrokes()
{
    Editor ed;
    ed.use("erase");
    sliceStroke(ed.tools, {{0, 3, 0}, {31, 3, 0}});
    for (int x = 0; x < 32; ++x)
        QVERIFY(!ed.doc.grid().isOn({x, 3, 0}));
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(32 * 31));
    ed.use("paint");
    ed.state.setColour(Blue);
    sliceStroke(ed.tools, {{4, 0, 0}, {4, 31, 0}});
    int blue = 0;
    ed.doc.grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        if (a.colour == Blue) {
            ++blue;
            QCOMPARE(p.x, 4);
        }
    });
    QCOMPARE(blue, 31); // the erased voxel at (4, 3) stays off: paint adds nothing
    QCOMPARE(ed.doc.undoStack()->count(), 2);
    ed.doc.undoStack()->undo();
    ed.doc.undoStack()->undo();
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(32 * 32));
}

void TestTools::pencilIn3dBuildsOnTheSurfaceItStartedOn()
{
    // Looking down at the floor, a stroke back and forth over the same voxels adds one layer:
    // what the stroke added is passed through, not built on.
    Editor ed;
    ed.use("pencil");
    const Document &doc = ed.doc;
    ed.tools.press(topEvent(doc, {5, 5}, {5, 5}));
    ed.tools.move(topEvent(doc, {15, 5}, {5, 5}));
    ed.tools.move(topEvent(doc, {5, 5}, {15, 5}));
    ed.tools.move(topEvent(doc, {15, 6}, {5, 5}));
    ed.tools.release(topEvent(doc, {15, 6}, {15, 6}));
    const auto added = voxelsAbove(doc.grid(), 1);
    QVERIFY(added.size() >= 11);
    for (const auto &[x, y, z] : added)
        QCOMPARE(z, 1);
    for (int x = 5; x <= 15; ++x)
        QVERIFY(added.count({x, 5, 1}));
    QCOMPARE(ed.doc.undoStack()->count(), 1);
    // A new stroke starts on the new surface.
    ed.tools.press(topEvent(doc, {5, 5}, {5, 5}));
    ed.tools.release(topEvent(doc, {5, 5}, {5, 5}));
    QVERIFY(doc.grid().isOn({5, 5, 2}));
}

void TestTools::paintIn3dRecoloursTheHitVoxels()
{
    Editor ed;
    ed.use("paint");
    ed.state.setBrushSize(1);
    ed.tools.press(topEvent(ed.doc, {8, 8}, {8, 8}));
    ed.tools.release(topEvent(ed.doc, {8, 8}, {8, 8}));
    QCOMPARE(ed.doc.grid().voxel({8, 8, 0})->colour, Blue);
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(32 * 32));
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Paint"));
}

void TestTools::boxInASliceCoversItsDepth()
{
    Editor ed;
    EditTool *box = ed.use("box");
    ed.state.setBoxMode(EditorState::Mode::Add);
    ed.state.setBoxDepth(3);
    QSignalSpy preview(&ed.tools, &ToolBox::previewChanged);
    ed.tools.press(sliceEvent({2, 2, 4}));
    ed.tools.move(sliceEvent({5, 6, 4}));
    const ToolPreview p = box->preview();
    QVERIFY(p.box);
    QCOMPARE(p.boxAxis, 2);
    QCOMPARE(p.box->first, glm::ivec3(2, 2, 4));
    QCOMPARE(p.box->second, glm::ivec3(5, 6, 4));
    QVERIFY(preview.size() >= 2);
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(32 * 32)); // nothing until release
    ed.tools.release(sliceEvent({5, 6, 4}));
    QVERIFY(!box->preview().box);
    QCOMPARE(voxelsAbove(ed.doc.grid(), 1).size(), std::size_t(4 * 5 * 3));
    QVERIFY(ed.doc.grid().isOn({5, 6, 6}) && !ed.doc.grid().isOn({5, 6, 7}));
    // Dragged the other way round, in the X slice, erasing.
    ed.state.setBoxMode(EditorState::Mode::Erase);
    ed.state.setBoxDepth(1);
    ed.tools.press(sliceEvent({3, 6, 6}, 0));
    ed.tools.move(sliceEvent({3, 2, 4}, 0));
    ed.tools.release(sliceEvent({3, 2, 4}, 0));
    for (int y = 2; y <= 6; ++y)
        for (int z = 4; z <= 6; ++z)
            QVERIFY(!ed.doc.grid().isOn({3, y, z}));
    QCOMPARE(ed.doc.undoStack()->count(), 2);
}

void TestTools::boxIn3dTakesTwoCorners()
{
    Editor ed;
    EditTool *box = ed.use("box");
    ed.state.setBoxMode(EditorState::Mode::Add);
    ed.tools.press(topEvent(ed.doc, {3, 3}, {3, 3}));
    ed.tools.release(topEvent(ed.doc, {3, 3}, {3, 3}));
    // Adding starts on the empty side of the face.
    QCOMPARE(box->preview().corner, std::optional<glm::ivec3>(glm::ivec3(3, 3, 1)));
    QCOMPARE(ed.doc.undoStack()->count(), 0);
    ed.tools.press(topEvent(ed.doc, {6, 4}, {6, 4}));
    QVERIFY(!box->preview().corner);
    QCOMPARE(voxelsAbove(ed.doc.grid(), 1).size(), std::size_t(4 * 2));
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Box"));
    // Painting: the corners are the voxels hit.
    ed.state.setBoxMode(EditorState::Mode::Paint);
    ed.state.setColour(Red);
    ed.tools.press(topEvent(ed.doc, {10, 10}, {10, 10}));
    QCOMPARE(box->preview().corner, std::optional<glm::ivec3>(glm::ivec3(10, 10, 0)));
}

void TestTools::halfMadeBoxIsDroppedOnEscToolChangeAndNewGrid()
{
    Editor ed;
    EditTool *box = ed.use("box");
    ed.tools.press(topEvent(ed.doc, {3, 3}, {3, 3}));
    QVERIFY(box->preview().corner);
    ed.tools.cancel(); // Esc
    QVERIFY(!box->preview().corner);
    ed.tools.press(topEvent(ed.doc, {3, 3}, {3, 3}));
    ed.use("pencil");
    QVERIFY(!box->preview().corner);
    ed.use("box");
    ed.tools.press(sliceEvent({1, 1, 1}));
    QVERIFY(box->preview().box);
    ed.doc.setGrid(floorGrid(16));
    QVERIFY(!box->preview().box);
    QVERIFY(!box->isBusy());
}

void TestTools::fillInASliceAndIn3d()
{
    // Two layers: the floor and a second red layer at z = 1. A fill in the Z slice at z = 1
    // that stays in the slice paints one layer; in 3D it paints both.
    VoxelGrid g = floorGrid(16);
    for (int x = 0; x < 16; ++x)
        for (int y = 0; y < 16; ++y)
            g.setVoxel({x, y, 1}, VoxelAttributes{Red});
    Editor ed(g);
    ed.use("fill");
    ed.state.setFillMode(EditorState::Mode::Paint);
    ed.state.setFillInPlane(true);
    ed.tools.press(sliceEvent({4, 4, 1}));
    ed.tools.release(sliceEvent({4, 4, 1}));
    int blue = 0;
    ed.doc.grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { blue += a.colour == Blue && p.z == 1; });
    QCOMPARE(blue, 256);
    QCOMPARE(ed.doc.grid().voxel({4, 4, 0})->colour, Red);
    ed.doc.undoStack()->undo();
    // A click on an empty cell fills nothing.
    ed.tools.press(sliceEvent({4, 4, 5}));
    QCOMPARE(ed.doc.undoStack()->count(), 1); // the undone step, still there to redo
    QVERIFY(ed.doc.undoStack()->canRedo());
    // In 3D, erasing, the whole connected model goes.
    ed.state.setFillMode(EditorState::Mode::Erase);
    ed.tools.press(topEvent(ed.doc, {2, 2}, {2, 2}));
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(0));
    ed.doc.undoStack()->undo();
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(512));
}

void TestTools::eyedropperTakesTheColour()
{
    VoxelGrid g = floorGrid(16);
    const Rgba8 green{20, 200, 40, 255};
    g.setVoxel({7, 7, 0}, VoxelAttributes{green});
    Editor ed(g);
    ed.use("eyedropper");
    ed.tools.press(topEvent(ed.doc, {7, 7}, {7, 7}));
    QCOMPARE(ed.state.colour(), green);
    ed.tools.press(sliceEvent({2, 2, 0}));
    QCOMPARE(ed.state.colour(), Red);
    QCOMPARE(ed.state.recentColours().front(), Red);
    ed.tools.press(sliceEvent({2, 2, 9})); // empty: the colour stays
    QCOMPARE(ed.state.colour(), Red);
    QCOMPARE(ed.doc.undoStack()->count(), 0);
}

void TestTools::selectMovesTheCursorAndSelects()
{
    Editor ed;
    ed.use("select");
    ed.tools.click(sliceEvent({6, 7, 0}));
    QCOMPARE(ed.doc.cursor(), glm::ivec3(6, 7, 0));
    QCOMPARE(ed.doc.selection(), std::optional<glm::ivec3>(glm::ivec3(6, 7, 0)));
    // An empty voxel: the cursor goes there, nothing is selected.
    ed.tools.click(sliceEvent({6, 7, 3}));
    QCOMPARE(ed.doc.cursor(), glm::ivec3(6, 7, 3));
    QVERIFY(!ed.doc.selection());
    // In 3D the slices go to the voxel picked.
    ed.tools.click(topEvent(ed.doc, {12, 2}, {12, 2}));
    QCOMPARE(ed.doc.selection(), std::optional<glm::ivec3>(glm::ivec3(12, 2, 0)));
    QCOMPARE(ed.doc.cursor(), glm::ivec3(12, 2, 0));
    // Outside the grid: nothing selected, the cursor stays.
    ed.tools.click(sliceEvent({-3, 2, 0}));
    QVERIFY(!ed.doc.selection());
    QCOMPARE(ed.doc.cursor(), glm::ivec3(12, 2, 0));
}

void TestTools::toolsAimWhereTheyAct()
{
    Editor ed;
    const ToolEvent e = topEvent(ed.doc, {4, 9}, {4, 9});
    QVERIFY(e.hit);
    QCOMPARE(e.hit->normal, glm::ivec3(0, 0, 1));
    QCOMPARE(ed.use("pencil")->aim(e), std::optional<glm::ivec3>(glm::ivec3(4, 9, 1)));
    QCOMPARE(ed.use("erase")->aim(e), std::optional<glm::ivec3>(glm::ivec3(4, 9, 0)));
    ed.state.setBoxMode(EditorState::Mode::Add);
    QCOMPARE(ed.use("box")->aim(e), std::optional<glm::ivec3>(glm::ivec3(4, 9, 1)));
    ed.state.setBoxMode(EditorState::Mode::Erase);
    QCOMPARE(ed.use("box")->aim(e), std::optional<glm::ivec3>(glm::ivec3(4, 9, 0)));
    // A ray that misses the model aims at nothing.
    ToolEvent miss = e;
    miss.hit = edit::castRay(ed.doc.grid(), edit::Ray{{4.5, 9.5, 1000.0}, {0.0, 0.0, 1.0}, 2000.0});
    QVERIFY(!miss.hit);
    QVERIFY(!ed.use("pencil")->aim(miss));
}

void TestTools::fillTakesTheClickedColourAtFirst()
{
    // A floor of red with a blue square in it: a click on the red with the new state's fill
    // paints the red only (tolerance 0), not the whole connected model.
    VoxelGrid g = floorGrid(16);
    for (int x = 4; x < 8; ++x)
        for (int y = 4; y < 8; ++y)
            g.setVoxel({x, y, 0}, VoxelAttributes{Blue});
    Editor ed(g);
    QCOMPARE(ed.state.fillTolerance(), 0);
    const Rgba8 green{20, 200, 40, 255};
    ed.state.setColour(green);
    ed.use("fill");
    ed.tools.press(sliceEvent({0, 0, 0}));
    int painted = 0, blue = 0;
    ed.doc.grid().forEachVoxel([&](const glm::ivec3 &, const VoxelAttributes &a) {
        painted += a.colour == green;
        blue += a.colour == Blue;
    });
    QCOMPARE(painted, 256 - 16);
    QCOMPARE(blue, 16);
}

void TestTools::selectBoxInASliceWithShiftAndCtrl()
{
    Editor ed(floorGrid(16));
    EditTool *select = ed.use("select");
    QVERIFY(!select->takesLeftButton()); // Pick navigates with the left button
    ed.state.setSelectMode(EditorState::SelectMode::Box);
    QVERIFY(select->takesLeftButton());
    // A rectangle dragged in the Z slice at z = 0 selects the floor's voxels in it.
    sliceStroke(ed.tools, {{2, 2, 0}, {4, 3, 0}, {5, 6, 0}});
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(4 * 5));
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Select Box"));
    QVERIFY(!select->preview().box);
    // Shift adds another rectangle; Ctrl takes a column away.
    ToolEvent a = sliceEvent({10, 10, 0}), b = sliceEvent({11, 11, 0});
    a.modifiers = b.modifiers = Qt::ShiftModifier;
    ed.tools.press(a);
    ed.tools.move(b);
    QVERIFY(select->preview().box); // the rectangle shows while it is dragged
    ed.tools.release(b);
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(20 + 4));
    a = sliceEvent({2, 0, 0});
    b = sliceEvent({2, 15, 0});
    a.modifiers = b.modifiers = Qt::ControlModifier;
    ed.tools.press(a);
    ed.tools.release(b);
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(24 - 5));
    QVERIFY(!ed.doc.selectedCells().contains({2, 4, 0}) && ed.doc.selectedCells().contains({3, 4, 0}));
    // A plain drag replaces it; one above the floor selects nothing (no voxels there).
    sliceStroke(ed.tools, {{0, 0, 3}, {15, 15, 3}});
    QVERIFY(ed.doc.selectedCells().empty());
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(256)); // selecting edits nothing
    // Undo goes back through the selections.
    ed.doc.undoStack()->undo();
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(19));
}

void TestTools::selectBoxIn3dWandAndColour()
{
    VoxelGrid g = floorGrid(16);
    for (int x = 4; x < 8; ++x)
        for (int y = 4; y < 8; ++y)
            g.setVoxel({x, y, 0}, VoxelAttributes{Blue});
    g.setVoxel({12, 12, 0}, VoxelAttributes{Blue});
    Editor ed(g);
    ed.use("select");
    // Box in 3D: two corners clicked on the floor.
    ed.state.setSelectMode(EditorState::SelectMode::Box);
    ed.tools.press(topEvent(ed.doc, {1, 1}, {1, 1}));
    QVERIFY(ed.tools.current()->preview().corner);
    ed.tools.press(topEvent(ed.doc, {3, 2}, {3, 2}));
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(3 * 2));
    // Magic wand: the blue square connected to the clicked voxel, not the lone blue voxel.
    ed.state.setSelectMode(EditorState::SelectMode::Wand);
    ed.tools.press(sliceEvent({5, 5, 0}));
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(16));
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Magic Wand"));
    // With any colour, the wand takes the whole floor.
    ed.state.setSelectTolerance(-1);
    ed.tools.press(topEvent(ed.doc, {5, 5}, {5, 5}));
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(256));
    // By colour: every blue voxel, the lone one too; a click on nothing changes nothing.
    ed.state.setSelectTolerance(0);
    ed.state.setSelectMode(EditorState::SelectMode::Colour);
    ed.tools.press(sliceEvent({6, 6, 0})); // on the selection: a click selects on release (a drag would move it)
    ed.tools.release(sliceEvent({6, 6, 0}));
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(17));
    QVERIFY(ed.doc.selectedCells().contains({12, 12, 0}));
    const int steps = ed.doc.undoStack()->count();
    ed.tools.press(sliceEvent({6, 6, 5}));
    QCOMPARE(ed.doc.undoStack()->count(), steps);
    // Pick mode inspects again, as before.
    ed.state.setSelectMode(EditorState::SelectMode::Pick);
    ed.tools.click(sliceEvent({3, 3, 0}));
    QCOMPARE(*ed.doc.selection(), glm::ivec3(3, 3, 0));
}

void TestTools::drawingOnTheFloorOfAnEmptyGrid()
{
    GridSpec spec;
    spec.dims = glm::ivec3(16);
    Editor ed{VoxelGrid(spec)};
    ed.doc.setUpAxis(2); // the camera of topEvent looks down Z onto the floor at z = 0
    EditTool *pencil = ed.use("pencil");
    // Nothing to hit: the floor is there, and the aim is the cell on it.
    const ToolEvent at = topEvent(ed.doc, {3, 4}, {3, 4});
    QVERIFY(at.hit && !at.hitsVoxel());
    QCOMPARE(pencil->aim(at), std::optional<glm::ivec3>(glm::ivec3(3, 4, 0)));
    ed.tools.press(at);
    ed.tools.move(topEvent(ed.doc, {9, 4}, {3, 4}));
    ed.tools.release(topEvent(ed.doc, {9, 4}, {9, 4}));
    // A line on the floor (the brush steps along the path), then on the voxels drawn.
    QVERIFY(ed.doc.grid().isOn({3, 4, 0}) && ed.doc.grid().isOn({9, 4, 0}));
    for (int x = 3; x <= 9; ++x)
        QVERIFY2(ed.doc.grid().isOn({x, 4, 0}), qPrintable(QStringLiteral("x %1").arg(x)));
    QCOMPARE(ed.doc.undoStack()->count(), 1);
    ed.tools.press(topEvent(ed.doc, {3, 4}, {3, 4}));
    ed.tools.release(topEvent(ed.doc, {3, 4}, {3, 4}));
    QVERIFY(ed.doc.grid().isOn({3, 4, 1})); // on top of the voxel now under the mouse
    // Tools that act on voxels do nothing on the floor: Erase with a big brush next to them.
    const std::uint64_t count = ed.doc.grid().voxelCount();
    ed.state.setBrushSize(8);
    EditTool *erase = ed.use("erase");
    QVERIFY(!erase->aim(topEvent(ed.doc, {10, 5}, {10, 5})));
    ed.tools.press(topEvent(ed.doc, {10, 5}, {10, 5})); // the brush would reach (6..9, 4, 0)
    ed.tools.release(topEvent(ed.doc, {10, 5}, {10, 5}));
    QCOMPARE(ed.doc.grid().voxelCount(), count);
    // Outside the grid's box there is no floor.
    QVERIFY(!topEvent(ed.doc, {20, 4}, {20, 4}).hit);

    // With the slice planes shown (the cursor at x = 10), a ray across the grid that meets
    // no voxel and never comes down to the floor draws in the slice it reaches first, on the
    // side it comes from; the tools that act on voxels do nothing there.
    ToolEvent across;
    across.view = ToolEvent::View::Volume;
    across.planes = glm::ivec3(10, 99, 99); // (the other two planes lie outside: ignored)
    across.rayAt = [](QPointF p) { return std::optional<edit::Ray>(edit::Ray{{-100.0, p.x() + 0.5, p.y() + 0.5}, {1.0, 0.0, 0.0}, 1000.0}); };
    across.pos = QPointF(5, 7);
    across.button = Qt::LeftButton;
    across.hit = edit::castRayOrFloor(ed.doc.grid(), *across.rayAt(across.pos), ed.doc.upAxis(), nullptr, across.planes);
    QVERIFY(across.hit && across.hit->surface && !across.hitsVoxel());
    QVERIFY(!edit::castRayOrFloor(ed.doc.grid(), *across.rayAt(across.pos), ed.doc.upAxis())); // no planes: nothing
    QVERIFY(!erase->aim(across));
    pencil = ed.use("pencil");
    ed.state.setBrushSize(1);
    QCOMPARE(pencil->aim(across), std::optional<glm::ivec3>(glm::ivec3(10, 5, 7)));
    ed.tools.press(across);
    ed.tools.release(across);
    QVERIFY(ed.doc.grid().isOn({10, 5, 7}));
    // From the other side, the same slice's cell: the ray comes into it from +x.
    ToolEvent back = across;
    back.rayAt = [](QPointF p) { return std::optional<edit::Ray>(edit::Ray{{100.0, p.x() + 0.5, p.y() + 0.5}, {-1.0, 0.0, 0.0}, 1000.0}); };
    back.pos = QPointF(6, 7);
    back.hit = edit::castRayOrFloor(ed.doc.grid(), *back.rayAt(back.pos), ed.doc.upAxis(), nullptr, back.planes);
    QCOMPARE(pencil->aim(back), std::optional<glm::ivec3>(glm::ivec3(10, 6, 7)));
}

void TestTools::shapesLineEllipsoidAndCylinder()
{
    GridSpec spec;
    spec.dims = glm::ivec3(32);
    Editor ed{VoxelGrid(spec)};
    ed.doc.setUpAxis(2);
    ed.use("shape");
    // A line dragged in the Z slice: from the press to the release, no gaps, one step.
    ed.state.setShapeKind(EditorState::ShapeKind::Line);
    sliceStroke(ed.tools, {{2, 2, 5}, {6, 4, 5}, {12, 7, 5}});
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(11)); // 11 steps along X
    QVERIFY(ed.doc.grid().isOn({2, 2, 5}) && ed.doc.grid().isOn({12, 7, 5}));
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Line"));
    ed.doc.undoStack()->undo();
    // An ellipsoid filling a 9^3 box (a ball of radius 4.5 about the box's centre)...
    ed.state.setShapeKind(EditorState::ShapeKind::Ellipsoid);
    ed.state.setBoxDepth(9);
    sliceStroke(ed.tools, {{10, 10, 10}, {18, 18, 10}});
    const std::uint64_t ball = ed.doc.grid().voxelCount();
    QCOMPARE(ball, std::uint64_t(edit::ellipsoid({10, 10, 10}, {18, 18, 18}, false).size()));
    QVERIFY(ball > 300 && ball < 9 * 9 * 9); // about 4/3 pi 4.5^3 = 382
    QVERIFY(ed.doc.grid().isOn({14, 14, 14}) && !ed.doc.grid().isOn({10, 10, 10}));
    ed.doc.undoStack()->undo();
    // ... hollow: its shell only, its centre empty.
    ed.state.setShapeHollow(true);
    sliceStroke(ed.tools, {{10, 10, 10}, {18, 18, 10}});
    QVERIFY(ed.doc.grid().voxelCount() < ball && !ed.doc.grid().isOn({14, 14, 14}) && ed.doc.grid().isOn({14, 14, 10}));
    ed.doc.undoStack()->undo();
    // A cylinder in 3D between two corners on the floor stands on the up axis: one layer
    // here (the corners are both on the floor), a disc; mirrored in X as the brush is.
    ed.state.setShapeHollow(false);
    ed.state.setShapeKind(EditorState::ShapeKind::Cylinder);
    ed.state.setMirror(1);
    ed.tools.press(topEvent(ed.doc, {2, 2}, {2, 2}));
    QVERIFY(ed.tools.current()->preview().corner);
    ed.tools.press(topEvent(ed.doc, {8, 8}, {8, 8}));
    const std::size_t disc = edit::cylinder({2, 2, 0}, {8, 8, 0}, 2, false).size();
    QCOMPARE(ed.doc.grid().voxelCount(), std::uint64_t(2 * disc));
    QVERIFY(ed.doc.grid().isOn({5, 5, 0}) && ed.doc.grid().isOn({31 - 5, 5, 0}));
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Cylinder"));
    // A tall cylinder's cross sections are the same disc; its hollow form has open ends closed.
    const auto tall = edit::cylinder({0, 0, 0}, {6, 6, 9}, 2, false);
    QCOMPARE(tall.size(), 10 * edit::cylinder({0, 0, 0}, {6, 6, 0}, 2, false).size());
    const auto shell = edit::cylinder({0, 0, 0}, {6, 6, 9}, 2, true);
    QVERIFY(std::find(shell.begin(), shell.end(), glm::ivec3(3, 3, 0)) != shell.end());  // an end
    QVERIFY(std::find(shell.begin(), shell.end(), glm::ivec3(3, 3, 5)) == shell.end());  // inside
}

void TestTools::extrudePullsAFaceOutAndPushesItIn()
{
    Editor ed; // the red floor, 32 x 32 at z = 0
    // A blue voxel on the floor, and a selection-free face: the whole floor's top, but not the
    // blue voxel's top (another plane) nor the red voxel under it (its top face is covered).
    ed.doc.addVoxels({{20, 20, 1}}, Blue);
    ed.doc.undoStack()->clear();
    QCOMPARE(edit::faceRegion(ed.doc.grid(), {3, 3, 0}, 1).size(), std::size_t(32 * 32 - 1));
    QCOMPARE(edit::faceRegion(ed.doc.grid(), {20, 20, 1}, 1).size(), std::size_t(1));
    QVERIFY(edit::faceRegion(ed.doc.grid(), {20, 20, 0}, 1).empty());
    ed.use("extrude");
    // The mouse's ray runs along +X at a height of the pointer's y (voxel units): dragging
    // up pulls the face out by the layers it rises past the face's middle.
    glm::ivec3 clicked(3, 3, 0);
    auto at = [&](double height) {
        ToolEvent e;
        e.view = ToolEvent::View::Volume;
        e.pos = QPointF(0, height);
        e.rayAt = [](QPointF p) { return std::optional<edit::Ray>(edit::Ray{{-100.0, 10.5, p.y()}, {1.0, 0.0, 0.0}, 1000.0}); };
        e.hit = edit::FaceHit{clicked, {0, 0, 1}};
        e.button = Qt::LeftButton;
        return e;
    };
    const std::uint64_t start = ed.doc.grid().voxelCount();
    ed.tools.press(at(1.0));
    ed.tools.move(at(4.2)); // three layers
    QCOMPARE(ed.doc.grid().voxelCount(), start + 3 * (32 * 32 - 1));
    QCOMPARE(ed.doc.grid().voxel({3, 3, 3})->colour, Red);
    QCOMPARE(ed.doc.grid().voxel({20, 20, 1})->colour, Blue); // over empty cells only
    ed.tools.move(at(2.1)); // back to one
    ed.tools.release(at(2.1));
    QCOMPARE(ed.doc.grid().voxelCount(), start + (32 * 32 - 1));
    QVERIFY(!ed.doc.grid().isOn({3, 3, 2}));
    QCOMPARE(ed.doc.undoStack()->count(), 1);
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Extrude"));
    ed.doc.undoStack()->undo();
    QCOMPARE(ed.doc.grid().voxelCount(), start);
    // Dragging down pushes it in: the face's own layer goes; with a selection, only its part.
    VoxelMask half;
    half.insertBox({0, 0, 0}, {15, 31, 0});
    ed.doc.changeSelection(half, Document::SelectOp::Replace, QStringLiteral("Select"));
    ed.tools.press(at(1.0));
    ed.tools.release(at(0.2));
    QCOMPARE(ed.doc.grid().voxelCount(), start - 16 * 32);
    QVERIFY(!ed.doc.grid().isOn({3, 3, 0}) && ed.doc.grid().isOn({20, 3, 0}));
    // Esc in the middle of a drag puts everything back.
    ed.doc.selectNone();
    clicked = {20, 3, 0};
    const std::uint64_t now = ed.doc.grid().voxelCount();
    const int steps = ed.doc.undoStack()->count();
    ed.tools.press(at(1.0));
    ed.tools.move(at(5.0));
    QVERIFY(ed.doc.grid().voxelCount() > now);
    ed.tools.cancel();
    QCOMPARE(ed.doc.grid().voxelCount(), now);
    QCOMPARE(ed.doc.undoStack()->count(), steps + 1); // (the stroke's step holds no change)
}

void TestTools::brushSelectionIsOneStep()
{
    Editor ed; // the red floor, 32 x 32 at z = 0
    ed.use("select");
    ed.state.setSelectMode(EditorState::SelectMode::Brush);
    ed.state.setBrushSize(3);
    // A stroke along X in the Z slice of the floor: a band three voxels wide, with no gaps
    // between the mouse's cells, as one undo step.
    const int steps = ed.doc.undoStack()->count();
    sliceStroke(ed.tools, {{5, 5, 0}, {9, 5, 0}, {12, 5, 0}});
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(10 * 3));
    QVERIFY(ed.doc.selectedCells().contains({4, 4, 0}) && ed.doc.selectedCells().contains({13, 6, 0}));
    QCOMPARE(ed.doc.undoStack()->count(), steps + 1);
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Brush Select"));
    // Only voxels: the empty cells above the floor are not taken.
    sliceStroke(ed.tools, {{5, 5, 1}, {9, 5, 1}});
    QVERIFY(ed.doc.selectedCells().empty());
    ed.doc.undoStack()->undo();
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(30));
    // Ctrl takes from it.
    ToolEvent take = sliceEvent({8, 5, 0});
    take.modifiers = Qt::ControlModifier;
    ed.tools.press(take);
    ed.tools.release(take);
    QCOMPARE(ed.doc.selectedCells().count(), std::uint64_t(30 - 9));
    // In 3D, about the voxels the stroke hits.
    ed.doc.selectNone();
    ed.tools.press(topEvent(ed.doc, {20, 20}, {20, 20}));
    ed.tools.move(topEvent(ed.doc, {24, 20}, {20, 20}));
    ed.tools.release(topEvent(ed.doc, {24, 20}, {24, 20}));
    QVERIFY(ed.doc.selectedCells().contains({20, 20, 0}) && ed.doc.selectedCells().contains({24, 20, 0}));
    QCOMPARE(ed.doc.undoStack()->undoText(), QStringLiteral("Brush Select"));
}

QTEST_MAIN(TestTools)
#include "test_tools.moc"
