// The voxel formats besides .vdb documents: .vox, .binvox, voxel meshes, points, NanoVDB and
// level sets. Each is written and read back, and checked against readers we did not write
// (assimp for the meshes, NanoVDB's and OpenVDB's libraries) or bytes assembled by hand from
// the published specifications.
#include "testutil.h"
#include "heldmemory.h"

#include "formats/binvoxformat.h"
#include "formats/meshformats.h"
#include "formats/nanovdbformat.h"
#include "formats/openvdbreader.h"
#include "formats/palette.h"
#include "formats/vdbformat.h"
#include "formats/voxelmesh.h"
#include "formats/voxformat.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "voxelize/cpuvoxelizer.h"

#include <nanovdb/util/IO.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLocale>
#include <QProcess>
#include <QRegularExpression>
#include <QTest>

#include <glm/geometric.hpp>

#include <functional>
#include <map>
#include <optional>
#include <set>
#include <random>

using namespace voxsmith;

namespace {

VoxelGrid sampleGrid(int resolution = 64)
{
    VoxelizeOptions o;
    o.resolution = resolution;
    Result<VoxelGrid> g = CpuVoxelizer::voxelize(meshgen::sample(), o);
    if (!g)
        qFatal("%s", qPrintable(g.error().message));
    g->metadata()[QStringLiteral("voxsmith_up_axis")] = QStringLiteral("Z");
    return std::move(g).value();
}

/// A grid of @p dims with random voxels in @p colours colours, in Z-up mesh units.
VoxelGrid randomGrid(const glm::ivec3 &dims, int colours, double fraction, unsigned seed)
{
    GridSpec spec;
    spec.dims = dims;
    spec.voxelSize = 0.25;
    spec.origin = {-3.0, 1.5, 0.75};
    VoxelGrid g(spec);
    g.setHasColour(true);
    g.metadata()[QStringLiteral("voxsmith_up_axis")] = QStringLiteral("Z");
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Rgba8> palette;
    for (int i = 0; i < colours; ++i)
        palette.push_back(Rgba8{std::uint8_t(rng()), std::uint8_t(rng()), std::uint8_t(rng()), 255});
    for (int x = 0; x < dims.x; ++x)
        for (int y = 0; y < dims.y; ++y)
            for (int z = 0; z < dims.z; ++z)
                if (u(rng) < fraction) {
                    VoxelAttributes a;
                    a.colour = palette[rng() % palette.size()];
                    a.samples = 1;
                    g.setVoxel({x, y, z}, a);
                }
    g.sortBlocks();
    return g;
}

/// Voxel centres in mesh units, with colours (the alpha and sample counts are not in every format).
std::map<std::tuple<long, long, long>, std::uint32_t> worldVoxels(const VoxelGrid &g)
{
    std::map<std::tuple<long, long, long>, std::uint32_t> out;
    g.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &a) {
        const glm::dvec3 c = g.spec().indexToWorld(v) / g.spec().voxelSize;
        out[{std::lround(c.x * 2), std::lround(c.y * 2), std::lround(c.z * 2)}] = packRgba8(Rgba8{a.colour.r, a.colour.g, a.colour.b, 0});
    });
    return out;
}

QString scratch(const QString &dir, const QString &name) { return test::scratchDir(dir) + QLatin1Char('/') + name; }

void putI32(QByteArray &b, std::int32_t v) { b.append(reinterpret_cast<const char *>(&v), 4); }
QByteArray chunk(const char *id, const QByteArray &content, const QByteArray &children = {})
{
    QByteArray b(id, 4);
    putI32(b, std::int32_t(content.size()));
    putI32(b, std::int32_t(children.size()));
    return b + content + children;
}
QByteArray voxString(const QByteArray &s)
{
    QByteArray b;
    putI32(b, std::int32_t(s.size()));
    return b + s;
}
QByteArray voxDict(const std::vector<std::pair<QByteArray, QByteArray>> &d)
{
    QByteArray b;
    putI32(b, std::int32_t(d.size()));
    for (const auto &[k, v] : d)
        b += voxString(k) + voxString(v);
    return b;
}
QByteArray voxFile(int version, const QByteArray &children)
{
    QByteArray b("VOX ", 4);
    putI32(b, version);
    return b + chunk("MAIN", {}, children);
}
QByteArray sizeChunk(int x, int y, int z)
{
    QByteArray c;
    putI32(c, x), putI32(c, y), putI32(c, z);
    return chunk("SIZE", c);
}
QByteArray xyziChunk(const std::vector<std::array<std::uint8_t, 4>> &voxels)
{
    QByteArray c;
    putI32(c, std::int32_t(voxels.size()));
    for (const auto &v : voxels)
        c.append(reinterpret_cast<const char *>(v.data()), 4);
    return chunk("XYZI", c);
}
/// Scene graph chunks: a transform node (translation @p t, rotation @p r), a group, a shape.
QByteArray voxTrn(int id, int child, const QByteArray &t, const QByteArray &r, int layer = 0)
{
    QByteArray c;
    putI32(c, id);
    c += voxDict({});
    putI32(c, child), putI32(c, -1), putI32(c, layer), putI32(c, 1);
    std::vector<std::pair<QByteArray, QByteArray>> frame;
    if (!t.isEmpty())
        frame.push_back({"_t", t});
    if (!r.isEmpty())
        frame.push_back({"_r", r});
    c += voxDict(frame);
    return chunk("nTRN", c);
}
QByteArray voxGrp(int id, const std::vector<int> &children)
{
    QByteArray c;
    putI32(c, id);
    c += voxDict({});
    putI32(c, std::int32_t(children.size()));
    for (int ch : children)
        putI32(c, ch);
    return chunk("nGRP", c);
}
QByteArray voxLayr(int id, const std::vector<std::pair<QByteArray, QByteArray>> &d)
{
    QByteArray c;
    putI32(c, id);
    c += voxDict(d);
    putI32(c, -1);
    return chunk("LAYR", c);
}
QByteArray voxShp(int id, int model)
{
    QByteArray c;
    putI32(c, id);
    c += voxDict({});
    putI32(c, 1), putI32(c, model);
    c += voxDict({});
    return chunk("nSHP", c);
}

} // namespace

class TestFormats : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { installOpenVdbReader(); }
    void registryFindsEveryFormat();
    void voxRoundTripExact();
    void voxSplitsLargeGrids();
    void voxQuantizes();
    void voxPaletteFile();
    void voxDefaultPaletteIsTheSpecs();
    void voxHandAssembled();
    void voxSceneGraphTransforms();
    void binvoxRoundTrip();
    void binvoxHandAssembled();
    void readersKeepTheMemoryBudget_data();
    void readersKeepTheMemoryBudget();
    void craftedFilesAreRefusedBeforeAllocating();
    void upAxisTurnsLikeBlender();
    void voxelMeshIsClosedAndExact();
    void voxelMeshIsAManifold();
    void stlReadsInAdmesh();
    void voxelMeshFilesReadInAssimp();
    void pointCloud();
    void nanovdbReadsInNanoVdb();
    void nanovdbGoesStraightToTheFile();
    void nanovdbFailedWriteKeepsTheOldFile();
    void levelSetFromMeshAndVoxels();
    void levelSetOfAnOpenMeshIsClosed();
    void openVdbsOwnTools();
    void goxelReadsOurVox();
    void voxKeepsLayers();
    void voxLayersFromAnotherProgram();
    void brokenVoxFilesOpenWithAWarning();
    void glbNodePerLayer();
    void hostileFiles_data();
    void hostileFiles();
};

void TestFormats::registryFindsEveryFormat()
{
    QStringList names;
    for (const auto &f : FormatRegistry::all())
        names << f->shortName();
    QCOMPARE(names, (QStringList{QStringLiteral("vdb"), QStringLiteral("vox"), QStringLiteral("binvox"), QStringLiteral("obj"),
                                 QStringLiteral("ply"), QStringLiteral("glb"), QStringLiteral("stl"), QStringLiteral("nvdb")}));
    QCOMPARE(FormatRegistry::extensions(VoxelFormat::Read), (QStringList{QStringLiteral("vdb"), QStringLiteral("vox"), QStringLiteral("binvox")}));
    QCOMPARE(FormatRegistry::forPath(QStringLiteral("a/B.VOX"), VoxelFormat::Write)->shortName(), QStringLiteral("vox"));
    QVERIFY(!FormatRegistry::forPath(QStringLiteral("a.obj"), VoxelFormat::Read)); // a mesh, not voxels
    for (const auto &f : FormatRegistry::all()) {
        QVERIFY(!f->description().isEmpty());
        for (const FormatOption &o : f->writeOptions())
            QVERIFY2(!o.label.isEmpty() && !o.help.isEmpty() && !o.tip.isEmpty() && o.valueLabels.size() == o.values.size(), qPrintable(o.key));
        QCOMPARE(f->writeOptions().first().key, QStringLiteral("up"));
    }
}

void TestFormats::voxRoundTripExact()
{
    const VoxelGrid grid = randomGrid({40, 30, 20}, 200, 0.2, 1);
    const QString path = scratch(QStringLiteral("vox"), QStringLiteral("exact.vox"));
    const Result<WriteReport> w = VoxFormat().write(grid, path);
    QVERIFY_OK(w);
    QVERIFY2(w->notes.join(QLatin1Char(' ')).contains(QLatin1String("exact")), qPrintable(w->notes.join(QLatin1Char(' '))));
    const Result<VoxelGrid> back = VoxFormat().read(path);
    QVERIFY_OK(back);
    QCOMPARE(back->voxelCount(), grid.voxelCount());
    QCOMPARE(back->spec().voxelSize, grid.spec().voxelSize);
    QVERIFY(worldVoxels(back.value()) == worldVoxels(grid)); // place and colour, voxel for voxel
    QVERIFY(FormatRegistry::forPath(path, VoxelFormat::Read));
}

