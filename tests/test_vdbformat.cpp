// OpenVDB export and import: files read back with OpenVDB itself, voxel by voxel.
#include "testutil.h"
#include "heldmemory.h"

#include "voxelize/cpuvoxelizer.h"
#include "mesh/meshgen.h"
#include "formats/openvdbreader.h"
#include "grid/colour.h"
#include "formats/vdbformat.h"
#include "formats/vdbhelper.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/File.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QTest>

#include <glm/geometric.hpp>

#include <tbb/task_arena.h>

#include <random>
#include <sstream>
#include <unordered_set>

using namespace voxsmith;

namespace {

/// What readVdb() says of @p path where it cannot read it; empty where it can.
QString readVdbError(const QString &path, const QString &grid)
{
    NullInterrupter none;
    const Result<VoxelGrid> g = readVdb(path, grid, none);
    return g ? QString() : g.error().message;
}
bool cdExists(openvdb::io::File &file) { return file.hasGrid("Cd"); }

VoxelGrid sampleGrid(bool normals)
{
    VoxelizeOptions o;
    o.resolution = 64;
    o.normals = normals;
    Result<VoxelGrid> g = CpuVoxelizer::voxelize(meshgen::sample(), o);
    if (!g)
        qFatal("%s", qPrintable(g.error().message));
    g->metadata()[QStringLiteral("source")] = QStringLiteral("built-in sample");
    g->metadata()[QStringLiteral("resolution")] = QStringLiteral("64");
    return std::move(g).value();
}
/// A solid torus: interior tiles (8^3 tiles of the lower internal nodes) beside leaves.
VoxelGrid solidGrid(int resolution = 64)
{
    VoxelizeOptions o;
    o.resolution = resolution;
    o.normals = true;
    o.fill = FillMode::Solid;
    TriangleMesh torus = meshgen::torus(1.0, 0.55, 96, 48);
    torus.colours().resize(torus.positions().size());
    for (std::size_t i = 0; i < torus.colours().size(); ++i)
        torus.colours()[i] = glm::vec4(torus.positions()[i].x * 0.3f + 0.5f, 0.4f, 0.2f, 1.0f);
    Result<VoxelGrid> g = CpuVoxelizer::voxelize(torus, o);
    if (!g)
        qFatal("%s", qPrintable(g.error().message));
    return std::move(g).value();
}

/// A few thousand voxels strewn over a 4096^3 grid (many internal nodes, blocks in no order),
/// or with @p span over [-span, span) on each axis: several root children, negative origins.
VoxelGrid scatteredGrid(int span = 0)
{
    GridSpec spec;
    spec.dims = glm::ivec3(GridSpec::MaxResolution);
    spec.voxelSize = 0.5;
    spec.origin = glm::dvec3(-3.0, 1.0, 2.0);
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    grid.setHasNormals(true);
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> coord(span ? -span : 0, span ? span - 1 : GridSpec::MaxResolution - 1), byte(0, 255);
    VoxelGrid::Accessor acc = grid.accessor();
    for (int i = 0; i < 3000; ++i) {
        const glm::ivec3 c(coord(rng), coord(rng), coord(rng));
        // Some runs of neighbours so that leaves hold more than one voxel.
        for (int k = 0; k < 1 + i % 5; ++k) {
            VoxelAttributes a;
            a.colour = Rgba8{std::uint8_t(byte(rng)), std::uint8_t(byte(rng)), std::uint8_t(byte(rng)), 255};
            a.normal = encodeNormal(glm::normalize(glm::vec3(1.0f, float(k), 2.0f)));
            a.samples = 1;
            acc.setVoxel(span ? c + glm::ivec3(0, 0, k) : glm::min(c + glm::ivec3(0, 0, k), glm::ivec3(GridSpec::MaxResolution - 1)), a);
        }
    }
    return grid;
}

/// The cells of @p grid's voxels and every cell next to one (a face, edge or corner away):
/// where a .vdb's Cd grid has colours.
std::unordered_set<std::uint64_t> grownCells(const VoxelGrid &grid)
{
    std::unordered_set<std::uint64_t> cells;
    auto key = [](const glm::ivec3 &c) { return (std::uint64_t(std::uint32_t(c.x + 4096)) << 42) | (std::uint64_t(std::uint32_t(c.y + 4096)) << 21) | std::uint64_t(std::uint32_t(c.z + 4096)); };
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz)
                    cells.insert(key(p + glm::ivec3(dx, dy, dz)));
    });
    return cells;
}

/// A cube of @p side^3 voxels, every one with a colour and normal of its own: its grids
/// hardly compress, so each is several MiB in the file.
VoxelGrid denseGrid(int side)
{
    GridSpec spec;
    spec.dims = glm::ivec3(side);
    spec.voxelSize = 0.25;
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    grid.setHasNormals(true);
    std::mt19937 rng(11);
    std::uniform_int_distribution<int> byte(0, 255);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    VoxelGrid::Accessor acc = grid.accessor();
    for (int x = 0; x < side; ++x)
        for (int y = 0; y < side; ++y)
            for (int z = 0; z < side; ++z) {
                VoxelAttributes a;
                a.colour = Rgba8{std::uint8_t(byte(rng)), std::uint8_t(byte(rng)), std::uint8_t(byte(rng)), 255};
                a.normal = encodeNormal(glm::normalize(glm::vec3(unit(rng), unit(rng), 1.5f)));
                a.samples = 1;
                acc.setVoxel(glm::ivec3(x, y, z), a);
            }
    return grid;
}

/// Archive's seekable writer is protected.
class Rewriter final : public openvdb::io::Archive
{
public:
    std::string write(const openvdb::GridPtrVec &grids, const openvdb::MetaMap &meta)
    {
        std::ostringstream os;
        setGridStatsMetadataEnabled(false);
        Archive::write(os, grids, /*seekable=*/true, meta);
        return os.str();
    }
};
} // namespace

class TestVdbFormat : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void initTestCase()
    {
        openvdb::initialize(); // the tests use OpenVDB directly too
        installOpenVdbReader();
    }
    void writtenFileReadsBackInOpenVdb();
    void transformPutsCentresOnTheMesh();
    void coloursRenderTrue();
    void roundTripThroughOurReader();
    void streamedTreeIsOpenVdbsOwn_data();
    void streamedTreeIsOpenVdbsOwn();
    void bigGridsAreWrittenAsTheyAreEncoded();
    void registryFindsVdb();
    void failedWriteLeavesNothing();
    void fullDisk();
    void existingFileSurvivesAFailedWrite();
    void cancelledWriteLeavesNothing();
    void cancelledAtAnyQuestionKeepsTheFileBefore();
    void cancelledReadIsACancellation();
    void documentsKeepEveryAttribute();
    void solidTilesStayTiles();
    void otherProgramsFilesOpen();
    void levelSetOpensAsItsSurface();
    void unreadableGridsAreNamed();
    void hostileFiles_data();
    void hostileFiles();
    void openVdbFailuresAreContained();
    void tileBombsAreRefused();
    void helperAnswersAreChecked();
    void layersAsGridSets();
};

