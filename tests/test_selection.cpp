// The selection without a window: VoxelMask's set operations, the ways to select (box,
// connected voxels, by colour, all, none, invert, with Shift adding and Ctrl taking away),
// and what a selection can do (delete, fill, paint, hollow, move, turn, flip, copy and paste),
// each with its undo and redo.
#include "testutil.h"

#include "document/document.h"
#include "grid/voxelmask.h"

#include <QTest>
#include <QtEndian>

#include <functional>
#include <random>

using namespace voxsmith;

namespace {

/// A document with an empty grid of @p dims and colour on.
void emptyGrid(Document &doc, const glm::ivec3 &dims)
{
    GridSpec spec;
    spec.dims = dims;
    spec.voxelSize = 1.0;
    VoxelGrid g(spec);
    g.setHasColour(true);
    doc.setGrid(std::move(g), QStringLiteral("test"));
}

/// An L of voxels (red bar along X, green bar along Y) and a blue voxel apart, with normals.
void lShape(Document &doc)
{
    emptyGrid(doc, {20, 16, 12});
    std::vector<glm::ivec3> red, green;
    for (int x = 2; x <= 9; ++x)
        red.push_back({x, 3, 4});
    for (int y = 4; y <= 8; ++y)
        green.push_back({2, y, 4});
    doc.addVoxels(red, Rgba8{255, 0, 0, 255});
    doc.addVoxels(green, Rgba8{0, 255, 0, 255});
    doc.addVoxels({{15, 12, 9}}, Rgba8{0, 0, 255, 255});
    doc.undoStack()->clear();
}

/// Every voxel of @p g with its attributes, as comparable values.
std::vector<std::tuple<int, int, int, std::uint32_t, std::uint32_t>> voxelsOf(const VoxelGrid &g)
{
    std::vector<std::tuple<int, int, int, std::uint32_t, std::uint32_t>> out;
    g.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { out.emplace_back(p.x, p.y, p.z, packRgba8(a.colour), a.normal); });
    std::sort(out.begin(), out.end());
    return out;
}

VoxelMask maskOf(std::initializer_list<glm::ivec3> cells)
{
    VoxelMask m;
    for (const glm::ivec3 &c : cells)
        m.insert(c);
    return m;
}

} // namespace

class TestSelection : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void maskSetOperations();
    void boxesMatchCellByCellInserts();
    void selectingChangesTheSelectionByItsOperation();
    void selectAllNoneAndInvert();
    void deleteFillPaintAndHollow();
    void moveThenUndoChangesNothing();
    void moveOverOtherVoxelsAndOutOfTheGrid();
    void blockwiseMovesMatchVoxelByVoxelOnes();
    void fourTurnsAndTwoFlipsGiveTheSameVoxels();
    void turningTheWholeModelTurnsItsGrid();
    void copyThenPasteInPlaceChangesNothing();
    void aPasteFloatsUntilAnotherStep();
    void pasteBetweenDocumentsOfOtherSizes();
    void pasteRefusesWhatIsNotACopy();
    void replacingAColourRecoloursItsVoxels();
    void cropAndResizeTheCanvas();
};

