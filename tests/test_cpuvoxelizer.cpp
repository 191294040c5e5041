// The exact CPU reference voxelizer: analytic counts, brute force, separation, colour.
#include "testutil.h"

#include "voxelize/cpuvoxelizer.h"
#include "voxelize/voxelizer.h"
#include "mesh/meshgen.h"
#include "interrupter.h"

#include <QTest>

#include <glm/geometric.hpp>

#include <array>
#include <random>

using namespace voxsmith;
using Tri = std::array<glm::dvec3, 3>;

namespace {

/// A mesh of triangles given in the index space of a unit grid at the origin.
TriangleMesh meshOf(const std::vector<Tri> &tris)
{
    TriangleMesh m;
    for (const Tri &t : tris)
        for (const glm::dvec3 &p : t) {
            m.indices().push_back(std::uint32_t(m.positions().size()));
            m.positions().push_back(glm::vec3(p));
        }
    return m;
}

GridSpec unitGrid(int n) { return GridSpec{glm::dvec3(0.0), 1.0, glm::ivec3(n)}; }

VoxelGrid run(const TriangleMesh &mesh, const GridSpec &spec, VoxelMode mode = VoxelMode::Conservative, bool colour = false)
{
    VoxelizeOptions o;
    o.grid = spec;
    o.voxels = mode;
    o.colour = colour;
    Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o);
    if (!g)
        qFatal("voxelize failed: %s", qPrintable(g.error().message));
    return std::move(g).value();
}

QString describe(const std::vector<glm::ivec3> &v)
{
    QStringList s;
    for (std::size_t i = 0; i < std::min<std::size_t>(v.size(), 5); ++i)
        s << QStringLiteral("(%1,%2,%3)").arg(v[i].x).arg(v[i].y).arg(v[i].z);
    return QStringLiteral("%1 voxels, e.g. %2").arg(v.size()).arg(s.join(QLatin1Char(' ')));
}

/// With boxes grown by the tie margin (VoxelizeOptions::TieMargin), the voxelizer must set
/// every voxel the brute force finds with 1e-7 less, and nothing it rejects with 1e-7 more.
void compareWithBruteForce(const TriangleMesh &mesh, const GridSpec &spec)
{
    const test::VoxelSet got = test::voxelSet(run(mesh, spec));
    const test::VoxelSet strict = test::bruteForceConservative(mesh, spec, VoxelizeOptions::TieMargin - 1e-7);
    const test::VoxelSet loose = test::bruteForceConservative(mesh, spec, VoxelizeOptions::TieMargin + 1e-7);
    const auto missing = test::difference(strict, got), extra = test::difference(got, loose);
    QVERIFY2(missing.empty(), qPrintable(QStringLiteral("missing ") + describe(missing)));
    QVERIFY2(extra.empty(), qPrintable(QStringLiteral("extra ") + describe(extra)));
}

} // namespace

class TestCpuVoxelizer : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void optionsRoundTripAsText();
    void metadataGivesTheOptionsBack();
    void analyticCounts_data();
    void analyticCounts();
    void tieRuleIsStableUnderScaling();
    void bruteForceShapes_data();
    void bruteForceShapes();
    void randomTriangles_data();
    void randomTriangles();
    void meshTouchingTheGridBorder();
    void nonCubicGrid();
    void thinSeparates_data();
    void thinSeparates();
    void uniformColourIsExact();
    void perMaterialColours();
    void dominantColour();
    void vertexColourGradient();
    void textureColour();
    void normalsFollowFaces();
    void deterministic();
    void cancel();
    void refusesWhatItCannotDo();
};