void TestVdbFormat::writtenFileReadsBackInOpenVdb()
{
    const VoxelGrid grid = sampleGrid(true);
    const QString path = test::scratchDir(QStringLiteral("vdb")) + QStringLiteral("/sample.vdb");
    VdbFormat format;
    QVERIFY_OK(format.write(grid, path));

    openvdb::io::File file(path.toStdString());
    file.open();
    const openvdb::MetaMap::Ptr meta = file.getMetadata();
    QCOMPARE(QString::fromStdString(meta->metaValue<std::string>("source")), QStringLiteral("built-in sample"));
    QCOMPARE(QString::fromStdString(meta->metaValue<std::string>("backend")), QStringLiteral("cpu"));
    QCOMPARE(QString::fromStdString(meta->metaValue<std::string>("resolution")), QStringLiteral("64"));
    QCOMPARE(QString::fromStdString(meta->metaValue<std::string>("voxsmith_version")), QStringLiteral(VOXSMITH_VERSION));
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    auto cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("Cd"));
    auto normal = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("normal"));
    QVERIFY(density && cd && normal);
    QCOMPARE(density->getGridClass(), openvdb::GRID_FOG_VOLUME);
    QCOMPARE(density->background(), 0.0f);
    QCOMPARE(std::uint64_t(density->activeVoxelCount()), grid.voxelCount());
    // Colours reach one voxel beyond the voxels (for trilinear filtering: see below).
    QCOMPARE(std::uint64_t(cd->activeVoxelCount()), std::uint64_t(grownCells(grid).size()));
    auto dAcc = density->getConstAccessor();
    auto cAcc = cd->getConstAccessor();
    auto nAcc = normal->getConstAccessor();
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const openvdb::Coord c(p.x, p.y, p.z);
        QVERIFY(dAcc.isValueOn(c));
        QCOMPARE(dAcc.getValue(c), 1.0f);
        const glm::vec4 want = decodeRgba8(a.colour);
        const openvdb::Vec3s got = cAcc.getValue(c);
        QCOMPARE(got.x(), want.r);
        QCOMPARE(got.y(), want.g);
        QCOMPARE(got.z(), want.b);
        const glm::vec3 n = decodeNormal(a.normal);
        QCOMPARE(nAcc.getValue(c).x(), n.x);
    });
}

// Blender and Houdini filter a volume's grids trilinearly. With colours only in the voxels,
// the colour between a voxel and the empty space beside it is mixed with the black there:
// the duck's yellow rendered 185, 155, 0. So Cd reaches one voxel beyond (density 0 there),
// and the colour, sampled as they sample it wherever there is density, is the voxels'.
void TestVdbFormat::coloursRenderTrue()
{
    GridSpec spec;
    spec.dims = glm::ivec3(24);
    spec.voxelSize = 1.0;
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    VoxelAttributes yellow;
    yellow.colour = Rgba8{255, 216, 0, 255};
    for (int x = 0; x < 24; ++x)
        for (int y = 0; y < 24; ++y)
            for (int z = 0; z < 24; ++z)
                if (glm::length(glm::vec3(x, y, z) - 11.5f) < 7.0f)
                    grid.setVoxel({x, y, z}, yellow);
    const QString path = test::scratchDir(QStringLiteral("vdbcolours")) + QStringLiteral("/ball.vdb");
    QVERIFY_OK(VdbFormat().write(grid, path));
    openvdb::io::File file(path.toStdString());
    file.open();
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    auto cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("Cd"));
    QVERIFY(density && cd);
    QCOMPARE(std::uint64_t(density->activeVoxelCount()), grid.voxelCount()); // the shape is as it was
    QCOMPARE(std::uint64_t(cd->activeVoxelCount()), std::uint64_t(grownCells(grid).size()));
    const auto &lut = srgb8ToLinearTable();
    const openvdb::Vec3s want(lut[255], lut[216], lut[0]);
    openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> d(*density);
    openvdb::tools::GridSampler<openvdb::Vec3SGrid, openvdb::tools::BoxSampler> c(*cd);
    int edge = 0, off = 0;
    for (double x = 0.0; x < 24.0; x += 0.37)
        for (double y = 0.0; y < 24.0; y += 0.41)
            for (double z = 0.0; z < 24.0; z += 0.43) {
                const openvdb::Vec3d p(x, y, z);
                const float rho = d.isSample(p);
                if (rho <= 0.01f)
                    continue;
                edge += rho < 0.95f; // where colours in the voxels alone would render darker
                const openvdb::Vec3s got = c.isSample(p);
                off += std::abs(got.x() - want.x()) > 0.05f * want.x() || std::abs(got.y() - want.y()) > 0.05f * want.y() || got.z() > 0.01f;
            }
    QVERIFY2(edge > 1000, qPrintable(QString::number(edge)));
    QCOMPARE(off, 0);
    // Where colours meet, a cell beside both takes the mean of its nearest voxels'.
    VoxelGrid two(spec);
    two.setHasColour(true);
    VoxelAttributes red, blue;
    red.colour = Rgba8{200, 0, 0, 255};
    blue.colour = Rgba8{0, 0, 100, 255};
    two.setVoxel({5, 5, 5}, red);
    two.setVoxel({7, 5, 5}, blue);
    VoxelAttributes green;
    green.colour = Rgba8{0, 150, 0, 255};
    two.setVoxel({20, 20, 20}, green); // in a leaf of one colour, in a grid of several
    QVERIFY_OK(VdbFormat().write(two, path));
    openvdb::io::File again(path.toStdString());
    again.open();
    cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(again.readGrid("Cd"));
    QVERIFY(cd);
    const openvdb::Vec3s between = cd->tree().getValue(openvdb::Coord(6, 5, 5));
    QCOMPARE(between, openvdb::Vec3s(lut[100], 0.0f, lut[50]));
    QCOMPARE(cd->tree().getValue(openvdb::Coord(4, 5, 5)), openvdb::Vec3s(lut[200], 0.0f, 0.0f));
    QCOMPARE(cd->tree().getValue(openvdb::Coord(19, 21, 20)), openvdb::Vec3s(0.0f, lut[150], 0.0f));
    QCOMPARE(cd->tree().getValue(openvdb::Coord(21, 21, 21)), openvdb::Vec3s(0.0f, lut[150], 0.0f));
    QCOMPARE(std::uint64_t(cd->activeVoxelCount()), std::uint64_t(27 + 27 + 27 - 9)); // red's and blue's overlap
}

void TestVdbFormat::transformPutsCentresOnTheMesh()
{
    // A box mesh far from the origin: the world position of every written voxel lies within
    // half a voxel diagonal of the box surface.
    const TriangleMesh box = meshgen::box(glm::dvec3(10.0, -3.0, 2.0), glm::dvec3(12.0, -2.0, 2.5));
    VoxelizeOptions o;
    o.resolution = 40;
    o.colour = false;
    const Result<VoxelGrid> grid = CpuVoxelizer::voxelize(box, o);
    QVERIFY(grid);
    const QString path = test::scratchDir(QStringLiteral("vdbxf")) + QStringLiteral("/box.vdb");
    QVERIFY(VdbFormat().write(grid.value(), path));
    openvdb::io::File file(path.toStdString());
    file.open();
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    QVERIFY(!cdExists(file));
    const double h = grid->spec().voxelSize;
    QVERIFY(std::abs(density->voxelSize().x() - h) < 1e-12);
    for (auto it = density->cbeginValueOn(); it; ++it) {
        const openvdb::Vec3d w = density->indexToWorld(it.getCoord());
        // Distance from the box surface: outside distance, or depth below the nearest face.
        const glm::dvec3 p(w.x(), w.y(), w.z()), lo(10.0, -3.0, 2.0), hi(12.0, -2.0, 2.5);
        const glm::dvec3 q = glm::max(lo - p, p - hi);
        const double outside = glm::length(glm::max(q, glm::dvec3(0.0)));
        const double inside = -std::max({q.x, q.y, q.z});
        const double dist = outside > 0.0 ? outside : inside;
        QVERIFY2(dist <= 0.5 * std::sqrt(3.0) * h + 1e-9, qPrintable(QString::number(dist / h)));
        const glm::dvec3 ours = grid->spec().indexToWorld({it.getCoord().x(), it.getCoord().y(), it.getCoord().z()});
        QVERIFY(glm::length(ours - p) < 1e-9 * h);
    }
}