void TestSelection::maskSetOperations()
{
    VoxelMask a;
    QVERIFY(a.empty());
    QVERIFY(!a.bounds());
    a.insertBox({-3, 0, 0}, {10, 1, 0}); // across blocks, negative indices included
    QCOMPARE(a.count(), std::uint64_t(14 * 2));
    QVERIFY(a.contains({-3, 1, 0}) && a.contains({10, 0, 0}) && !a.contains({11, 0, 0}) && !a.contains({0, 2, 0}));
    QCOMPARE(a.bounds()->first, glm::ivec3(-3, 0, 0));
    QCOMPARE(a.bounds()->second, glm::ivec3(10, 1, 0));
    a.insert({0, 0, 0}); // already in
    QCOMPARE(a.count(), std::uint64_t(28));
    VoxelMask b;
    b.insertBox({5, 0, 0}, {20, 0, 0});
    VoxelMask u = a, s = a, i = a;
    u.unite(b);
    s.subtract(b);
    i.intersect(b);
    QCOMPARE(u.count(), std::uint64_t(28 + 10)); // 11..20 on row 0
    QCOMPARE(s.count(), std::uint64_t(28 - 6));  // 5..10 of row 0 gone
    QCOMPARE(i.count(), std::uint64_t(6));
    QVERIFY(!s.contains({5, 0, 0}) && s.contains({5, 1, 0}));
    // Inverting twice in a box gives the set back; shifting by a block or by one moves it.
    VoxelMask in;
    in.insertBox({0, 0, 0}, {3, 3, 3});
    in.erase({1, 1, 1});
    QCOMPARE(in.count(), std::uint64_t(63));
    const VoxelMask inv = in.inverted({4, 4, 4});
    QCOMPARE(inv.count(), std::uint64_t(1));
    QVERIFY(inv.contains({1, 1, 1}));
    QVERIFY(inv.inverted({4, 4, 4}) == in);
    for (const glm::ivec3 d : {glm::ivec3(8, 0, -16), glm::ivec3(1, -2, 3)}) {
        const VoxelMask moved = in.shifted(d);
        QCOMPARE(moved.count(), in.count());
        QVERIFY(moved.contains(glm::ivec3(0, 0, 0) + d) && !moved.contains(glm::ivec3(1, 1, 1) + d));
        QVERIFY(moved.shifted(-d) == in);
    }
    // Erasing the last cell of a block leaves an empty set equal to a new one.
    VoxelMask one = maskOf({{100, 100, 100}});
    one.erase({100, 100, 100});
    QVERIFY(one.empty() && one == VoxelMask());
    QCOMPARE(one.memoryUsage(), std::size_t(0));
}

void TestSelection::boxesMatchCellByCellInserts()
{
    // insertBox fills rows of bits a block at a time; the same cells one by one must agree.
    std::mt19937 rng(5);
    for (int round = 0; round < 40; ++round) {
        const glm::ivec3 a(int(rng() % 40) - 20, int(rng() % 40) - 20, int(rng() % 40) - 20);
        const glm::ivec3 b = a + glm::ivec3(int(rng() % 19), int(rng() % 19), int(rng() % 19));
        VoxelMask boxed, one;
        boxed.insertBox(b, a); // corners in either order
        for (int z = a.z; z <= b.z; ++z)
            for (int y = a.y; y <= b.y; ++y)
                for (int x = a.x; x <= b.x; ++x)
                    one.insert({x, y, z});
        QVERIFY(boxed == one);
        QCOMPARE(boxed.count(), std::uint64_t(b.x - a.x + 1) * std::uint64_t(b.y - a.y + 1) * std::uint64_t(b.z - a.z + 1));
    }
}

void TestSelection::selectingChangesTheSelectionByItsOperation()
{
    Document doc;
    lShape(doc);
    using Op = Document::SelectOp;
    // A box over the corner of the L takes the occupied voxels in it only.
    QVERIFY(doc.changeSelection(doc.occupiedInBox({0, 0, 0}, {4, 5, 6}), Op::Replace, QStringLiteral("Select")));
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(3 + 2)); // (2..4, 3) red and (2, 4..5) green
    QCOMPARE(doc.undoStack()->count(), 1);
    // Shift adds, Ctrl takes away; the same selection again is no step.
    QVERIFY(doc.changeSelection(maskOf({{15, 12, 9}}), Op::Add, QStringLiteral("Select")));
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(6));
    QVERIFY(doc.changeSelection(maskOf({{2, 3, 4}}), Op::Subtract, QStringLiteral("Select")));
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(5));
    QVERIFY(!doc.changeSelection(maskOf({{2, 3, 4}}), Op::Subtract, QStringLiteral("Select")));
    QCOMPARE(doc.undoStack()->count(), 3);
    // Cells outside the grid are not selected.
    QVERIFY(doc.changeSelection(maskOf({{-1, 0, 0}, {19, 15, 11}, {20, 0, 0}}), Op::Replace, QStringLiteral("Select")));
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(1));
    // Connected voxels: the L is one piece (any colour), the red bar alone (same colour).
    const VoxelMask wholeL = doc.connectedTo({5, 3, 4}, edit::FloodOptions{6, -1, -1});
    QCOMPARE(wholeL.count(), std::uint64_t(8 + 5));
    const VoxelMask redBar = doc.connectedTo({5, 3, 4}, edit::FloodOptions{6, 0, -1});
    QCOMPARE(redBar.count(), std::uint64_t(8));
    // By colour: every voxel of it anywhere.
    QCOMPARE(doc.withColour(Rgba8{0, 0, 255, 255}, 0).count(), std::uint64_t(1));
    QCOMPARE(doc.withColour(Rgba8{0, 250, 5, 255}, 10).count(), std::uint64_t(5));
    QCOMPARE(doc.withColour(Rgba8{0, 0, 0, 255}, -1).count(), doc.grid().voxelCount());
    // Undo and redo walk the selections back and forth.
    doc.undoStack()->undo();
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(5));
    doc.undoStack()->setIndex(0);
    QVERIFY(doc.selectedCells().empty());
    doc.undoStack()->redo();
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(5));
}

