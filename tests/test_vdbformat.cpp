// OpenVDB export and import: files read back with OpenVDB itself, voxel by voxel.
#include "testutil.h"

#include "cpuvoxelizer.h"
#include "meshgen.h"
#include "openvdbreader.h"
#include "vdbformat.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QTest>

#include <glm/geometric.hpp>

#include <csignal>
#include <random>
#include <sstream>
#include <sys/resource.h>

using namespace voxsmith;

namespace {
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
    void roundTripThroughOurReader();
    void streamedTreeIsOpenVdbsOwn_data();
    void streamedTreeIsOpenVdbsOwn();
    void registryFindsVdb();
    void failedWriteLeavesNothing();
    void fullDisk();
    void existingFileSurvivesAFailedWrite();
    void cancelledWriteLeavesNothing();
    void hostileFiles_data();
    void hostileFiles();
};

void TestVdbFormat::writtenFileReadsBackInOpenVdb()
{
    const VoxelGrid grid = sampleGrid(true);
    const QString path = test::scratchDir(QStringLiteral("vdb")) + QStringLiteral("/sample.vdb");
    VdbFormat format;
    QVERIFY2(format.write(grid, path), qPrintable(format.errorString()));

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
    QCOMPARE(std::uint64_t(cd->activeVoxelCount()), grid.voxelCount());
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
    const std::unique_ptr<VoxelGrid> back = format.read(path);
    QVERIFY2(back, qPrintable(format.errorString()));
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
}

// The writer streams the tree from our blocks without building an OpenVDB tree. OpenVDB
// reading that file and writing it again with its own tree code must give the same bytes
// (but for the file's random UUID): same topology, same node order, same compression.
void TestVdbFormat::streamedTreeIsOpenVdbsOwn()
{
    QFETCH(int, kind);
    VoxelGrid grid = kind == 1 ? scatteredGrid() : kind == 4 ? scatteredGrid(9000) : sampleGrid(true);
    if (kind == 2 || kind == 3) {
        grid.setHasColour(false);
        grid.setHasNormals(false);
    }
    if (kind == 3)
        grid.clear();
    const QString path = test::scratchDir(QStringLiteral("vdbstream")) + QStringLiteral("/s.vdb");
    VdbFormat format;
    QVERIFY2(format.write(grid, path), qPrintable(format.errorString()));
    const QByteArray ours = test::readFile(path);
    QVERIFY(!ours.isEmpty());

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
    QVERIFY(!format.write(grid, QStringLiteral("/nonexistent-folder/x/out.vdb")));
    QVERIFY(format.errorString().contains(QLatin1String("does not exist")));
    // A folder nobody can write to, not even root.
    QVERIFY(!format.write(grid, QStringLiteral("/proc/out.vdb")));
    QVERIFY(!format.errorString().isEmpty());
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
    struct rlimit old;
    QCOMPARE(getrlimit(RLIMIT_FSIZE, &old), 0);
    std::signal(SIGXFSZ, SIG_IGN);
    struct rlimit small = old;
    small.rlim_cur = 32 * 1024;
    QCOMPARE(setrlimit(RLIMIT_FSIZE, &small), 0);
    VdbFormat format;
    const bool ok = format.write(grid, path);
    setrlimit(RLIMIT_FSIZE, &old);
    QVERIFY(!ok);
    QVERIFY2(format.errorString().contains(QLatin1String("cannot write")), qPrintable(format.errorString()));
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
    QVERIFY(!format.write(sampleGrid(false), path, cancel));
    QCOMPARE(test::readFile(path), QByteArray("precious"));
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), 1);
}

void TestVdbFormat::cancelledWriteLeavesNothing()
{
    const QString dir = test::scratchDir(QStringLiteral("vdbcancel"));
    FlagInterrupter cancel;
    cancel.cancel();
    VdbFormat format;
    QVERIFY(!format.write(sampleGrid(false), dir + QStringLiteral("/c.vdb"), cancel));
    QVERIFY(format.errorString().contains(QLatin1String("cancelled")));
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), 0);
}

void TestVdbFormat::hostileFiles_data()
{
    QTest::addColumn<QByteArray>("content");
    QByteArray garbage;
    for (int i = 0; i < 10000; ++i)
        garbage.append(char((i * 31 + 7) % 251));
    QTest::newRow("garbage") << garbage;
    QTest::newRow("empty") << QByteArray();
    // A real file cut short.
    const QString path = test::scratchDir(QStringLiteral("vdbsrc")) + QStringLiteral("/src.vdb");
    VdbFormat().write(sampleGrid(false), path);
    const QByteArray whole = test::readFile(path);
    QTest::newRow("truncated") << whole.left(whole.size() / 2);
    QTest::newRow("header only") << whole.left(64);
}

void TestVdbFormat::hostileFiles()
{
    QFETCH(QByteArray, content);
    const QString path = test::scratchDir(QStringLiteral("vdbhostile")) + QStringLiteral("/h.vdb");
    QVERIFY(test::writeFile(path, content));
    VdbFormat format;
    QVERIFY(!format.read(path));
    QVERIFY(format.errorString().startsWith(QLatin1String("cannot read")));
}

QTEST_GUILESS_MAIN(TestVdbFormat)
#include "test_vdbformat.moc"