void TestVdbFormat::roundTripThroughOurReader()
{
    const VoxelGrid grid = sampleGrid(true);
    const QString path = test::scratchDir(QStringLiteral("vdbrt")) + QStringLiteral("/rt.vdb");
    VdbFormat format;
    QVERIFY(format.write(grid, path));
    const Result<VoxelGrid> back = format.read(path);
    QVERIFY_OK(back);
    QCOMPARE(back->spec().dims, grid.spec().dims);
    QVERIFY(glm::length(back->spec().origin - grid.spec().origin) < 1e-9);
    QCOMPARE(back->voxelCount(), grid.voxelCount());
    QVERIFY(back->hasColour() && back->hasNormals());
    QCOMPARE(back->metadata().value(QStringLiteral("source")), QStringLiteral("built-in sample"));
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const auto b = back->voxel(p);
        QVERIFY(b);
        QCOMPARE(b->colour.r, a.colour.r);
        QCOMPARE(b->colour.g, a.colour.g);
        QCOMPARE(b->colour.b, a.colour.b);
        QVERIFY(glm::dot(decodeNormal(b->normal), decodeNormal(a.normal)) > 0.9999f);
    });
}

void TestVdbFormat::streamedTreeIsOpenVdbsOwn_data()
{
    QTest::addColumn<int>("kind");
    QTest::newRow("sample at 64") << 0;
    QTest::newRow("scattered over 4096^3") << 1;
    QTest::newRow("density only") << 2;
    QTest::newRow("empty") << 3;
    QTest::newRow("negative, several root children") << 4;
    QTest::newRow("solid, interior tiles") << 5;
    QTest::newRow("dense, MiBs a grid") << 6; // the tree and buffers are moved down in several pieces
}

// The writer streams the tree from our blocks without building an OpenVDB tree. OpenVDB
// reading that file and writing it again with its own tree code must give the same bytes
// (but for the file's random UUID): same topology, same node order, same compression.
void TestVdbFormat::streamedTreeIsOpenVdbsOwn()
{
    QFETCH(int, kind);
    VoxelGrid grid = kind == 1 ? scatteredGrid() : kind == 4 ? scatteredGrid(9000) : kind == 5 ? solidGrid(128) : kind == 6 ? denseGrid(96) : sampleGrid(true);
    if (kind == 5)
        QVERIFY2(grid.tileCount() > 100, qPrintable(QStringLiteral("%1 tiles, %2 voxels, %3").arg(grid.tileCount()).arg(grid.voxelCount()).arg(grid.metadata().value(QStringLiteral("inside")))));
    if (kind == 2 || kind == 3) {
        grid.setHasColour(false);
        grid.setHasNormals(false);
    }
    if (kind == 3)
        grid.clear();
    const QString path = test::scratchDir(QStringLiteral("vdbstream")) + QStringLiteral("/s.vdb");
    VdbFormat format;
    QVERIFY_OK(format.write(grid, path));
    const QByteArray ours = test::readFile(path);
    QVERIFY(!ours.isEmpty());
    if (kind == 6)
        QVERIFY2(ours.size() > (qsizetype(8) << 20), qPrintable(QString::number(ours.size())));

    openvdb::io::File file(path.toStdString());
    file.open(false);
    // In the order written (getGrids() sorts them by name).
    openvdb::GridPtrVec grids;
    for (const char *name : {"density", "Cd", "normal"})
        if (file.hasGrid(name))
            grids.push_back(file.readGrid(name));
    QCOMPARE(int(grids.size()), kind == 2 || kind == 3 ? 1 : 3);
    QCOMPARE(std::uint64_t(grids.front()->activeVoxelCount()), grid.voxelCount());
    const std::string theirs = Rewriter().write(grids, *file.getMetadata());
    QCOMPARE(qsizetype(theirs.size()), ours.size());
    // Header: magic (8), file version (4), library version (8), offsets flag (1), UUID (36).
    constexpr qsizetype UuidAt = 21, UuidSize = 36;
    qsizetype firstDiff = -1;
    for (qsizetype i = 0; i < ours.size() && firstDiff < 0; ++i)
        if ((i < UuidAt || i >= UuidAt + UuidSize) && ours[i] != theirs[std::size_t(i)])
            firstDiff = i;
    if (firstDiff >= 0) {
        const QString ref = path + QStringLiteral(".openvdb");
        QVERIFY(test::writeFile(ref, QByteArray::fromStdString(theirs)));
        qWarning("first difference at byte %lld; OpenVDB's bytes are in %s", qlonglong(firstDiff), qPrintable(ref));
    }
    QCOMPARE(firstDiff, qsizetype(-1));
}

// A grid's tree and leaf buffers go to the file as they are made, not held until its head
// (whose metadata holds every leaf's compressed size) can be written.
void TestVdbFormat::bigGridsAreWrittenAsTheyAreEncoded()
{
#if VOXSMITH_SANITIZER_BUILD
    QSKIP("the sanitizer brings its own operator new: memory is measured in the normal build");
#else
    const VoxelGrid grid = denseGrid(128); // 4,096 full leaves
    const QString path = test::scratchDir(QStringLiteral("vdbbig")) + QStringLiteral("/big.vdb");
    VdbFormat format;
    test::resetPeakHeld();
    const std::size_t before = test::heldBytes();
    QVERIFY_OK(format.write(grid, path));
    const std::size_t held = test::peakHeldBytes() - before;
    const qint64 fileBytes = QFileInfo(path).size();
    // Each of the colour and normal grids is over a third of the file (the density, all ones,
    // is next to nothing): holding one took that much (37 MiB). Now: one batch of leaves (at
    // most 4 MiB as they are in memory), a MiB of tree or of moving, the per-leaf sizes, and
    // each thread's buffer for its part of a batch (64 leaves).
    QVERIFY2(fileBytes > (qint64(40) << 20), qPrintable(QString::number(fileBytes)));
    const std::size_t bound = (std::size_t(5) << 20) + std::size_t(tbb::this_task_arena::max_concurrency()) * (std::size_t(512) << 10);
    QVERIFY2(held < bound, qPrintable(QStringLiteral("writing a %1 MiB file held %2 MiB (at most %3)")
                                          .arg(fileBytes >> 20).arg(held >> 20).arg(bound >> 20)));

    // And what was written is the grid, voxel for voxel.
    openvdb::io::File file(path.toStdString());
    file.open(false);
    const auto cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("Cd"));
    QVERIFY(cd);
    QCOMPARE(std::uint64_t(cd->activeVoxelCount()), std::uint64_t(130) * 130 * 130); // the cube and a voxel all round
    const auto &lut = srgb8ToLinearTable();
    std::uint64_t same = 0;
    const auto acc = cd->getConstAccessor();
    grid.forEachVoxel([&](const glm::ivec3 &c, const VoxelAttributes &a) {
        if (acc.getValue(openvdb::Coord(c.x, c.y, c.z)) == openvdb::Vec3s(lut[a.colour.r], lut[a.colour.g], lut[a.colour.b]))
            ++same;
    });
    QCOMPARE(same, grid.voxelCount());