void TestSelection::selectAllNoneAndInvert()
{
    Document doc;
    lShape(doc);
    QVERIFY(doc.selectAll());
    QCOMPARE(doc.selectedCells().count(), doc.grid().voxelCount());
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Select All"));
    QVERIFY(doc.invertSelection());
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(20 * 16 * 12) - doc.grid().voxelCount());
    QVERIFY(!doc.selectedCells().contains({15, 12, 9}));
    QVERIFY(doc.selectNone());
    QVERIFY(doc.selectedCells().empty());
    QVERIFY(!doc.selectNone()); // nothing to drop: no step
    QCOMPARE(doc.undoStack()->count(), 3);
    // A new grid starts with nothing selected.
    doc.selectAll();
    emptyGrid(doc, {8, 8, 8});
    QVERIFY(doc.selectedCells().empty());
}

void TestSelection::deleteFillPaintAndHollow()
{
    Document doc;
    lShape(doc);
    const auto start = voxelsOf(doc.grid());
    // Delete takes the selected voxels only.
    doc.changeSelection(doc.connectedTo({5, 3, 4}, {6, 0, -1}), Document::SelectOp::Replace, QStringLiteral("Select"));
    QCOMPARE(doc.deleteSelection(), std::size_t(8));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(6));
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Delete"));
    doc.undoStack()->undo();
    QVERIFY(voxelsOf(doc.grid()) == start);
    // Fill makes every selected cell a voxel of the colour, empty or not; Paint only recolours.
    VoxelMask box;
    box.insertBox({8, 2, 4}, {10, 4, 4}); // 9 cells, 2 of them red voxels
    doc.changeSelection(box, Document::SelectOp::Replace, QStringLiteral("Select"));
    const Rgba8 grey{90, 90, 90, 255};
    QCOMPARE(doc.paintSelection(grey), std::size_t(2));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(14));
    QCOMPARE(doc.fillSelection(grey).value(), std::size_t(7));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(14 + 7));
    QCOMPARE(doc.grid().voxel({10, 2, 4})->colour, grey);
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    QVERIFY(voxelsOf(doc.grid()) == start);
    // Hollow: a 5^3 cube keeps its shell (125 - 27 inside).
    Document cube;
    emptyGrid(cube, {9, 9, 9});
    cube.editBox(EditorState::Mode::Add, {2, 2, 2}, {6, 6, 6}, Rgba8{1, 2, 3, 255});
    cube.selectAll();
    QCOMPARE(cube.hollowSelection(), std::size_t(27));
    QCOMPARE(cube.grid().voxelCount(), std::uint64_t(98));
    QVERIFY(!cube.grid().isOn({4, 4, 4}) && cube.grid().isOn({2, 4, 4}));
    QCOMPARE(cube.hollowSelection(), std::size_t(0)); // a shell has no inside
    // Fill past 2^26 cells (the whole of a 512 x 512 x 257 grid) is refused with the reason,
    // before anything is made.
    Document big;
    emptyGrid(big, {512, 512, 257});
    QVERIFY(big.invertSelection());
    QCOMPARE(big.selectedCells().count(), std::uint64_t(512) * 512 * 257);
    const int steps = big.undoStack()->count();
    const Result<std::size_t> refused = big.fillSelection(grey);
    QVERIFY(!refused);
    QVERIFY2(refused.error().message.contains(QLatin1String("too big to fill")), qPrintable(refused.error().message));
    QCOMPARE(big.undoStack()->count(), steps);
    QVERIFY(big.grid().isEmpty());
}