void TestCpuVoxelizer::analyticCounts_data()
{
    QTest::addColumn<int>("grid");
    QTest::addColumn<std::vector<Tri>>("tris");
    QTest::addColumn<int>("count");
    auto box = [](double lo, double hi) {
        const TriangleMesh b = meshgen::box(glm::dvec3(lo), glm::dvec3(hi));
        std::vector<Tri> t;
        for (std::size_t i = 0; i < b.triangleCount(); ++i)
            t.push_back({glm::dvec3(b.positions()[b.indices()[3 * i]]), glm::dvec3(b.positions()[b.indices()[3 * i + 1]]),
                         glm::dvec3(b.positions()[b.indices()[3 * i + 2]])});
        return t;
    };
    // Faces exactly on voxel boundaries touch two layers each: (n+2)^3 - (n-2)^3 for n = 10.
    QTest::newRow("cube on voxel boundaries") << 20 << box(4, 14) << (12 * 12 * 12 - 8 * 8 * 8);
    // Offset by half a voxel: each face lies inside one layer, (n+1)^3 - (n-1)^3.
    QTest::newRow("cube offset by half a voxel") << 20 << box(4.5, 14.5) << (11 * 11 * 11 - 9 * 9 * 9);
    // Right triangle x, y >= 3, x + y <= 16 inside layer z = 5. Square (i, j) touches it iff
    // max(i, 3) + max(j, 3) <= 16 with i, j >= 2: 66 pairs (a, b) of a, b >= 3, a + b <= 16,
    // where a = 3 stands for i = 2 and i = 3 (likewise b): 66 + 11 + 11 + 1 = 89.
    QTest::newRow("single triangle") << 20 << std::vector<Tri>{{glm::dvec3(3, 3, 5.5), glm::dvec3(13, 3, 5.5), glm::dvec3(3, 13, 5.5)}} << 89;
    QTest::newRow("triangle on a voxel boundary") << 20 << std::vector<Tri>{{glm::dvec3(3, 3, 5), glm::dvec3(13, 3, 5), glm::dvec3(3, 13, 5)}} << 178;
    QTest::newRow("thin sliver") << 30 << std::vector<Tri>{{glm::dvec3(2.5, 6.5, 6.5), glm::dvec3(22.5, 6.5, 6.5), glm::dvec3(22.5, 6.501, 6.5)}} << 21;
    QTest::newRow("triangle inside one voxel") << 10 << std::vector<Tri>{{glm::dvec3(5.2, 5.2, 5.2), glm::dvec3(5.4, 5.3, 5.2), glm::dvec3(5.3, 5.6, 5.7)}} << 1;
    QTest::newRow("small triangle over a voxel corner") << 10 << std::vector<Tri>{{glm::dvec3(4.9, 4.9, 5.5), glm::dvec3(5.2, 4.9, 5.5), glm::dvec3(4.9, 5.2, 5.5)}} << 4;
    QTest::newRow("point triangle") << 10 << std::vector<Tri>{{glm::dvec3(3.5, 4.5, 5.5), glm::dvec3(3.5, 4.5, 5.5), glm::dvec3(3.5, 4.5, 5.5)}} << 1;
    QTest::newRow("point on a voxel corner") << 10 << std::vector<Tri>{{glm::dvec3(3, 4, 5), glm::dvec3(3, 4, 5), glm::dvec3(3, 4, 5)}} << 8;
    QTest::newRow("axis-aligned segment") << 20 << std::vector<Tri>{{glm::dvec3(2.5, 4.5, 5.5), glm::dvec3(12.5, 4.5, 5.5), glm::dvec3(7.5, 4.5, 5.5)}} << 11;
}

void TestCpuVoxelizer::analyticCounts()
{
    QFETCH(int, grid);
    QFETCH(std::vector<Tri>, tris);
    QFETCH(int, count);
    const TriangleMesh mesh = meshOf(tris);
    QCOMPARE(int(run(mesh, unitGrid(grid)).voxelCount()), count);
    compareWithBruteForce(mesh, unitGrid(grid));
}