#endif
}

void TestVdbFormat::registryFindsVdb()
{
    auto f = FormatRegistry::forPath(QStringLiteral("/x/Y.VDB"), VoxelFormat::Write);
    QVERIFY(f);
    QCOMPARE(f->shortName(), QStringLiteral("vdb"));
    QCOMPARE(f->nameFilter(), QStringLiteral("OpenVDB (*.vdb)"));
    QVERIFY(!FormatRegistry::forPath(QStringLiteral("/x/y.txt"), VoxelFormat::Write));
    QVERIFY(FormatRegistry::forName(QStringLiteral("vdb")));
}

void TestVdbFormat::failedWriteLeavesNothing()
{
    const VoxelGrid grid = sampleGrid(false);
    VdbFormat format;
    const Result<WriteReport> missing = format.write(grid, QStringLiteral("/nonexistent-folder/x/out.vdb"));
    QVERIFY(!missing);
    QVERIFY(missing.error().message.contains(QLatin1String("does not exist")));
    // A folder nobody can write to, not even root.
    const Result<WriteReport> proc = format.write(grid, QStringLiteral("/proc/out.vdb"));
    QVERIFY(!proc);
    QVERIFY(!proc.error().message.isEmpty());
    QVERIFY(!QFile::exists(QStringLiteral("/proc/out.vdb")));
    // A folder where the file should go.
    const QString dir = test::scratchDir(QStringLiteral("vdbfail"));
    QDir(dir).mkdir(QStringLiteral("taken.vdb"));
    QVERIFY(!format.write(grid, dir + QStringLiteral("/taken.vdb")));
    QVERIFY(QFileInfo(dir + QStringLiteral("/taken.vdb")).isDir());
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), 0);
}

void TestVdbFormat::fullDisk()
{
    // A file size limit makes write() fail part-way, as a full disk does.
    const VoxelGrid grid = sampleGrid(true);
    const QString dir = test::scratchDir(QStringLiteral("vdbfull"));
    const QString path = dir + QStringLiteral("/full.vdb");
    QVERIFY(test::writeFile(path, "old contents"));
    VdbFormat format;
    std::optional<Result<WriteReport>> written;
    {
        test::FileSizeLimit full(32 * 1024);
        QVERIFY(full.isSet());
        written.emplace(format.write(grid, path));
    }
    QVERIFY(!*written);
    QVERIFY2(written->error().message.contains(QLatin1String("cannot write")), qPrintable(written->error().message));
    QCOMPARE(test::readFile(path), QByteArray("old contents"));
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), 1);
}

void TestVdbFormat::existingFileSurvivesAFailedWrite()
{
    const QString dir = test::scratchDir(QStringLiteral("vdbkeep"));
    const QString path = dir + QStringLiteral("/keep.vdb");
    QVERIFY(test::writeFile(path, "precious"));
    // Cancelling after the temporary file exists must leave the old file as it was.
    FlagInterrupter cancel;
    cancel.cancel();
    VdbFormat format;
    QVERIFY(!format.write(sampleGrid(false), path, {}, cancel));
    QCOMPARE(test::readFile(path), QByteArray("precious"));
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), 1);
}

void TestVdbFormat::cancelledWriteLeavesNothing()
{
    const QString dir = test::scratchDir(QStringLiteral("vdbcancel"));
    FlagInterrupter cancel;
    cancel.cancel();
    VdbFormat format;
    const Result<WriteReport> r = format.write(sampleGrid(false), dir + QStringLiteral("/c.vdb"), {}, cancel);
    QVERIFY(!r);
    QVERIFY(r.error().message.contains(QLatin1String("cancelled")));
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), 0);
}

void TestVdbFormat::cancelledAtAnyQuestionKeepsTheFileBefore()
{
    // Cancelled at any question the writer asks (laying out the grids, growing the colours'
    // layout, between batches of leaves), the write is Cancelled and the file before stays.
    struct CancelAt : Interrupter
    {
        int at = 0, asked = 0;
        bool wasInterrupted(int) override { return ++asked >= at; }
    };
    const QString path = test::scratchDir(QStringLiteral("vdbcancelat")) + QStringLiteral("/keep.vdb");
    QVERIFY(test::writeFile(path, "precious"));
    const VoxelGrid grid = scatteredGrid();
    QVERIFY(grid.hasColour());
    int cancelled = 0;
    for (int at = 1;; ++at) {
        CancelAt cancel;
        cancel.at = at;
        const Result<WriteReport> r = VdbFormat().write(grid, path, {}, cancel);
        if (r)
            break;
        QCOMPARE(r.error().kind, Error::Kind::Cancelled);
        QCOMPARE(test::readFile(path), QByteArray("precious"));
        ++cancelled;
        QVERIFY(at < 10000);
    }
    QVERIFY2(cancelled >= 5, qPrintable(QString::number(cancelled))); // 25 questions for this grid
}

void TestVdbFormat::documentsKeepEveryAttribute()
{
    // Alpha, sample counts and normal codes survive only through the attributes grid.
    VoxelGrid grid = scatteredGrid();
    VoxelGrid::Accessor acc = grid.accessor();
    int k = 0;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        VoxelAttributes b = a;
        b.colour.a = std::uint8_t(k * 37);
        b.samples = std::uint32_t(k) * 1000003u; // wraps, as unsigned arithmetic may
        b.normal = k % 3 ? encodeNormal(glm::vec3(float(k % 7) - 3.0f, 1.0f, 0.5f)) : VoxelAttributes::NoNormal;
        ++k;
        acc.setVoxel(p, b);
    });
    const QString path = test::scratchDir(QStringLiteral("vdbdoc")) + QStringLiteral("/doc.vdb");
    VdbFormat format;
    format.setExactAttributes(true);
    QVERIFY(format.write(grid, path));
    NullInterrupter none;
    const Result<VoxelGrid> back = readVdb(path, QString(), none);
    QVERIFY_OK(back);
    QCOMPARE(back->voxelCount(), grid.voxelCount());
    std::uint64_t wrong = 0;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { wrong += back->voxel(p) != std::optional<VoxelAttributes>(a); });
    QCOMPARE(wrong, std::uint64_t(0));
    // OpenVDB reads the extra grid as the Vec3IGrid it is, next to the usual three.
    openvdb::io::File file(path.toStdString());
    file.open();
    auto attrs = openvdb::gridPtrCast<openvdb::Vec3IGrid>(file.readGrid(VdbFormat::AttributesGrid));
    QVERIFY(attrs);
    QCOMPARE(std::uint64_t(attrs->activeVoxelCount()), grid.voxelCount());
    QVERIFY(file.hasGrid("density") && file.hasGrid("Cd") && file.hasGrid("normal"));
    // Without it (an export), the sample counts are not kept.
    VdbFormat plain;
    QVERIFY(plain.write(grid, path));
    const Result<VoxelGrid> exported = readVdb(path, QString(), none);
    QVERIFY_OK(exported);
    QCOMPARE(exported->voxelCount(), grid.voxelCount());
    std::uint64_t kept = 0;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { kept += exported->voxel(p)->samples == a.samples; });
    QVERIFY(kept < grid.voxelCount() / 100);
}

