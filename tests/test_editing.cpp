// Editing without a window: every tool's document operation, undo and redo of hundreds of
// random edits on a voxelized mesh, strokes, flood fill, and the views' incremental data
// (face buffers, slice images) against a full rebuild.
#include "testutil.h"

#include "backgroundtask.h"
#include "document/commands.h"
#include "document/document.h"
#include "document/editops.h"
#include "views/cellgrid.h"
#include "views/facebuffer.h"
#include "formats/voxelformat.h"
#include "interrupter.h"
#include "mesh/meshgen.h"
#include "views/sliceview.h"
#include "views/volumeview.h"
#include "voxelize/voxelizer.h"

#include <glm/geometric.hpp>

#include <QApplication>
#include <QSignalSpy>
#include <QTest>

#include <optional>
#include <random>
#include <set>
#include <tuple>

using namespace voxsmith;

namespace {

/// The sample mesh, voxelized on the CPU at @p n.
VoxelGrid voxelizedSample(int n, bool colour)
{
    VoxelizeOptions o;
    o.resolution = n;
    o.backend = Backend::Cpu;
    o.colour = colour;
    NullInterrupter none;
    Result<VoxelGrid> g = Voxelizer::run(meshgen::sample(), o, none);
    if (!g)
        qFatal("voxelizing the sample failed");
    return std::move(g).value();
}

/// Voxel for voxel and attribute for attribute, plus the colour flag.
bool sameGrid(const VoxelGrid &a, const VoxelGrid &b, QString *why)
{
    if (a.voxelCount() != b.voxelCount()) {
        *why = QStringLiteral("%1 voxels against %2").arg(a.voxelCount()).arg(b.voxelCount());
        return false;
    }
    if (a.hasColour() != b.hasColour()) {
        *why = QStringLiteral("colour flag differs");
        return false;
    }
    bool same = true;
    a.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &v) {
        if (!same)
            return;
        const auto w = b.voxel(p);
        if (!w || !(*w == v)) {
            same = false;
            *why = QStringLiteral("voxel (%1, %2, %3) differs").arg(p.x).arg(p.y).arg(p.z);
        }
    });
    return same;
}

Rgba8 randomColour(std::mt19937 &rng)
{
    std::uniform_int_distribution<int> c(0, 255);
    return Rgba8{std::uint8_t(c(rng)), std::uint8_t(c(rng)), std::uint8_t(c(rng)), 255};
}

/// One random edit with a random tool, as the views would make it. Returns its name.
QString randomEdit(Document &doc, std::mt19937 &rng)
{
    const glm::ivec3 dims = doc.grid().spec().dims;
    auto uni = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
    auto anyVoxel = [&] { return glm::ivec3(uni(0, dims.x - 1), uni(0, dims.y - 1), uni(0, dims.z - 1)); };
    auto occupied = [&] {
        // A voxel that is on, found from a random block (the grid is never empty here).
        const auto &blocks = doc.grid().blocks();
        const VoxelBlock &b = *blocks[std::size_t(uni(0, int(blocks.size()) - 1))];
        glm::ivec3 p = b.origin();
        b.forEachOn([&](int off, const VoxelAttributes &) { p = b.origin() + VoxelBlock::localOf(off); });
        return p;
    };
    auto brush = [&](const glm::ivec3 &c) {
        const auto shape = uni(0, 1) ? EditorState::Shape::Sphere : EditorState::Shape::Cube;
        return edit::mirrored(edit::brush(c, uni(1, 6), shape, uni(-1, 2)), uni(0, 7), dims);
    };
    switch (uni(0, 7)) {
    case 0: doc.addVoxels(brush(anyVoxel()), randomColour(rng)); return QStringLiteral("pencil");
    case 1: doc.eraseVoxels(brush(occupied())); return QStringLiteral("erase");
    case 2: doc.paintVoxels(brush(occupied()), randomColour(rng)); return QStringLiteral("paint");
    case 3: {
        const glm::ivec3 a = anyVoxel(), b = a + glm::ivec3(uni(-8, 8), uni(-8, 8), uni(-3, 3));
        doc.editBox(EditorState::Mode(uni(0, 2)), a, b, randomColour(rng));
        return QStringLiteral("box");
    }
    case 4: {
        edit::FloodOptions o{uni(0, 1) ? 26 : 6, uni(0, 1) ? -1 : uni(0, 80), uni(-1, 2)};
        doc.floodFill(occupied(), o, uni(0, 1) ? EditorState::Mode::Erase : EditorState::Mode::Paint, randomColour(rng));
        return QStringLiteral("fill");
    }
    case 5: {
        // A stroke: several brush stamps along lines, one undo step.
        doc.beginStroke();
        glm::ivec3 at = anyVoxel();
        const int tool = uni(0, 2);
        const Rgba8 colour = randomColour(rng);
        for (int i = 0; i < uni(2, 12); ++i) {
            const glm::ivec3 next = glm::clamp(at + glm::ivec3(uni(-6, 6), uni(-6, 6), uni(-2, 2)), glm::ivec3(0), dims - 1);
            std::vector<glm::ivec3> v;
            for (const glm::ivec3 &c : edit::line(at, next))
                for (const glm::ivec3 &b : edit::brush(c, 2, EditorState::Shape::Cube, 2))
                    v.push_back(b);
            if (tool == 0)
                doc.addVoxels(v, colour);
            else if (tool == 1)
                doc.eraseVoxels(v);
            else
                doc.paintVoxels(v, colour);
            at = next;
        }
        doc.endStroke();
        return QStringLiteral("stroke");
    }
    case 6: doc.deleteVoxel(occupied()); return QStringLiteral("delete");
    default: doc.eraseBox(anyVoxel(), anyVoxel() + glm::ivec3(uni(0, 4))); return QStringLiteral("erase box");
    }
}

} // namespace