// A triangle through voxel edges (the plane x = y at 45 degrees) touches the voxels beside the
// diagonal only along an edge: with an exact test their fate was the last bit of a scaled
// coordinate (6394 voxels at one scale, 2511 at 1.7782794100389228). With the tie margin the
// count is the same at every scale and offset, and both backends agree.
void TestCpuVoxelizer::tieRuleIsStableUnderScaling()
{
    const std::vector<Tri> tris{{glm::dvec3(1, 1, 1), glm::dvec3(30, 30, 1), glm::dvec3(1, 1, 30)},
                                {glm::dvec3(30, 30, 1), glm::dvec3(30, 30, 30), glm::dvec3(1, 1, 30)},
                                {glm::dvec3(2, 1.5, 3), glm::dvec3(28, 1.5, 3), glm::dvec3(2, 1.5, 27)}}; // a face on y = 1.5 too
    const TriangleMesh unit = meshOf(tris);
    const int expected = int(run(unit, unitGrid(32)).voxelCount());
    // Exactly: 3 voxels across the diagonal per (x = y) step and layer, the face in one layer.
    QVERIFY(expected > 2000);
    for (double scale : {1.0, 1.7782794100389228, 0.1, 3.3, 1e-3, 1e3, 12345.678, 0.7071067811865476})
        // Offsets within what float coordinates hold to a small part of the margin: a few
        // hundred voxels, and 0.37 mesh units at any scale.
        for (const glm::dvec3 offset : {glm::dvec3(0.0), glm::dvec3(0.37, -1.1, 5.0) * std::min(scale, 1.0), glm::dvec3(-300.0, 200.0, 17.3) * scale}) {
            TriangleMesh m = unit;
            for (glm::vec3 &p : m.positions())
                p = glm::vec3(glm::dvec3(p) * scale + offset);
            const GridSpec spec{offset, scale, glm::ivec3(32)};
            QVERIFY2(int(run(m, spec).voxelCount()) == expected,
                     qPrintable(QStringLiteral("scale %1, offset (%2, %3, %4): %5 voxels, not %6")
                                    .arg(scale, 0, 'g', 17).arg(offset.x).arg(offset.y).arg(offset.z).arg(run(m, spec).voxelCount()).arg(expected)));
        }
}

void TestCpuVoxelizer::bruteForceShapes_data()
{
    QTest::addColumn<int>("grid");
    QTest::addColumn<std::vector<Tri>>("tris");
    QTest::newRow("triangle spanning the whole grid") << 48 << std::vector<Tri>{{glm::dvec3(0, 0, 0), glm::dvec3(48, 0, 24), glm::dvec3(0, 48, 48)}};
    QTest::newRow("steep diagonal triangle") << 40 << std::vector<Tri>{{glm::dvec3(1.3, 2.7, 0.2), glm::dvec3(38.1, 39.4, 3.3), glm::dvec3(20.5, 1.1, 39.9)}};
    QTest::newRow("degenerate diagonal segment") << 32 << std::vector<Tri>{{glm::dvec3(2.3, 3.1, 4.7), glm::dvec3(29.2, 17.9, 9.4), glm::dvec3(15.75, 10.5, 7.05)}};
    QTest::newRow("needle") << 32 << std::vector<Tri>{{glm::dvec3(1.1, 1.2, 1.3), glm::dvec3(30.7, 29.9, 28.1), glm::dvec3(30.7, 29.9, 28.1000001)}};
    QTest::newRow("huge triangle clipped by the grid") << 24 << std::vector<Tri>{{glm::dvec3(-100, -50, 12.3), glm::dvec3(200, -40, 3.7), glm::dvec3(10, 300, 20.1)}};
}

void TestCpuVoxelizer::bruteForceShapes()
{
    QFETCH(int, grid);
    QFETCH(std::vector<Tri>, tris);
    compareWithBruteForce(meshOf(tris), unitGrid(grid));
}

void TestCpuVoxelizer::randomTriangles_data()
{
    QTest::addColumn<int>("seed");
    QTest::addColumn<double>("size");
    QTest::addColumn<double>("snap");
    QTest::newRow("small, generic") << 1 << 1.5 << 0.0;
    QTest::newRow("medium, generic") << 2 << 8.0 << 0.0;
    QTest::newRow("large, generic") << 3 << 30.0 << 0.0;
    QTest::newRow("snapped to half voxels (ties)") << 4 << 8.0 << 0.5;
    QTest::newRow("snapped to whole voxels (ties)") << 5 << 6.0 << 1.0;
}

