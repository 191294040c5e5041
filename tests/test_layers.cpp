// Layers without a window: each operation with its undo and redo, edits that act on the
// current layer (and undo on it when another is current), the composite the views show
// against the layers merged by brute force after random edits, locks, and what a layer costs.
#include "testutil.h"

#include "document/document.h"
#include "documentactions.h"
#include "formats/openvdbreader.h"
#include "formats/vdbformat.h"
#include "interrupter.h"
#include "mesh/meshgen.h"
#include "voxelize/voxelizer.h"

#include <QSignalSpy>
#include <QTest>

#include <openvdb/openvdb.h>

#include <random>

using namespace voxsmith;

namespace {

VoxelGrid sampleGrid(int n)
{
    VoxelizeOptions o;
    o.resolution = n;
    o.backend = Backend::Cpu;
    NullInterrupter none;
    Result<VoxelGrid> g = Voxelizer::run(meshgen::sample(), o, none);
    if (!g)
        qFatal("voxelizing the sample failed");
    return std::move(g).value();
}

/// An empty grid of @p dims with colour.
VoxelGrid emptyGrid(const glm::ivec3 &dims)
{
    GridSpec spec;
    spec.dims = dims;
    VoxelGrid g(spec);
    g.setHasColour(true);
    return g;
}

/// The visible layers merged voxel by voxel, bottom to top.
std::map<std::tuple<int, int, int>, VoxelAttributes> mergedByHand(const Document &doc)
{
    std::map<std::tuple<int, int, int>, VoxelAttributes> out;
    for (int i = 0; i < doc.layerCount(); ++i)
        if (doc.layer(i).visible)
            doc.layer(i).grid->forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { out[{p.x, p.y, p.z}] = a; });
    return out;
}

std::map<std::tuple<int, int, int>, VoxelAttributes> voxelsOf(const VoxelGrid &g)
{
    std::map<std::tuple<int, int, int>, VoxelAttributes> out;
    g.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { out[{p.x, p.y, p.z}] = a; });
    return out;
}

const Rgba8 Red{255, 0, 0, 255}, Blue{0, 0, 255, 255};

} // namespace

class TestLayers : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void oneLayerAndEmptyLayersCostOneGrid();
    void editsActOnTheCurrentLayer();
    void undoFindsTheLayerItEdited();
    void upperLayerWinsAndHiddenLayersDoNotShow();
    void eachOperationIsOneUndoStep();
    void mergeDownAndMergeVisible();
    void lockedAndHiddenLayersRefuseEdits();
    void wholeModelEditsTurnEveryLayer();
    void compositeFollowsRandomEdits();
    void newGridIsOneLayerAgain();
    void savedDocumentReopensWithItsLayers();
    void layersKeepTheirMeshAndVoxelizeAgain();
    void dimOtherLayersInTheViewsOnly();
};

void TestLayers::oneLayerAndEmptyLayersCostOneGrid()
{
    Document doc;
    doc.setGrid(sampleGrid(48));
    QCOMPARE(doc.layerCount(), 1);
    QCOMPARE(doc.layer(0).name, QStringLiteral("Layer 1"));
    QVERIFY(&doc.grid() == doc.layer(0).grid.get()); // the views read the layer itself
    const std::size_t one = doc.grid().memoryUsage();
    for (int i = 0; i < 20; ++i)
        doc.addLayer();
    QCOMPARE(doc.layerCount(), 21);
    QCOMPARE(doc.currentLayer(), 20);
    QVERIFY(&doc.grid() == doc.layer(0).grid.get()); // still: the others are empty
    std::size_t all = 0;
    for (int i = 0; i < doc.layerCount(); ++i)
        all += doc.layer(i).grid->memoryUsage();
    QVERIFY2(all < one + 20 * 1024, qPrintable(QStringLiteral("%1 bytes for 21 layers, %2 for one").arg(all).arg(one)));
    QCOMPARE(doc.layer(20).name, QStringLiteral("Layer 21"));
}