class TestEditing : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void documentKnowsWhereItCameFrom();
    void documentStateRoundTripsThroughItsSnapshot();
    void brushShapes();
    void mirrorAndLine();
    void floodFillConnectivity();
    void floodFillTolerance();
    void floodFillMatchesAVoxelByVoxelSearch();
    void editsChangeOnlyWhatTheySay();
    void randomEditsUndoAndRedo_data();
    void randomEditsUndoAndRedo();
    void strokeIsOneUndoStep();
    void commandMemoryFollowsTheEdit();
    void incrementalFacesMatchFullRebuild();
    void facesCarryCornerOcclusion();
    void facesMergeIntoRectangles();
    void bigGridsShowCellsAsFaces();
    void cellsFollowEditsAsARebuildWould();
    void backgroundWorkOutOfMemory();
    void incrementalSliceImagesMatchFullRebuild();
    void paletteMergesSimilarColours();
};

void TestEditing::brushShapes()
{
    using S = EditorState::Shape;
    QCOMPARE(edit::brush({5, 5, 5}, 1, S::Cube).size(), std::size_t(1));
    QCOMPARE(edit::brush({5, 5, 5}, 3, S::Cube).size(), std::size_t(27));
    QCOMPARE(edit::brush({5, 5, 5}, 4, S::Cube, 2).size(), std::size_t(16));
    // Size 4 spans offsets -1..2 on each axis, one further on the positive side.
    for (const glm::ivec3 &p : edit::brush({5, 5, 5}, 4, S::Cube, 2)) {
        QCOMPARE(p.z, 5);
        QVERIFY(p.x >= 4 && p.x <= 7 && p.y >= 4 && p.y <= 7);
    }
    // A ball of diameter 5: the voxel centres within 2.5 of the centre (81 of 125), a disc 21.
    QCOMPARE(edit::brush({0, 0, 0}, 5, S::Sphere).size(), std::size_t(81));
    QCOMPARE(edit::brush({0, 0, 0}, 5, S::Sphere, 0).size(), std::size_t(21));
    QCOMPARE(edit::brush({0, 0, 0}, 64, S::Cube).size(), std::size_t(64 * 64 * 64));
    QCOMPARE(edit::brush({0, 0, 0}, 1000, S::Cube, 1).size(), std::size_t(64 * 64)); // clamped to 64
}

void TestEditing::mirrorAndLine()
{
    const glm::ivec3 dims(10, 20, 30);
    auto m = edit::mirrored({{1, 2, 3}}, 1 | 4, dims);
    QCOMPARE(m.size(), std::size_t(4));
    QVERIFY(std::find(m.begin(), m.end(), glm::ivec3(8, 2, 26)) != m.end());
    QVERIFY(std::find(m.begin(), m.end(), glm::ivec3(8, 2, 3)) != m.end());
    // A voxel on the mirror plane of an odd axis is its own image: no duplicates.
    QCOMPARE(edit::mirrored({{4, 2, 3}, {5, 2, 3}}, 1, dims).size(), std::size_t(2));
    QCOMPARE(edit::mirrored({{1, 2, 3}}, 0, dims).size(), std::size_t(1));
    // Lines: both ends, each step one voxel along the longest axis (no gaps).
    const auto l = edit::line({0, 0, 0}, {10, -4, 3});
    QCOMPARE(l.size(), std::size_t(11));
    QCOMPARE(l.front(), glm::ivec3(0, 0, 0));
    QCOMPARE(l.back(), glm::ivec3(10, -4, 3));
    for (std::size_t i = 1; i < l.size(); ++i) {
        const glm::ivec3 d = glm::abs(l[i] - l[i - 1]);
        QCOMPARE(std::max({d.x, d.y, d.z}), 1);
    }
    QCOMPARE(edit::line({3, 3, 3}, {3, 3, 3}).size(), std::size_t(1));
    QCOMPARE(edit::box({-5, 2, 2}, {1, 0, 2}, dims).size(), std::size_t(2 * 3 * 1)); // clipped to the grid
}

void TestEditing::floodFillConnectivity()
{
    // Two 3^3 cubes that touch only along an edge, and a third one apart.
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {32, 32, 32}});
    g.setHasColour(true);
    auto cube = [&](glm::ivec3 lo, Rgba8 c) {
        for (const glm::ivec3 &p : edit::box(lo, lo + 2, g.spec().dims))
            g.setVoxel(p, VoxelAttributes{c, VoxelAttributes::NoNormal, 1});
    };
    cube({2, 2, 2}, {255, 0, 0, 255});
    cube({5, 5, 2}, {255, 0, 0, 255});   // shares the edge x = 4..5, y = 4..5 only diagonally
    cube({20, 20, 20}, {255, 0, 0, 255});
    QCOMPARE(edit::floodFill(g, {2, 2, 2}, {6, -1, -1}).size(), std::size_t(27));
    QCOMPARE(edit::floodFill(g, {2, 2, 2}, {26, -1, -1}).size(), std::size_t(54));
    QCOMPARE(edit::floodFill(g, {21, 21, 21}, {26, -1, -1}).size(), std::size_t(27));
    QVERIFY(edit::floodFill(g, {10, 10, 10}, {26, -1, -1}).empty()); // an empty seed fills nothing
    // In the plane z = 3 only: one 3x3 layer, or two joined at a corner with 26 neighbours.
    QCOMPARE(edit::floodFill(g, {3, 3, 3}, {6, -1, 2}).size(), std::size_t(9));
    QCOMPARE(edit::floodFill(g, {3, 3, 3}, {26, -1, 2}).size(), std::size_t(18));
    // Each voxel once.
    const auto all = edit::floodFill(g, {2, 2, 2}, {26, -1, -1});
    test::VoxelSet s;
    for (const auto &p : all)
        QVERIFY(s.insert(test::pack(p)).second);
}