void TestVdbFormat::solidTilesStayTiles()
{
    const VoxelGrid grid = solidGrid(128);
    QVERIFY(grid.tileCount() > 100);
    const QString path = test::scratchDir(QStringLiteral("vdbtiles")) + QStringLiteral("/solid.vdb");
    VdbFormat format;
    format.setExactAttributes(true);
    QVERIFY_OK(format.write(grid, path));
    // OpenVDB: the interior is tiles, and every voxel is active with its value.
    openvdb::io::File file(path.toStdString());
    file.open();
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    auto cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("Cd"));
    QVERIFY(density && cd);
    QCOMPARE(std::uint64_t(density->activeVoxelCount()), grid.voxelCount());
    QCOMPARE(std::uint64_t(density->tree().activeTileCount()), std::uint64_t(grid.tileCount()));
    QCOMPARE(std::uint64_t(density->tree().activeLeafVoxelCount()), grid.voxelCount() - std::uint64_t(grid.tileCount()) * 512);
    auto dAcc = density->getConstAccessor();
    auto cAcc = cd->getConstAccessor();
    std::uint64_t wrong = 0;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const openvdb::Coord c(p.x, p.y, p.z);
        const glm::vec4 want = decodeRgba8(a.colour);
        wrong += !dAcc.isValueOn(c) || dAcc.getValue(c) != 1.0f || cAcc.getValue(c).x() != want.r || cAcc.getValue(c).z() != want.b;
    });
    QCOMPARE(wrong, std::uint64_t(0));
    // Our reader keeps them as tiles, with every attribute.
    NullInterrupter none;
    const Result<VoxelGrid> back = readVdb(path, QString(), none);
    QVERIFY_OK(back);
    QCOMPARE(back->tileCount(), grid.tileCount());
    QCOMPARE(back->voxelCount(), grid.voxelCount());
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { wrong += back->voxel(p) != std::optional<VoxelAttributes>(a); });
    QCOMPARE(wrong, std::uint64_t(0));
    // A file without the attributes grid (an export) still reads whole, its tiles as voxels.
    VdbFormat plain;
    QVERIFY(plain.write(grid, path));
    const Result<VoxelGrid> exported = readVdb(path, QString(), none);
    QVERIFY_OK(exported);
    QCOMPARE(exported->voxelCount(), grid.voxelCount());
}

void TestVdbFormat::otherProgramsFilesOpen()
{
    const QString dir = test::scratchDir(QStringLiteral("vdbforeign"));
    // A double fog volume with a negative corner and a colour grid in double precision, an
    // active tile, and a mask grid, in one file written by OpenVDB.
    auto fog = openvdb::DoubleGrid::create(0.0);
    fog->setName("density");
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    fog->setTransform(openvdb::math::Transform::createLinearTransform(0.25));
    fog->fill(openvdb::CoordBBox(openvdb::Coord(-8, 0, 0), openvdb::Coord(-1, 7, 7)), 1.0, true); // one leaf-sized tile... or voxels
    fog->tree().setValue(openvdb::Coord(3, 4, 5), 0.5);
    auto cd = openvdb::Vec3DGrid::create();
    cd->setName("Cd");
    cd->setTransform(fog->transform().copy());
    cd->tree().setValue(openvdb::Coord(3, 4, 5), openvdb::Vec3d(0.0, 1.0, 0.0));
    auto mask = openvdb::MaskGrid::create();
    mask->setName("selection");
    mask->tree().setValueOn(openvdb::Coord(1, 2, 3));
    mask->tree().setValueOn(openvdb::Coord(1, 2, 4));
    const QString path = dir + QStringLiteral("/foreign.vdb");
    {
        openvdb::io::File f(path.toStdString());
        f.write({fog, cd, mask});
    }
    Result<VdbFileInfo> info = inspectVdb(path);
    QVERIFY2(info, info ? "" : qPrintable(info.error().message));
    QVERIFY(!info->isDocument());
    QCOMPARE(info->shapeGrids().size(), std::size_t(2));
    QCOMPARE(info->defaultShapeGrid(), QStringLiteral("density"));
    NullInterrupter none;
    Result<VoxelGrid> g = readVdb(path, QString(), none);
    QVERIFY_OK(g);
    QCOMPARE(g->voxelCount(), std::uint64_t(8 * 8 * 8 + 1));
    QCOMPARE(g->spec().voxelSize, 0.25);
    // The grid starts at the lowest voxel: index (-8, 0, 0) is voxel (0, 0, 0).
    QCOMPARE(g->spec().dims, glm::ivec3(12, 8, 8));
    QVERIFY(std::abs(g->spec().origin.x - (-8 * 0.25 - 0.125)) < 1e-12);
    QVERIFY(g->hasColour());
    QCOMPARE(g->voxel({11, 4, 5})->colour, (Rgba8{0, 255, 0, 255}));
    // The mask, chosen by name.
    g = readVdb(path, QStringLiteral("selection"), none);
    QVERIFY_OK(g);
    QCOMPARE(g->voxelCount(), std::uint64_t(2));
    QVERIFY(!g->hasColour()); // the colour grid's transform is the fog's, not the mask's
    // A bool grid and a float grid alone.
    auto flags = openvdb::BoolGrid::create(false);
    flags->setName("flags");
    for (int i = 0; i < 5; ++i)
        flags->tree().setValue(openvdb::Coord(i, i, i), true);
    {
        openvdb::io::File f((dir + QStringLiteral("/bool.vdb")).toStdString());
        f.write({flags});
    }
    g = readVdb(dir + QStringLiteral("/bool.vdb"), QString(), none);
    QVERIFY_OK(g);
    QCOMPARE(g->voxelCount(), std::uint64_t(5));
    QVERIFY(g->isOn({4, 4, 4}) && !g->isOn({1, 2, 3}));
    QVERIFY(!hasDeclaredUpAxis(g.value())); // nothing says which way is up
    // Up is the writer's where the file's "creator" names it: Blender's Z, Houdini's Y.
    for (const auto &[creator, up] : {std::pair{"Blender/Smoke", 2}, std::pair{"Houdini 19.5.303/GEO_VDBTranslator", 1},
                                      std::pair{"Maya/DWriteOpenVDB", 1}, std::pair{"Unreal Engine", 2}}) {
        openvdb::MetaMap meta;
        meta.insertMeta("creator", openvdb::StringMetadata(creator));
        const QString named = dir + QStringLiteral("/created.vdb");
        {
            openvdb::io::File f(named.toStdString());
            f.write({flags}, meta);
        }
        g = readVdb(named, QString(), none);
        QVERIFY_OK(g);
        QVERIFY2(hasDeclaredUpAxis(g.value()) && modelUpAxis(g.value()) == up, creator);
    }
    QVERIFY(!upAxisOfCreator(QStringLiteral("vdb_tool")));
}

qint64 gridCountAt(const QByteArray &file); // (below)