void TestCpuVoxelizer::randomTriangles()
{
    QFETCH(int, seed);
    QFETCH(double, size);
    QFETCH(double, snap);
    std::mt19937 rng{std::uint32_t(seed)};
    std::uniform_real_distribution<double> pos(0.0, 40.0), off(-size, size);
    auto s = [&](double v) { return snap > 0.0 ? std::round(v / snap) * snap : v; };
    std::vector<Tri> tris;
    for (int i = 0; i < 150; ++i) {
        const glm::dvec3 c(pos(rng), pos(rng), pos(rng));
        Tri t;
        for (glm::dvec3 &p : t)
            p = glm::dvec3(s(c.x + off(rng)), s(c.y + off(rng)), s(c.z + off(rng)));
        tris.push_back(t);
    }
    compareWithBruteForce(meshOf(tris), unitGrid(40));
}

void TestCpuVoxelizer::meshTouchingTheGridBorder()
{
    // A fitted grid puts the box faces on the grid's outer boundary: the outer layers are set.
    const TriangleMesh box = meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0));
    VoxelizeOptions o;
    o.resolution = 16;
    o.colour = false;
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(box, o);
    QVERIFY(g);
    QCOMPARE(g->spec().dims, glm::ivec3(16));
    QCOMPARE(int(g->voxelCount()), 16 * 16 * 16 - 14 * 14 * 14);
}

void TestCpuVoxelizer::nonCubicGrid()
{
    const TriangleMesh box = meshgen::box(glm::dvec3(0.0), glm::dvec3(2.0, 1.0, 1.0));
    VoxelizeOptions o;
    o.resolution = 32;
    o.colour = false;
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(box, o);
    QVERIFY(g);
    QCOMPARE(g->spec().dims, glm::ivec3(32, 16, 16));
    QCOMPARE(int(g->voxelCount()), 32 * 16 * 16 - 30 * 14 * 14);
    compareWithBruteForce(box, g->spec());
}

void TestCpuVoxelizer::thinSeparates_data()
{
    QTest::addColumn<int>("shape");
    QTest::addColumn<int>("n");
    for (int n : {16, 37, 64}) {
        QTest::addRow("sphere at %d", n) << 0 << n;
        QTest::addRow("torus at %d", n) << 1 << n;
        QTest::addRow("rotated box at %d", n) << 2 << n;
    }
}

void TestCpuVoxelizer::thinSeparates()
{
    QFETCH(int, shape);
    QFETCH(int, n);
    TriangleMesh mesh;
    glm::dvec3 inside(0.0);
    if (shape == 0) {
        mesh = meshgen::sphere(1.0, 40, 20);
    } else if (shape == 1) {
        mesh = meshgen::torus(1.0, 0.35, 60, 24);
        inside = glm::dvec3(1.0, 0.0, 0.0);
    } else {
        mesh = meshgen::box(glm::dvec3(-1.0), glm::dvec3(1.0));
        const double a = 0.5, c = std::cos(a), s = std::sin(a);
        for (glm::vec3 &p : mesh.positions())
            p = glm::vec3(float(c * p.x - s * p.y), float(s * p.x + c * p.y), p.z);
    }
    const GridSpec spec = test::paddedGrid(mesh, n, 2);
    const test::VoxelSet thin = test::voxelSet(run(mesh, spec, VoxelMode::Thin));
    const test::VoxelSet cons = test::voxelSet(run(mesh, spec, VoxelMode::Conservative));
    QVERIFY(!thin.empty());
    QVERIFY2(test::difference(thin, cons).empty(), "every thin voxel is touched by the surface");
    QVERIFY(thin.size() < cons.size());
    QVERIFY2(!test::reachableFromOutside(thin, spec.dims, spec.voxelAt(inside)), "6-connected leak through the thin shell");
    QVERIFY(!test::reachableFromOutside(cons, spec.dims, spec.voxelAt(inside)));
}