void TestLayers::editsActOnTheCurrentLayer()
{
    Document doc;
    doc.setGrid(sampleGrid(48));
    const std::uint64_t base = doc.grid().voxelCount();
    QSignalSpy layers(&doc, &Document::layersChanged);
    doc.addLayer(QStringLiteral("Details"));
    QCOMPARE(layers.count(), 1);
    QCOMPARE(doc.layer(1).name, QStringLiteral("Details"));
    const glm::ivec3 p(1, 1, 1);
    QVERIFY(!doc.grid().isOn(p));
    QCOMPARE(doc.addVoxels({p}, Red), std::size_t(1));
    QVERIFY(doc.layer(1).grid->isOn(p));
    QVERIFY(!doc.layer(0).grid->isOn(p));
    QVERIFY(doc.grid().isOn(p)); // the composite shows both
    QCOMPARE(doc.grid().voxelCount(), base + 1);
    QCOMPARE(doc.layerAt(p), std::optional<int>(1));
    // Voxels of the layer below are not the current layer's: paint and erase leave them.
    glm::ivec3 q(-1);
    doc.layer(0).grid->forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) { q = v; });
    QCOMPARE(doc.eraseVoxels({q}), std::size_t(0));
    QCOMPARE(doc.paintVoxels({q}, Blue), std::size_t(0));
    QVERIFY(doc.grid().isOn(q));
    QCOMPARE(doc.layerAt(q), std::optional<int>(0));
    // Select All takes the current layer's voxels.
    QVERIFY(doc.selectAll());
    QCOMPARE(doc.selectedCells().count(), std::size_t(1));
    // Undo: the selection, the voxel, the layer.
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    QVERIFY(!doc.grid().isOn(p));
    QCOMPARE(doc.grid().voxelCount(), base);
    doc.undoStack()->undo();
    QCOMPARE(doc.layerCount(), 1);
    QVERIFY(&doc.grid() == doc.layer(0).grid.get());
    doc.undoStack()->redo();
    doc.undoStack()->redo();
    QCOMPARE(doc.layerCount(), 2);
    QVERIFY(doc.layer(1).grid->isOn(p) && doc.grid().isOn(p));
}

void TestLayers::undoFindsTheLayerItEdited()
{
    Document doc;
    VoxelGrid g = emptyGrid(glm::ivec3(16));
    g.setVoxel({5, 5, 5}, VoxelAttributes{Red, VoxelAttributes::NoNormal, 1});
    doc.setGrid(std::move(g));
    doc.addLayer();
    const glm::ivec3 p(0, 0, 0);
    QCOMPARE(doc.addVoxels({p}, Blue), std::size_t(1));
    doc.setCurrentLayer(0); // not an undo step
    QCOMPARE(doc.undoStack()->count(), 2);
    doc.undoStack()->undo(); // takes the voxel from layer 2, not from the current one
    QVERIFY(!doc.layer(1).grid->isOn(p));
    QVERIFY(!doc.layer(0).grid->isOn(p));
    doc.undoStack()->redo();
    QVERIFY(doc.layer(1).grid->isOn(p));
    QVERIFY(!doc.layer(0).grid->isOn(p));
    QCOMPARE(doc.currentLayer(), 0);
}