void TestVdbFormat::levelSetOpensAsItsSurface()
{
    // A sphere of radius 10 voxels: the shell of voxels inside it that touch the outside.
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(10.0f, openvdb::Vec3f(0.0f), 1.0f, 3.0f);
    sphere->setName("surface");
    const QString path = test::scratchDir(QStringLiteral("vdblevelset")) + QStringLiteral("/sphere.vdb");
    {
        openvdb::io::File f(path.toStdString());
        f.write({sphere});
    }
    NullInterrupter none;
    Result<VoxelGrid> g = readVdb(path, QString(), none);
    QVERIFY_OK(g);
    // Independently: every voxel whose centre is inside, with a 6-neighbour outside.
    auto acc = sphere->getConstAccessor();
    std::uint64_t expected = 0, missing = 0;
    const openvdb::Coord steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    const glm::ivec3 shift(-10);
    for (int x = -12; x <= 12; ++x)
        for (int y = -12; y <= 12; ++y)
            for (int z = -12; z <= 12; ++z) {
                const openvdb::Coord c(x, y, z);
                if (!(acc.getValue(c) <= 0.0f))
                    continue;
                bool edge = false;
                for (const auto &s : steps)
                    edge = edge || acc.getValue(c + s) > 0.0f;
                if (!edge)
                    continue;
                ++expected;
                missing += !g->isOn(glm::ivec3(x, y, z) - shift);
            }
    QVERIFY(expected > 500); // about 4 pi r^2
    QCOMPARE(missing, std::uint64_t(0));
    QCOMPARE(g->voxelCount(), expected);
    QCOMPARE(g->spec().dims, glm::ivec3(21)); // -10 to 10
    // Written as a stream, as our level-set exports are (no grid offsets): its one grid is
    // walked, and reads the same; cut inside the grid's description, it is refused first.
    std::ostringstream stream;
    openvdb::io::Stream(stream).write({sphere});
    const QByteArray bytes = QByteArray::fromStdString(stream.str());
    const QString streamed = QFileInfo(path).absolutePath() + QStringLiteral("/streamed.vdb");
    QVERIFY(test::writeFile(streamed, bytes));
    const Result<VoxelGrid> fromStream = readVdb(streamed, QString(), none);
    QVERIFY_OK(fromStream);
    QCOMPARE(fromStream->voxelCount(), expected);
    QVERIFY(test::writeFile(streamed, bytes.left(gridCountAt(bytes) + 30)));
    const Result<VoxelGrid> cut = readVdb(streamed, QString(), none);
    QVERIFY(!cut);
    QVERIFY2(cut.error().message.contains(QLatin1String("the description of grid 1 runs past the end of the file")), qPrintable(cut.error().message));
}

void TestVdbFormat::unreadableGridsAreNamed()
{
    auto vel = openvdb::Vec3SGrid::create();
    vel->setName("vel");
    vel->tree().setValue(openvdb::Coord(0), openvdb::Vec3s(1.0f));
    auto rotated = openvdb::FloatGrid::create();
    rotated->setName("density");
    openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(1.0);
    xf->postRotate(0.5, openvdb::math::Z_AXIS);
    rotated->setTransform(xf);
    rotated->tree().setValue(openvdb::Coord(0), 1.0f);
    const QString dir = test::scratchDir(QStringLiteral("vdbunreadable"));
    {
        openvdb::io::File f((dir + QStringLiteral("/vel.vdb")).toStdString());
        f.write({vel});
        openvdb::io::File g((dir + QStringLiteral("/rotated.vdb")).toStdString());
        g.write({rotated, vel});
    }
    QString error;
    NullInterrupter none;
    error = readVdbError(dir + QStringLiteral("/vel.vdb"), QString());
    QVERIFY(!error.isEmpty());
    QVERIFY2(error.contains(QLatin1String("'vel' (vec3s)")), qPrintable(error));
    error = readVdbError(dir + QStringLiteral("/rotated.vdb"), QString());
    QVERIFY(!error.isEmpty());
    QVERIFY2(error.contains(QLatin1String("grid 'density'")) && error.contains(QLatin1String("rotated")), qPrintable(error));
    error = readVdbError(dir + QStringLiteral("/rotated.vdb"), QStringLiteral("vel"));
    QVERIFY(!error.isEmpty());
    QVERIFY2(error.contains(QLatin1String("grid 'vel' holds vec3s values")), qPrintable(error));
    error = readVdbError(dir + QStringLiteral("/rotated.vdb"), QStringLiteral("nothere"));
    QVERIFY(!error.isEmpty());
    QVERIFY2(error.contains(QLatin1String("no grid named 'nothere'")), qPrintable(error));
}

/// Where the grid count of a .vdb with grid offsets (format 224, as ours are) is: after the
/// header and the file's metadata.
qint64 gridCountAt(const QByteArray &file)
{
    qint64 at = 8 + 4 + 8 + 1 + 36;
    auto int32 = [&](qint64 pos) {
        std::int32_t v = 0;
        std::memcpy(&v, file.constData() + pos, 4);
        return v;
    };
    const std::int32_t count = int32(at);
    at += 4;
    for (std::int32_t i = 0; i < count; ++i)
        for (int field = 0; field < 3; ++field)
            at += 4 + int32(at);
    return at;
}

void putInt(QByteArray &file, qint64 at, std::int64_t v, int bytes)
{
    std::memcpy(file.data() + at, &v, std::size_t(bytes));
}

void TestVdbFormat::hostileFiles_data()
{
    QTest::addColumn<QByteArray>("content");
    QTest::addColumn<QString>("says");
    QByteArray garbage;
    for (int i = 0; i < 10000; ++i)
        garbage.append(char((i * 31 + 7) % 251));
    QTest::newRow("garbage") << garbage << QStringLiteral("not an OpenVDB file");
    QTest::newRow("empty") << QByteArray() << QStringLiteral("not an OpenVDB file");
    // A real file cut short.
    const QString path = test::scratchDir(QStringLiteral("vdbsrc")) + QStringLiteral("/src.vdb");
    VdbFormat().write(sampleGrid(false), path);
    const QByteArray whole = test::readFile(path);
    QTest::newRow("truncated") << whole.left(whole.size() / 2) << QString();
    QTest::newRow("header only") << whole.left(64) << QStringLiteral("the file ends inside its header");
    // Cut inside the file's metadata: OpenVDB read on with garbage lengths (24 GB under ASan).
    for (int cut : {20, 57, 61, 90, 200})
        QTest::addRow("cut at %d", cut) << whole.left(cut) << QStringLiteral("the file ends inside its header");
    // One length changed: OpenVDB made a string of it and cleared it, descriptor after
    // descriptor (6.5 GB in 20 s, for ever). The grid descriptors are walked first now.
    const qint64 count = gridCountAt(whole);
    QByteArray b = whole;
    putInt(b, count, 0x7fffffff, 4);
    QTest::newRow("grid count 2^31 - 1") << b << QStringLiteral("it holds 2147483647 grids (up to 4096 are read)");
    b = whole;
    putInt(b, count, 40, 4);
    QTest::newRow("grid count 40") << b << QStringLiteral("runs past the end of the file"); // (a count under the cap: walked)
    b = whole;
    putInt(b, count + 4, 0x7ffffff0, 4);
    QTest::newRow("grid name 2 GB long") << b << QStringLiteral("it holds a name 2147483632 bytes long (names of up to 1024 bytes are read)");
    b = whole;
    putInt(b, count + 4, 1025, 4); // within the file, past the cap
    QTest::newRow("grid name 1025 bytes long") << b << QStringLiteral("it holds a name 1025 bytes long");
    b = whole;
    putInt(b, 8 + 4 + 8 + 1 + 36, 5000, 4); // the file's metadata count
    QTest::newRow("5000 metadata entries") << b << QStringLiteral("it holds 5000 metadata entries (up to 4096 are read)");
    b = whole;
    b[8 + 4 + 8] = 0; // the offsets flag: as io::Stream writes, but two grids
    QTest::newRow("written as a stream") << b << QStringLiteral("it holds 2 grids written as a stream, without the places of its grids");
    b = whole;
    qint64 offsets = count + 4;
    for (int field = 0; field < 3; ++field) { // name, type, instance parent
        std::int32_t n = 0;
        std::memcpy(&n, whole.constData() + offsets, 4);
        offsets += 4 + n;
    }
    putInt(b, offsets + 16, whole.size() + 1000, 8); // where the grid ends
    QTest::newRow("grid past the end") << b << QStringLiteral("grid 1 lies outside the file");
    b = whole;
    putInt(b, offsets, 3, 8); // where the grid starts: inside its own descriptor
    QTest::newRow("grid inside its descriptor") << b << QStringLiteral("grid 1 lies outside the file");
}