void TestFormats::voxSplitsLargeGrids()
{
    // 600 x 300 x 40: three models by two along x and y, read back whole.
    const VoxelGrid grid = randomGrid({600, 300, 40}, 50, 0.004, 2);
    const QString path = scratch(QStringLiteral("voxbig"), QStringLiteral("big.vox"));
    const Result<WriteReport> w = VoxFormat().write(grid, path);
    QVERIFY_OK(w);
    QVERIFY2(w->notes.join(QLatin1Char(' ')).contains(QLatin1String("6 models of at most 256")), qPrintable(w->notes.join(QLatin1Char(' '))));
    QVERIFY(w->warnings.isEmpty());
    const Result<VoxelGrid> back = VoxFormat().read(path);
    QVERIFY_OK(back);
    QVERIFY(worldVoxels(back.value()) == worldVoxels(grid));
    // Every SIZE chunk is at most 256 a side, as MagicaVoxel needs.
    const QByteArray bytes = test::readFile(path);
    int sizes = 0;
    for (qsizetype at = bytes.indexOf("SIZE"); at >= 0; at = bytes.indexOf("SIZE", at + 4)) {
        std::int32_t s[3];
        std::memcpy(s, bytes.constData() + at + 12, 12);
        QVERIFY(s[0] <= 256 && s[1] <= 256 && s[2] <= 256);
        // Even: three.js's VOXLoader centres a model at size / 2, MagicaVoxel and Goxel at
        // floor(size / 2); at an even size they put every voxel in the same place.
        QVERIFY(s[0] % 2 == 0 && s[1] % 2 == 0 && s[2] % 2 == 0);
        ++sizes;
    }
    QCOMPARE(sizes, 6);
    // A model whose voxels span odd sizes gets one empty layer more on each of those sides.
    const VoxelGrid odd = randomGrid({237, 167, 29}, 7, 0.05, 5);
    QCOMPARE(odd.activeBounds()->second - odd.activeBounds()->first + 1, glm::ivec3(237, 167, 29));
    const QString oddPath = scratch(QStringLiteral("voxodd"), QStringLiteral("odd.vox"));
    QVERIFY_OK(VoxFormat().write(odd, oddPath));
    const QByteArray oddBytes = test::readFile(oddPath);
    std::int32_t oddSize[3];
    std::memcpy(oddSize, oddBytes.constData() + oddBytes.indexOf("SIZE") + 12, 12);
    QCOMPARE(glm::ivec3(oddSize[0], oddSize[1], oddSize[2]), glm::ivec3(238, 168, 30));
    const Result<VoxelGrid> oddBack = VoxFormat().read(oddPath);
    QVERIFY_OK(oddBack);
    QVERIFY(worldVoxels(oddBack.value()) == worldVoxels(odd));
    // Beyond MagicaVoxel's world: written whole, with a warning.
    const VoxelGrid huge = randomGrid({2100, 8, 8}, 3, 0.01, 3);
    const Result<WriteReport> hw = VoxFormat().write(huge, scratch(QStringLiteral("voxhuge"), QStringLiteral("huge.vox")));
    QVERIFY_OK(hw);
    QVERIFY(hw->warnings.join(QLatin1Char(' ')).contains(QLatin1String("MagicaVoxel shows at most 2048")));
}

void TestFormats::voxQuantizes()
{
    // 4000 colours: 255 entries chosen, each voxel the nearest entry in OKLab.
    const VoxelGrid grid = randomGrid({48, 48, 48}, 4000, 0.1, 4);
    const Palette palette = quantize(grid, 255);
    QVERIFY(!palette.exact);
    QCOMPARE(palette.colours.size(), std::size_t(255));
    std::set<std::uint32_t> distinct;
    for (const auto &[where, colour] : worldVoxels(grid))
        distinct.insert(colour);
    QCOMPARE(palette.sourceColours, distinct.size());
    QVERIFY(distinct.size() > 3000);
    const QString path = scratch(QStringLiteral("voxq"), QStringLiteral("q.vox"));
    QVERIFY_OK(VoxFormat().write(grid, path));
    const Result<VoxelGrid> back = VoxFormat().read(path);
    QVERIFY_OK(back);
    QCOMPARE(back->voxelCount(), grid.voxelCount());
    double sum = 0, worst = 0;
    const auto after = worldVoxels(back.value());
    for (const auto &[where, colour] : worldVoxels(grid)) {
        const glm::vec3 original = toOkLab(unpackRgba8(colour));
        float best = 1e9f;
        for (Rgba8 p : palette.colours)
            best = std::min(best, glm::length(toOkLab(p) - original));
        const float got = glm::length(toOkLab(unpackRgba8(after.at(where))) - original);
        QVERIFY2(got <= best + 1e-5f, "each voxel takes its nearest palette entry");
        sum += got, worst = std::max(worst, double(got));
    }
    const double mean = sum / double(grid.voxelCount());
    QVERIFY2(std::abs(mean - palette.meanError) < 1e-4 && std::abs(worst - palette.maxError) < 1e-4, "the stated error is the error");
    // Random colours are the worst case; the mean error stays below a just-noticeable 0.05.
    QVERIFY2(mean < 0.05, qPrintable(QString::number(mean)));
}

void TestFormats::voxPaletteFile()
{
    const QString dir = test::scratchDir(QStringLiteral("voxpal"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/p.txt"), "; two colours\n#ff0000\n00ff00\n"));
    const VoxelGrid grid = randomGrid({16, 16, 16}, 30, 0.3, 5);
    WriteOptions o;
    o.values[QStringLiteral("palette")] = dir + QStringLiteral("/p.txt");
    QVERIFY_OK(VoxFormat().write(grid, dir + QStringLiteral("/p.vox"), o));
    const Result<VoxelGrid> back = VoxFormat().read(dir + QStringLiteral("/p.vox"));
    QVERIFY_OK(back);
    back->forEachVoxel([&](const glm::ivec3 &, const VoxelAttributes &a) {
        QVERIFY(a.colour == (Rgba8{255, 0, 0, 255}) || a.colour == (Rgba8{0, 255, 0, 255}));
    });
    // The palette of a .vox file, and errors for bad palettes.
    o.values[QStringLiteral("palette")] = dir + QStringLiteral("/p.vox");
    QVERIFY_OK(VoxFormat().write(grid, dir + QStringLiteral("/p2.vox"), o));
    QVERIFY(test::writeFile(dir + QStringLiteral("/bad.txt"), "#ff0000\nnot a colour\n"));
    o.values[QStringLiteral("palette")] = dir + QStringLiteral("/bad.txt");
    const Result<WriteReport> bad = VoxFormat().write(grid, dir + QStringLiteral("/p3.vox"), o);
    QVERIFY(!bad);
    QVERIFY2(bad.error().message.contains(QLatin1String("line 2")), qPrintable(bad.error().message));
    QVERIFY(!QFile::exists(dir + QStringLiteral("/p3.vox")));
}

void TestFormats::voxDefaultPaletteIsTheSpecs()
{
    // Entries from the table in MagicaVoxel-file-format-vox.txt (0xAABBGGRR, by colour index).
    const std::array<Rgba8, 256> &p = VoxFormat::defaultPalette();
    auto abgr = [](std::uint32_t v) { return Rgba8{std::uint8_t(v), std::uint8_t(v >> 8), std::uint8_t(v >> 16), std::uint8_t(v >> 24)}; };
    QVERIFY(p[1] == abgr(0xffffffff));
    QVERIFY(p[2] == abgr(0xffccffff));
    QVERIFY(p[7] == abgr(0xffffccff));
    QVERIFY(p[215] == abgr(0xff330000));
    QVERIFY(p[216] == abgr(0xff0000ee));
    QVERIFY(p[226] == abgr(0xff00ee00));
    QVERIFY(p[236] == abgr(0xffee0000));
    QVERIFY(p[246] == abgr(0xffeeeeee));
    QVERIFY(p[255] == abgr(0xff111111));
}

void TestFormats::voxHandAssembled()
{
    // Version 150 with no scene graph and no palette: voxels where XYZI puts them, colours
    // from the default palette.
    const QByteArray bytes = voxFile(150, sizeChunk(3, 2, 4) + xyziChunk({{0, 0, 0, 1}, {2, 1, 3, 216}, {1, 0, 2, 0}}));
    const QString path = scratch(QStringLiteral("voxhand"), QStringLiteral("a.vox"));
    QVERIFY(test::writeFile(path, bytes));
    const Result<VoxelGrid> g = VoxFormat().read(path);
    QVERIFY_OK(g);
    QCOMPARE(g->voxelCount(), std::uint64_t(2)); // colour index 0 is empty
    QVERIFY(g->voxel({0, 0, 0})->colour == VoxFormat::defaultPalette()[1]);
    QVERIFY(g->voxel({2, 1, 3})->colour == (Rgba8{0xee, 0, 0, 255}));
    // With an RGBA chunk: entry i of the chunk is colour index i + 1. Unknown chunks are skipped.
    QByteArray rgba(1024, '\0');
    rgba[4 * 4 + 0] = char(10), rgba[4 * 4 + 1] = char(20), rgba[4 * 4 + 2] = char(30), rgba[4 * 4 + 3] = char(255);
    const QByteArray withPalette = voxFile(200, chunk("PACK", QByteArray("\1\0\0\0", 4)) + sizeChunk(1, 1, 1) + xyziChunk({{0, 0, 0, 5}}) + chunk("MATL", QByteArray(20, '\7')) + chunk("RGBA", rgba));
    QVERIFY(test::writeFile(path, withPalette));
    const Result<VoxelGrid> p = VoxFormat().read(path);
    QVERIFY_OK(p);
    QVERIFY(p->voxel({0, 0, 0})->colour == (Rgba8{10, 20, 30, 255}));
}

void TestFormats::voxSceneGraphTransforms()
{
    // Two models of 2 x 2 x 2 (pivot (1, 1, 1)); one placed at (10, 0, 0), the other at the
    // origin turned by _r = 0b0010001 (row 0 -> column 1 negated... see rotationOf): a
    // quarter turn about z, x -> y.
    // Rotation byte: row 0 has its one in column 1 (bits 0-1 = 1), row 1 in column 0 (bits 2-3 = 0),
    // row 0's sign negative (bit 4): x' = -y, y' = x: a quarter turn about z.
    const QByteArray scene = voxTrn(0, 1, {}, {}) + voxGrp(1, {2, 4}) + voxTrn(2, 3, "10 0 0", {}) + voxShp(3, 0) + voxTrn(4, 5, "0 0 0", "17") + voxShp(5, 1);
    const QByteArray bytes = voxFile(150, sizeChunk(2, 2, 2) + xyziChunk({{0, 0, 0, 1}}) + sizeChunk(2, 2, 2) + xyziChunk({{1, 0, 0, 2}}) + scene);
    const QString path = scratch(QStringLiteral("voxscene"), QStringLiteral("s.vox"));
    QVERIFY(test::writeFile(path, bytes));
    const Result<VoxelGrid> g = VoxFormat().read(path);
    QVERIFY_OK(g);
    QCOMPARE(g->voxelCount(), std::uint64_t(2));
    // Model 0's voxel (0,0,0): centre (-0.5,-0.5,-0.5) from the pivot, + (10,0,0): world voxel (9,-1,-1).
    // Model 1's voxel (1,0,0): centre (0.5,-0.5,-0.5); turned: (0.5, 0.5, -0.5): world voxel (0, 0, -1).
    // The grid starts at the lowest corner of the placed models, (-1, -1, -1), in voxels of size 1.
    QCOMPARE(g->spec().origin, glm::dvec3(-1.0, -1.0, -1.0));
    QVERIFY(g->isOn(glm::ivec3(9, -1, -1) + 1));
    QVERIFY(g->isOn(glm::ivec3(0, 0, -1) + 1));
    // Groups that share children: 2^40 paths in a few hundred bytes; an error, not a hang.
    QByteArray diamond = sizeChunk(1, 1, 1) + xyziChunk({{0, 0, 0, 1}}) + voxTrn(0, 1, {}, {});
    for (int level = 0; level < 40; ++level)
        diamond += voxGrp(1 + level, {2 + level, 2 + level});
    diamond += voxGrp(41, {});
    QVERIFY(test::writeFile(path, voxFile(150, diamond)));
    const Result<VoxelGrid> d = VoxFormat().read(path);
    QVERIFY(!d);
    QVERIFY2(d.error().message.contains(QLatin1String("4 million paths")), qPrintable(d.error().message));
    // A loop in the scene graph is an error, not a hang.
    const QByteArray loop = voxFile(150, sizeChunk(1, 1, 1) + xyziChunk({{0, 0, 0, 1}}) + voxTrn(0, 1, {}, {}) + voxGrp(1, {0}));
    QVERIFY(test::writeFile(path, loop));
    const Result<VoxelGrid> l = VoxFormat().read(path);
    QVERIFY(!l);
    QVERIFY2(l.error().message.contains(QLatin1String("loops")), qPrintable(l.error().message));
}

void TestFormats::binvoxRoundTrip()
{
    const VoxelGrid grid = sampleGrid(96);
    const QString path = scratch(QStringLiteral("binvox"), QStringLiteral("s.binvox"));
    QVERIFY_OK(BinvoxFormat().write(grid, path));
    const Result<VoxelGrid> back = BinvoxFormat().read(path);
    QVERIFY_OK(back);
    QCOMPARE(back->spec().dims, glm::ivec3(96)); // a cube
    QVERIFY(std::abs(back->spec().voxelSize - grid.spec().voxelSize) < 1e-6 * grid.spec().voxelSize);
    QCOMPARE(back->voxelCount(), grid.voxelCount());
    // The same voxels in the same place (the header's numbers carry 9 digits).
    std::uint64_t same = 0;
    back->forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) {
        same += grid.isOn(grid.spec().voxelAt(back->spec().indexToWorld(v)));
    });
    QCOMPARE(same, grid.voxelCount());
}