void TestLayers::upperLayerWinsAndHiddenLayersDoNotShow()
{
    Document doc;
    doc.setGrid(emptyGrid(glm::ivec3(16)));
    const glm::ivec3 p(3, 4, 5);
    doc.addVoxels({p}, Red);
    doc.addLayer();
    doc.addVoxels({p, p + 1}, Blue);
    QCOMPARE(doc.grid().voxel(p)->colour, Blue);
    QCOMPARE(doc.layerAt(p), std::optional<int>(1));
    doc.setLayerVisible(1, false);
    QCOMPARE(doc.grid().voxel(p)->colour, Red);
    QVERIFY(!doc.grid().isOn(p + 1));
    QCOMPARE(doc.layerAt(p), std::optional<int>(0));
    QCOMPARE(doc.layerAt(p + 1), std::nullopt);
    doc.moveLayer(1, 0); // the hidden one to the bottom, then shown: under the red voxel
    QCOMPARE(doc.layer(0).name, QStringLiteral("Layer 2"));
    doc.setLayerVisible(0, true);
    QCOMPARE(doc.grid().voxel(p)->colour, Red);
    QVERIFY(doc.grid().isOn(p + 1));
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().voxel(p)->colour, Blue);
    QCOMPARE(doc.layer(1).name, QStringLiteral("Layer 2"));
}

void TestLayers::eachOperationIsOneUndoStep()
{
    Document doc;
    doc.setGrid(sampleGrid(32));
    const std::uint64_t base = doc.grid().voxelCount();
    struct Step
    {
        const char *name;
        std::function<void()> run;
        std::function<bool()> done;
    };
    const std::vector<Step> steps = {
        {"add", [&] { doc.addLayer(); }, [&] { return doc.layerCount() == 2 && doc.currentLayer() == 1; }},
        {"rename", [&] { doc.renameLayer(1, QStringLiteral(" Top ")); }, [&] { return doc.layer(1).name == QLatin1String("Top"); }},
        {"duplicate", [&] { doc.duplicateLayer(0); }, [&] { return doc.layerCount() == 3 && doc.layer(1).name == QLatin1String("Layer 1 copy") && doc.layer(1).grid->voxelCount() == base; }},
        {"hide", [&] { doc.setLayerVisible(0, false); }, [&] { return !doc.layer(0).visible && doc.grid().voxelCount() == base; }},
        {"lock", [&] { doc.setLayerLocked(2, true); }, [&] { return doc.layer(2).locked; }},
        {"move", [&] { doc.moveLayer(2, 0); }, [&] { return doc.layer(0).name == QLatin1String("Top") && doc.layer(0).locked; }},
        {"delete", [&] { QVERIFY(doc.deleteLayer(1)); }, [&] { return doc.layerCount() == 2 && doc.layer(1).name == QLatin1String("Layer 1 copy"); }},
    };
    for (const Step &s : steps) {
        const int before = doc.undoStack()->count();
        s.run();
        QVERIFY2(s.done(), s.name);
        QVERIFY2(doc.undoStack()->count() == before + 1, s.name);
    }
    for (auto it = steps.rbegin(); it != steps.rend(); ++it) {
        QVERIFY2(it->done(), it->name);
        doc.undoStack()->undo();
        QVERIFY2(!it->done(), it->name);
    }
    QCOMPARE(doc.layerCount(), 1);
    QCOMPARE(doc.grid().voxelCount(), base);
    for (const Step &s : steps) {
        doc.undoStack()->redo();
        QVERIFY2(s.done(), s.name);
    }
    QVERIFY(!doc.deleteLayer(5));
    doc.deleteLayer(0);
    QVERIFY(!doc.deleteLayer(0)); // the last layer stays
    QCOMPARE(doc.layerCount(), 1);
}