void TestVdbFormat::hostileFiles()
{
    QFETCH(QByteArray, content);
    QFETCH(QString, says);
    const QString path = test::scratchDir(QStringLiteral("vdbhostile")) + QStringLiteral("/h.vdb");
    QVERIFY(test::writeFile(path, content));
    VdbFormat format;
    const Result<VoxelGrid> r = format.read(path);
    QVERIFY(!r);
    QVERIFY2(r.error().message.startsWith(QStringLiteral("cannot read ") + path + QStringLiteral(": ")), qPrintable(r.error().message));
    QVERIFY2(r.error().message.contains(says), qPrintable(r.error().message));
    // The GUI's way in says the same, in this process as in the helper.
    const Result<VdbFileInfo> info = inspectVdb(path);
    const Result<VdbFileInfo> here = inspectVdbInProcess(path);
    if (!says.isEmpty()) {
        QVERIFY(!info && !here);
        QCOMPARE(info.error().message, here.error().message);
    }
}

// Files on which OpenVDB itself overflows a heap buffer (one byte changed in a leaf's
// compressed buffer; glibc then aborts: "malloc(): corrupted top size"), found by mutating
// our own files. Read in this process they end it; through the helper they are an error.
void TestVdbFormat::openVdbFailuresAreContained()
{
    QVERIFY2(!vdbhelper::helper().isEmpty(), "the .vdb helper is not built beside the modules");
    const QDir dir(QStringLiteral(VOXSMITH_SOURCE_DIR "/tests/hostile/vdb"));
    const QStringList files = dir.entryList({QStringLiteral("*.vdb")}, QDir::Files);
    QVERIFY(files.size() >= 3);
    for (const QString &name : files) {
        const QString path = dir.filePath(name);
        const Result<VoxelGrid> r = VdbFormat().read(path);
        QVERIFY2(!r, qPrintable(name));
        QVERIFY2(r.error().message.startsWith(QStringLiteral("cannot read ") + path + QStringLiteral(": OpenVDB crashed on it (")),
                 qPrintable(r.error().message));
        QCOMPARE(readVdbError(path, QString()), r.error().message);
    }
    // Cancelling ends the helper.
    FlagInterrupter cancelled;
    cancelled.cancel();
    const QString good = test::scratchDir(QStringLiteral("vdbcancel")) + QStringLiteral("/good.vdb");
    QVERIFY_OK(VdbFormat().write(sampleGrid(false), good));
    const Result<VoxelGrid> r = VdbFormat().read(good, cancelled);
    QVERIFY(!r);
    QCOMPARE(r.error().kind, Error::Kind::Cancelled);
    // An answer that does not decode (a helper that writes garbage) is said in words, with the file.
    const QString liar = test::scratchDir(QStringLiteral("vdbliar")) + QStringLiteral("/liar.sh");
    QVERIFY(test::writeFile(liar, "#!/bin/sh\necho input 1\nprintf 'VXSGRID1garbage' > \"$2\"\n"));
    QVERIFY(QFile::setPermissions(liar, QFile::permissions(liar) | QFile::ExeOwner));
    NullInterrupter none;
    for (const Error &e : {vdbhelper::read(liar, good, QString(), none).error(), vdbhelper::inspect(liar, good, none).error()}) {
        QCOMPARE(e.kind, Error::Kind::Internal);
        QVERIFY2(e.message.startsWith(QStringLiteral("cannot read ") + good + QStringLiteral(": the answer OpenVDB sent back from its helper process does not check out")),
                 qPrintable(e.message));
    }
    // What the answer's and an in-process read's grids are checked for: blocks on the grid.
    VoxelGrid g(GridSpec{glm::dvec3(0.0), 1.0, glm::ivec3(16)});
    for (const glm::ivec3 &origin : {glm::ivec3(8, 0, 8), glm::ivec3(16, 0, 0)}) {
        auto b = std::make_unique<VoxelBlock>(origin);
        b->fillTile(VoxelAttributes{});
        g.insertBlock(std::move(b));
        QCOMPARE(vdbhelper::isSound(g), origin.x < 16);
    }
}

// 9 KB that declare 16^3 active tiles of 128^3 voxels beside a colour grid: every voxel would
// need attributes of its own (106 GB). Refused before a voxel is read, on any machine.
void TestVdbFormat::tileBombsAreRefused()
{
    openvdb::initialize();
    auto density = openvdb::FloatGrid::create(0.0f);
    density->setName("density");
    density->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(2047)), 1.0f, true);
    QCOMPARE(density->tree().activeTileCount(), openvdb::Index64(4096));
    auto cd = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.0f));
    cd->setName("Cd");
    cd->tree().setValue(openvdb::Coord(0), openvdb::Vec3s(1.0f, 0.0f, 0.0f));
    const QString path = test::scratchDir(QStringLiteral("vdbbomb")) + QStringLiteral("/bomb.vdb");
    openvdb::io::File(QFile::encodeName(path).toStdString()).write({density, cd});
    QVERIFY(QFileInfo(path).size() < 64 * 1024);
    QElapsedTimer clock;
    clock.start();
    const Result<VoxelGrid> r = VdbFormat().read(path);
    QVERIFY(!r);
    QVERIFY2(r.error().message.contains(QLatin1String("grid 'density' has 8589934592 active voxels, which would take about 106.4 GB once read")),
             qPrintable(r.error().message));
    QVERIFY(clock.elapsed() < 20000);
}