void TestCpuVoxelizer::uniformColourIsExact()
{
    TriangleMesh mesh = meshgen::sphere(1.0, 30, 15);
    const glm::vec4 colour(0.8f, 0.2f, 0.05f, 1.0f);
    mesh.materials().push_back(Material{QStringLiteral("red"), colour});
    VoxelizeOptions o;
    o.resolution = 48;
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(g);
    QVERIFY(g->hasColour());
    const Rgba8 want = encodeRgba8(colour);
    g->forEachVoxel([&](const glm::ivec3 &, const VoxelAttributes &a) { QCOMPARE(a.colour, want); });
}

void TestCpuVoxelizer::perMaterialColours()
{
    // A box whose top face is blue and the rest red. Away from the top edges, top-layer voxels
    // see only blue; voxels on a top edge see both and get a mix.
    TriangleMesh mesh = meshgen::box(glm::dvec3(0.25), glm::dvec3(10.25));
    const glm::vec4 red(1, 0, 0, 1), blue(0, 0, 1, 1);
    mesh.materials() = {Material{QStringLiteral("red"), red}, Material{QStringLiteral("blue"), blue}};
    mesh.triangleMaterials().assign(mesh.triangleCount(), 0);
    mesh.triangleMaterials()[2] = mesh.triangleMaterials()[3] = 1; // z = hi quad
    VoxelizeOptions o;
    o.grid = unitGrid(12);
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(g);
    QCOMPARE(g->voxel({5, 5, 10})->colour, encodeRgba8(blue));
    QCOMPARE(g->voxel({0, 5, 5})->colour, encodeRgba8(red));
    // The edge voxel (5, 0, 10) holds 1 x 0.75 of the blue top (y from 0.25 to 1) and
    // 1 x 0.25 of the red wall y = 0.25 (z from 10 to 10.25): an area-weighted mix, 3:1.
    const glm::vec4 edge = decodeRgba8(g->voxel({5, 0, 10})->colour);
    const glm::vec4 want = (blue * 0.75f + red * 0.25f) / 1.0f;
    QVERIFY2(glm::length(edge - want) < 0.06f, qPrintable(QStringLiteral("edge %1 %2 %3").arg(edge.r).arg(edge.g).arg(edge.b)));
}

void TestCpuVoxelizer::dominantColour()
{
    // The edge voxel of the box above holds 3 parts blue to 1 part red: dominant gives blue
    // exactly (no mixed colour is invented); every voxel's colour is one the surface has.
    TriangleMesh mesh = meshgen::box(glm::dvec3(0.25), glm::dvec3(10.25));
    const glm::vec4 red(1, 0, 0, 1), blue(0, 0, 1, 1);
    mesh.materials() = {Material{QStringLiteral("red"), red}, Material{QStringLiteral("blue"), blue}};
    mesh.triangleMaterials().assign(mesh.triangleCount(), 0);
    mesh.triangleMaterials()[2] = mesh.triangleMaterials()[3] = 1;
    VoxelizeOptions o;
    o.grid = unitGrid(12);
    o.colourMode = ColourMode::Dominant;
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(g);
    QCOMPARE(g->voxel({5, 0, 10})->colour, encodeRgba8(blue));
    QCOMPARE(g->voxel({0, 5, 5})->colour, encodeRgba8(red));
    QCOMPARE(g->metadata().value(GridMetadata::Colour), QStringLiteral("dominant"));
    g->forEachVoxel([&](const glm::ivec3 &, const VoxelAttributes &a) { QVERIFY(a.colour == encodeRgba8(blue) || a.colour == encodeRgba8(red)); });
    // The GPU backend averages with atomics: it says so instead of averaging.
    o.backend = Backend::Gpu;
    VoxelizeOptions mean = o;
    mean.colourMode = ColourMode::Mean;
    QVERIFY(CpuVoxelizer::voxelize(mesh, mean)->voxel({5, 0, 10})->colour != encodeRgba8(blue));
}