void TestFormats::binvoxHandAssembled()
{
    // From the spec: index = x * d * d + z * d + y, runs of (value, count). d = 2: voxels at
    // indices 1 (x0 z0 y1) and 6, 7 (x1 z1 y0, y1).
    QByteArray bytes("#binvox 1\ndim 2 2 2\ntranslate 1 2 3\nscale 4\ndata\n");
    bytes += QByteArray("\0\1\1\1\0\4\1\2", 8);
    const QString path = scratch(QStringLiteral("binvoxhand"), QStringLiteral("h.binvox"));
    QVERIFY(test::writeFile(path, bytes));
    const Result<VoxelGrid> g = BinvoxFormat().read(path);
    QVERIFY_OK(g);
    QCOMPARE(g->voxelCount(), std::uint64_t(3));
    QVERIFY(g->isOn({0, 1, 0}) && g->isOn({1, 0, 1}) && g->isOn({1, 1, 1}));
    // Voxel (i, j, k)'s centre is translate + (i + 0.5) / d * scale.
    QCOMPARE(g->spec().indexToWorld({0, 1, 0}), glm::dvec3(1 + 1.0, 2 + 3.0, 3 + 1.0));
    // And what we write is what the spec says, byte for byte.
    const QString out = scratch(QStringLiteral("binvoxhand2"), QStringLiteral("w.binvox"));
    QVERIFY_OK(BinvoxFormat().write(g.value(), out));
    QCOMPARE(test::readFile(out), bytes);
}

void TestFormats::readersKeepTheMemoryBudget_data()
{
    QTest::addColumn<QString>("extension");
    QTest::addColumn<int>("kind"); // 0: a voxelized surface, 1: a solid box, 2: random voxels
    for (const char *ext : {"binvox", "vox", "vdb"})
        for (int kind : {0, 1, 2})
            QTest::addRow("%s %s", ext, kind == 0 ? "surface" : kind == 1 ? "solid" : "random") << QString::fromLatin1(ext) << kind;
}

// The estimate a reader makes from the file before a voxel is read against what reading then
// holds (operator new's peak; for a .vdb, the grid it makes): within a factor of 2 either way.
// Half what it holds is refused, twice is read.
void TestFormats::readersKeepTheMemoryBudget()
{
#if VOXSMITH_SANITIZER_BUILD
    QSKIP("the sanitizer brings its own operator new: memory is measured in the normal build");
#else
    QFETCH(QString, extension);
    QFETCH(int, kind);
    VoxelGrid grid = kind == 0 ? sampleGrid(160) : randomGrid(glm::ivec3(kind == 1 ? 96 : 120), 7, kind == 1 ? 1.0 : 0.2, 3);
    if (extension == QLatin1String("vox") && kind == 0)
        grid.setHasColour(true);
    const QString path = scratch(QStringLiteral("budget"), QStringLiteral("g.") + extension);
    std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(path, VoxelFormat::Read);
    QVERIFY(format);
    QVERIFY_OK(format->write(grid, path));
    // A .vdb in this process (the helper is another), where its memory can be measured: the
    // budget is for our grid; OpenVDB's trees, read first and freed after, have 2.5 GiB of
    // their own in the helper.
    NullInterrupter none;
    auto read = [&] { return extension == QLatin1String("vdb") ? readVdbInProcess(path, QString(), none) : format->read(path); };
    const std::size_t before = test::heldBytes();
    test::resetPeakHeld();
    std::size_t measured = 0;
    double grown = 0.0; // gridBytes() of the grid read: the estimate, where the blocks are counted exactly
    std::size_t peak = 0;
    {
        const Result<VoxelGrid> got = read();
        QVERIFY_OK(got);
        QCOMPARE(got->voxelCount(), grid.voxelCount());
        peak = test::peakHeldBytes() - before;
        // The .vdb's budget is for the grid it makes (what stays held): OpenVDB's trees, read
        // first and freed after, have the helper's 2.5 GiB of their own.
        measured = extension == QLatin1String("vdb") ? test::heldBytes() - before : peak;
        grown = VoxelFormat::gridBytes(got->voxelCount(), got->blocks().size());
    }
    qInfo("%s: %llu voxels, %.2f MB held at most while reading, %.2f MB after, %.2f MB by gridBytes() of what was read",
          qPrintable(QFileInfo(path).fileName()), static_cast<unsigned long long>(grid.voxelCount()), double(peak) / 1e6,
          double(measured) / 1e6, grown / 1e6);
    VoxelFormat::setReadBudget(measured * 2);
    const Result<VoxelGrid> twice = read();
    VoxelFormat::setReadBudget(measured / 2);
    const Result<VoxelGrid> half = read();
    VoxelFormat::setReadBudget(0);
    QVERIFY_OK(twice);
    QVERIFY(!half);
    QVERIFY2(half.error().message.contains(QStringLiteral("which would take about")), qPrintable(half.error().message));
#endif
}

// Files that claim more than the budget are refused with both figures, having held little:
// a 4 MB .binvox of 2^29 voxels on (6.7 GB once read), a .vox whose scene places one model 400 times.
void TestFormats::craftedFilesAreRefusedBeforeAllocating()
{
    VoxelFormat::setReadBudget(std::uint64_t(1) << 30);
    QByteArray binvox("#binvox 1\ndim 1024 1024 512\ntranslate 0 0 0\nscale 1\ndata\n");
    const std::uint64_t on = std::uint64_t(1) << 29;
    for (std::uint64_t left = on; left > 0;) {
        const std::uint64_t n = std::min<std::uint64_t>(left, 255);
        binvox += char(1);
        binvox += char(n);
        left -= n;
    }
    const QString bv = scratch(QStringLiteral("craftedbinvox"), QStringLiteral("all.binvox"));
    QVERIFY(test::writeFile(bv, binvox));
    // A 1 MB .vox: one 64^3 model (262,144 voxels) placed by 400 transforms under one group.
    std::vector<std::array<std::uint8_t, 4>> full;
    for (int x = 0; x < 64; ++x)
        for (int y = 0; y < 64; ++y)
            for (int z = 0; z < 64; ++z)
                full.push_back({std::uint8_t(x), std::uint8_t(y), std::uint8_t(z), 1});
    std::vector<int> children;
    QByteArray placed;
    for (int i = 0; i < 400; ++i) {
        children.push_back(2 + 2 * i);
        placed += voxTrn(2 + 2 * i, 3 + 2 * i, QByteArray::number(64 * (i % 20)) + ' ' + QByteArray::number(64 * (i / 20)) + " 0", {})
                  + voxShp(3 + 2 * i, 0);
    }
    const QString vx = scratch(QStringLiteral("craftedvox"), QStringLiteral("many.vox"));
    QVERIFY(test::writeFile(vx, voxFile(150, sizeChunk(64, 64, 64) + xyziChunk(full) + voxTrn(0, 1, {}, {}) + voxGrp(1, children) + placed)));
    const struct
    {
        QString path;
        const char *says;
    } cases[] = {{bv, "it holds 536870912 voxels, which would take about 6.7 GB once read; a grid read from a file may take at most 1.1 GB here"},
                 {vx, "it holds 104857600 voxels, which would take about 1.3 GB once read; a grid read from a file may take at most 1.1 GB here"}};
    for (const auto &c : cases) {
#if !VOXSMITH_SANITIZER_BUILD
        const std::size_t before = test::heldBytes();
        test::resetPeakHeld();
#endif
        const Result<VoxelGrid> r = FormatRegistry::forPath(c.path, VoxelFormat::Read)->read(c.path);
        QVERIFY(!r);
        QVERIFY2(r.error().message.contains(QLatin1String(c.says)), qPrintable(r.error().message));
#if !VOXSMITH_SANITIZER_BUILD
        QVERIFY2(test::peakHeldBytes() - before < (std::size_t(64) << 20), qPrintable(QString::number(test::peakHeldBytes() - before)));
#endif
    }
    VoxelFormat::setReadBudget(0);
}

void TestFormats::upAxisTurnsLikeBlender()
{
    VoxelGrid grid = randomGrid({12, 10, 6}, 5, 0.3, 6);
    grid.metadata()[QStringLiteral("voxsmith_up_axis")] = QStringLiteral("Y");
    const VoxelGrid z = reorientGrid(grid, 1, 2);
    QCOMPARE(z.spec().dims, glm::ivec3(12, 6, 10));
    QCOMPARE(modelUpAxis(z), 2);
    // Blender's Y-up import: (x, y, z) -> (x, -z, y), in mesh units.
    grid.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) {
        const glm::dvec3 p = grid.spec().indexToWorld(v);
        const glm::ivec3 w = z.spec().voxelAt(glm::dvec3(p.x, -p.z, p.y));
        QVERIFY(z.isOn(w));
    });
    QVERIFY(worldVoxels(reorientGrid(z, 2, 1)) == worldVoxels(grid));
    // A .vdb written Z up has that voxel there, and says so.
    const QString path = scratch(QStringLiteral("up"), QStringLiteral("z.vdb"));
    WriteOptions o;
    o.values[QStringLiteral("up")] = QStringLiteral("z");
    QVERIFY_OK(VdbFormat().write(grid, path, o));
    const Result<VoxelGrid> back = VdbFormat().read(path);
    QVERIFY_OK(back);
    QCOMPARE(back->metadata().value(QStringLiteral("voxsmith_up_axis")), QStringLiteral("Z"));
    QVERIFY(worldVoxels(back.value()) == worldVoxels(z));
    o.values[QStringLiteral("up")] = QStringLiteral("x");
    QVERIFY(!VdbFormat().write(grid, path, o));
}

namespace {

/// Every exposed face of every voxel, by brute force: (axis, sign, voxel) -> colour.
std::map<std::tuple<int, int, int, int, int>, std::uint32_t> exposedFaces(const VoxelGrid &g)
{
    std::map<std::tuple<int, int, int, int, int>, std::uint32_t> out;
    g.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &a) {
        for (int axis = 0; axis < 3; ++axis)
            for (int s : {-1, 1}) {
                glm::ivec3 n = v;
                n[axis] += s;
                if (!g.isOn(n))
                    out[{axis, s, v.x, v.y, v.z}] = packRgba8(Rgba8{a.colour.r, a.colour.g, a.colour.b, 255});
            }
    });
    return out;
}

} // namespace