void TestSelection::moveThenUndoChangesNothing()
{
    Document doc;
    lShape(doc);
    const auto start = voxelsOf(doc.grid());
    doc.changeSelection(doc.connectedTo({5, 3, 4}, {6, -1, -1}), Document::SelectOp::Replace, QStringLiteral("Select"));
    const VoxelMask selected = doc.selectedCells();
    const int steps = doc.undoStack()->count();
    QVERIFY(doc.moveSelection({3, 1, 2}).ok());
    QCOMPARE(doc.undoStack()->count(), steps + 1); // one step: voxels and selection
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Move"));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(14));
    QVERIFY(!doc.grid().isOn({2, 3, 4}));
    QCOMPARE(doc.grid().voxel({5, 4, 6})->colour, (Rgba8{255, 0, 0, 255}));
    QCOMPARE(doc.grid().voxel({5, 9, 6})->colour, (Rgba8{0, 255, 0, 255}));
    QVERIFY(doc.selectedCells() == selected.shifted({3, 1, 2}));
    doc.undoStack()->undo();
    QVERIFY(voxelsOf(doc.grid()) == start);
    QVERIFY(doc.selectedCells() == selected);
    doc.undoStack()->redo();
    QVERIFY(doc.selectedCells() == selected.shifted({3, 1, 2}));
    // Moving by one voxel at a time there and back gives the voxels back.
    for (int i = 0; i < 3; ++i)
        QVERIFY(doc.moveSelection({0, 0, -1}).ok());
    for (int i = 0; i < 3; ++i)
        QVERIFY(doc.moveSelection({0, 0, 1}).ok());
    QVERIFY(doc.selectedCells() == selected.shifted({3, 1, 2}));
}

void TestSelection::moveOverOtherVoxelsAndOutOfTheGrid()
{
    Document doc;
    lShape(doc);
    // The blue voxel moved onto the red bar replaces the red voxel there.
    doc.changeSelection(maskOf({{15, 12, 9}}), Document::SelectOp::Replace, QStringLiteral("Select"));
    QVERIFY(doc.moveSelection({-10, -9, -5}).ok());
    QCOMPARE(doc.grid().voxel({5, 3, 4})->colour, (Rgba8{0, 0, 255, 255}));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(13));
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().voxel({5, 3, 4})->colour, (Rgba8{255, 0, 0, 255}));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(14));
    // Out of the grid: refused, nothing changes, no step.
    const int steps = doc.undoStack()->count();
    const Result<void> r = doc.moveSelection({5, 0, 0});
    QVERIFY(!r);
    QVERIFY(r.error().message.contains(QLatin1String("leave the grid")));
    QCOMPARE(doc.undoStack()->count(), steps);
    QVERIFY(doc.grid().isOn({15, 12, 9}));
    // A long row along X turned about Z would stick out of the grid's 16 along Y: refused,
    // for one turn or three, with no step.
    VoxelMask row;
    row.insertBox({1, 0, 4}, {19, 0, 4});
    doc.changeSelection(row, Document::SelectOp::Replace, QStringLiteral("Select"));
    const int before = doc.undoStack()->count();
    QVERIFY(!doc.turn(2, 1));
    QVERIFY(!doc.turn(2, -1));
    QCOMPARE(doc.undoStack()->count(), before);
    QVERIFY(doc.turn(2, 2).ok()); // a half turn keeps the box
}