void TestLayers::mergeDownAndMergeVisible()
{
    Document doc;
    doc.setGrid(emptyGrid(glm::ivec3(16)));
    doc.addVoxels({{1, 1, 1}, {2, 2, 2}}, Red);
    doc.addLayer();
    doc.addVoxels({{2, 2, 2}, {3, 3, 3}}, Blue);
    doc.addLayer();
    doc.addVoxels({{4, 4, 4}}, Red);
    doc.setLayerVisible(2, false);
    QVERIFY(!doc.mergeDown(0));
    const auto shown = voxelsOf(doc.grid());
    QVERIFY(doc.mergeDown(1));
    QCOMPARE(doc.layerCount(), 2);
    QCOMPARE(doc.currentLayer(), 0);
    QCOMPARE(doc.layer(0).grid->voxelCount(), std::uint64_t(3));
    QCOMPARE(doc.layer(0).grid->voxel({2, 2, 2})->colour, Blue); // the upper one won
    QVERIFY(voxelsOf(doc.grid()) == shown);
    doc.undoStack()->undo();
    QCOMPARE(doc.layerCount(), 3);
    QCOMPARE(doc.layer(0).grid->voxelCount(), std::uint64_t(2)); // the lower layer as it was
    QCOMPARE(doc.layer(1).grid->voxelCount(), std::uint64_t(2));
    // Merge Visible: the two visible into the lowest, the hidden one left.
    QVERIFY(doc.mergeVisible());
    QCOMPARE(doc.layerCount(), 2);
    QCOMPARE(doc.layer(0).grid->voxelCount(), std::uint64_t(3));
    QVERIFY(!doc.layer(1).visible);
    QCOMPARE(doc.layer(1).grid->voxelCount(), std::uint64_t(1));
    doc.undoStack()->undo();
    QCOMPARE(doc.layerCount(), 3);
    doc.setLayerLocked(1, true);
    const Result<void> locked = doc.mergeDown(1);
    QVERIFY(!locked);
    QVERIFY2(locked.error().message.contains(QLatin1String("Layer 2")), qPrintable(locked.error().message));
}

void TestLayers::lockedAndHiddenLayersRefuseEdits()
{
    Document doc;
    doc.setGrid(sampleGrid(32));
    doc.addLayer(QStringLiteral("Base"));
    doc.setLayerLocked(1, true);
    QVERIFY(doc.isLocked());
    QVERIFY2(doc.lockReason().contains(QStringLiteral("\u201cBase\u201d is locked")), qPrintable(doc.lockReason()));
    const int steps = doc.undoStack()->count();
    QCOMPARE(doc.addVoxels({{0, 0, 0}}, Red), std::size_t(0));
    VoxelMask cells;
    cells.insert({0, 0, 0});
    QVERIFY(doc.changeSelection(cells, Document::SelectOp::Replace, QStringLiteral("Select")));
    const Result<std::size_t> fill = doc.fillSelection(Red);
    QVERIFY(!fill && fill.error().message.contains(QLatin1String("locked")));
    QVERIFY(!doc.moveSelection({1, 0, 0}));
    QCOMPARE(doc.undoStack()->count(), steps + 1); // only the selection
    doc.selectNone();
    // The whole model is every layer: a lock on any refuses it.
    doc.setCurrentLayer(0);
    QVERIFY(!doc.isLocked());
    const Result<void> turn = doc.turn(1, 1);
    QVERIFY(!turn && turn.error().message.contains(QLatin1String("every layer")));
    QVERIFY(!doc.resizeCanvas(glm::ivec3(1), glm::ivec3(1)));
    doc.setLayerLocked(1, false);
    // A hidden current layer refuses too: what is drawn would not be seen.
    doc.setLayerVisible(0, false);
    QVERIFY2(doc.lockReason().contains(QLatin1String("hidden")), qPrintable(doc.lockReason()));
    QCOMPARE(doc.addVoxels({{0, 0, 0}}, Red), std::size_t(0));
}