void TestEditing::floodFillTolerance()
{
    // A bar along x whose red channel rises by 10 per voxel.
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {26, 4, 4}});
    g.setHasColour(true);
    for (int x = 0; x < 26; ++x)
        g.setVoxel({x, 1, 1}, VoxelAttributes{Rgba8{std::uint8_t(x * 10), 50, 50, 255}, VoxelAttributes::NoNormal, 1});
    QCOMPARE(edit::floodFill(g, {10, 1, 1}, {6, -1, -1}).size(), std::size_t(26)); // any colour
    QCOMPARE(edit::floodFill(g, {10, 1, 1}, {6, 0, -1}).size(), std::size_t(1));
    QCOMPARE(edit::floodFill(g, {10, 1, 1}, {6, 25, -1}).size(), std::size_t(5)); // red 80..120
    QCOMPARE(edit::floodFill(g, {10, 1, 1}, {6, 35, -1}).size(), std::size_t(7)); // red 70..130
    // Only through voxels within the tolerance: a break in the colours stops the fill.
    g.setVoxel({12, 1, 1}, VoxelAttributes{Rgba8{250, 50, 50, 255}, VoxelAttributes::NoNormal, 1});
    QCOMPARE(edit::floodFill(g, {10, 1, 1}, {26, 35, -1}).size(), std::size_t(5)); // 70 to 110; 130 lies beyond the break
}

void TestEditing::floodFillMatchesAVoxelByVoxelSearch()
{
    // The fill works on whole blocks of bits; a plain breadth-first search over voxels, written
    // here, must find the same cells for random grids spanning many blocks (and reaching their
    // faces, edges and corners), with every connectivity, tolerance and plane.
    std::mt19937 rng(29);
    for (int round = 0; round < 24; ++round) {
        const glm::ivec3 dims(19 + int(rng() % 14), 17 + int(rng() % 14), 18 + int(rng() % 14));
        VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, dims});
        g.setHasColour(true);
        const double density = 0.25 + 0.05 * double(round % 6);
        std::uniform_real_distribution<double> uni(0, 1);
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x)
                    if (uni(rng) < density)
                        g.setVoxel({x, y, z}, VoxelAttributes{Rgba8{std::uint8_t(rng() % 4 * 20), 9, 9, 255}, VoxelAttributes::NoNormal, 1});
        const edit::FloodOptions options{round % 2 ? 26 : 6, round % 3 == 0 ? -1 : int(round % 3 - 1) * 20, round % 4 == 3 ? int(rng() % 3) : -1};
        glm::ivec3 seed(0);
        for (int tries = 0; tries < 1000 && !g.isOn(seed); ++tries)
            seed = glm::ivec3(int(rng() % unsigned(dims.x)), int(rng() % unsigned(dims.y)), int(rng() % unsigned(dims.z)));
        QVERIFY(g.isOn(seed));

        const Rgba8 start = g.voxel(seed)->colour;
        test::VoxelSet seen{test::pack(seed)};
        std::vector<glm::ivec3> queue{seed};
        for (std::size_t head = 0; head < queue.size(); ++head)
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const glm::ivec3 d(dx, dy, dz);
                        const int n = std::abs(dx) + std::abs(dy) + std::abs(dz);
                        if (n == 0 || (options.connectivity == 6 && n != 1) || (options.planeAxis >= 0 && d[options.planeAxis] != 0))
                            continue;
                        const glm::ivec3 q = queue[head] + d;
                        const auto a = g.voxel(q);
                        if (!a || (options.tolerance >= 0 && std::abs(int(a->colour.r) - int(start.r)) > options.tolerance))
                            continue;
                        if (seen.insert(test::pack(q)).second)
                            queue.push_back(q);
                    }
        const std::vector<glm::ivec3> found = edit::floodFill(g, seed, options);
        QCOMPARE(found.size(), queue.size());
        for (const glm::ivec3 &p : found)
            QVERIFY(seen.count(test::pack(p)));
        QCOMPARE(edit::floodMask(g, seed, options).count(), std::uint64_t(queue.size()));
    }
}

void TestEditing::editsChangeOnlyWhatTheySay()
{
    Document doc;
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {16, 16, 16}});
    g.setHasColour(true);
    g.setVoxel({1, 1, 1}, VoxelAttributes{Rgba8{1, 2, 3, 255}, 1234u, 7});
    doc.setGrid(std::move(g), QStringLiteral("test"));
    const Rgba8 red{255, 0, 0, 255};
    // Pencil adds only where empty; the existing voxel keeps everything.
    QCOMPARE(doc.addVoxels({{1, 1, 1}, {2, 1, 1}, {99, 1, 1}}, red), std::size_t(1));
    QCOMPARE(doc.grid().voxel({1, 1, 1})->colour, (Rgba8{1, 2, 3, 255}));
    QCOMPARE(doc.grid().voxel({2, 1, 1})->colour, red);
    // Paint recolours existing voxels only, keeping their normals and sample counts.
    QCOMPARE(doc.paintVoxels({{1, 1, 1}, {3, 3, 3}}, red), std::size_t(1));
    QCOMPARE(doc.grid().voxel({1, 1, 1})->normal, 1234u);
    QCOMPARE(doc.grid().voxel({1, 1, 1})->samples, 7u);
    QVERIFY(!doc.grid().isOn({3, 3, 3}));
    QCOMPARE(doc.paintVoxels({{1, 1, 1}}, red), std::size_t(0)); // no change, no undo step
    QCOMPARE(doc.undoStack()->count(), 2);
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Paint"));
    QCOMPARE(doc.editBox(EditorState::Mode::Add, {0, 0, 0}, {3, 3, 3}, red), std::size_t(64 - 2));
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Box"));
    QCOMPARE(doc.eraseBox({0, 0, 0}, {1, 3, 3}), std::size_t(32));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(32));
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Box Erase"));
    QCOMPARE(doc.floodFill({2, 2, 2}, {}, EditorState::Mode::Erase, {}), std::size_t(32));
    QVERIFY(doc.grid().isEmpty());
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Fill Erase"));
    // The change signal names the region.
    glm::ivec3 lo, hi;
    connect(&doc, &Document::changed, this, [&](Document::Change c, glm::ivec3 l, glm::ivec3 h) {
        if (c == Document::Change::Voxels)
            lo = l, hi = h;
    });
    doc.addVoxels({{4, 5, 6}, {7, 2, 9}}, red);
    QCOMPARE(lo, glm::ivec3(4, 2, 6));
    QCOMPARE(hi, glm::ivec3(7, 5, 9));
}