void TestSelection::blockwiseMovesMatchVoxelByVoxelOnes()
{
    // Moves, turns and flips rebuild whole blocks; here each is done again voxel by voxel from
    // its definition (the selected voxels leave their cells, then land on their new ones over
    // what is there) on random grids whose selections cover blocks partly, with empty selected
    // cells and with the moved voxels landing on selected and unselected ones.
    std::mt19937 rng(31);
    for (int round = 0; round < 30; ++round) {
        Document doc;
        emptyGrid(doc, {40, 36, 38});
        std::uniform_int_distribution<int> c(0, 255), coin(0, 2);
        std::vector<glm::ivec3> cells;
        for (int z = 4; z < 30; ++z)
            for (int y = 5; y < 28; ++y)
                for (int x = 6; x < 31; ++x)
                    if (coin(rng) == 0)
                        cells.push_back({x, y, z});
        doc.addVoxels(cells, Rgba8{std::uint8_t(c(rng)), 40, 90, 255});
        doc.paintVoxels(std::vector<glm::ivec3>(cells.begin(), cells.begin() + std::ptrdiff_t(cells.size() / 3)), Rgba8{9, 200, 7, 255});
        VoxelMask sel;
        const glm::ivec3 lo(7 + int(rng() % 5), 6 + int(rng() % 6), 5 + int(rng() % 7));
        sel.insertBox(lo, lo + glm::ivec3(6 + int(rng() % 12), 5 + int(rng() % 10), 7 + int(rng() % 9)));
        for (int i = 0; i < 40; ++i)
            sel.erase(lo + glm::ivec3(int(rng() % 8), int(rng() % 8), int(rng() % 8)));
        doc.changeSelection(sel, Document::SelectOp::Replace, QStringLiteral("Select"));
        sel = doc.selectedCells();
        const VoxelGrid before = doc.grid();
        const auto original = voxelsOf(before);

        const int kind = round % 4;
        const int axis = int(rng() % 3);
        const glm::ivec3 offset(int(rng() % 7) - 3, int(rng() % 7) - 3, int(rng() % 7) - 3);
        const auto box = *sel.bounds();
        std::function<glm::ivec3(glm::ivec3)> map;
        if (kind == 0) {
            map = [&](glm::ivec3 p) { return p + offset; };
            QVERIFY(doc.moveSelection(offset).ok());
        } else if (kind == 3) {
            map = [&](glm::ivec3 p) {
                p[axis] = box.first[axis] + box.second[axis] - p[axis];
                return p;
            };
            QVERIFY(doc.flip(axis).ok());
        } else { // a quarter turn (kind 1) or a half turn (kind 2) about the box's centre
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            const glm::ivec3 l = box.first, h = box.second;
            glm::ivec3 newLo = l;
            newLo[u] = l[u] + ((h[u] - l[u]) - (h[v] - l[v])) / 2;
            newLo[v] = l[v] + ((h[v] - l[v]) - (h[u] - l[u])) / 2;
            map = [=](glm::ivec3 p) {
                if (kind == 2) {
                    p[u] = l[u] + h[u] - p[u];
                    p[v] = l[v] + h[v] - p[v];
                    return p;
                }
                glm::ivec3 q = p;
                q[u] = newLo[u] + (h[v] - p[v]);
                q[v] = newLo[v] + (p[u] - l[u]);
                return q;
            };
            QVERIFY(doc.turn(axis, kind).ok());
        }
        VoxelGrid expected = before;
        std::vector<std::pair<glm::ivec3, VoxelAttributes>> moving;
        sel.forEach([&](const glm::ivec3 &p) {
            if (const auto a = before.voxel(p)) {
                moving.emplace_back(map(p), *a);
                expected.clearVoxel(p);
            }
        });
        for (const auto &[q, a] : moving) // (no normals here: the turns of normals are checked above)
            expected.setVoxel(q, a);
        QCOMPARE(voxelsOf(doc.grid()), voxelsOf(expected));
        QCOMPARE(doc.grid().voxelCount(), expected.voxelCount());
        VoxelMask movedSel;
        sel.forEach([&](const glm::ivec3 &p) { movedSel.insert(map(p)); });
        QVERIFY(doc.selectedCells() == movedSel);
        doc.undoStack()->undo();
        QCOMPARE(voxelsOf(doc.grid()), original);
        QVERIFY(doc.selectedCells() == sel);
        doc.undoStack()->redo();
        QCOMPARE(voxelsOf(doc.grid()), voxelsOf(expected));

        // Copy and paste after deleting the selection gives the moved voxels back, and the paste
        // over other voxels replaces them.
        const QByteArray copied = doc.copySelection();
        doc.deleteSelection();
        const auto deleted = voxelsOf(doc.grid());
        const auto pasted = doc.paste(copied);
        QVERIFY(pasted.ok());
        QCOMPARE(voxelsOf(doc.grid()), voxelsOf(expected));
        doc.undoStack()->undo();
        QCOMPARE(voxelsOf(doc.grid()), deleted);
    }
}