void TestCpuVoxelizer::vertexColourGradient()
{
    // A quad in the plane z = 4.5 whose vertex colour ramps in x: each voxel gets the mean of
    // the ramp over its own x range, i.e. the value at its centre.
    TriangleMesh mesh = meshOf({{glm::dvec3(0, 0, 4.5), glm::dvec3(32, 0, 4.5), glm::dvec3(32, 8, 4.5)},
                                {glm::dvec3(0, 0, 4.5), glm::dvec3(32, 8, 4.5), glm::dvec3(0, 8, 4.5)}});
    for (const glm::vec3 &p : mesh.positions())
        mesh.colours().push_back(glm::vec4(p.x / 32.0f, 0.5f, 1.0f - p.x / 32.0f, 1.0f));
    VoxelizeOptions o;
    o.grid = GridSpec{glm::dvec3(0.0), 1.0, glm::ivec3(32, 8, 9)};
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(g);
    QCOMPARE(int(g->voxelCount()), 32 * 8);
    for (int x = 0; x < 32; ++x) {
        const glm::vec4 c = decodeRgba8(g->voxel({x, 3, 4})->colour);
        const float want = (x + 0.5f) / 32.0f;
        QVERIFY2(std::abs(c.r - want) < 0.01f && std::abs(c.b - (1.0f - want)) < 0.01f,
                 qPrintable(QStringLiteral("x %1: %2 vs %3").arg(x).arg(c.r).arg(want)));
    }
}

void TestCpuVoxelizer::textureColour()
{
    // A 4x1 texture of four colours across a quad 16 voxels wide: voxels inside each quarter
    // take that texel's colour (bilinear filtering blends only near the texel borders).
    // Red, green, blue, yellow as RGBA8888 bytes (little-endian words).
    const std::vector<std::uint32_t> texels{0xff0000ffu, 0xff00ff00u, 0xffff0000u, 0xff00ffffu};
    TriangleMesh mesh = meshOf({{glm::dvec3(0, 0, 2.5), glm::dvec3(16, 0, 2.5), glm::dvec3(16, 4, 2.5)},
                                {glm::dvec3(0, 0, 2.5), glm::dvec3(16, 4, 2.5), glm::dvec3(0, 4, 2.5)}});
    for (const glm::vec3 &p : mesh.positions())
        mesh.uvs().push_back(glm::vec2(p.x / 16.0f, p.y / 4.0f));
    mesh.textures().emplace_back(4, 1, texels, QStringLiteral("test"));
    mesh.materials().push_back(Material{QStringLiteral("textured"), glm::vec4(1.0f), 0});
    VoxelizeOptions o;
    o.grid = GridSpec{glm::dvec3(0.0), 1.0, glm::ivec3(16, 4, 5)};
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(g);
    // Texel i covers x in [4i, 4i + 4] with its centre at 4i + 2. Over voxel 4i + 1 (x in
    // [4i+1, 4i+2]) bilinear filtering gives texel i-1 a weight falling from 1/4 to 0, mean
    // 1/8; over voxel 4i + 2 the same holds for texel i+1. Coordinates wrap.
    const glm::vec4 colours[4] = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}, {1, 1, 0, 1}}; // linear = sRGB at 0 and 1
    auto lin = [&](int i) { return colours[(i + 4) % 4]; };
    for (int i = 0; i < 4; ++i) {
        const glm::vec4 left = decodeRgba8(g->voxel({4 * i + 1, 1, 2})->colour);
        const glm::vec4 right = decodeRgba8(g->voxel({4 * i + 2, 1, 2})->colour);
        const glm::vec4 wantLeft = lin(i) * 0.875f + lin(i - 1) * 0.125f;
        const glm::vec4 wantRight = lin(i) * 0.875f + lin(i + 1) * 0.125f;
        // 4 x 4 samples per voxel estimate the mean of the ramp to about 0.02.
        QVERIFY2(glm::length(left - wantLeft) < 0.03f, qPrintable(QStringLiteral("texel %1 left: %2 %3 %4").arg(i).arg(left.r).arg(left.g).arg(left.b)));
        QVERIFY2(glm::length(right - wantRight) < 0.03f, qPrintable(QStringLiteral("texel %1 right: %2 %3 %4").arg(i).arg(right.r).arg(right.g).arg(right.b)));
    }
}