void TestLayers::wholeModelEditsTurnEveryLayer()
{
    Document doc;
    doc.setGrid(emptyGrid(glm::ivec3(8, 12, 16)));
    doc.addVoxels({{0, 0, 0}}, Red);
    doc.addLayer();
    doc.addVoxels({{7, 11, 15}}, Blue);
    QVERIFY(doc.turn(2, 1)); // about Z: x and y swap sides
    for (int i = 0; i < 2; ++i)
        QCOMPARE(doc.layer(i).grid->spec().dims, glm::ivec3(12, 8, 16));
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(12, 8, 16));
    QCOMPARE(doc.layer(0).grid->voxelCount(), std::uint64_t(1));
    QCOMPARE(doc.layer(1).grid->voxelCount(), std::uint64_t(1));
    QCOMPARE(doc.grid().voxelCount(), std::uint64_t(2));
    QVERIFY(doc.resizeCanvas(glm::ivec3(1, 0, 0), glm::ivec3(0)));
    QCOMPARE(doc.layer(1).grid->spec().dims, glm::ivec3(13, 8, 16));
    doc.undoStack()->undo();
    doc.undoStack()->undo();
    QVERIFY(doc.layer(0).grid->isOn({0, 0, 0}));
    QVERIFY(doc.layer(1).grid->isOn({7, 11, 15}));
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(8, 12, 16));
    QVERIFY(doc.grid().isOn({7, 11, 15}));
}

void TestLayers::compositeFollowsRandomEdits()
{
    Document doc;
    doc.setGrid(sampleGrid(40));
    const auto original = voxelsOf(doc.grid());
    const glm::ivec3 dims = doc.grid().spec().dims;
    std::mt19937 rng(7);
    auto pick = [&](int n) { return int(rng() % unsigned(n)); };
    for (int step = 0; step < 300; ++step) {
        switch (pick(10)) {
        case 0:
            doc.addLayer();
            break;
        case 1:
            doc.setLayerVisible(pick(doc.layerCount()), pick(2) == 0);
            break;
        case 2:
            doc.moveLayer(pick(doc.layerCount()), pick(doc.layerCount()));
            break;
        case 3:
            doc.setCurrentLayer(pick(doc.layerCount()));
            break;
        case 4:
            if (doc.layerCount() > 1 && pick(3) == 0)
                doc.mergeDown(pick(doc.layerCount()));
            break;
        case 5:
            doc.undoStack()->undo();
            break;
        default: {
            const glm::ivec3 a(pick(dims.x), pick(dims.y), pick(dims.z));
            const Rgba8 c{std::uint8_t(pick(256)), std::uint8_t(pick(256)), 0, 255};
            if (pick(3) == 0)
                doc.eraseBox(a, a + 3);
            else
                doc.editBox(Document::Mode::Add, a, a + pick(4), c);
            break;
        }
        }
        QVERIFY2(voxelsOf(doc.grid()) == mergedByHand(doc), qPrintable(QStringLiteral("step %1").arg(step)));
    }
    while (doc.undoStack()->canUndo())
        doc.undoStack()->undo();
    QCOMPARE(doc.layerCount(), 1);
    QVERIFY(voxelsOf(doc.grid()) == original);
    QVERIFY(&doc.grid() == doc.layer(0).grid.get());
}

void TestLayers::newGridIsOneLayerAgain()
{
    Document doc;
    doc.setGrid(sampleGrid(32));
    doc.addLayer();
    doc.addLayer();
    doc.setGrid(sampleGrid(24));
    QCOMPARE(doc.layerCount(), 1);
    QCOMPARE(doc.currentLayer(), 0);
    QCOMPARE(doc.undoStack()->count(), 0);
    QVERIFY(&doc.grid() == doc.layer(0).grid.get());
}