void TestFormats::voxelMeshIsClosedAndExact()
{
    for (const VoxelGrid &grid : {randomGrid({20, 16, 12}, 3, 0.45, 7), sampleGrid(48)}) {
        NullInterrupter n;
        const auto faces = exposedFaces(grid);
        for (bool merge : {false, true}) {
            const std::vector<VoxelQuad> quads = voxelQuads(grid, merge, n);
            // The quads cover exactly the exposed faces, each once, in the voxel's colour.
            std::map<std::tuple<int, int, int, int, int>, std::uint32_t> covered;
            for (const VoxelQuad &q : quads)
                for (int u = q.u0; u < q.u1; ++u)
                    for (int v = q.v0; v < q.v1; ++v) {
                        glm::ivec3 p(0);
                        p[q.axis] = q.layer - (q.sign > 0 ? 1 : 0);
                        p[(q.axis + 1) % 3] = u;
                        p[(q.axis + 2) % 3] = v;
                        QVERIFY(covered.emplace(std::make_tuple(int(q.axis), int(q.sign), p.x, p.y, p.z), q.colour).second);
                    }
            QVERIFY(covered == faces);
            if (merge)
                QVERIFY2(quads.size() < faces.size(), "merging merges");
            // Closed: every directed edge has its reverse, as many times.
            const VoxelMesh mesh = triangulate(quads, grid, n);
            std::map<std::pair<std::tuple<int, int, int>, std::tuple<int, int, int>>, int> edges;
            double volume6 = 0; // six times the enclosed volume, in half-voxel units cubed
            for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
                const glm::ivec3 a = mesh.positions2[mesh.indices[t]], b = mesh.positions2[mesh.indices[t + 1]], c = mesh.positions2[mesh.indices[t + 2]];
                QVERIFY2(glm::length(glm::cross(glm::dvec3(b - a), glm::dvec3(c - a))) > 0, "no degenerate triangles");
                const glm::ivec3 tri[3] = {a, b, c};
                for (int e = 0; e < 3; ++e) {
                    const glm::ivec3 p = tri[e], q = tri[(e + 1) % 3];
                    edges[{{p.x, p.y, p.z}, {q.x, q.y, q.z}}] += 1;
                    edges[{{q.x, q.y, q.z}, {p.x, p.y, p.z}}] -= 1;
                }
                volume6 += glm::dot(glm::dvec3(a), glm::cross(glm::dvec3(b), glm::dvec3(c)));
            }
            for (const auto &[e, count] : edges)
                QVERIFY2(count == 0, "an edge without its partner");
            // It encloses exactly the voxels: volume = voxel count (positions are doubled: / 8).
            QCOMPARE(volume6 / 6.0 / 8.0, double(grid.voxelCount()));
        }
    }
}

namespace {

/// How many triangles each undirected edge of @p triangles (vertex ids) is in, and whether
/// every vertex's triangles are one fan (its link, the edges opposite it, one cycle).
struct Topology
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edgeUse; // undirected
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    int verticesWithSeveralFans = 0;

    explicit Topology(const std::vector<std::uint32_t> &triangles)
    {
        std::map<std::uint32_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> link;
        for (std::size_t t = 0; t + 2 < triangles.size(); t += 3)
            for (int e = 0; e < 3; ++e) {
                const std::uint32_t a = triangles[t + std::size_t(e)], b = triangles[t + std::size_t(e + 1) % 3],
                                    c = triangles[t + std::size_t(e + 2) % 3];
                ++edgeUse[{std::min(a, b), std::max(a, b)}];
                ++directed[{a, b}];
                link[a].push_back({b, c});
            }
        for (const auto &[v, edges] : link) {
            std::map<std::uint32_t, std::uint32_t> parent;
            std::function<std::uint32_t(std::uint32_t)> root = [&](std::uint32_t x) { return parent[x] == x ? x : parent[x] = root(parent[x]); };
            for (const auto &[b, c] : edges)
                parent.try_emplace(b, b), parent.try_emplace(c, c);
            for (const auto &[b, c] : edges)
                parent[root(b)] = root(c);
            std::set<std::uint32_t> roots;
            for (const auto &[x, p] : parent)
                roots.insert(root(x));
            verticesWithSeveralFans += roots.size() != 1;
        }
    }
    /// Every edge in exactly two triangles, once each way, and each vertex's triangles one fan.
    bool closedManifold() const { return problem().isEmpty(); }
    /// What is not so, for a failure's message.
    QString problem() const
    {
        for (const auto &[e, n] : edgeUse)
            if (n != 2 || directed.count({e.first, e.second}) != 1 || directed.count({e.second, e.first}) != 1)
                return QStringLiteral("the edge %1-%2 is in %3 triangles").arg(e.first).arg(e.second).arg(n);
        return verticesWithSeveralFans == 0 ? QString() : QStringLiteral("%1 vertices have several fans").arg(verticesWithSeveralFans);
    }
    int edgesInMoreThanTwo() const
    {
        return int(std::count_if(edgeUse.begin(), edgeUse.end(), [](const auto &e) { return e.second > 2; }));
    }
};

/// A grid of single voxels at @p cells, in one colour or a colour each.
VoxelGrid voxelsAt(const std::vector<glm::ivec3> &cells, bool colourEach)
{
    GridSpec spec;
    spec.dims = glm::ivec3(6);
    spec.voxelSize = 0.5;
    VoxelGrid g(spec);
    g.setHasColour(true);
    g.metadata()[QStringLiteral("voxsmith_up_axis")] = QStringLiteral("Z");
    for (std::size_t i = 0; i < cells.size(); ++i) {
        VoxelAttributes a;
        a.colour = colourEach ? Rgba8{std::uint8_t(40 * i), 100, 200, 255} : Rgba8{200, 100, 50, 255};
        g.setVoxel(cells[i], a);
    }
    return g;
}

} // namespace

void TestFormats::voxelMeshIsAManifold()
{
    struct Shape { const char *name; VoxelGrid grid; int contacts; bool oneColour = true; }; // contacts: -1 unknown
    std::vector<Shape> shapes = {
        {"two voxels along an edge", voxelsAt({{1, 1, 1}, {2, 2, 1}}, false), 1},
        {"two voxels at a corner", voxelsAt({{1, 1, 1}, {2, 2, 2}}, false), 1},
        {"an edge and a corner, a colour each", voxelsAt({{1, 1, 1}, {2, 2, 1}, {3, 3, 2}, {1, 1, 2}}, true), 2, false},
        {"a staircase of edges", voxelsAt({{0, 0, 0}, {1, 1, 0}, {2, 2, 0}, {3, 3, 0}, {0, 0, 1}, {1, 1, 1}}, false), 3},
        {"random voxels, one colour", randomGrid({14, 12, 10}, 1, 0.4, 11), -1},
        {"sparse random voxels", randomGrid({14, 12, 10}, 1, 0.2, 13), -1},
        {"dense random voxels", randomGrid({14, 12, 10}, 1, 0.65, 14), -1},
        {"random voxels, colours", randomGrid({14, 12, 10}, 4, 0.4, 12), -1, false},
        {"the sample", sampleGrid(48), -1, false},
        // Two voxel columns meeting along a line of edges, joined by others at both ends.
        {"a line of edges joined at both ends", voxelsAt({{1, 1, 1}, {1, 1, 2}, {1, 1, 3}, {2, 2, 1}, {2, 2, 2}, {2, 2, 3},
                                                          {1, 1, 0}, {1, 2, 0}, {2, 2, 0}, {1, 1, 4}, {2, 1, 4}, {2, 2, 4}}, false), 1},
    };
    for (double fraction : {0.3, 0.5, 0.65, 0.8})
        for (unsigned seed : {21u, 22u, 23u})
            shapes.push_back({"random voxels", randomGrid({12, 10, 9}, 1, fraction, seed), -1});
    NullInterrupter n;
    for (const Shape &shape : shapes) {
        const VoxelGrid &grid = shape.grid;
        for (bool merge : {false, true}) {
            const VoxelMesh mesh = triangulate(voxelQuads(grid, merge, n), grid, n);
            QCOMPARE(mesh.points.size(), mesh.positions2.size());
            // Welded by position (what a format without indices gives), the contacts are edges
            // of four triangles or points of two fans ...
            std::map<std::tuple<int, int, int>, std::uint32_t> byPosition;
            std::vector<std::uint32_t> welded, points;
            for (std::uint32_t v : mesh.indices) {
                const glm::ivec3 p = mesh.positions2[v];
                welded.push_back(byPosition.try_emplace({p.x, p.y, p.z}, std::uint32_t(byPosition.size())).first->second);
                points.push_back(mesh.points[v]);
                QVERIFY(mesh.points[v] <= v && mesh.points[mesh.points[v]] == mesh.points[v]);
            }
            // (A point is at one position.)
            std::map<std::uint32_t, glm::ivec3> at;
            for (std::size_t v = 0; v < mesh.points.size(); ++v)
                QVERIFY(at.try_emplace(mesh.points[v], mesh.positions2[v]).first->second == mesh.positions2[v]);
            const Topology weld(welded);
            if (shape.contacts > 0)
                QVERIFY2(!weld.closedManifold(), shape.name);
            else if (shape.contacts == 0)
                QVERIFY2(weld.closedManifold(), shape.name);
            // ... while the mesh's points make a closed manifold,
            const QString problem = Topology(points).problem();
            QVERIFY2(problem.isEmpty(), qPrintable(QStringLiteral("%1: %2").arg(QLatin1String(shape.name), problem)));
            // which its vertices are too where the colours do not split them.
            if (shape.oneColour)
                QVERIFY2(Topology(mesh.indices).closedManifold(), shape.name);
        }
    }
    // The .obj's vertices are those points, whatever the colours.
    const VoxelGrid grid = randomGrid({14, 12, 10}, 4, 0.4, 12);
    const QString path = scratch(QStringLiteral("manifold"), QStringLiteral("m.obj"));
    QVERIFY_OK(ObjVoxelFormat().write(grid, path));
    std::vector<std::uint32_t> faces;
    for (const QByteArray &line : test::readFile(path).split('\n'))
        if (line.startsWith("f "))
            for (const QByteArray &corner : line.mid(2).split(' '))
                faces.push_back(corner.split('/').front().toUInt() - 1);
    QVERIFY(!faces.empty());
    QVERIFY(Topology(faces).closedManifold());
}