void TestCpuVoxelizer::normalsFollowFaces()
{
    const TriangleMesh box = meshgen::box(glm::dvec3(2.5), glm::dvec3(12.5));
    VoxelizeOptions o;
    o.grid = unitGrid(16);
    o.normals = true;
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(box, o);
    QVERIFY(g);
    QVERIFY(g->hasNormals());
    const glm::vec3 top = decodeNormal(g->voxel({7, 7, 12})->normal);
    QVERIFY2(glm::dot(top, glm::vec3(0, 0, 1)) > 0.999f, "top face normal points up");
    const glm::vec3 corner = decodeNormal(g->voxel({12, 12, 12})->normal);
    QVERIFY2(glm::dot(corner, glm::normalize(glm::vec3(1, 1, 1))) > 0.99f, "a corner voxel averages three faces");
}

void TestCpuVoxelizer::deterministic()
{
    TriangleMesh mesh = meshgen::sample();
    VoxelizeOptions o;
    o.resolution = 96;
    o.normals = true;
    const Result<VoxelGrid> a = CpuVoxelizer::voxelize(mesh, o), b = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(a && b);
    QCOMPARE(a->voxelCount(), b->voxelCount());
    QCOMPARE(a->blockCount(), b->blockCount());
    for (std::size_t i = 0; i < a->blockCount(); ++i) {
        QCOMPARE(a->blocks()[i]->origin(), b->blocks()[i]->origin());
        QVERIFY(a->blocks()[i]->attributes() == b->blocks()[i]->attributes());
    }
}

void TestCpuVoxelizer::cancel()
{
    const TriangleMesh mesh = meshgen::torus(1.0, 0.3, 200, 100);
    FlagInterrupter interrupter;
    interrupter.cancel();
    VoxelizeOptions o;
    o.resolution = 512;
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o, interrupter);
    QVERIFY(!g);
    QCOMPARE(g.error().kind, Error::Kind::Cancelled);
}

void TestCpuVoxelizer::refusesWhatItCannotDo()
{
    const TriangleMesh mesh = meshgen::sphere(1.0, 8, 4);
    VoxelizeOptions o;
    o.resolution = 8;
    Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(!g);
    QCOMPARE(g.error().kind, Error::Kind::Limit);
    QVERIFY(!CpuVoxelizer::voxelize(TriangleMesh{}, VoxelizeOptions{}));
}

namespace {
bool sameOptions(const VoxelizeOptions &a, const VoxelizeOptions &b)
{
    return a.resolution == b.resolution && a.voxelSize == b.voxelSize && a.backend == b.backend && a.raster == b.raster
        && a.voxels == b.voxels && a.fill == b.fill && a.inside == b.inside && a.fillColour == b.fillColour && a.colour == b.colour
        && a.colourMode == b.colourMode && a.normals == b.normals;
}
} // namespace