// The document's .vdb keeps each layer as a grid set of its own, named by the layer, with the
// layers' names, order, flags and the current one; reopening gives every layer back exactly.
// OpenVDB itself reads each set.
void TestLayers::savedDocumentReopensWithItsLayers()
{
    Document doc;
    EditorState state;
    doc.setGrid(sampleGrid(40));
    doc.renameLayer(0, QStringLiteral("Body"));
    doc.addLayer(QStringLiteral("Head/Hat")); // a "/" in a name
    doc.editBox(Document::Mode::Add, glm::ivec3(2), glm::ivec3(9), Blue);
    doc.addLayer(QStringLiteral("Head/Hat")); // a name twice
    doc.editBox(Document::Mode::Add, glm::ivec3(5), glm::ivec3(6), Red);
    doc.setLayerVisible(2, false);
    doc.addLayer(QStringLiteral("Empty"));
    doc.setLayerLocked(3, true);
    doc.setCurrentLayer(1);
    const QString path = test::scratchDir(QStringLiteral("layers")) + QStringLiteral("/doc.vdb");
    NullInterrupter none;
    const DocumentSnapshot file = doc.snapshot(state);
    QVERIFY_OK(file.write(path, none));

    // What OpenVDB sees: the bottom layer's set as any file's, then one per layer.
    openvdb::initialize();
    openvdb::io::File f(path.toStdString());
    f.open();
    std::map<std::string, openvdb::Index64> active;
    for (auto it = f.beginName(); it != f.endName(); ++it)
        active[*it] = f.readGrid(*it)->activeVoxelCount();
    f.close();
    QCOMPARE(active.at("density"), openvdb::Index64(doc.layer(0).grid->voxelCount()));
    QCOMPARE(active.at("Head/Hat/density"), openvdb::Index64(512));
    QCOMPARE(active.at("Head/Hat/Cd"), openvdb::Index64(10 * 10 * 10)); // the 8^3 hat and a voxel all round
    QCOMPARE(active.at("Head/Hat 2/density"), openvdb::Index64(8));
    QCOMPARE(active.at("Empty/density"), openvdb::Index64(0));

    // Read as any .vdb (what the CLI converts): what the document shows, the visible layers merged.
    const Result<VoxelGrid> shown = VdbFormat().read(path, none);
    QVERIFY_OK(shown);
    QVERIFY(voxelsOf(shown.value()) == voxelsOf(doc.grid()));

    Result<VoxelGrid> first = readVdb(path, QString(), none);
    QVERIFY_OK(first);
    std::vector<LayerFile> layers;
    std::vector<VoxelGrid> more;
    Error error;
    DocumentActions::readLayers(path, first.value(), layers, more, error, none);
    QVERIFY2(error.message.isEmpty(), qPrintable(error.message));
    QCOMPARE(int(layers.size()), 4);
    QCOMPARE(int(more.size()), 3);
    const int current = currentLayerOf(first->metadata());
    Document back;
    EditorState state2;
    VoxelGrid grid = std::move(first).value();
    back.restoreState(grid, state2, VoxelizeOptions());
    more.insert(more.begin(), std::move(grid));
    back.setLayers(std::move(more), layers, current, path);
    QCOMPARE(back.layerCount(), 4);
    QCOMPARE(back.currentLayer(), 1);
    for (int i = 0; i < 4; ++i) {
        QCOMPARE(back.layer(i).name, doc.layer(i).name);
        QCOMPARE(back.layer(i).visible, doc.layer(i).visible);
        QCOMPARE(back.layer(i).locked, doc.layer(i).locked);
        QVERIFY2(voxelsOf(*back.layer(i).grid) == voxelsOf(*doc.layer(i).grid), qPrintable(back.layer(i).name));
        QCOMPARE(back.layer(i).grid->spec().dims, doc.layer(i).grid->spec().dims);
    }
    QVERIFY(voxelsOf(back.grid()) == voxelsOf(doc.grid()));
    QCOMPARE(back.undoStack()->count(), 0);
    // Down to one layer that came from the file: saved as one layer, no list of the old ones.
    while (back.layerCount() > 1)
        back.deleteLayer(0);
    back.renameLayer(0, QStringLiteral("Layer 1"));
    back.setLayerVisible(0, true);
    back.setLayerLocked(0, false);
    QVERIFY(!back.snapshot(state2).metadata().contains(QStringLiteral("voxsmith_layers")));

    // One layer as it was: no layer list, the file as before layers came.
    Document single;
    single.setGrid(sampleGrid(24));
    QVERIFY(!single.snapshot(state).metadata().contains(QStringLiteral("voxsmith_layers")));
}