// The caller's side decodes what the helper wrote with every count checked: a helper that went
// wrong must not become a crash in the GUI.
void TestVdbFormat::helperAnswersAreChecked()
{
    const VoxelGrid grid = solidGrid(32);
    helperprocess::Writer w;
    vdbhelper::encode(Result<VoxelGrid>(grid), w);
    const QByteArray answer = w.take();
    const Result<VoxelGrid> back = vdbhelper::decodeGrid(answer.constData(), std::size_t(answer.size()));
    QVERIFY_OK(back);
    QCOMPARE(back->voxelCount(), grid.voxelCount());
    QCOMPARE(back->tileCount(), grid.tileCount());
    QCOMPARE(back->spec(), grid.spec());
    std::uint64_t same = 0;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { same += back->voxel(p) == std::optional<VoxelAttributes>(a); });
    QCOMPARE(same, grid.voxelCount());
    // Every prefix and every single-byte change: an error or a grid that is whole, never a crash.
    int refused = 0;
    for (qsizetype cut = 0; cut < answer.size(); cut += std::max<qsizetype>(1, answer.size() / 997))
        refused += !vdbhelper::decodeGrid(answer.constData(), std::size_t(cut));
    QVERIFY(refused > 900);
    std::mt19937 random(5);
    for (int i = 0; i < 2000; ++i) {
        QByteArray b = answer;
        b[qsizetype(random() % std::uint32_t(b.size()))] = char(random());
        const Result<VoxelGrid> g = vdbhelper::decodeGrid(b.constData(), std::size_t(b.size()));
        if (!g)
            QCOMPARE(g.error().message, QStringLiteral("the .vdb helper's answer is malformed"));
        else
            QVERIFY(g->voxelCount() <= std::uint64_t(g->blockCount()) * 512);
    }
    // The file description too.
    VdbFileInfo info;
    info.metadata[QStringLiteral("source")] = QStringLiteral("bunny.obj");
    info.grids.push_back({QStringLiteral("density"), QStringLiteral("float"), QString(), 12, VdbGridInfo::Role::Shape});
    helperprocess::Writer iw;
    vdbhelper::encode(Result<VdbFileInfo>(info), iw);
    const QByteArray ia = iw.take();
    const Result<VdbFileInfo> ib = vdbhelper::decodeInfo(ia.constData(), std::size_t(ia.size()));
    QVERIFY_OK(ib);
    QCOMPARE(ib->metadata, info.metadata);
    QCOMPARE(ib->grids.size(), std::size_t(1));
    QCOMPARE(ib->grids[0].activeVoxels, std::uint64_t(12));
    for (qsizetype cut = 0; cut < ia.size(); ++cut)
        QVERIFY(!vdbhelper::decodeInfo(ia.constData(), std::size_t(cut)));
}


void TestVdbFormat::cancelledReadIsACancellation()
{
    // A cancelled read is an error of kind Cancelled (callers stay quiet about it), through the
    // helper, in this process and through the format: not a message to search for a word.
    const QString path = test::scratchDir(QStringLiteral("vdbcancel")) + QStringLiteral("/s.vdb");
    QVERIFY_OK(VdbFormat().write(sampleGrid(false), path));
    FlagInterrupter stop;
    stop.cancel();
    for (const Result<VoxelGrid> &r : {readVdb(path, QString(), stop), readVdbInProcess(path, QString(), stop), VdbFormat().read(path, stop)}) {
        QVERIFY(!r);
        QVERIFY2(r.error().kind == Error::Kind::Cancelled, qPrintable(r.error().message));
    }
    // And a bad file is no cancellation.
    const QString bad = test::scratchDir(QStringLiteral("vdbcancel")) + QStringLiteral("/bad.vdb");
    QFile f(bad);
    QVERIFY(f.open(QIODevice::WriteOnly));
    f.write("not a vdb file at all");
    f.close();
    NullInterrupter none;
    const Result<VoxelGrid> r = readVdbInProcess(bad, QString(), none);
    QVERIFY(!r);
    QVERIFY(r.error().kind == Error::Kind::Input);
}

void TestVdbFormat::layersAsGridSets()
{
    // Two layers of one spec: the sample's left half (shown) and its right half (hidden).
    const VoxelGrid sample = sampleGrid(true);
    VoxelGrid left = sample.emptyLike(sample.spec()), right = sample.emptyLike(sample.spec());
    left.metadata() = sample.metadata();
    VoxelGrid::Accessor l = left.accessor(), r = right.accessor();
    sample.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &a) { (v.x < 32 ? l : r).setVoxel(v, a); });
    QVERIFY(left.voxelCount() > 0 && right.voxelCount() > 0);
    WriteOptions options;
    options.layers = {WriteLayer{QStringLiteral("Base"), true, &left}, WriteLayer{QStringLiteral("Top"), false, &right, true}};
    const QString dir = test::scratchDir(QStringLiteral("vdblayers"));
    auto gridNames = [](const QString &path) {
        openvdb::io::File file(path.toStdString());
        file.open();
        QStringList names;
        for (auto it = file.beginName(); it != file.endName(); ++it)
            names << QString::fromStdString(it.gridName());
        names.sort();
        return names;
    };

    // Merged, the default: one set, of the grid given.
    QVERIFY_OK(VdbFormat().write(left, dir + QStringLiteral("/merged.vdb"), options));
    QCOMPARE(gridNames(dir + QStringLiteral("/merged.vdb")), (QStringList{QStringLiteral("Cd"), QStringLiteral("density"), QStringLiteral("normal")}));

    // Separate, turned Z up: each layer's set, turned as that layer alone would be, listed.
    options.values = {{QStringLiteral("vdb-layers"), QStringLiteral("separate")}, {QStringLiteral("up"), QStringLiteral("z")}};
    const QString path = dir + QStringLiteral("/layers.vdb");
    QVERIFY_OK(VdbFormat().write(left, path, options));
    QCOMPARE(gridNames(path), (QStringList{QStringLiteral("Cd"), QStringLiteral("Top/Cd"), QStringLiteral("Top/density"), QStringLiteral("Top/normal"),
                                           QStringLiteral("density"), QStringLiteral("normal")}));
    WriteOptions alone;
    alone.values = {{QStringLiteral("up"), QStringLiteral("z")}};
    QVERIFY_OK(VdbFormat().write(right, dir + QStringLiteral("/right.vdb"), alone));
    openvdb::io::File file(path.toStdString()), single((dir + QStringLiteral("/right.vdb")).toStdString());
    file.open();
    single.open();
    auto base = file.readGrid("density"), top = file.readGrid("Top/density"), want = single.readGrid("density");
    QCOMPARE(std::uint64_t(base->activeVoxelCount()), left.voxelCount());
    QCOMPARE(std::uint64_t(top->activeVoxelCount()), right.voxelCount());
    QCOMPARE(top->evalActiveVoxelBoundingBox(), want->evalActiveVoxelBoundingBox());
    QCOMPARE(top->transform(), want->transform());
    const openvdb::MetaMap::Ptr meta = file.getMetadata();
    QCOMPARE(QString::fromStdString(meta->metaValue<std::string>("source")), QStringLiteral("built-in sample"));
    const QString list = QString::fromStdString(meta->metaValue<std::string>(VdbFormat::LayersKey));
    QVERIFY2(list.contains(QLatin1String("\"name\":\"Top\"")) && list.contains(QLatin1String("\"grid\":\"Top/\"")) &&
                 list.contains(QLatin1String("\"visible\":false")) && list.contains(QLatin1String("\"locked\":true")),
             qPrintable(list));

    // A level set is one surface; a word that is not a choice is refused.
    options.values = {{QStringLiteral("vdb-layers"), QStringLiteral("separate")}, {QStringLiteral("vdb"), QStringLiteral("levelset")}};
    Result<WriteReport> refused = VdbFormat().write(left, dir + QStringLiteral("/ls.vdb"), options);
    QVERIFY(!refused && refused.error().kind == Error::Kind::Input);
    QVERIFY2(refused.error().message.contains(QLatin1String("merged")), qPrintable(refused.error().message));
    options.values = {{QStringLiteral("vdb-layers"), QStringLiteral("apart")}};
    refused = VdbFormat().write(left, dir + QStringLiteral("/ls.vdb"), options);
    QVERIFY(!refused && refused.error().message.contains(QLatin1String("'apart'")));
    QVERIFY(!QFileInfo::exists(dir + QStringLiteral("/ls.vdb")));
}

QTEST_GUILESS_MAIN(TestVdbFormat)
#include "test_vdbformat.moc"