void TestEditing::randomEditsUndoAndRedo_data()
{
    QTest::addColumn<bool>("colour");
    QTest::addColumn<int>("seed");
    QTest::newRow("colour, seed 1") << true << 1;
    QTest::newRow("colour, seed 2") << true << 2;
    QTest::newRow("no colour, seed 3") << false << 3;
}

void TestEditing::randomEditsUndoAndRedo()
{
    QFETCH(bool, colour);
    QFETCH(int, seed);
    Document doc;
    doc.setGrid(voxelizedSample(64, colour), QStringLiteral("sample"));
    const VoxelGrid start = doc.grid();
    QVERIFY(start.voxelCount() > 5000);
    std::mt19937 rng{std::uint32_t(seed)};
    QMap<QString, int> used;
    for (int i = 0; i < 300; ++i)
        ++used[randomEdit(doc, rng)];
    QCOMPARE(used.size(), 8); // every kind of edit ran
    const VoxelGrid after = doc.grid();
    QString why;
    QVERIFY2(!sameGrid(start, after, &why), "the edits changed something");
    QVERIFY(doc.undoStack()->count() > 200);
    while (doc.undoStack()->canUndo())
        doc.undoStack()->undo();
    QVERIFY2(sameGrid(doc.grid(), start, &why), qPrintable(why));
    QVERIFY(!doc.hasEdits());
    while (doc.undoStack()->canRedo())
        doc.undoStack()->redo();
    QVERIFY2(sameGrid(doc.grid(), after, &why), qPrintable(why));
}

void TestEditing::strokeIsOneUndoStep()
{
    Document doc;
    doc.setGrid(VoxelGrid(GridSpec{{0, 0, 0}, 1.0, {64, 64, 64}}), QStringLiteral("empty"));
    const Rgba8 c{10, 20, 30, 255};
    doc.beginStroke();
    for (int i = 0; i < 40; ++i)
        doc.addVoxels({{i, 10, 10}}, c);
    doc.addVoxels({{5, 10, 10}}, c); // already on: no change
    doc.endStroke();
    QCOMPARE(doc.undoStack()->count(), 1);
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Pencil"));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(40));
    // A stroke that erases what it added keeps each voxel's first before and last after.
    doc.beginStroke();
    doc.addVoxels({{0, 0, 0}}, c);
    doc.eraseVoxels({{0, 0, 0}}); // another tool's name: a step of its own
    doc.endStroke();
    QCOMPARE(doc.undoStack()->count(), 3);
    // A new stroke is a new step, even with the same tool.
    doc.beginStroke();
    doc.addVoxels({{0, 20, 20}}, c);
    doc.addVoxels({{1, 20, 20}}, c);
    doc.endStroke();
    doc.beginStroke();
    doc.addVoxels({{2, 20, 20}}, c);
    doc.endStroke();
    QCOMPARE(doc.undoStack()->count(), 5);
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(42));
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(40));
    doc.undoStack()->setIndex(0);
    QVERIFY(doc.grid().isEmpty());
    // Outside a stroke, equal edits stay separate steps.
    doc.addVoxels({{0, 0, 0}}, c);
    doc.addVoxels({{1, 0, 0}}, c);
    QCOMPARE(doc.undoStack()->count(), 2);
}

void TestEditing::commandMemoryFollowsTheEdit()
{
    // The same small edit on a small grid and on a grid of a million voxels costs the same;
    // a hundred times the voxels costs about a hundred times the memory.
    auto commandBytes = [](int dims, int filled, int edited) {
        Document doc;
        VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {dims, dims, dims}});
        for (int x = 0; x < filled; ++x)
            for (int y = 0; y < 100; ++y)
                for (int z = 0; z < 100; ++z)
                    g.setVoxel({x, y, z}, VoxelAttributes{});
        doc.setGrid(std::move(g), QStringLiteral("g"));
        std::vector<glm::ivec3> v;
        for (int i = 0; i < edited; ++i)
            v.emplace_back(i % 100, (i / 100) % 100, 200 + i / 10000);
        doc.beginStroke();
        doc.addVoxels(v, {});
        doc.endStroke();
        const auto *cmd = dynamic_cast<const SetVoxelsCommand *>(doc.undoStack()->command(0));
        if (!cmd || cmd->voxelCount() != std::size_t(edited))
            return std::size_t(0);
        return cmd->memoryUsage();
    };
    const std::size_t small = commandBytes(256, 1, 100), big = commandBytes(1024, 100, 100), many = commandBytes(256, 1, 10000);
    QVERIFY(small > 0 && big > 0 && many > 0);
    QVERIFY2(big < small * 2, qPrintable(QStringLiteral("%1 against %2 bytes").arg(big).arg(small)));
    QVERIFY2(small < 100 * 200, qPrintable(QString::number(small))); // under 200 bytes a voxel
    const double ratio = double(many) / double(small);
    QVERIFY2(ratio > 30 && ratio < 200, qPrintable(QString::number(ratio)));
}

// Faces in a side's array that are not a voxel's face on that side (a voxel with nothing there).
static int facesNotOnTheirSide(const VoxelGrid &grid, const FaceBuffer &faces, int side)
{
    int wrong = 0;
    for (const FaceBuffer::Face &f : faces.faces(side))
        FaceBuffer::forEachFaceOf(f, side, [&](const FaceBuffer::VoxelFace &v) {
            wrong += int(v.side != side || !grid.isOn(v.voxel) || grid.isOn(v.voxel + FaceBuffer::FaceSteps[side]));
        });
    return wrong;
}