void TestSelection::fourTurnsAndTwoFlipsGiveTheSameVoxels()
{
    Document doc;
    emptyGrid(doc, {24, 24, 24});
    // A random lump with normals, off the centre and not cubic.
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> x(3, 11), y(5, 9), z(4, 15), c(0, 255);
    std::vector<glm::ivec3> cells;
    for (int i = 0; i < 300; ++i)
        cells.push_back({x(rng), y(rng), z(rng)});
    doc.addVoxels(cells, Rgba8{std::uint8_t(c(rng)), 10, 20, 255});
    doc.selectAll();
    const auto start = voxelsOf(doc.grid());
    const VoxelMask selected = doc.selectedCells();
    for (int axis = 0; axis < 3; ++axis) {
        for (int i = 0; i < 4; ++i) {
            QVERIFY(doc.turn(axis, 1).ok());
            if (i == 0)
                QVERIFY(voxelsOf(doc.grid()) != start);
        }
        QVERIFY2(voxelsOf(doc.grid()) == start, qPrintable(QStringLiteral("axis %1").arg(axis)));
        QVERIFY(doc.selectedCells() == selected);
        QVERIFY(doc.flip(axis).ok());
        QVERIFY(voxelsOf(doc.grid()) != start);
        QVERIFY(doc.flip(axis).ok());
        QVERIFY(voxelsOf(doc.grid()) == start);
    }
    // A turn keeps the selection's box where it was, about its centre: 9 x 5 becomes 5 x 9.
    const auto before = doc.selectedCells().bounds();
    QVERIFY(doc.turn(2, 1).ok());
    const auto after = doc.selectedCells().bounds();
    QCOMPARE(after->second - after->first, glm::ivec3(before->second.y - before->first.y, before->second.x - before->first.x,
                                                       before->second.z - before->first.z));
    QCOMPARE((after->first + after->second) / 2, (before->first + before->second) / 2);
    // Three quarter turns are one step; undoing every one gives the voxels back.
    const int steps = doc.undoStack()->count();
    QVERIFY(doc.turn(0, -1).ok());
    QCOMPARE(doc.undoStack()->count(), steps + 1);
    doc.undoStack()->setIndex(1); // after Select All
    QVERIFY(voxelsOf(doc.grid()) == start);
}

void TestSelection::turningTheWholeModelTurnsItsGrid()
{
    Document doc;
    lShape(doc); // 20 x 16 x 12
    const auto start = voxelsOf(doc.grid());
    QVERIFY(doc.turn(2, 1).ok()); // nothing selected: the whole model and its grid
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(16, 20, 12));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(14));
    // The red bar along X now runs along Y: (x, 3) -> (16 - 1 - 3, x).
    QCOMPARE(doc.grid().voxel({12, 5, 4})->colour, (Rgba8{255, 0, 0, 255}));
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Turn"));
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(20, 16, 12));
    QVERIFY(voxelsOf(doc.grid()) == start);
    QVERIFY(doc.turn(0, -1).ok());
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(20, 12, 16));
    QVERIFY(doc.turn(0, 1).ok());
    QVERIFY(voxelsOf(doc.grid()) == start);
    QVERIFY(doc.flip(1).ok());
    QCOMPARE(doc.grid().voxel({2, 12, 4})->colour, (Rgba8{255, 0, 0, 255}));
}

void TestSelection::copyThenPasteInPlaceChangesNothing()
{
    Document doc;
    lShape(doc);
    const auto start = voxelsOf(doc.grid());
    doc.changeSelection(doc.connectedTo({5, 3, 4}, {6, -1, -1}), Document::SelectOp::Replace, QStringLiteral("Select"));
    const QByteArray copied = doc.copySelection();
    QVERIFY(!copied.isEmpty());
    const Result<std::size_t> pasted = doc.paste(copied);
    QVERIFY(pasted.ok());
    QCOMPARE(pasted.value(), std::size_t(0)); // the same voxels where they are: nothing changes
    QVERIFY(voxelsOf(doc.grid()) == start);
    // Cut: copy, then delete; paste puts them back.
    doc.deleteSelection();
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(1));
    QCOMPARE(doc.paste(copied).value(), std::size_t(13));
    QVERIFY(voxelsOf(doc.grid()) == start);
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Paste"));
    QCOMPARE(doc.selectedCells().count(), std::uint64_t(13));
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(1));
    QVERIFY(Document().copySelection().isEmpty());
}