void TestLayers::layersKeepTheirMeshAndVoxelizeAgain()
{
    Document doc;
    doc.setGrid(emptyGrid({16, 16, 16}));
    doc.setOrigin(QStringLiteral("/meshes/base.obj"));
    QCOMPARE(doc.layerMeshPath(0), QStringLiteral("/meshes/base.obj")); // the layer the document began with
    VoxelGrid part = emptyGrid({16, 16, 16});
    part.setVoxel({1, 1, 1}, VoxelAttributes{Red, VoxelAttributes::NoNormal, 1});
    QVERIFY_OK(doc.addGridAsLayer(part, QStringLiteral("Part"), glm::ivec3(0), glm::ivec3(0), QStringLiteral("/meshes/part.obj")));
    QCOMPARE(doc.layerMeshPath(1), QStringLiteral("/meshes/part.obj"));
    doc.addLayer(QStringLiteral("Drawn"));
    QVERIFY(doc.layerMeshPath(2).isEmpty());
    const Result<void> none = doc.canRevoxelizeLayer(2);
    QVERIFY(!none && none.error().message.contains(QLatin1String("not made from a mesh")));
    doc.duplicateLayer(1);
    QCOMPARE(doc.layerMeshPath(2), QStringLiteral("/meshes/part.obj"));
    doc.deleteLayer(2);

    // Again: the layer's voxels replaced, the grid grown where the mesh now reaches, one step.
    const int steps = doc.undoStack()->count();
    VoxelGrid again = emptyGrid({18, 16, 16});
    again.setVoxel({17, 2, 2}, VoxelAttributes{Blue, VoxelAttributes::NoNormal, 1});
    QVERIFY_OK(doc.revoxelizeLayer(1, again, glm::ivec3(0), glm::ivec3(2, 0, 0)));
    QCOMPARE(doc.undoStack()->count(), steps + 1);
    QCOMPARE(doc.undoStack()->undoText(), QStringLiteral("Voxelize Layer Again"));
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(18, 16, 16));
    QCOMPARE(doc.layer(1).grid->voxelCount(), std::uint64_t(1));
    QVERIFY(doc.layer(1).grid->isOn({17, 2, 2}));
    QCOMPARE(doc.layer(1).grid->spec().dims, glm::ivec3(18, 16, 16));
    QCOMPARE(doc.layerMeshPath(1), QStringLiteral("/meshes/part.obj"));
    doc.undoStack()->undo();
    QCOMPARE(doc.grid().spec().dims, glm::ivec3(16, 16, 16));
    QVERIFY(doc.layer(1).grid->isOn({1, 1, 1}) && doc.layer(1).grid->voxelCount() == 1);
    doc.undoStack()->redo();
    QVERIFY(doc.layer(1).grid->isOn({17, 2, 2}));
    // Locked: refused, nothing changed; a grid off the document's voxels too.
    doc.setLayerLocked(1, true);
    const Result<void> locked = doc.revoxelizeLayer(1, emptyGrid({18, 16, 16}), glm::ivec3(0), glm::ivec3(0));
    QVERIFY(!locked && locked.error().message.contains(QLatin1String("locked")));
    QVERIFY(doc.layer(1).grid->isOn({17, 2, 2}));
    doc.setLayerLocked(1, false);
    QVERIFY(!doc.revoxelizeLayer(1, emptyGrid({5, 5, 5}), glm::ivec3(0), glm::ivec3(0)));

    // Saved with the document: each layer's mesh in the layer list.
    EditorState state;
    DocumentSnapshot file = doc.snapshot(state);
    const std::vector<LayerFile> layers = VdbFormat::layerList(file.metadata());
    QCOMPARE(int(layers.size()), 3);
    QCOMPARE(layers[0].source, QStringLiteral("/meshes/base.obj"));
    QCOMPARE(layers[1].source, QStringLiteral("/meshes/part.obj"));
    QVERIFY(layers[2].source.isEmpty());
    Document back;
    std::vector<VoxelGrid> grids;
    for (const auto &g : file.grids)
        grids.push_back(*g);
    back.setLayers(std::move(grids), layers, 1, QStringLiteral("doc.vdb"));
    QCOMPARE(back.layerMeshPath(0), QStringLiteral("/meshes/base.obj"));
    QCOMPARE(back.layerMeshPath(1), QStringLiteral("/meshes/part.obj"));
    QVERIFY(back.layerMeshPath(2).isEmpty());
}