void TestEditing::incrementalFacesMatchFullRebuild()
{
    Document doc;
    doc.setGrid(voxelizedSample(64, true), QStringLiteral("sample"));
    FaceBuffer live;
    live.rebuild(doc.grid());
    // What the GPU buffers (one per side) would hold, updated only from the dirty ranges as
    // the view uploads.
    std::vector<FaceBuffer::Face> gpu[FaceBuffer::Sides];
    for (int side = 0; side < FaceBuffer::Sides; ++side) {
        gpu[side] = live.faces(side);
        QCOMPARE(facesNotOnTheirSide(doc.grid(), live, side), 0); // each array holds one side's faces
    }
    live.markUploaded();
    connect(&doc, &Document::changed, this, [&](Document::Change c, glm::ivec3 lo, glm::ivec3 hi) {
        if (c == Document::Change::Voxels)
            live.update(doc.grid(), lo, hi);
    });
    std::mt19937 rng(7);
    int partial = 0;
    for (int i = 0; i < 150; ++i) {
        randomEdit(doc, rng);
        if (i % 3 == 0)
            doc.undoStack()->undo(); // undo is an edit too
        for (int side = 0; side < FaceBuffer::Sides; ++side) {
            const auto &faces = live.faces(side);
            if (live.wholeChanged()) {
                gpu[side] = faces;
            } else {
                gpu[side].resize(faces.size());
                for (const auto &[first, last] : live.dirtyRanges(side)) {
                    std::copy(faces.begin() + std::ptrdiff_t(first), faces.begin() + std::ptrdiff_t(last), gpu[side].begin() + std::ptrdiff_t(first));
                    ++partial;
                }
            }
        }
        live.markUploaded();
        if (i % 10 == 0 || i == 149) {
            FaceBuffer full;
            full.rebuild(doc.grid());
            QCOMPARE(live.faceCount(), full.faceCount());
            QVERIFY2(live.sortedFaces() == full.sortedFaces(), qPrintable(QStringLiteral("after edit %1").arg(i)));
            for (int side = 0; side < FaceBuffer::Sides; ++side) {
                QVERIFY2(gpu[side] == live.faces(side), qPrintable(QStringLiteral("uploaded copy of side %1 after edit %2").arg(side).arg(i)));
                QCOMPARE(facesNotOnTheirSide(doc.grid(), live, side), 0);
            }
        }
    }
    QVERIFY(partial > 100); // most edits went up as ranges, not whole
}

void TestEditing::incrementalSliceImagesMatchFullRebuild()
{
    Document doc;
    EditorState state;
    ToolBox tools(&doc, &state);
    doc.setGrid(voxelizedSample(64, true), QStringLiteral("sample"));
    SliceView *views[3];
    for (int a = 0; a < 3; ++a)
        views[a] = new SliceView(&doc, &tools, a);
    for (SliceView *v : views)
        v->image();
    std::mt19937 rng(11);
    for (int i = 0; i < 120; ++i) {
        // Edits around the cursor, so that they cross the three slices.
        const glm::ivec3 c = doc.cursor();
        std::uniform_int_distribution<int> d(-6, 6);
        const glm::ivec3 at = c + glm::ivec3(d(rng), d(rng), d(rng));
        switch (i % 4) {
        case 0: doc.addVoxels(edit::brush(at, 5, EditorState::Shape::Sphere), randomColour(rng)); break;
        case 1: doc.eraseVoxels(edit::brush(at, 3, EditorState::Shape::Cube)); break;
        case 2: doc.editBox(EditorState::Mode::Paint, at - 8, at + 8, randomColour(rng)); break;
        default: randomEdit(doc, rng); break;
        }
        if (i % 5 == 0)
            doc.undoStack()->undo();
        if (i % 17 == 0)
            doc.setCursor(at); // the slices move too
        for (int a = 0; a < 3; ++a) {
            const QImage live = views[a]->image();
            QVERIFY2(live == SliceView::render(doc.grid(), a, doc.cursor()[a], doc.upAxis()), qPrintable(QStringLiteral("axis %1 after edit %2").arg(a).arg(i)));
        }
    }
    for (SliceView *v : views)
        delete v;

    // Zoomed out (a 256 grid in a small view), the reduced picture is updated in place too.
    doc.setGrid(voxelizedSample(256, true), QStringLiteral("sample"));
    SliceView small(&doc, &tools, 2);
    small.resize(160, 160);
    (void)small.grab(); // paints, building the reduced picture
    int k = 0;
    QVERIFY(!small.pooledImage(&k).isNull());
    QVERIFY(k >= 2);
    for (int i = 0; i < 40; ++i) {
        std::uniform_int_distribution<int> d(-40, 40);
        const glm::ivec3 at = doc.cursor() + glm::ivec3(d(rng), d(rng), 0);
        if (i % 2)
            doc.addVoxels(edit::brush(at, 9, EditorState::Shape::Sphere, 2), randomColour(rng));
        else
            doc.eraseVoxels(edit::brush(at, 7, EditorState::Shape::Cube, 2));
        (void)small.grab();
        const QImage full = SliceView::render(doc.grid(), 2, doc.cursor().z, doc.upAxis());
        QImage expected(small.pooledImage().size(), QImage::Format_ARGB32);
        SliceView::pool(full, expected, k, expected.rect());
        QVERIFY2(small.pooledImage() == expected, qPrintable(QStringLiteral("reduced picture after edit %1").arg(i)));
    }
}

void TestEditing::paletteMergesSimilarColours()
{
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {64, 64, 64}});
    g.setHasColour(true);
    // 4096 voxels in 4096 slightly different reds, 100 in one blue.
    for (int i = 0; i < 4096; ++i)
        g.setVoxel({i % 64, i / 64, 0}, VoxelAttributes{Rgba8{std::uint8_t(240 + i % 8), std::uint8_t(i % 4), 0, 255}, VoxelAttributes::NoNormal, 1});
    for (int i = 0; i < 100; ++i)
        g.setVoxel({i % 64, i / 64, 5}, VoxelAttributes{Rgba8{0, 0, 200, 255}, VoxelAttributes::NoNormal, 1});
    const auto p = edit::palette(g, 64);
    QCOMPARE(p.size(), std::size_t(2));
    QCOMPARE(p[0].count, std::uint64_t(4096));
    QVERIFY(p[0].colour.r >= 240 && p[0].colour.g <= 3);
    QCOMPARE(p[1].colour, (Rgba8{0, 0, 200, 255}));
    QCOMPARE(edit::palette(g, 1).size(), std::size_t(1));
}