void TestSelection::aPasteFloatsUntilAnotherStep()
{
    Document doc;
    lShape(doc);
    const auto start = voxelsOf(doc.grid());
    // Copy the blue voxel and paste it onto the red bar: it floats there.
    doc.changeSelection(maskOf({{15, 12, 9}}), Document::SelectOp::Replace, QStringLiteral("Select"));
    const QByteArray blue = doc.copySelection();
    doc.selectNone();
    const int steps = doc.undoStack()->count();
    QVERIFY(doc.paste(blue, {-10, -9, -5}).ok());
    QVERIFY(doc.isFloating());
    QCOMPARE(doc.grid().voxel({5, 3, 4})->colour, (Rgba8{0, 0, 255, 255}));
    // Moving it brings the red voxel it covered back, and the paste stays one step.
    QVERIFY(doc.moveSelection({1, 0, 0}).ok());
    QVERIFY(doc.moveSelection({1, 0, 0}).ok());
    QVERIFY(doc.isFloating());
    QCOMPARE(doc.undoStack()->count(), steps + 1);
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Paste"));
    QCOMPARE(doc.grid().voxel({5, 3, 4})->colour, (Rgba8{255, 0, 0, 255}));
    QCOMPARE(doc.grid().voxel({6, 3, 4})->colour, (Rgba8{255, 0, 0, 255}));
    QCOMPARE(doc.grid().voxel({7, 3, 4})->colour, (Rgba8{0, 0, 255, 255}));
    QVERIFY(doc.selectedCells() == maskOf({{7, 3, 4}}));
    QVERIFY(!doc.moveSelection({30, 0, 0})); // out of the grid: refused, still floating where it was
    QVERIFY(doc.isFloating());
    QCOMPARE(doc.grid().voxel({7, 3, 4})->colour, (Rgba8{0, 0, 255, 255}));
    // Dropping it takes the paste away: the grid and the selection as before it.
    QVERIFY(doc.dropFloating());
    QVERIFY(!doc.isFloating());
    QVERIFY(voxelsOf(doc.grid()) == start);
    QVERIFY(doc.selectedCells().empty());
    QVERIFY(!doc.dropFloating());
    // Another step places it: a move then leaves the covered cell empty, as moves do.
    QVERIFY(doc.paste(blue, {-10, -9, -5}).ok());
    doc.paintSelection(Rgba8{0, 0, 200, 255});
    QVERIFY(!doc.isFloating());
    QVERIFY(doc.moveSelection({0, 1, 0}).ok());
    QVERIFY(!doc.grid().isOn({5, 3, 4}));
    QCOMPARE(doc.grid().voxel({5, 4, 4})->colour, (Rgba8{0, 0, 200, 255}));
    // An undo places it too.
    QVERIFY(doc.paste(blue, {-10, -9, -5}).ok());
    QVERIFY(doc.isFloating());
    doc.undoStack()->undo();
    QVERIFY(!doc.isFloating());
}

void TestSelection::pasteBetweenDocumentsOfOtherSizes()
{
    Document from;
    lShape(from);
    from.changeSelection(maskOf({{15, 12, 9}, {9, 3, 4}}), Document::SelectOp::Replace, QStringLiteral("Select"));
    const QByteArray copied = from.copySelection();
    // A smaller grid: moved in just enough to fit, by voxel index.
    Document to;
    emptyGrid(to, {12, 12, 12});
    QCOMPARE(to.paste(copied).value(), std::size_t(2));
    QVERIFY(to.grid().isOn({11, 11, 9})); // (15, 12, 9) moved by (-4, -1, 0)
    QCOMPARE(to.grid().voxel({11, 11, 9})->colour, (Rgba8{0, 0, 255, 255}));
    QVERIFY(to.grid().isOn({5, 2, 4})); // (9, 3, 4) too
    QCOMPARE(to.grid().voxel({5, 2, 4})->colour, (Rgba8{255, 0, 0, 255}));
    QCOMPARE(to.selectedCells().count(), std::uint64_t(2));
    // Too big for the grid: refused.
    Document tiny;
    emptyGrid(tiny, {4, 4, 4});
    const Result<std::size_t> r = tiny.paste(copied);
    QVERIFY(!r);
    QVERIFY(r.error().message.contains(QLatin1String("do not fit")));
    QCOMPARE(tiny.undoStack()->count(), 0);
}