void TestLayers::dimOtherLayersInTheViewsOnly()
{
    Document doc;
    doc.setGrid(sampleGrid(40));
    doc.addLayer(QStringLiteral("Box"));
    doc.editBox(Document::Mode::Add, glm::ivec3(2), glm::ivec3(9), Blue);
    QVERIFY(&doc.viewGrid() == &doc.grid()); // off: the views draw what there is
    // What the views must show: the current layer's voxels as they are, the others' changed,
    // and the grid itself (what exports read) as it was.
    auto check = [&](const char *when) {
        std::size_t own = 0, other = 0;
        QCOMPARE(doc.viewGrid().voxelCount(), doc.grid().voxelCount());
        VoxelGrid::ConstAccessor view(doc.viewGrid());
        doc.grid().forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &a) {
            const VoxelAttributes *shown = view.find(v);
            QVERIFY2(shown, when);
            const bool isOwn = doc.layerAt(v) == doc.currentLayer();
            // (the others faded 70% toward grey 150, as Document::viewGrid() says)
            auto fade = [](std::uint8_t c) { return std::uint8_t((int(c) * 3 + 150 * 7) / 10); };
            const Rgba8 want = isOwn ? a.colour : Rgba8{fade(a.colour.r), fade(a.colour.g), fade(a.colour.b), a.colour.a};
            QVERIFY2(shown->colour == want, when);
            (isOwn ? own : other)++;
        });
        QVERIFY2(own > 0 && other > 0, qPrintable(QStringLiteral("%1: %2 own, %3 other, current %4, undo %5").arg(QLatin1String(when)).arg(own).arg(other).arg(doc.currentLayer()).arg(doc.undoStack()->undoText())));
    };
    const std::map<std::tuple<int, int, int>, VoxelAttributes> before = voxelsOf(doc.grid());
    doc.setDimOtherLayers(true);
    QVERIFY(&doc.viewGrid() != &doc.grid());
    check("the box current");
    QVERIFY(voxelsOf(doc.grid()) == before);
    doc.setCurrentLayer(0);
    check("the model current");
    // Edits, undo and redo keep it true, in the current layer and (undo) another.
    std::vector<glm::ivec3> some;
    doc.layer(0).grid->forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) {
        if (some.size() < 50 && glm::any(glm::greaterThan(v, glm::ivec3(9))))
            some.push_back(v);
    });
    QCOMPARE(doc.paintVoxels(some, Red), some.size());
    check("after an edit");
    doc.setCurrentLayer(1);
    doc.undoStack()->undo(); // the model's box, undone while the box layer is current
    check("after undoing the other layer's edit");
    doc.undoStack()->redo();
    check("after redo");
    doc.eraseBox(glm::ivec3(2), glm::ivec3(5));
    check("after erasing in the current layer");
    // Only the current layer shown: nothing to dim, no copy.
    doc.setLayerVisible(0, false);
    QVERIFY(&doc.viewGrid() == &doc.grid());
    doc.setLayerVisible(0, true);
    check("shown again");
    doc.setDimOtherLayers(false);
    QVERIFY(&doc.viewGrid() == &doc.grid());
}

QTEST_GUILESS_MAIN(TestLayers)
#include "test_layers.moc"