void TestFormats::stlReadsInAdmesh()
{
    // The contacts are counted where they are.
    QCOMPARE(voxelContacts(voxelsAt({{1, 1, 1}, {2, 2, 1}}, false)).edges, std::size_t(1));
    QCOMPARE(voxelContacts(voxelsAt({{1, 1, 1}, {2, 2, 1}}, false)).corners, std::size_t(0));
    QCOMPARE(voxelContacts(voxelsAt({{1, 1, 1}, {2, 2, 2}}, false)).corners, std::size_t(1));
    QCOMPARE(voxelContacts(voxelsAt({{1, 1, 1}, {2, 2, 2}}, false)).edges, std::size_t(0));
    QCOMPARE(voxelContacts(voxelsAt({{1, 1, 1}, {1, 1, 2}, {2, 2, 1}, {2, 2, 2}}, false)).edges, std::size_t(2));
    QCOMPARE(voxelContacts(voxelsAt({{1, 1, 1}, {2, 1, 1}}, false)).total(), std::size_t(0));

    // The sample at 48 has voxels meeting along edges, inside its grid.
    const VoxelGrid grid = sampleGrid(48);
    const VoxelContacts contacts = voxelContacts(grid);
    QVERIFY(contacts.total() > 0);
    const QString dir = test::scratchDir(QStringLiteral("stl"));
    auto admesh = [](const QString &path) {
        QProcess p;
        p.start(QStringLiteral("admesh"), {path});
        if (!p.waitForFinished(120000) || p.exitCode() != 0)
            qFatal("admesh failed on %s", qPrintable(path));
        // "Number of parts       :     1        Volume   :  0.000368" and the like, by name.
        std::map<QString, double> stats;
        for (const QString &line : QString::fromLocal8Bit(p.readAllStandardOutput()).split(QLatin1Char('\n')))
            for (const QString &part : line.split(QRegularExpression(QStringLiteral("\\s{3,}(?=[A-Z])")))) {
                const qsizetype colon = part.indexOf(QLatin1Char(':'));
                if (colon > 0)
                    stats[part.left(colon).trimmed()] = part.mid(colon + 1).trimmed().split(QLatin1Char(' ')).front().toDouble();
            }
        return stats;
    };
    NullInterrupter n;
    const double voxelVolume = std::pow(grid.spec().voxelSize, 3);
    {
        const QString path = dir + QStringLiteral("/keep.stl");
        const Result<WriteReport> w = StlVoxelFormat().write(grid, path);
        QVERIFY_OK(w);
        QCOMPARE(w->warnings.size(), 1);
        QVERIFY2(w->warnings.front().contains(QStringLiteral("along %1 edge").arg(contacts.edges)), qPrintable(w->warnings.front()));
        // Binary: 80 bytes, a count, 50 bytes a triangle, as many as the voxels' surface has.
        const std::size_t triangles = triangulate(voxelQuads(grid, true, n), grid, n).indices.size() / 3;
        QCOMPARE(QFileInfo(path).size(), qint64(84 + 50 * triangles));
        QVERIFY(!test::readFile(path).startsWith("solid"));
        const auto stats = admesh(path);
        QCOMPARE(stats.at(QStringLiteral("Number of facets")), double(triangles));
        QCOMPARE(stats.at(QStringLiteral("Total disconnected facets")), 0.0);
        QCOMPARE(stats.at(QStringLiteral("Degenerate facets")), 0.0);
        // assimp reads the same triangles, in the mesh's units.
        const Result<TriangleMesh> mesh = MeshImporter::load(path, MeshImporter::Options{false, false}, n);
        QVERIFY_OK(mesh);
        QCOMPARE(mesh->triangleCount(), triangles);
    }
    {
        // Bridged, admesh finds a closed manifold it need not turn a facet of, enclosing the
        // voxels and those added.
        const QString path = dir + QStringLiteral("/bridged.stl");
        WriteOptions o;
        o.values[QStringLiteral("contacts")] = QStringLiteral("bridge");
        const Result<WriteReport> w = StlVoxelFormat().write(grid, path, o);
        QVERIFY_OK(w);
        QVERIFY2(w->warnings.isEmpty(), qPrintable(w->warnings.join(QLatin1Char('\n'))));
        VoxelGrid bridged = grid;
        const std::size_t added = bridgeContacts(bridged, n);
        QVERIFY(added >= contacts.total() / 2 && added > 0);
        QCOMPARE(voxelContacts(bridged).total(), std::size_t(0));
        QVERIFY2(w->notes.join(QLatin1Char(' ')).contains(QStringLiteral("%1 voxel").arg(added)), qPrintable(w->notes.join(QLatin1Char(' '))));
        const auto stats = admesh(path);
        for (const char *none : {"Total disconnected facets", "Degenerate facets", "Edges fixed", "Facets reversed", "Backwards edges", "Normals fixed"})
            QVERIFY2(stats.at(QLatin1String(none)) == 0.0, none);
        QVERIFY(std::abs(stats.at(QStringLiteral("Volume")) - double(bridged.voxelCount()) * voxelVolume) < 0.01 * double(bridged.voxelCount()) * voxelVolume);
    }
}

void TestFormats::voxelMeshFilesReadInAssimp()
{
    const VoxelGrid grid = sampleGrid(32);
    const auto bounds = grid.activeBounds();
    const glm::dvec3 lo = grid.spec().origin + glm::dvec3(bounds->first) * grid.spec().voxelSize;
    const glm::dvec3 hi = grid.spec().origin + glm::dvec3(bounds->second + 1) * grid.spec().voxelSize;
    NullInterrupter n;
    const std::size_t triangles = triangulate(voxelQuads(grid, true, n), grid, n).indices.size() / 3;
    const QString dir = test::scratchDir(QStringLiteral("voxmesh"));
    for (const QString &ext : {QStringLiteral("obj"), QStringLiteral("ply"), QStringLiteral("glb")}) {
        const QString path = dir + QStringLiteral("/m.") + ext;
        WriteOptions o; // glTF defaults to Y up (its definition); kept Z up here to compare bounds
        o.values[QStringLiteral("up")] = QStringLiteral("z");
        const Result<WriteReport> w = FormatRegistry::forPath(path, VoxelFormat::Write)->write(grid, path, o);
        QVERIFY_OK(w);
        for (const QString &f : w->files)
            QVERIFY(QFileInfo(f).size() > 0);
        // assimp reads it back: the triangles, in the mesh's units and place, in colour.
        const Result<TriangleMesh> mesh = MeshImporter::load(path, MeshImporter::Options{true, false}, n);
        QVERIFY_OK(mesh);
        QCOMPARE(mesh->triangleCount(), triangles);
        const Bounds b = mesh->bounds();
        QVERIFY2(glm::length(glm::dvec3(b.min) - lo) < 1e-4 && glm::length(glm::dvec3(b.max) - hi) < 1e-4, qPrintable(ext));
        QVERIFY2(!mesh->hasUniformColour(), qPrintable(ext));
    }
    QCOMPARE(QFileInfo(dir + QStringLiteral("/m.obj")).dir().entryList({QStringLiteral("m.*")}, QDir::Files).size(), 5); // obj, mtl, png + ply, glb
}

void TestFormats::pointCloud()
{
    const VoxelGrid grid = sampleGrid(32);
    const QString path = scratch(QStringLiteral("points"), QStringLiteral("p.ply"));
    WriteOptions o;
    o.values[QStringLiteral("ply")] = QStringLiteral("points");
    QVERIFY_OK(PlyVoxelFormat().write(grid, path, o));
    const QByteArray bytes = test::readFile(path);
    const qsizetype end = bytes.indexOf("end_header\n") + 11;
    QVERIFY(bytes.contains(QByteArray("element vertex ") + QByteArray::number(qulonglong(grid.voxelCount()))));
    QCOMPARE(std::uint64_t(bytes.size() - end), grid.voxelCount() * (6 * 4 + 3));
    // The first point is the first voxel's centre, with its colour and a unit normal.
    float f[6];
    std::memcpy(f, bytes.constData() + end, sizeof f);
    const glm::ivec3 first = grid.blocks().front()->origin() + VoxelBlock::localOf(std::countr_zero(grid.blocks().front()->mask()[0]) + 0);
    if (grid.blocks().front()->mask()[0] != 0) {
        const glm::dvec3 c = grid.spec().indexToWorld(first);
        QVERIFY(glm::length(glm::dvec3(f[0], f[1], f[2]) - c) < 1e-5);
        QVERIFY(std::abs(glm::length(glm::vec3(f[3], f[4], f[5])) - 1.0f) < 1e-4f);
    }
}

void TestFormats::nanovdbReadsInNanoVdb()
{
    const VoxelGrid grid = sampleGrid(48);
    const QString path = scratch(QStringLiteral("nvdb"), QStringLiteral("s.nvdb"));
    QVERIFY_OK(NanoVdbFormat().write(grid, path));
    auto density = nanovdb::io::readGrid(path.toStdString(), "density");
    const nanovdb::NanoGrid<float> *g = density.grid<float>();
    QVERIFY(g);
    QCOMPARE(std::uint64_t(g->activeVoxelCount()), grid.voxelCount());
    QVERIFY(g->isFogVolume());
    auto acc = g->getAccessor();
    std::uint64_t ones = 0;
    grid.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) { ones += acc.getValue(nanovdb::Coord(v.x, v.y, v.z)) == 1.0f; });
    QCOMPARE(ones, grid.voxelCount());
    // Index (i, j, k) is voxel (i, j, k)'s centre, in mesh units.
    const glm::ivec3 v = grid.blocks().front()->origin();
    const nanovdb::Vec3d w = g->indexToWorld(nanovdb::Vec3d(v.x, v.y, v.z));
    QVERIFY(glm::length(glm::dvec3(w[0], w[1], w[2]) - grid.spec().indexToWorld(v)) < 1e-9);
    auto cd = nanovdb::io::readGrid(path.toStdString(), "Cd");
    QVERIFY(cd.grid<nanovdb::Vec3f>());
    QCOMPARE(std::uint64_t(cd.grid<nanovdb::Vec3f>()->activeVoxelCount()), grid.voxelCount());
}

// NanoVDB's grids are written to the file as NanoVDB's writer makes its stream: nothing
// beside them as big as the file.
void TestFormats::nanovdbGoesStraightToTheFile()
{
#if VOXSMITH_SANITIZER_BUILD
    QSKIP("the sanitizer brings its own operator new: memory is measured in the normal build");
#else
    const VoxelGrid grid = sampleGrid(160);
    const QString path = scratch(QStringLiteral("nvdbbig"), QStringLiteral("s.nvdb"));
    test::resetPeakHeld();
    const std::size_t before = test::heldBytes();
    QVERIFY_OK(NanoVdbFormat().write(grid, path));
    const std::size_t held = test::peakHeldBytes() - before;
    const std::size_t fileBytes = std::size_t(QFileInfo(path).size());
    QVERIFY2(fileBytes > (std::size_t(8) << 20), qPrintable(QString::number(fileBytes)));
    // The grids themselves are the file, and a builder is beside them while it works: held at
    // most, 0.73 of the file. A string stream as big as the file, then its copy, made 2.0.
    QVERIFY2(held < fileBytes + fileBytes / 4, qPrintable(QStringLiteral("writing a %1 MiB file held %2 MiB").arg(fileBytes >> 20).arg(held >> 20)));
    // The bytes are NanoVDB's own, whole: every voxel reads back.
    auto cd = nanovdb::io::readGrid(path.toStdString(), "Cd");
    QVERIFY(cd.grid<nanovdb::Vec3f>());
    QCOMPARE(std::uint64_t(cd.grid<nanovdb::Vec3f>()->activeVoxelCount()), grid.voxelCount());
    auto density = nanovdb::io::readGrid(path.toStdString(), "density");
    QVERIFY(density.grid<float>());
    QCOMPARE(std::uint64_t(density.grid<float>()->activeVoxelCount()), grid.voxelCount());
#endif
}