void TestSelection::pasteRefusesWhatIsNotACopy()
{
    Document doc;
    lShape(doc);
    doc.selectAll();
    QByteArray copied = doc.copySelection();
    for (const QByteArray &bad : {QByteArray(), QByteArray("hello"), copied.left(copied.size() - 3), copied + "x",
                                  QByteArray(copied).replace(8 + 1, 8, QByteArray(8, '\xff'))}) {
        const Result<std::size_t> r = doc.paste(bad);
        QVERIFY(!r);
        QVERIFY(r.error().message.contains(QLatin1String("no voxels copied")));
    }
    // Two voxels at the ends of the index range (crafted: no grid holds them) do not fit.
    QByteArray far = copied.left(8 + 1 + 8 + 2 * 24);
    qToLittleEndian<quint64>(2, far.data() + 9);
    qToLittleEndian<qint32>(std::numeric_limits<qint32>::min(), far.data() + 17);
    qToLittleEndian<qint32>(std::numeric_limits<qint32>::max(), far.data() + 17 + 24);
    const Result<std::size_t> r = doc.paste(far);
    QVERIFY(!r);
    QVERIFY2(r.error().message.contains(QLatin1String("do not fit")), qPrintable(r.error().message));
    QCOMPARE(doc.undoStack()->count(), 1);
}

void TestSelection::replacingAColourRecoloursItsVoxels()
{
    Document doc;
    lShape(doc);
    const Rgba8 grey{90, 90, 90, 255};
    // Red and a shade of it within the tolerance go; green and blue stay.
    doc.paintVoxels({{9, 3, 4}}, Rgba8{250, 4, 3, 255});
    QCOMPARE(doc.replaceColour(Rgba8{255, 0, 0, 255}, 8, grey), std::size_t(8));
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Replace Colour"));
    QCOMPARE(doc.withColour(grey, 0).count(), std::uint64_t(8));
    QCOMPARE(doc.withColour(Rgba8{0, 255, 0, 255}, 0).count(), std::uint64_t(5));
    doc.undoStack()->undo();
    QCOMPARE(doc.withColour(Rgba8{255, 0, 0, 255}, 0).count(), std::uint64_t(7));
    QCOMPARE(doc.replaceColour(Rgba8{1, 2, 3, 255}, 0, grey), std::size_t(0)); // no voxel of it: no step
}

void TestSelection::cropAndResizeTheCanvas()
{
    Document doc;
    lShape(doc); // 20 x 16 x 12, voxel size 1 at the origin
    const auto start = voxelsOf(doc.grid());
    QVERIFY(!doc.cropToSelection()); // nothing selected
    // Crop to the red bar: a 8 x 1 x 1 grid whose voxels stay where they were in the model.
    doc.changeSelection(doc.connectedTo({5, 3, 4}, {6, 0, -1}), Document::SelectOp::Replace, QStringLiteral("Select"));
    QVERIFY(doc.cropToSelection().ok());
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(8, 1, 1));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(8));
    QCOMPARE(doc.grid().spec().origin, glm::dvec3(2.0, 3.0, 4.0));
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Crop"));
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(20, 16, 12));
    QVERIFY(voxelsOf(doc.grid()) == start);
    // Grow by 2 before X and 3 after Z: indices shift by the 2, nothing is lost.
    QVERIFY(doc.resizeCanvas({2, 0, 0}, {0, 0, 3}).ok());
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(22, 16, 15));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(14));
    QVERIFY(doc.grid().isOn({4, 3, 4}) && !doc.grid().isOn({2, 3, 4}));
    QCOMPARE(doc.grid().spec().origin.x, -2.0);
    // Shrinking past a side is refused; to nothing too.
    QVERIFY(!doc.resizeCanvas({-22, 0, 0}, {0, 0, 0}));
    QVERIFY(!doc.resizeCanvas({0, 0, 0}, {0, 0, GridSpec::MaxResolution}));
    doc.undoStack()->undo();
    QVERIFY(voxelsOf(doc.grid()) == start);
}

QTEST_MAIN(TestSelection)
#include "test_selection.moc"