void TestEditing::documentKnowsWhereItCameFrom()
{
    Document doc;
    auto mesh = std::make_shared<const TriangleMesh>(meshgen::sample());
    doc.setMesh(mesh, QStringLiteral("knot.obj"), QStringLiteral("/models/knot.obj"), {QStringLiteral("2 faces skipped")});
    QCOMPARE(doc.meshPath(), QStringLiteral("/models/knot.obj"));
    QCOMPARE(doc.loadNotes(), QStringList{QStringLiteral("2 faces skipped")});
    QVERIFY(!doc.isUntouchedVoxelization());
    VoxelizeOptions o;
    o.resolution = 48;
    o.fill = FillMode::Solid;
    doc.setVoxelization(voxelizedSample(48, true), o);
    QVERIFY(doc.isUntouchedVoxelization());
    QCOMPARE(doc.voxelizeOptions().resolution, 48);
    QVERIFY(doc.voxelizeOptions().fill == FillMode::Solid);
    QCOMPARE(doc.meshPath(), QStringLiteral("/models/knot.obj")); // a voxelization keeps the mesh's origin
    // An edit makes it something voxelizing the mesh would not give; undoing it, again what it gives.
    std::optional<glm::ivec3> v;
    doc.grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!v) v = p; });
    QVERIFY(doc.eraseVoxels({*v}) == 1);
    QVERIFY(!doc.isUntouchedVoxelization());
    doc.undoStack()->undo();
    QVERIFY(doc.isUntouchedVoxelization());
    // Voxels from a file are no voxelization of the mesh; a new mesh forgets the old origin.
    doc.setGrid(voxelizedSample(32, false));
    QVERIFY(!doc.isUntouchedVoxelization());
    doc.setMesh(mesh, QStringLiteral("Built-in sample"));
    QVERIFY(doc.meshPath().isEmpty() && doc.loadNotes().isEmpty());
}

void TestEditing::documentStateRoundTripsThroughItsSnapshot()
{
    Document doc;
    EditorState state;
    doc.setMesh(std::make_shared<const TriangleMesh>(meshgen::sample()), QStringLiteral("knot.obj"), QStringLiteral("/models/knot.obj"));
    VoxelizeOptions o;
    o.resolution = 40;
    o.backend = Backend::Cpu;
    o.colourMode = ColourMode::Dominant;
    NullInterrupter none;
    Result<VoxelGrid> g = Voxelizer::run(meshgen::sample(), o, none);
    QVERIFY_OK(g);
    doc.setVoxelization(std::move(g).value(), o);
    doc.setUpAxis(1);
    const Rgba8 a{10, 20, 30, 255}, b{200, 100, 50, 128};
    state.setColour(a);
    state.setColour(b);
    const std::shared_ptr<VoxelGrid> saved = doc.snapshot(state).grids.front();
    QCOMPARE(saved->metadata().value(QStringLiteral("voxsmith_document")), QStringLiteral("1"));
    QCOMPARE(saved->metadata().value(QStringLiteral("source_path")), QStringLiteral("/models/knot.obj"));
    QVERIFY(!doc.grid().metadata().contains(QStringLiteral("voxsmith_document"))); // a copy: the document's own grid is as it was
    // Opened again in another window: the colours, the mesh path and the options come back,
    // and the grid keeps none of the editor's keys (an export of it is no document).
    Document back;
    EditorState state2;
    VoxelGrid copy = *saved;
    VoxelizeOptions base;
    base.inside = InsideMethod::Parity; // not in the metadata: the base's
    back.restoreState(copy, state2, base);
    QCOMPARE(state2.colour(), b);
    QCOMPARE(state2.recentColours().mid(0, 2), (QList<Rgba8>{b, a}));
    QCOMPARE(back.meshPath(), QStringLiteral("/models/knot.obj"));
    QCOMPARE(back.voxelizeOptions().resolution, 40);
    QVERIFY(back.voxelizeOptions().backend == Backend::Cpu && back.voxelizeOptions().colourMode == ColourMode::Dominant);
    QVERIFY(back.voxelizeOptions().inside == InsideMethod::Parity);
    QVERIFY(back.voxelizeOptions().colour);
    for (const QString &key : copy.metadata().keys())
        QVERIFY2(!key.startsWith(QLatin1String("voxsmith_")), qPrintable(key));
    QCOMPARE(modelUpAxis(copy), 1);
}

QTEST_MAIN(TestEditing)
// Each exposed face knows how shut in its four corners are (the 3D view's ambient occlusion):
// a corner at a wall is 1, in a corner 3, in the open 0; across block borders too.
void TestEditing::facesCarryCornerOcclusion()
{
    GridSpec spec;
    spec.dims = {16, 16, 16};
    VoxelGrid grid(spec);
    VoxelAttributes a;
    a.samples = 1;
    // A floor voxel at (7, 7, 7), the last of its block on every axis, with a wall beside
    // its top face at +x (in the next block along x) and one at +x+y (a corner's diagonal).
    grid.setVoxel({7, 7, 7}, a);
    grid.setVoxel({8, 7, 8}, a);
    grid.sortBlocks();
    FaceBuffer faces;
    faces.rebuild(grid);
    auto occlusionOf = [&](glm::ivec3 v, int side) -> std::optional<std::uint32_t> {
        std::optional<std::uint32_t> out;
        faces.forEachFace([&](const FaceBuffer::VoxelFace &f) {
            if (f.voxel == v && f.side == side)
                out = f.occlusion;
        });
        return out;
    };
    // The +z face (side 1) of (7, 7, 7): u = x, v = y; the corners at u = 1 touch the wall.
    QCOMPARE(occlusionOf({7, 7, 7}, 1).value_or(99), (1u << 2) | (1u << 6));
    // Add the diagonal (8, 8, 8): the corner (u 1, v 1) now has a wall and a diagonal
    // neighbour, two; and (7, 8, 8) beside it shuts that corner in: three.
    grid.setVoxel({8, 8, 8}, a);
    faces.update(grid, {8, 8, 8}, {8, 8, 8});
    QCOMPARE(occlusionOf({7, 7, 7}, 1).value_or(99), (1u << 2) | (2u << 6));
    grid.setVoxel({7, 8, 8}, a);
    faces.update(grid, {7, 8, 8}, {7, 8, 8});
    QCOMPARE(occlusionOf({7, 7, 7}, 1).value_or(99), (1u << 2) | (3u << 6) | (1u << 4));
    FaceBuffer full;
    full.rebuild(grid);
    QVERIFY(full.sortedFaces() == faces.sortedFaces());
    // The bottom face (side 0) sees nothing below it.
    QCOMPARE(occlusionOf({7, 7, 7}, 0).value_or(99), 0u);
}