// A write that fails part-way (a file size limit, as a full disk) comes out of NanoVDB's
// stream writer as the system's error, and the old file stays.
void TestFormats::nanovdbFailedWriteKeepsTheOldFile()
{
    const QString path = scratch(QStringLiteral("nvdbfull"), QStringLiteral("s.nvdb"));
    QVERIFY(test::writeFile(path, "old contents"));
    std::optional<Result<WriteReport>> written;
    {
        test::FileSizeLimit full(256 * 1024);
        QVERIFY(full.isSet());
        written.emplace(NanoVdbFormat().write(sampleGrid(64), path));
    }
    QVERIFY(!*written);
    QVERIFY2(written->error().message.contains(QStringLiteral("cannot write ") + path + QStringLiteral(": File too large")),
             qPrintable(written->error().message));
    QCOMPARE(test::readFile(path), QByteArray("old contents"));
    QCOMPARE(QFileInfo(path).dir().entryList(QDir::Files | QDir::Hidden).size(), 1);
}

void TestFormats::levelSetFromMeshAndVoxels()
{
    // A sphere of radius 1: the level set is the signed distance to it.
    const TriangleMesh sphere = meshgen::sphere(1.0, 64, 32);
    VoxelizeOptions o;
    o.resolution = 64;
    Result<VoxelGrid> grid = CpuVoxelizer::voxelize(sphere, o);
    QVERIFY_OK(grid);
    const QString dir = test::scratchDir(QStringLiteral("levelset"));
    WriteOptions w;
    w.values[QStringLiteral("vdb")] = QStringLiteral("levelset");
    w.mesh = &sphere;
    QVERIFY_OK(VdbFormat().write(grid.value(), dir + QStringLiteral("/mesh.vdb"), w));
    w.mesh = nullptr;
    o.fill = FillMode::Solid; // from the voxels: a solid's boundary
    Result<VoxelGrid> solid = CpuVoxelizer::voxelize(sphere, o);
    QVERIFY_OK(solid);
    const Result<WriteReport> fromVoxels = VdbFormat().write(solid.value(), dir + QStringLiteral("/voxels.vdb"), w);
    QVERIFY_OK(fromVoxels);
    QVERIFY(fromVoxels->warnings.join(QLatin1Char(' ')).contains(QLatin1String("from the voxels")));
    for (const QString &name : {QStringLiteral("mesh"), QStringLiteral("voxels")}) {
        openvdb::io::File file((dir + QLatin1Char('/') + name + QStringLiteral(".vdb")).toStdString());
        file.open();
        openvdb::FloatGrid::Ptr sdf = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("surface"));
        QVERIFY(sdf);
        QCOMPARE(sdf->getGridClass(), openvdb::GRID_LEVEL_SET);
        const double vs = sdf->voxelSize()[0];
        QVERIFY(std::abs(vs - grid->spec().voxelSize) < 1e-9);
        auto value = [&](const openvdb::Vec3d &world) {
            const openvdb::Coord c = openvdb::Coord::round(sdf->worldToIndex(world));
            return sdf->tree().getValue(c);
        };
        // Inside negative, outside positive, about the distance to the sphere near it.
        QVERIFY(value({0.0, 0.0, 0.0}) < 0.0f);
        QVERIFY(value({3.0, 0.0, 0.0}) > 0.0f);
        if (name == QLatin1String("mesh")) {
            const float d = value({1.0 + 1.5 * vs, 0.0, 0.0});
            QVERIFY2(std::abs(d - 1.5 * vs) < 0.6 * vs, qPrintable(QString::number(d / vs)));
        }
    }
}

void TestFormats::levelSetOfAnOpenMeshIsClosed()
{
    // A unit box without its top (4 open edges), as a scan with a hole is. OpenVDB's own sign
    // floods in through the hole: the level set would have almost no inside.
    TriangleMesh box = meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0));
    std::vector<std::uint32_t> kept;
    for (std::size_t t = 0; t < box.indices().size(); t += 3) {
        bool top = true;
        for (std::size_t k = 0; k < 3; ++k)
            top = top && box.positions()[box.indices()[t + k]].z > 0.5f;
        if (!top)
            kept.insert(kept.end(), box.indices().begin() + std::ptrdiff_t(t), box.indices().begin() + std::ptrdiff_t(t + 3));
    }
    QCOMPARE(kept.size(), box.indices().size() - 6);
    box.indices() = kept;
    VoxelizeOptions o;
    o.resolution = 32;
    Result<VoxelGrid> grid = CpuVoxelizer::voxelize(box, o);
    QVERIFY_OK(grid);
    const QString dir = test::scratchDir(QStringLiteral("openlevelset"));
    WriteOptions w;
    w.values[QStringLiteral("vdb")] = QStringLiteral("levelset");
    w.values[QStringLiteral("up")] = QStringLiteral("y"); // the mesh's own axes
    w.mesh = &box;
    const Result<WriteReport> written = VdbFormat().write(grid.value(), dir + QStringLiteral("/box.vdb"), w);
    QVERIFY_OK(written);
    QVERIFY2(written->notes.join(QLatin1Char(' ')).contains(QLatin1String("has 4 open edges")), qPrintable(written->notes.join(QLatin1Char(' '))));
    openvdb::io::File file((dir + QStringLiteral("/box.vdb")).toStdString());
    file.open();
    openvdb::FloatGrid::Ptr sdf = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("surface"));
    QVERIFY(sdf);
    const double vs = sdf->voxelSize()[0];
    auto value = [&](const openvdb::Vec3d &world) { return sdf->tree().getValue(openvdb::Coord::round(sdf->worldToIndex(world))); };
    // Signed as the solid fill sees it: inside below the hole, outside above it and around.
    QVERIFY(value({0.5, 0.5, 0.5}) < 0.0f);
    QVERIFY(value({0.5, 0.5, 1.0 - 2 * vs}) < 0.0f);
    QVERIFY(value({0.5, 0.5, 1.0 + 2 * vs}) > 0.0f);
    QVERIFY(value({2.0, 2.0, 2.0}) > 0.0f);
    // Near a side, the distance to it: the surface lies on the triangles, not the voxels' faces.
    const float nearSide = value({1.0 + 1.5 * vs, 0.5, 0.5});
    QVERIFY2(std::abs(nearSide - 1.5 * vs) < 0.6 * vs, qPrintable(QString::number(nearSide / vs)));
    // Its zero surface, as Blender's Volume to Mesh makes it (OpenVDB's volumeToMesh), is
    // closed and within a voxel of the box, the hole capped in its plane (where the winding
    // number is one half).
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    std::vector<openvdb::Vec4I> quads;
    openvdb::tools::volumeToMesh(*sdf, points, triangles, quads, 0.0);
    QVERIFY(quads.size() + triangles.size() > 1000);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    auto face = [&](const std::uint32_t *v, std::uint32_t n) {
        for (std::uint32_t k = 0; k < n; ++k)
            ++edges[{std::min(v[k], v[(k + 1) % n]), std::max(v[k], v[(k + 1) % n])}];
    };
    for (const openvdb::Vec4I &q : quads)
        face(q.asPointer(), 4);
    for (const openvdb::Vec3I &t : triangles)
        face(t.asPointer(), 3);
    int open = 0;
    for (const auto &[e, n] : edges)
        open += n != 2;
    QCOMPARE(open, 0);
    double worst = 0;
    bool top = false;
    for (const openvdb::Vec3s &p : points) {
        const glm::dvec3 q(p.x(), p.y(), p.z());
        const glm::dvec3 in = glm::clamp(q, glm::dvec3(0.0), glm::dvec3(1.0));
        const double toFaces = std::min({q.x, 1 - q.x, q.y, 1 - q.y, q.z, 1 - q.z});
        worst = std::max(worst, q == in ? toFaces : glm::length(q - in));
        top = top || (std::abs(q.z - 1.0) < vs && std::abs(q.x - 0.5) < 0.1 && std::abs(q.y - 0.5) < 0.1);
    }
    QVERIFY2(worst <= vs, qPrintable(QStringLiteral("%1 voxels off").arg(worst / vs)));
    QVERIFY(top); // the cap is there

    // Cancelled at any of its questions (voxelizing, filling, the centres, OpenVDB's distance,
    // the sign), the export is Cancelled and the file there before stays as it was.
    struct CancelAt : Interrupter
    {
        int at = 0, asked = 0;
        bool wasInterrupted(int) override { return ++asked >= at; }
    };
    const QByteArray before = test::readFile(dir + QStringLiteral("/box.vdb"));
    int cancelled = 0;
    for (int at = 1;; at += 1 + at / 3) { // every phase, without asking each question in turn
        CancelAt cancel;
        cancel.at = at;
        const Result<WriteReport> r = VdbFormat().write(grid.value(), dir + QStringLiteral("/box.vdb"), w, cancel);
        if (r)
            break;
        QCOMPARE(r.error().kind, Error::Kind::Cancelled);
        QCOMPARE(test::readFile(dir + QStringLiteral("/box.vdb")), before);
        ++cancelled;
        QVERIFY(at < 1000000);
    }
    QVERIFY2(cancelled > 5, qPrintable(QString::number(cancelled)));

    // A mesh with holes that encloses no voxel (one square) has no level set: the error says
    // why, and no file is left.
    TriangleMesh square;
    square.positions() = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    square.indices() = {0, 1, 2, 0, 2, 3};
    Result<VoxelGrid> flat = CpuVoxelizer::voxelize(square, o);
    QVERIFY_OK(flat);
    w.mesh = &square;
    const Result<WriteReport> none = VdbFormat().write(flat.value(), dir + QStringLiteral("/square.vdb"), w);
    QVERIFY(!none);
    QCOMPARE(none.error().kind, Error::Kind::Input);
    QVERIFY2(none.error().message.contains(QLatin1String("encloses no voxel (it has 4 open edges)")), qPrintable(none.error().message));
    QVERIFY(!QFile::exists(dir + QStringLiteral("/square.vdb")));
}

namespace {
struct Tool
{
    int code = -1;
    QString out;
};
Tool runTool(const QString &program, const QStringList &args)
{
    QProcess p;
    p.setProcessChannelMode(QProcess::MergedChannels);
    p.start(program, args);
    if (!p.waitForFinished(120000))
        return {};
    return {p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, QString::fromUtf8(p.readAll())};
}
} // namespace