void TestCpuVoxelizer::optionsRoundTripAsText()
{
    // Every value of every option, each against a base where it differs: written as text and
    // read back over that base, the options are what they were.
    std::vector<VoxelizeOptions> all;
    auto vary = [&](auto set) {
        VoxelizeOptions o;
        set(o);
        all.push_back(o);
    };
    for (int n : {VoxelizeOptions::MinResolution, 100, 256, VoxelizeOptions::MaxResolution})
        vary([n](VoxelizeOptions &o) { o.resolution = n; });
    for (double size : {0.0, 0.125, 1e-3 / 3.0})
        vary([size](VoxelizeOptions &o) { o.voxelSize = size; });
    for (Backend b : {Backend::Auto, Backend::Cpu, Backend::Gpu})
        vary([b](VoxelizeOptions &o) { o.backend = b; });
    for (RasterMode m : {RasterMode::Best, RasterMode::Hardware, RasterMode::Software, RasterMode::None})
        vary([m](VoxelizeOptions &o) { o.raster = m; });
    for (VoxelMode m : {VoxelMode::Conservative, VoxelMode::Thin})
        vary([m](VoxelizeOptions &o) { o.voxels = m; });
    for (FillMode m : {FillMode::Surface, FillMode::Solid})
        vary([m](VoxelizeOptions &o) { o.fill = m; });
    for (InsideMethod m : {InsideMethod::Auto, InsideMethod::Flood, InsideMethod::Winding, InsideMethod::Parity})
        vary([m](VoxelizeOptions &o) { o.inside = m; });
    for (std::optional<Rgba8> c : {std::optional<Rgba8>(), std::optional<Rgba8>(Rgba8{1, 2, 3, 255}), std::optional<Rgba8>(Rgba8{250, 128, 0, 7})})
        vary([c](VoxelizeOptions &o) { o.fillColour = c; });
    for (ColourMode m : {ColourMode::Mean, ColourMode::Dominant})
        vary([m](VoxelizeOptions &o) { o.colourMode = m; });
    for (bool on : {false, true})
        vary([on](VoxelizeOptions &o) { o.colour = on; o.normals = !on; });
    // A base unlike the defaults in every field that has text (so a key read wrong shows).
    VoxelizeOptions other;
    other.resolution = 999;
    other.backend = Backend::Gpu;
    other.raster = RasterMode::Software;
    other.voxels = VoxelMode::Thin;
    other.fill = FillMode::Solid;
    other.inside = InsideMethod::Parity;
    other.colour = false;
    other.colourMode = ColourMode::Dominant;
    other.normals = true;
    for (const VoxelizeOptions &o : all) {
        // The base gets what the options do not write (no voxel size, no interior colour).
        VoxelizeOptions back = other;
        back.voxelSize = 0.0;
        back.fillColour.reset();
        QString text;
        for (const auto &[key, value] : optionsToText(o)) {
            QVERIFY2(setOptionFromText(back, key, value), qPrintable(key + QLatin1Char('=') + value));
            text += key + QLatin1Char('=') + value + QLatin1Char(' ');
        }
        QVERIFY2(sameOptions(back, o), qPrintable(text));
    }
    // What it refuses leaves the options as they were; a resolution out of range is clamped.
    VoxelizeOptions o;
    const VoxelizeOptions before = o;
    for (const auto &[key, value] : {std::pair{"backend", "quantum"}, {"raster", "plain (three axes)"}, {"colour", "yes"}, {"voxelSize", "-1"},
                                     {"interior", "#12"}, {"resolution", "many"}, {"nonsense", "1"}})
        QVERIFY2(!setOptionFromText(o, QString::fromLatin1(key), QString::fromLatin1(value)), key);
    QVERIFY(sameOptions(o, before));
    QVERIFY(setOptionFromText(o, QStringLiteral("resolution"), QStringLiteral("100000")));
    QCOMPARE(o.resolution, VoxelizeOptions::MaxResolution);
}

void TestCpuVoxelizer::metadataGivesTheOptionsBack()
{
    // What Voxelizer::run() writes in the grid's metadata reads back as the options it ran with.
    for (const bool solid : {false, true}) {
        VoxelizeOptions o;
        o.resolution = 40;
        o.backend = Backend::Cpu;
        o.fill = solid ? FillMode::Solid : FillMode::Surface;
        o.voxels = solid ? VoxelMode::Conservative : VoxelMode::Thin;
        o.colourMode = ColourMode::Dominant;
        NullInterrupter none;
        Result<VoxelGrid> g = Voxelizer::run(meshgen::sample(), o, none);
        QVERIFY_OK(g);
        VoxelizeOptions base;
        base.resolution = 300;
        const VoxelizeOptions back = optionsFromMetadata(g->metadata(), base);
        QCOMPARE(back.resolution, 40);
        QCOMPARE(toString(back.backend), QStringLiteral("cpu"));
        QCOMPARE(toString(back.fill), toString(o.fill));
        QCOMPARE(toString(back.voxels), toString(o.voxels));
        QCOMPARE(toString(back.colourMode), QStringLiteral("dominant"));
    }
}

QTEST_GUILESS_MAIN(TestCpuVoxelizer)
#include "test_cpuvoxelizer.moc"