// Faces of one side and colour next to each other are one rectangle (one triangle on the GPU),
// inside a block, as many faces as its corners' occlusion has room for; taken apart, the
// rectangles are exactly the voxels' faces with their own corners' occlusion.
void TestEditing::facesMergeIntoRectangles()
{
    GridSpec spec;
    spec.dims = {32, 16, 16};
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    // A row of 20 voxels along x from (2, 3, 3), crossing two block borders, red but for
    // x = 12, with a voxel at (4, 4, 4) to give some corners occlusion.
    for (int x = 2; x < 22; ++x) {
        VoxelAttributes a;
        a.samples = 1;
        a.colour = x == 12 ? Rgba8{0, 0, 255, 255} : Rgba8{255, 0, 0, 255};
        grid.setVoxel({x, 3, 3}, a);
    }
    VoxelAttributes above;
    above.samples = 1;
    above.colour = Rgba8{255, 0, 0, 255};
    grid.setVoxel({4, 4, 4}, above);
    grid.sortBlocks();
    FaceBuffer faces;
    faces.rebuild(grid);
    // The +z side (1): u is x, v is y. Rectangles of one row, whatever their corners'
    // occlusion: x 2-7 (to the block's end), 8-11 (blue 12 breaks it), 12, 13-15, 16-21; and
    // the top of (4, 4, 4).
    std::vector<std::pair<int, int>> rects; // (x, width) of the row's +z rectangles
    int top = 0;
    for (const FaceBuffer::Face &f : faces.faces(1)) {
        if (f.isHole())
            continue;
        QCOMPARE(f.height(), 1);
        if (int(f.z) == 4)
            ++top;
        else
            rects.emplace_back(int(f.x), f.width());
    }
    std::sort(rects.begin(), rects.end());
    const std::vector<std::pair<int, int>> expected = {{2, 6}, {8, 4}, {12, 1}, {13, 3}, {16, 6}};
    QCOMPARE(rects, expected);
    QCOMPARE(top, 1);
    QCOMPARE(faces.rectangleCount(1), std::size_t(6));
    // A floor of one block, 8 x 8: its top is 8 x 2 rectangles, the most whose 9 x 3 corners
    // fit (MaxCorners); a row of 8 is one.
    VoxelGrid floor(spec);
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            floor.setVoxel({x, y, 0}, above);
    FaceBuffer floorFaces;
    floorFaces.rebuild(floor);
    QCOMPARE(floorFaces.rectangleCount(1), std::size_t(4));
    QCOMPARE(floorFaces.faceCount(1), std::size_t(64));
    for (const FaceBuffer::Face &f : floorFaces.faces(1))
        QVERIFY(f.width() == 8 && f.height() == 2);
    QCOMPARE(floorFaces.rectangleCount(4), std::size_t(1)); // the -x side: u = y, one row of 8
    // Taken apart: every exposed face of every voxel once, with the occlusion of its own
    // corners, as computed face by face.
    // A sphere's shell too, whose faces make rectangles of every shape and corners of every
    // level.
    for (int x = 0; x < 32; ++x)
        for (int y = 0; y < 16; ++y)
            for (int z = 8; z < 16; ++z) {
                const glm::vec3 d = glm::vec3(x, y, z) - glm::vec3(16.0f, 8.0f, 16.0f);
                if (glm::dot(d, d) < 49.0f && glm::dot(d, d) > 25.0f)
                    grid.setVoxel({x, y, z}, above);
            }
    grid.sortBlocks();
    faces.rebuild(grid);
    std::vector<FaceBuffer::VoxelFace> single;
    for (const auto &block : grid.blocks())
        block->forEachOn([&](int off, const VoxelAttributes &a) {
            const glm::ivec3 p = block->origin() + VoxelBlock::localOf(off);
            for (int side = 0; side < FaceBuffer::Sides; ++side)
                if (!grid.isOn(p + FaceBuffer::FaceSteps[side]))
                    single.push_back({p, side, FaceBuffer::colourOf(grid, a), FaceBuffer::occlusionOf(p, side, [&](const glm::ivec3 &q) { return grid.isOn(q); })});
        });
    QCOMPARE(faces.faceCount(), single.size());
    const auto sorted = faces.sortedFaces();
    std::sort(single.begin(), single.end());
    QVERIFY(sorted == single);
    std::size_t rectangles = 0;
    for (int side = 0; side < FaceBuffer::Sides; ++side)
        rectangles += faces.rectangleCount(side);
    QVERIFY2(rectangles * 3 < single.size() * 2, qPrintable(QStringLiteral("%1 rectangles for %2 faces").arg(rectangles).arg(single.size())));
    // (4, 4, 4) stands beside the cell in front of (4, 3, 3)'s top face, which the rectangle
    // from x = 2 holds third: its two corners at v = 1 (y) are occluded, one level each.
    const auto top3 = std::find_if(sorted.begin(), sorted.end(), [](const FaceBuffer::VoxelFace &f) { return f.voxel == glm::ivec3(4, 3, 3) && f.side == 1; });
    QVERIFY(top3 != sorted.end());
    QCOMPARE(top3->occlusion, (1u << 4) | (1u << 6));
}