void TestFormats::openVdbsOwnTools()
{
    // Debian's libopenvdb-tools and libnanovdb-tools (dev.sh installs them): vdb_print reads
    // our .vdb files, fog and level set; nanovdb_validate checks our .nvdb's checksums and
    // structure, nanovdb_print lists its grids.
    const VoxelGrid grid = sampleGrid(48);
    const QString dir = test::scratchDir(QStringLiteral("vdbtools"));
    QVERIFY_OK(VdbFormat().write(grid, dir + QStringLiteral("/fog.vdb")));
    WriteOptions ls;
    ls.values[QStringLiteral("vdb")] = QStringLiteral("levelset");
    const TriangleMesh sample = meshgen::sample();
    ls.mesh = &sample;
    QVERIFY_OK(VdbFormat().write(grid, dir + QStringLiteral("/ls.vdb"), ls));
    QVERIFY_OK(NanoVdbFormat().write(grid, dir + QStringLiteral("/fog.nvdb")));
    Tool t = runTool(QStringLiteral("vdb_print"), {QStringLiteral("-l"), dir + QStringLiteral("/fog.vdb")});
    QVERIFY2(t.code == 0, qPrintable(t.out));
    QVERIFY2(t.out.contains(QLatin1String("density")) && t.out.contains(QLatin1String("Cd")), qPrintable(t.out));
    const QString count = QLocale(QLocale::English).toString(qulonglong(grid.voxelCount())); // "9,544"
    // (density has the voxels; Cd has them and the cells next to them, for trilinear filtering)
    QVERIFY2(t.out.count(QLatin1String("Number of active voxels:       ") + count) == 1, qPrintable(t.out));
    t = runTool(QStringLiteral("vdb_print"), {dir + QStringLiteral("/ls.vdb")});
    QVERIFY2(t.code == 0 && t.out.contains(QLatin1String("surface")), qPrintable(t.out));
    t = runTool(QStringLiteral("nanovdb_validate"), {QStringLiteral("-v"), dir + QStringLiteral("/fog.nvdb")});
    QVERIFY2(t.code == 0 && t.out.count(QLatin1String(": passed")) == 2, qPrintable(t.out));
    t = runTool(QStringLiteral("nanovdb_print"), {dir + QStringLiteral("/fog.nvdb")});
    QVERIFY2(t.code == 0 && t.out.contains(QLatin1String("FOG")) && t.out.contains(QString::number(grid.voxelCount())), qPrintable(t.out));
}

void TestFormats::goxelReadsOurVox()
{
    // Goxel (Debian's goxel, a voxel editor with its own MagicaVoxel reader) opens our .vox,
    // all its models, and exports its voxels as text: "x y z rrggbb" in MagicaVoxel's world.
    // They must be ours, voxel for voxel and colour for colour (200 colours: an exact palette).
    const VoxelGrid grid = randomGrid({300, 40, 20}, 200, 0.05, 8);
    const QString dir = test::scratchDir(QStringLiteral("goxel"));
    QVERIFY_OK(VoxFormat().write(grid, dir + QStringLiteral("/g.vox")));
    const bool display = !qEnvironmentVariableIsEmpty("DISPLAY");
    const QStringList goxel{QStringLiteral("goxel"), dir + QStringLiteral("/g.vox"), QStringLiteral("-e"), dir + QStringLiteral("/g.txt")};
    const Tool t = display ? runTool(goxel[0], goxel.mid(1)) : runTool(QStringLiteral("xvfb-run"), QStringList{QStringLiteral("-a")} + goxel);
    QVERIFY2(t.code == 0, qPrintable(t.out));
    std::set<std::tuple<int, int, int, std::uint32_t>> theirs, ours;
    glm::ivec3 lo(std::numeric_limits<int>::max());
    std::vector<std::pair<glm::ivec3, std::uint32_t>> rows;
    for (const QByteArray &line : test::readFile(dir + QStringLiteral("/g.txt")).split('\n')) {
        if (line.isEmpty() || line.startsWith('#'))
            continue;
        const QList<QByteArray> f = line.split(' ');
        QCOMPARE(f.size(), 4);
        const glm::ivec3 v(f[0].toInt(), f[1].toInt(), f[2].toInt());
        lo = glm::min(lo, v);
        rows.push_back({v, f[3].toUInt(nullptr, 16)});
    }
    for (const auto &[v, rgb] : rows)
        theirs.insert({v.x - lo.x, v.y - lo.y, v.z - lo.z, rgb});
    const glm::ivec3 ourLo = grid.activeBounds()->first;
    grid.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &a) {
        ours.insert({v.x - ourLo.x, v.y - ourLo.y, v.z - ourLo.z, std::uint32_t(a.colour.r) << 16 | std::uint32_t(a.colour.g) << 8 | a.colour.b});
    });
    QCOMPARE(theirs.size(), std::size_t(grid.voxelCount()));
    QVERIFY(theirs == ours);
    // Standing on MagicaVoxel's ground, centred on it.
    QCOMPARE(lo.z, 0);
    QCOMPARE(lo.x, -150);

}

namespace {
/// The layers of a Qubicle file as Goxel writes it (its export keeps layers): voxels per
/// layer, in order. A header of six 32-bit words, then per layer with voxels its name (a
/// length byte), its size (x, z, y) and place, and an RGBA word per cell of its box.
std::vector<std::pair<QString, int>> qubicleLayers(const QByteArray &file)
{
    std::vector<std::pair<QString, int>> layers;
    auto u32 = [&](qsizetype at) {
        std::uint32_t v = 0;
        std::memcpy(&v, file.constData() + at, 4);
        return v;
    };
    for (qsizetype at = 24; at < file.size();) {
        const int n = std::uint8_t(file[at]);
        const QString name = QString::fromUtf8(file.mid(at + 1, n));
        at += 1 + n;
        const qsizetype cells = qsizetype(u32(at)) * u32(at + 4) * u32(at + 8);
        at += 24;
        if (at + 4 * cells > file.size())
            return {};
        int voxels = 0;
        for (qsizetype i = 0; i < cells; ++i)
            voxels += file[at + 4 * i + 3] != 0;
        at += 4 * cells;
        layers.push_back({name, voxels});
    }
    return layers;
}
} // namespace

// A document's layers in a .vox: one model per layer, in a layer of the scene named as ours
// (LAYR _name, hidden ones _hidden), placed where they are. Goxel opens it with three layers
// holding each layer's voxels (checked in the Qubicle file it exports, which keeps layers),
// and our reader, which reads the scene whole, finds every voxel.
void TestFormats::brokenVoxFilesOpenWithAWarning()
{
    // A model of 300 along x (what Goxel writes for a bigger model): the voxel at x = 299 is
    // stored as 43, a byte. No palette: MagicaVoxel's default.
    const QString path = scratch(QStringLiteral("voxwrap"), QStringLiteral("wide.vox"));
    QVERIFY(test::writeFile(path, voxFile(150, sizeChunk(300, 2, 2) + xyziChunk({{0, 0, 0, 1}, {43, 1, 1, 2}}))));
    VoxFormat format;
    const Result<VoxelGrid> grid = format.read(path);
    QVERIFY_OK(grid);
    QCOMPARE(grid->voxelCount(), std::uint64_t(2));
    const QStringList &warnings = format.lastRead().warnings;
    QCOMPARE(warnings.size(), 2);
    QVERIFY2(warnings.join(QLatin1Char(' ')).contains(QLatin1String("no palette")), qPrintable(warnings.join(QLatin1Char('\n'))));
    QVERIFY2(warnings.join(QLatin1Char(' ')).contains(QLatin1String("model 1 is 300 x 2 x 2 voxels")), qPrintable(warnings.join(QLatin1Char('\n'))));
    QCOMPARE(grid->voxel(grid->activeBounds()->first)->colour, VoxFormat::defaultPalette()[1]);
    QCOMPARE(format.lastRead().details.at(1), std::make_pair(QStringLiteral("models"), QStringLiteral("1")));
    // Our own files have neither.
    const QString ours = scratch(QStringLiteral("voxwrap"), QStringLiteral("ours.vox"));
    QVERIFY_OK(VoxFormat().write(randomGrid({300, 10, 10}, 5, 0.05, 4), ours));
    VoxFormat again;
    NullInterrupter n;
    QVERIFY_OK(again.readLayers(ours, n));
    QVERIFY2(again.lastRead().warnings.isEmpty(), qPrintable(again.lastRead().warnings.join(QLatin1Char('\n'))));
    QCOMPARE(again.lastRead().details.at(2).second, QStringLiteral("the file's own"));
}

void TestFormats::glbNodePerLayer()
{
    // Body, Hat over part of it, and a hidden Rod.
    const VoxelGrid body = randomGrid({30, 30, 30}, 5, 0.3, 3);
    VoxelGrid hat = body.emptyLike(body.spec()), rod = body.emptyLike(body.spec());
    hat.setHasColour(true);
    rod.setHasColour(true);
    for (int x = 10; x < 20; ++x)
        for (int y = 10; y < 20; ++y)
            for (int z = 20; z < 30; ++z)
                hat.setVoxel({x, y, z}, VoxelAttributes{Rgba8{0, 255, 0, 255}, VoxelAttributes::NoNormal, 1});
    rod.setVoxel({0, 0, 0}, VoxelAttributes{Rgba8{0, 0, 255, 255}, VoxelAttributes::NoNormal, 1});
    VoxelGrid merged = body;
    merged.overlay(hat);
    WriteOptions o;
    o.values[QStringLiteral("up")] = QStringLiteral("z");
    o.layers = {{QStringLiteral("Body"), true, &body}, {QStringLiteral("Hat"), true, &hat}, {QStringLiteral("Rod"), false, &rod}};
    const QString path = scratch(QStringLiteral("glblayers"), QStringLiteral("l.glb"));
    const Result<WriteReport> w = GlbVoxelFormat().write(merged, path, o);
    QVERIFY_OK(w);
    QVERIFY2(w->notes.join(QLatin1Char(' ')).contains(QLatin1String("2 nodes")), qPrintable(w->notes.join(QLatin1Char(' '))));
    // The JSON chunk: a node per visible layer, named, each with its own surface; the body
    // without what the hat covers, as the views show it; one palette texture for all.
    const QByteArray bytes = test::readFile(path);
    std::uint32_t jsonLength = 0;
    std::memcpy(&jsonLength, bytes.constData() + 12, 4);
    const QJsonObject gltf = QJsonDocument::fromJson(bytes.mid(20, jsonLength)).object();
    const QJsonArray nodes = gltf.value(QStringLiteral("nodes")).toArray();
    QCOMPARE(nodes.size(), 2);
    QCOMPARE(nodes[0].toObject().value(QStringLiteral("name")).toString(), QStringLiteral("Body"));
    QCOMPARE(nodes[1].toObject().value(QStringLiteral("name")).toString(), QStringLiteral("Hat"));
    QCOMPARE(gltf.value(QStringLiteral("scenes")).toArray()[0].toObject().value(QStringLiteral("nodes")).toArray().size(), 2);
    QCOMPARE(gltf.value(QStringLiteral("images")).toArray().size(), 1);
    VoxelGrid uncovered = body;
    hat.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) { uncovered.clearVoxel(v); });
    NullInterrupter n;
    const QJsonArray meshes = gltf.value(QStringLiteral("meshes")).toArray(), accessors = gltf.value(QStringLiteral("accessors")).toArray();
    std::size_t total = 0;
    for (int k = 0; k < 2; ++k) {
        const VoxelGrid &g = k == 0 ? uncovered : hat;
        const int indices = meshes[k].toObject().value(QStringLiteral("primitives")).toArray()[0].toObject().value(QStringLiteral("indices")).toInt();
        const std::size_t triangles = triangulate(voxelQuads(g, true, n), g, n).indices.size() / 3;
        QCOMPARE(std::size_t(accessors[indices].toObject().value(QStringLiteral("count")).toInteger()) / 3, triangles);
        total += triangles;
    }
    // assimp reads both nodes.
    const Result<TriangleMesh> mesh = MeshImporter::load(path, MeshImporter::Options{true, false}, n);
    QVERIFY_OK(mesh);
    QCOMPARE(mesh->triangleCount(), total);
}

void TestFormats::voxKeepsLayers()
{
    const VoxelGrid a = randomGrid({60, 50, 40}, 20, 0.05, 1), b = randomGrid({60, 50, 40}, 20, 0.02, 2);
    VoxelGrid c = a.emptyLike(a.spec());
    c.setHasColour(true);
    for (int x = 40; x < 50; ++x)
        c.setVoxel({x, 45, 35}, VoxelAttributes{Rgba8{255, 0, 0, 255}, VoxelAttributes::NoNormal, 1});
    std::uint64_t distinct = 0;
    VoxelGrid merged = a;
    for (const VoxelGrid *g : {&b, static_cast<const VoxelGrid *>(&c)})
        g->forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &v) { merged.setVoxel(p, v); });
    distinct = merged.voxelCount();
    WriteOptions o;
    o.layers = {{QStringLiteral("Body"), true, &a}, {QStringLiteral("Hat"), true, &b}, {QStringLiteral("Rod"), false, &c}};
    const QString dir = test::scratchDir(QStringLiteral("voxlayers"));
    const Result<WriteReport> r = VoxFormat().write(merged, dir + QStringLiteral("/l.vox"), o);
    QVERIFY_OK(r);
    QVERIFY2(r->notes.join(QLatin1Char(' ')).contains(QLatin1String("3 layers, 3 models")), qPrintable(r->notes.join(QLatin1Char(' '))));
    const QByteArray bytes = test::readFile(dir + QStringLiteral("/l.vox"));
    QCOMPARE(bytes.count("LAYR"), 3);
    QVERIFY(bytes.contains("Hat") && bytes.contains("_hidden"));
    // Our reader: the scene whole, every layer's voxels where they were.
    const Result<VoxelGrid> back = VoxFormat().read(dir + QStringLiteral("/l.vox"));
    QVERIFY_OK(back);
    QCOMPARE(back->voxelCount(), distinct);
    // Read as layers: the three, named, the hidden one hidden, each with its voxels.
    NullInterrupter none;
    const Result<std::vector<ReadLayer>> split = VoxFormat().readLayers(dir + QStringLiteral("/l.vox"), none);
    QVERIFY_OK(split);
    QCOMPARE(int(split->size()), 3);
    const std::vector<std::pair<QString, const VoxelGrid *>> want{{QStringLiteral("Body"), &a}, {QStringLiteral("Hat"), &b}, {QStringLiteral("Rod"), &c}};
    for (std::size_t l = 0; l < 3; ++l) {
        QCOMPARE(split->at(l).name, want[l].first);
        QCOMPARE(split->at(l).visible, l != 2);
        QCOMPARE(split->at(l).grid.voxelCount(), want[l].second->voxelCount());
        QCOMPARE(split->at(l).grid.spec().dims, back->spec().dims);
    }
    // Goxel: three layers, each with its voxels.
    const bool display = !qEnvironmentVariableIsEmpty("DISPLAY");
    const QStringList goxel{QStringLiteral("goxel"), dir + QStringLiteral("/l.vox"), QStringLiteral("-e"), dir + QStringLiteral("/l.qb")};
    const Tool t = display ? runTool(goxel[0], goxel.mid(1)) : runTool(QStringLiteral("xvfb-run"), QStringList{QStringLiteral("-a")} + goxel);
    QVERIFY2(t.code == 0, qPrintable(t.out));
    const std::vector<std::pair<QString, int>> layers = qubicleLayers(test::readFile(dir + QStringLiteral("/l.qb")));
    QCOMPARE(int(layers.size()), 3);
    std::multiset<int> theirs, ours{int(a.voxelCount()), int(b.voxelCount()), int(c.voxelCount())};
    for (const auto &[name, n] : layers)
        theirs.insert(n);
    QVERIFY2(theirs == ours, qPrintable(QStringLiteral("Goxel's layers hold %1, %2 and %3 voxels").arg(layers[0].second).arg(layers[1].second).arg(layers[2].second)));
}

// A .vox from another program: groups in groups, a model placed twice, transforms that name
// no layer under ones that do, and a layer no model is in. Each layer that places models
// becomes a layer, in the file's order, with its name and whether it is hidden; each voxel
// lands where the merged read puts it.
void TestFormats::voxLayersFromAnotherProgram()
{
    const QByteArray models = sizeChunk(2, 2, 2) + xyziChunk({{0, 0, 0, 1}, {1, 1, 1, 2}}) + sizeChunk(3, 1, 1) + xyziChunk({{0, 0, 0, 3}, {1, 0, 0, 3}, {2, 0, 0, 3}});
    const QByteArray scene = voxTrn(0, 1, {}, {}, -1) + voxGrp(1, {2, 8}) + voxTrn(2, 3, "0 0 10", {}, -1) + voxGrp(3, {4, 6})
        + voxTrn(4, 5, "10 0 0", {}, 1) + voxShp(5, 0) + voxTrn(6, 7, "-10 0 0", "17", 1) + voxShp(7, 1) + voxTrn(8, 9, {}, {}, 0) + voxShp(9, 0)
        + voxLayr(0, {{"_name", "ground"}}) + voxLayr(1, {{"_name", "props"}, {"_hidden", "1"}}) + voxLayr(2, {{"_name", "unused"}});
    const QString path = test::scratchDir(QStringLiteral("voxforeign")) + QStringLiteral("/f.vox");
    QVERIFY(test::writeFile(path, voxFile(200, models + scene)));
    NullInterrupter none;
    const Result<std::vector<ReadLayer>> layers = VoxFormat().readLayers(path, none);
    QVERIFY_OK(layers);
    QCOMPARE(int(layers->size()), 2);
    QCOMPARE(layers->at(0).name, QStringLiteral("ground"));
    QVERIFY(layers->at(0).visible);
    QCOMPARE(layers->at(0).grid.voxelCount(), std::uint64_t(2));
    QCOMPARE(layers->at(1).name, QStringLiteral("props"));
    QVERIFY(!layers->at(1).visible);
    QCOMPARE(layers->at(1).grid.voxelCount(), std::uint64_t(5));
    const Result<VoxelGrid> merged = VoxFormat().read(path, none);
    QVERIFY_OK(merged);
    QCOMPARE(merged->spec().dims, layers->at(0).grid.spec().dims);
    std::uint64_t found = 0;
    for (const ReadLayer &l : layers.value())
        l.grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { found += merged->voxel(p) == std::optional<VoxelAttributes>(a); });
    QCOMPARE(found, merged->voxelCount());
    // A file without layers is one layer, named after the file.
    const QString plain = test::scratchDir(QStringLiteral("voxplain")) + QStringLiteral("/plain.vox");
    QVERIFY(test::writeFile(plain, voxFile(150, sizeChunk(2, 2, 2) + xyziChunk({{0, 0, 0, 1}}))));
    const Result<std::vector<ReadLayer>> one = VoxFormat().readLayers(plain, none);
    QVERIFY_OK(one);
    QCOMPARE(int(one->size()), 1);
    QCOMPARE(one->front().name, QStringLiteral("plain"));
}

void TestFormats::hostileFiles_data()
{
    QTest::addColumn<QString>("name");
    QTest::addColumn<QByteArray>("content");
    QTest::addColumn<QString>("why");
    const QByteArray good = voxFile(150, sizeChunk(2, 2, 2) + xyziChunk({{0, 0, 0, 1}, {1, 1, 1, 2}}));
    QTest::newRow("vox empty") << "e.vox" << QByteArray() << "empty";
    QTest::newRow("vox not vox") << "n.vox" << QByteArray("hello world, not a vox file") << "not a MagicaVoxel file";
    QTest::newRow("vox truncated") << "t.vox" << good.left(good.size() - 5) << "claims 48 bytes, but the file has 43";
    QTest::newRow("vox header only") << "h.vox" << good.left(8) << "chunk id";
    QByteArray claim = voxFile(150, sizeChunk(2, 2, 2) + xyziChunk({{0, 0, 0, 1}}));
    std::int32_t many = 0x7fffffff;
    std::memcpy(claim.data() + claim.size() - 8, &many, 4); // XYZI claims 2^31 voxels
    QTest::newRow("vox voxel count") << "c.vox" << claim << "claims";
    QByteArray huge = voxFile(150, sizeChunk(100000, 100000, 100000) + xyziChunk({}));
    QTest::newRow("vox 100000^3") << "g.vox" << huge << "100000 x 100000 x 100000";
    QByteArray past = good;
    std::int32_t big = 1 << 30;
    std::memcpy(past.data() + 16, &big, 4); // MAIN's children past the end
    QTest::newRow("vox chunk past end") << "p.vox" << past << "claims";
    QByteArray negative = good;
    std::int32_t minus = -4;
    std::memcpy(negative.data() + 24, &minus, 4); // SIZE's content size
    QTest::newRow("vox negative size") << "m.vox" << negative << "claims";
    QTest::newRow("vox no models") << "z.vox" << voxFile(150, {}) << "no models";
    QTest::newRow("vox bad shape") << "s.vox" << voxFile(150, sizeChunk(1, 1, 1) + xyziChunk({{0, 0, 0, 1}}) + [] {
        QByteArray c;
        putI32(c, 0);
        c += voxDict({});
        putI32(c, 1), putI32(c, 7);
        c += voxDict({});
        return chunk("nSHP", c);
    }()) << "model 7";
    QTest::newRow("binvox empty") << "e.binvox" << QByteArray() << "not a binvox file";
    QTest::newRow("binvox 100000^3") << "g.binvox" << QByteArray("#binvox 1\ndim 100000 100000 100000\ndata\n\1\377") << "100000 x 100000 x 100000";
    QTest::newRow("binvox truncated") << "t.binvox" << QByteArray("#binvox 1\ndim 4 4 4\ndata\n\1\40") << "ends after 32 of 64";
    QTest::newRow("binvox bad dim") << "d.binvox" << QByteArray("#binvox 1\ndim -1 2 x\ndata\n") << "not positive";
    QTest::newRow("binvox no data") << "n.binvox" << QByteArray("#binvox 1\ndim 2 2 2\n") << "'data' line";
    QTest::newRow("binvox version") << "v.binvox" << QByteArray("#binvox 9\ndim 2 2 2\ndata\n") << "version";
    QTest::newRow("binvox garbage header") << "h.binvox" << QByteArray("#binvox 1\n\xff\xfe garbage\ndata\n") << "not one binvox defines";
}

void TestFormats::hostileFiles()
{
    QFETCH(QString, name);
    QFETCH(QByteArray, content);
    QFETCH(QString, why);
    const QString path = scratch(QStringLiteral("hostile"), name);
    QVERIFY(test::writeFile(path, content));
    const Result<VoxelGrid> r = FormatRegistry::forPath(path, VoxelFormat::Read)->read(path);
    QVERIFY(!r);
    QVERIFY(r.error().kind == Error::Kind::Input);
    QVERIFY2(r.error().message.startsWith(QLatin1String("cannot read")) && r.error().message.contains(why), qPrintable(r.error().message));
}

QTEST_GUILESS_MAIN(TestFormats)
#include "test_formats.moc"