// A grid with more voxels to show than the 3D view's rest budget is shown as cells of 2^k
// voxels: a grid of cells, one wherever a voxel inside shows a face, drawn through the same
// rectangles as full detail (scaled), with coarser levels above it for a moving camera.
void TestEditing::bigGridsShowCellsAsFaces()
{
    const VoxelGrid grid = voxelizedSample(128, true);
    const std::uint64_t shown = FaceBuffer::exposedEstimate(grid);
    const auto full = VolumeView::prepare(grid, 1000);
    QVERIFY(!full->big());
    QCOMPARE(full->scale, 1);
    // A budget a third of what shows: cells of 2 voxels (a quarter as many faces).
    const auto big = VolumeView::prepare(grid, 1000, shown / 3);
    QVERIFY(big->big());
    QCOMPARE(big->scale, 2);
    std::set<std::tuple<int, int, int>> cells, expected;
    big->faces.forEachFace([&](const FaceBuffer::VoxelFace &f) { cells.emplace(f.voxel.x, f.voxel.y, f.voxel.z); });
    full->faces.forEachFace([&](const FaceBuffer::VoxelFace &f) { expected.emplace(f.voxel.x / 2, f.voxel.y / 2, f.voxel.z / 2); });
    // Every cell drawn holds a voxel with a face, and every such voxel's cell that shows a
    // face is drawn (cells inside others show none).
    for (const auto &c : cells)
        QVERIFY(expected.count(c));
    QVERIFY(cells.size() > expected.size() / 2);
    QVERIFY(big->faces.faceCount() < full->faces.faceCount() / 2);
    // The moving levels start above the cells, and the coarsest fits the moving budget.
    QVERIFY(!big->levels.empty());
    QVERIFY(big->levels.front().scale >= 4);
    QVERIFY(big->levels.back().instances.size() <= 1000);
}

// A big grid's cells follow edits and undos block by block, and end as building them again
// would: the same cells, colours and faces, at scales inside one block (2) and across blocks
// (16).
void TestEditing::cellsFollowEditsAsARebuildWould()
{
    for (const int scale : {2, 16}) {
        Document doc;
        doc.setGrid(voxelizedSample(scale == 2 ? 96 : 160, true), QStringLiteral("sample")); // room for a block of cells and more
        CellGrid cells(doc.grid(), scale);
        FaceBuffer faces;
        faces.rebuild(cells.cells());
        int updates = 0;
        connect(&doc, &Document::changed, &doc, [&](Document::Change what, glm::ivec3 lo, glm::ivec3 hi) {
            if (what != Document::Change::Voxels)
                return;
            if (const auto changed = cells.update(doc.grid(), lo, hi))
                faces.update(cells.cells(), changed->first, changed->second);
            ++updates;
        });
        std::mt19937 random(7 + scale);
        auto anywhere = [&](int margin) {
            const glm::ivec3 d = doc.grid().spec().dims;
            return glm::ivec3(int(random() % unsigned(d.x + 2 * margin)) - margin, int(random() % unsigned(d.y + 2 * margin)) - margin,
                              int(random() % unsigned(d.z + 2 * margin)) - margin);
        };
        std::vector<glm::ivec3> model;
        doc.grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { model.push_back(p); });
        const Rgba8 colours[3] = {{200, 30, 30, 255}, {30, 200, 30, 255}, {30, 30, 200, 255}};
        for (int i = 0; i < 40; ++i) {
            // On the model mostly, anywhere in the grid and just outside it at times.
            const glm::ivec3 p = i % 3 ? model[random() % model.size()] : anywhere(4);
            switch (i % 5) {
            case 0: doc.eraseVoxels({p, p + glm::ivec3(1, 0, 0)}); break;
            case 1: doc.addVoxels({p}, colours[i % 3]); break;
            case 2: doc.editBox(EditorState::Mode::Add, p, p + glm::ivec3(int(random() % 20)), colours[i % 3]); break;
            case 3: doc.editBox(EditorState::Mode::Erase, p, p + glm::ivec3(int(random() % 30)), colours[0]); break;
            default: doc.undoStack()->undo(); break;
            }
        }
        // A solid where a block of cells ends: the voxel taken out at the first cell of the next
        // block bares one in the block before.
        const int edge = 8 * scale;
        doc.editBox(EditorState::Mode::Add, glm::ivec3(edge - 12, 0, 0), glm::ivec3(edge + 11, 23, 23), colours[1]);
        doc.eraseVoxels({glm::ivec3(edge, 11, 11)});
        QVERIFY2(doc.grid().isOn(glm::ivec3(edge - 1, 11, 11)) && !doc.grid().isOn(glm::ivec3(edge, 11, 11)), qPrintable(QString::number(scale)));
        QVERIFY2(cells.cells().isOn(glm::ivec3(edge - 1, 11, 11) / scale), qPrintable(QString::number(scale)));
        doc.undoStack()->undo();
        doc.undoStack()->undo();
        doc.undoStack()->redo();
        QVERIFY2(updates > 30, qPrintable(QString::number(updates)));
        const CellGrid fresh(doc.grid(), scale);
        QCOMPARE(cells.cells().voxelCount(), fresh.cells().voxelCount());
        fresh.cells().forEachVoxel([&](const glm::ivec3 &c, const VoxelAttributes &a) {
            const auto mine = cells.cells().voxel(c);
            QVERIFY(mine);
            QCOMPARE(mine->colour, a.colour);
        });
        FaceBuffer expected;
        expected.rebuild(fresh.cells());
        QVERIFY(faces.sortedFaces() == expected.sortedFaces());
    }
}

// Work that runs out of memory in the background ends as a task that says so, instead of an
// exception leaving its thread (which ends the process and the user's edits with it).
void TestEditing::backgroundWorkOutOfMemory()
{
    BackgroundTask task(QStringLiteral("Voxelizing"), [](Interrupter &) { throw std::bad_alloc(); });
    QSignalSpy finished(&task, &BackgroundTask::finished);
    task.start();
    QVERIFY(finished.wait(10000));
    QVERIFY(task.ranOutOfMemory());
    BackgroundTask fine(QStringLiteral("Saving"), [](Interrupter &) {});
    QSignalSpy done(&fine, &BackgroundTask::finished);
    fine.start();
    QVERIFY(done.wait(10000));
    QVERIFY(!fine.ranOutOfMemory());
}

#include "test_editing.moc"
