// The GPU voxelizer on real GL (llvmpipe here, no display), voxel by voxel against the CPU.
#include "testutil.h"

#include "voxelize/cpuvoxelizer.h"
#include "gl/glcontext.h"
#include "voxelize/gpuvoxelizer.h"
#include "voxelize/insidetest.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"

#include <QTest>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <random>

using namespace voxsmith;

namespace {

struct Case
{
    QString name;
    TriangleMesh mesh;
};

/// Generated meshes for the cases peers get wrong.
std::vector<Case> generatedCases()
{
    std::vector<Case> c;
    c.push_back({QStringLiteral("cube"), meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0))});
    // A cube whose faces fall on voxel boundaries inside the grid: pad the bounds with two
    // specks so that the grid is [0, 1]^3 and the cube [0.25, 0.75]^3.
    TriangleMesh onBoundaries = meshgen::box(glm::dvec3(0.25), glm::dvec3(0.75));
    meshgen::append(onBoundaries, meshgen::box(glm::dvec3(0.0), glm::dvec3(1e-4)));
    meshgen::append(onBoundaries, meshgen::box(glm::dvec3(1.0 - 1e-4), glm::dvec3(1.0)));
    c.push_back({QStringLiteral("faces on voxel boundaries"), onBoundaries});
    c.push_back({QStringLiteral("non-cubic box 2:1:0.5"), meshgen::box(glm::dvec3(-1.0, 0.0, 0.0), glm::dvec3(1.0, 1.0, 0.5))});
    c.push_back({QStringLiteral("sphere"), meshgen::sphere(1.0, 48, 24)});
    c.push_back({QStringLiteral("torus"), meshgen::torus(1.0, 0.35, 80, 30)});
    TriangleMesh tris;
    auto tri = [&](glm::vec3 a, glm::vec3 b, glm::vec3 cc) {
        for (const glm::vec3 &p : {a, b, cc}) {
            tris.indices().push_back(std::uint32_t(tris.positions().size()));
            tris.positions().push_back(p);
        }
    };
    tri({0, 0, 0}, {1, 0, 0.5f}, {0, 1, 1});                       // a huge triangle spanning the grid
    tri({0.1f, 0.5f, 0.5f}, {0.9f, 0.5f, 0.5f}, {0.9f, 0.5004f, 0.5f}); // a sliver thinner than a voxel
    tri({0.3f, 0.3f, 0.3f}, {0.3004f, 0.3f, 0.3f}, {0.3f, 0.3003f, 0.3002f}); // smaller than a voxel
    tri({0.2f, 0.7f, 0.1f}, {0.6f, 0.7f, 0.1f}, {0.2f, 0.7f, 0.6f});  // axis-aligned
    tri({0.5f, 0.1f, 0.9f}, {0.8f, 0.4f, 0.2f}, {0.65f, 0.25f, 0.55f}); // degenerate: a segment
    c.push_back({QStringLiteral("special triangles"), tris});
    return c;
}

const char *const Models[] = {
    "OBJ/spider.obj", "OBJ/WusonOBJ.obj", "OBJ/concave_polygon.obj", "PLY/Wuson.ply", "PLY/cube_binary.ply",
    "STL/Spider_binary.stl", "STL/sphereWithHole.stl", "OFF/Wuson.off", "glTF2/BoxTextured-glTF/BoxTextured.gltf",
    "glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", "FBX/spider.fbx", "Collada/duck.dae",
    "Collada/teapot_instancenodes.DAE", "3DS/fels.3ds", "AC/Wuson.ac", "X/Testwuson.X", "MS3D/jeep1.ms3d",
};

/// Every point of every triangle must lie in a set voxel: samples (corners, edge midpoints,
/// the centroid and random points) are looked up, with every voxel that contains the point
/// when it sits on a boundary.
int holes(const TriangleMesh &mesh, const VoxelGrid &grid)
{
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    int missing = 0;
    const GridSpec &s = grid.spec();
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        glm::dvec3 v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = s.worldToIndex(glm::dvec3(mesh.positions()[mesh.indices()[3 * t + std::size_t(k)]]));
        std::vector<glm::dvec3> pts{v[0], v[1], v[2], (v[0] + v[1]) * 0.5, (v[1] + v[2]) * 0.5, (v[2] + v[0]) * 0.5, (v[0] + v[1] + v[2]) / 3.0};
        for (int i = 0; i < 3; ++i) {
            double a = u(rng), b = u(rng);
            if (a + b > 1.0)
                a = 1.0 - a, b = 1.0 - b;
            pts.push_back(v[0] + (v[1] - v[0]) * a + (v[2] - v[0]) * b);
        }
        for (const glm::dvec3 &p : pts) {
            bool found = false;
            for (int dx = -1; dx <= 0 && !found; ++dx)
                for (int dy = -1; dy <= 0 && !found; ++dy)
                    for (int dz = -1; dz <= 0 && !found; ++dz) {
                        const glm::ivec3 d(dx, dy, dz);
                        glm::ivec3 q;
                        bool ok = true;
                        for (int k = 0; k < 3; ++k) {
                            const double f = std::floor(p[k]);
                            if (d[k] == -1 && p[k] - f > 1e-3)
                                ok = false; // only a point on a boundary belongs to both sides
                            q[k] = int(f) + d[k];
                            q[k] = std::clamp(q[k], 0, s.dims[k] - 1);
                        }
                        found = ok && grid.isOn(q);
                    }
            missing += !found;
        }
    }
    return missing;
}

} // namespace

class TestGpuVoxelizer : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void initTestCase();
    void cleanupTestCase();
    void conservativeMatchesCpu_data();
    void conservativeMatchesCpu();
    void thinSeparates_data();
    void thinSeparates();
    void thinVoxelsHaveColour();
    void noneReportsMissing();
    void coloursMatchCpu_data();
    void coloursMatchCpu();
    void tiledEqualsDense();
    void solidMatchesCpu();
    void highResolutionStaysSparse();
    void hardwareRaster();
    void cancel();

private:
    void data(bool models, std::initializer_list<int> resolutions);
    std::unique_ptr<HeadlessGLContext> m_context;
    std::unique_ptr<GpuVoxelizer> m_gpu;
    std::vector<Case> m_cases;
    RasterMode m_conservative = RasterMode::Software;
};

void TestGpuVoxelizer::initTestCase()
{
    auto ctx = HeadlessGLContext::create();
    QVERIFY2(ctx, ctx ? "" : qPrintable(ctx.error().message));
    m_context = std::move(ctx).value();
    m_gpu = std::make_unique<GpuVoxelizer>();
    qInfo("GL renderer: %s", qPrintable(m_gpu->capabilities().renderer));
    // VOXSMITH_TEST_RASTER=hardware runs the exactness cases with the GPU's own conservative
    // raster (bench/gpu-check.sh does on NVIDIA); the default is the software raster.
    if (qgetenv("VOXSMITH_TEST_RASTER") == "hardware") {
        QVERIFY2(m_gpu->capabilities().hasHardwareConservativeRaster(),
                 "VOXSMITH_TEST_RASTER=hardware needs GL_NV_conservative_raster, which this GPU lacks");
        m_conservative = RasterMode::Hardware;
    }
    qInfo("conservative raster under test: %s", m_conservative == RasterMode::Hardware ? "hardware" : "software");
    m_cases = generatedCases();
    for (const char *m : Models) {
        auto mesh = MeshImporter::load(test::assimpModel(QString::fromLatin1(m)));
        QVERIFY2(mesh, m);
        m_cases.push_back({QString::fromLatin1(m), std::move(mesh).value()});
    }
}

void TestGpuVoxelizer::cleanupTestCase()
{
    m_gpu.reset(); // frees GL objects while the context is current
    m_context.reset();
}

void TestGpuVoxelizer::data(bool models, std::initializer_list<int> resolutions)
{
    QTest::addColumn<int>("mesh");
    QTest::addColumn<int>("n");
    for (std::size_t i = 0; i < m_cases.size(); ++i) {
        const bool isModel = i >= generatedCases().size();
        if (isModel && !models)
            continue;
        for (int n : resolutions)
            QTest::addRow("%s at %d", qPrintable(m_cases[i].name), n) << int(i) << n;
    }
}

void TestGpuVoxelizer::conservativeMatchesCpu_data() { data(true, {32, 100, 256}); }

void TestGpuVoxelizer::conservativeMatchesCpu()
{
    QFETCH(int, mesh);
    QFETCH(int, n);
    const TriangleMesh &m = m_cases[std::size_t(mesh)].mesh;
    VoxelizeOptions o;
    o.resolution = n;
    o.colour = false;
    o.raster = m_conservative;
    const Result<VoxelGrid> gpu = m_gpu->voxelize(m, o);
    QVERIFY2(gpu, gpu ? "" : qPrintable(gpu.error().message));
    const Result<VoxelGrid> cpu = CpuVoxelizer::voxelize(m, o);
    QVERIFY(cpu);
    QCOMPARE(gpu->spec(), cpu->spec());
    // Ties (within 2e-4 voxel) may go either way; nothing else may differ.
    o.boxGrow = -2e-4;
    const test::VoxelSet strict = test::voxelSet(CpuVoxelizer::voxelize(m, o).value());
    o.boxGrow = 2e-4;
    const test::VoxelSet loose = test::voxelSet(CpuVoxelizer::voxelize(m, o).value());
    const test::VoxelSet g = test::voxelSet(gpu.value()), c = test::voxelSet(cpu.value());
    const auto missing = test::difference(strict, g), extra = test::difference(g, loose);
    QVERIFY2(missing.empty(), qPrintable(QStringLiteral("%1 voxels missing").arg(missing.size())));
    QVERIFY2(extra.empty(), qPrintable(QStringLiteral("%1 voxels extra").arg(extra.size())));
    const std::size_t ties = test::difference(g, c).size() + test::difference(c, g).size();
    if (ties)
        qInfo("%zu of %zu voxels are ties decided differently from the CPU", ties, c.size());
    QCOMPARE(holes(m, gpu.value()), 0);
}

void TestGpuVoxelizer::thinSeparates_data()
{
    QTest::addColumn<int>("shape");
    QTest::addColumn<int>("n");
    for (int n : {32, 100, 256}) {
        QTest::addRow("sphere at %d", n) << 0 << n;
        QTest::addRow("torus at %d", n) << 1 << n;
        QTest::addRow("box at %d", n) << 2 << n;
    }
}

void TestGpuVoxelizer::thinSeparates()
{
    QFETCH(int, shape);
    QFETCH(int, n);
    TriangleMesh mesh = shape == 0 ? meshgen::sphere(1.0, 64, 32)
        : shape == 1            ? meshgen::torus(1.0, 0.35, 96, 32)
                                : meshgen::box(glm::dvec3(-1.0, -0.6, -0.3), glm::dvec3(1.0, 0.6, 0.3));
    const glm::dvec3 inside = shape == 1 ? glm::dvec3(1.0, 0.0, 0.0) : glm::dvec3(0.0);
    VoxelizeOptions o;
    o.grid = test::paddedGrid(mesh, n, 2);
    o.voxels = VoxelMode::Thin;
    o.colour = false;
    const Result<VoxelGrid> thin = m_gpu->voxelize(mesh, o);
    QVERIFY2(thin, thin ? "" : qPrintable(thin.error().message));
    const test::VoxelSet t = test::voxelSet(thin.value());
    QVERIFY(!test::reachableFromOutside(t, o.grid->dims, o.grid->voxelAt(inside)));
    o.voxels = VoxelMode::Conservative;
    o.boxGrow = 2e-4;
    const test::VoxelSet loose = test::voxelSet(CpuVoxelizer::voxelize(mesh, o).value());
    QVERIFY2(test::difference(t, loose).empty(), "thin voxels are touched voxels");
    QVERIFY(t.size() <= loose.size());
}

// Voxels that only the thin passes along a triangle's other axes find got no colour at all
// (black): 80 of the sample's 5,025 at 40. They take the triangle's colour now, as on the CPU.
void TestGpuVoxelizer::thinVoxelsHaveColour()
{
    const TriangleMesh mesh = meshgen::sample();
    for (int n : {40, 96}) {
        VoxelizeOptions o;
        o.resolution = n;
        o.voxels = VoxelMode::Thin;
        const Result<VoxelGrid> gpu = m_gpu->voxelize(mesh, o);
        QVERIFY2(gpu, gpu ? "" : qPrintable(gpu.error().message));
        const Result<VoxelGrid> cpu = CpuVoxelizer::voxelize(mesh, o);
        QVERIFY(cpu);
        std::size_t common = 0, far = 0;
        gpu->forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
            const auto b = cpu->voxel(p);
            if (!b)
                return;
            ++common;
            const glm::vec3 d = glm::abs(glm::vec3(decodeRgba8(a.colour)) - glm::vec3(decodeRgba8(b->colour)));
            far += std::max({d.x, d.y, d.z}) > 0.3f;
        });
        qInfo("thin at %d: %zu voxels in both, %zu of them with colours more than 0.3 apart", n, common, far);
        QVERIFY(common > 1000);
        QVERIFY2(far * 500 < common, qPrintable(QString::number(far)));
    }
}

void TestGpuVoxelizer::noneReportsMissing()
{
    // Plain rasterization loses voxels; how many is what conservative raster buys. It is a
    // measurement, not a pass/fail, except that it never sets a voxel no triangle touches.
    for (const char *m : {"STL/sphereWithHole.stl", "OBJ/spider.obj"}) {
        auto mesh = MeshImporter::load(test::assimpModel(QString::fromLatin1(m)));
        QVERIFY(mesh);
        for (int n : {32, 100, 256}) {
            VoxelizeOptions o;
            o.resolution = n;
            o.colour = false;
            o.raster = RasterMode::None;
            const Result<VoxelGrid> none = m_gpu->voxelize(mesh.value(), o);
            QVERIFY(none);
            o.boxGrow = 2e-4;
            const test::VoxelSet loose = test::voxelSet(CpuVoxelizer::voxelize(mesh.value(), o).value());
            o.boxGrow = 0.0;
            const test::VoxelSet exact = test::voxelSet(CpuVoxelizer::voxelize(mesh.value(), o).value());
            const test::VoxelSet g = test::voxelSet(none.value());
            QVERIFY(test::difference(g, loose).empty());
            const std::size_t missing = test::difference(exact, g).size();
            qInfo("raster none, %s at %d: %zu of %zu voxels missing (%.1f%%)", m, n, missing, exact.size(),
                  100.0 * double(missing) / double(exact.size()));
        }
    }
}

void TestGpuVoxelizer::coloursMatchCpu_data()
{
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("n");
    QTest::addColumn<float>("p99Limit");
    QTest::newRow("textured box 64") << QStringLiteral("glTF2/BoxTextured-glTF/BoxTextured.gltf") << 64 << 0.1f;
    QTest::newRow("textured duck 100") << QStringLiteral("Collada/duck.dae") << 100 << 0.1f;
    QTest::newRow("textured spider 100") << QStringLiteral("OBJ/spider.obj") << 100 << 0.1f;
    QTest::newRow("vertex colours 48") << QStringLiteral("OBJ/cube_with_vertexcolors.obj") << 48 << 0.04f;
    QTest::newRow("sample (vertex colours, two materials) 128") << QString() << 128 << 0.04f;
}

void TestGpuVoxelizer::coloursMatchCpu()
{
    QFETCH(QString, file);
    QFETCH(int, n);
    QFETCH(float, p99Limit);
    TriangleMesh mesh;
    if (file.isEmpty()) {
        mesh = meshgen::sample();
    } else {
        auto loaded = MeshImporter::load(test::assimpModel(file));
        QVERIFY(loaded);
        mesh = std::move(loaded).value();
    }
    VoxelizeOptions o;
    o.resolution = n;
    o.normals = true;
    const Result<VoxelGrid> gpu = m_gpu->voxelize(mesh, o);
    QVERIFY2(gpu, gpu ? "" : qPrintable(gpu.error().message));
    const Result<VoxelGrid> cpu = CpuVoxelizer::voxelize(mesh, o);
    QVERIFY(cpu);
    // The stated tolerance: both backends estimate the same area-weighted mean colour of a
    // voxel's patch of surface from 16 samples each, at different places. In linear RGB the
    // mean difference stays under 0.01; 99% of the voxels agree within 0.04 on smooth colour
    // (materials, vertex colours) and within 0.1 on detailed textures, where 16 samples of a
    // busy patch differ by sampling noise alone.
    std::vector<float> diffs;
    double sum = 0.0, normalDots = 0.0;
    std::size_t common = 0;
    cpu->forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const auto b = gpu->voxel(p);
        if (!b)
            return;
        const glm::vec4 ca = decodeRgba8(a.colour), cb = decodeRgba8(b->colour);
        const glm::vec3 d = glm::abs(glm::vec3(ca) - glm::vec3(cb));
        const float m = std::max({d.x, d.y, d.z});
        diffs.push_back(m);
        sum += (d.x + d.y + d.z) / 3.0;
        normalDots += glm::dot(decodeNormal(a.normal), decodeNormal(b->normal));
        ++common;
    });
    QVERIFY(common > 100);
    std::sort(diffs.begin(), diffs.end());
    const double mean = sum / double(common);
    const float p99 = diffs[std::size_t(double(diffs.size() - 1) * 0.99)];
    qInfo("%zu voxels: mean |diff| %.4f, 99th percentile %.4f, max %.4f, mean normal agreement %.4f", common, mean, p99, diffs.back(),
          normalDots / double(common));
    QVERIFY2(mean < 0.01, qPrintable(QString::number(mean)));
    QVERIFY2(p99 <= p99Limit, qPrintable(QString::number(p99)));
    QVERIFY(normalDots / double(common) > 0.95);
}

void TestGpuVoxelizer::tiledEqualsDense()
{
    for (const Case &c : m_cases) {
        if (c.name != QLatin1String("sphere") && c.name != QLatin1String("Collada/duck.dae") && c.name != QLatin1String("special triangles"))
            continue;
        VoxelizeOptions o;
        o.resolution = 100;
        m_gpu->setBrickSize(0);
        const Result<VoxelGrid> dense = m_gpu->voxelize(c.mesh, o);
        QVERIFY(dense);
        QCOMPARE(m_gpu->lastBrickSize(), 104); // one brick: the dense path
        m_gpu->setBrickSize(24);
        const Result<VoxelGrid> tiled = m_gpu->voxelize(c.mesh, o);
        m_gpu->setBrickSize(0);
        QVERIFY(tiled);
        // The same voxels, but for ties (brick-local coordinates round differently).
        const test::VoxelSet ts = test::voxelSet(tiled.value()), ds = test::voxelSet(dense.value());
        VoxelizeOptions b = o;
        b.colour = false;
        b.boxGrow = -2e-4;
        const test::VoxelSet strict = test::voxelSet(CpuVoxelizer::voxelize(c.mesh, b).value());
        b.boxGrow = 2e-4;
        const test::VoxelSet loose = test::voxelSet(CpuVoxelizer::voxelize(c.mesh, b).value());
        std::size_t differ = 0;
        for (const auto &diff : {test::difference(ds, ts), test::difference(ts, ds)})
            for (const glm::ivec3 &p : diff) {
                ++differ;
                if (strict.count(test::pack(p)) || !loose.count(test::pack(p)))
                    QFAIL(qPrintable(QStringLiteral("%1: (%2 %3 %4) differs and is no tie").arg(c.name).arg(p.x).arg(p.y).arg(p.z)));
            }
        QVERIFY2(differ * 100 <= ds.size(), qPrintable(QStringLiteral("%1: %2 tie voxels differ").arg(c.name).arg(differ)));
        int colourOff = 0;
        dense->forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
            const auto t = tiled->voxel(p);
            // Atomics add in another order and tie fragments may differ: colours agree to one
            // 8-bit step nearly everywhere.
            if (t && (std::abs(int(a.colour.r) - int(t->colour.r)) > 1 || std::abs(int(a.colour.g) - int(t->colour.g)) > 1))
                ++colourOff;
        });
        QVERIFY2(colourOff * 200 <= int(ds.size()), qPrintable(QStringLiteral("%1: %2 colours differ").arg(c.name).arg(colourOff)));
    }
}

// One fill for both backends: the solids differ only where the surfaces do (ties).
void TestGpuVoxelizer::solidMatchesCpu()
{
    int checked = 0;
    for (const Case &c : m_cases) {
        if (c.name != QLatin1String("sphere") && c.name != QLatin1String("torus") && c.name != QLatin1String("STL/sphereWithHole.stl")
            && c.name != QLatin1String("Collada/duck.dae"))
            continue;
        VoxelizeOptions o;
        o.resolution = 80;
        o.colour = false;
        o.raster = m_conservative;
        o.fill = FillMode::Solid;
        VoxelizeStats gs, cs;
        NullInterrupter none;
        const Result<VoxelGrid> gpu = m_gpu->voxelize(c.mesh, o, none, &gs);
        const Result<VoxelGrid> cpu = CpuVoxelizer::voxelize(c.mesh, o, none, &cs);
        QVERIFY2(gpu && cpu, qPrintable(c.name));
        QCOMPARE(gs.fillMethod, cs.fillMethod);
        QCOMPARE(gpu->metadata().value(GridMetadata::Fill), QStringLiteral("solid"));
        QVERIFY(gpu->tileCount() > 0);
        VoxelizeOptions b = o;
        b.fill = FillMode::Surface;
        b.boxGrow = -2e-4;
        const test::VoxelSet strict = test::voxelSet(CpuVoxelizer::voxelize(c.mesh, b).value());
        b.boxGrow = 2e-4;
        const test::VoxelSet loose = test::voxelSet(CpuVoxelizer::voxelize(c.mesh, b).value());
        const test::VoxelSet g = test::voxelSet(gpu.value()), cs2 = test::voxelSet(cpu.value());
        // Next to a hole the winding number passes 1/2 smoothly and the fill decides per
        // tile there, from the surface's empty regions: ties may move that line a little.
        std::vector<glm::dvec3> index(c.mesh.positions().size());
        for (std::size_t i = 0; i < index.size(); ++i)
            index[i] = cpu->spec().worldToIndex(glm::dvec3(c.mesh.positions()[i]));
        InsideTest inside(index, c.mesh.indices());
        inside.buildTree();
        const bool closed = InsideTest::topology(c.mesh.positions(), c.mesh.indices()).windingExact();
        std::size_t nearHole = 0;
        for (const auto &diff : {test::difference(g, cs2), test::difference(cs2, g)})
            for (const glm::ivec3 &p : diff) {
                if (!strict.count(test::pack(p)) && loose.count(test::pack(p)))
                    continue; // a tie
                if (!closed && std::abs(inside.windingNumber(glm::dvec3(p) + 0.5) - 0.5) < 0.25) {
                    ++nearHole;
                    continue;
                }
                QFAIL(qPrintable(QStringLiteral("%1: (%2 %3 %4) differs and is no tie").arg(c.name).arg(p.x).arg(p.y).arg(p.z)));
            }
        QVERIFY2(nearHole * 1000 <= cs2.size(), qPrintable(QStringLiteral("%1: %2 voxels differ next to holes").arg(c.name).arg(nearHole)));
        ++checked;
    }
    QCOMPARE(checked, 4);
}

void TestGpuVoxelizer::highResolutionStaysSparse()
{
    // 2048 along the longest axis: far beyond a dense 3D texture, done in bricks.
    const TriangleMesh mesh = meshgen::sphere(1.0, 64, 32);
    VoxelizeOptions o;
    o.resolution = 2048;
    o.colour = false;
    VoxelizeStats stats;
    NullInterrupter none;
    const Result<VoxelGrid> g = m_gpu->voxelize(mesh, o, none, &stats);
    QVERIFY2(g, g ? "" : qPrintable(g.error().message));
    QVERIFY(stats.passes > 1);
    QVERIFY2(stats.peakGpuBytes < (std::uint64_t(400) << 20), qPrintable(QString::number(stats.peakGpuBytes)));
    // About 4 pi r^2 / h^2 * 1.5 surface voxels: memory follows them, not 2048^3.
    QVERIFY(g->voxelCount() > 10'000'000 && g->voxelCount() < 40'000'000);
    QVERIFY2(double(g->memoryUsage()) / double(g->voxelCount()) < 32.0, qPrintable(QString::number(g->memoryUsage())));
    qInfo("2048: %llu voxels in %d bricks, GPU %.1f MiB, grid %.1f MiB", static_cast<unsigned long long>(g->voxelCount()), stats.passes,
          double(stats.peakGpuBytes) / 1048576.0, double(g->memoryUsage()) / 1048576.0);
}

void TestGpuVoxelizer::hardwareRaster()
{
    const GLCapabilities &caps = m_gpu->capabilities();
    VoxelizeOptions o;
    o.resolution = 100;
    o.colour = false;
    o.raster = RasterMode::Hardware;
    const TriangleMesh &mesh = m_cases[3].mesh; // the sphere
    const Result<VoxelGrid> hw = m_gpu->voxelize(mesh, o);
    if (!caps.hasHardwareConservativeRaster()) {
        // llvmpipe: the documented refusal, naming what is missing.
        QVERIFY(!hw);
        QCOMPARE(hw.error().kind, Error::Kind::Unsupported);
        QVERIFY2(hw.error().message.contains(QLatin1String("GL_NV_conservative_raster")), qPrintable(hw.error().message));
        QVERIFY(!m_gpu->resolveRaster(RasterMode::Hardware));
        QVERIFY(m_gpu->resolveRaster(RasterMode::Best).value() == RasterMode::Software);
        return;
    }
    // A GPU with conservative raster: the same exactness as software raster.
    QVERIFY2(hw, hw ? "" : qPrintable(hw.error().message));
    QVERIFY(m_gpu->resolveRaster(RasterMode::Best).value() == RasterMode::Hardware);
    o.boxGrow = -2e-4;
    const test::VoxelSet strict = test::voxelSet(CpuVoxelizer::voxelize(mesh, o).value());
    o.boxGrow = 2e-4;
    const test::VoxelSet loose = test::voxelSet(CpuVoxelizer::voxelize(mesh, o).value());
    const test::VoxelSet g = test::voxelSet(hw.value());
    QVERIFY(test::difference(strict, g).empty());
    QVERIFY(test::difference(g, loose).empty());
}

void TestGpuVoxelizer::cancel()
{
    FlagInterrupter stop;
    stop.cancel();
    VoxelizeOptions o;
    o.resolution = 256;
    const Result<VoxelGrid> g = m_gpu->voxelize(m_cases[4].mesh, o, stop);
    QVERIFY(!g);
    QCOMPARE(g.error().kind, Error::Kind::Cancelled);
    // The voxelizer is usable afterwards, and gives the full result.
    const Result<VoxelGrid> again = m_gpu->voxelize(m_cases[4].mesh, o);
    QVERIFY(again);
    o.colour = false;
    QCOMPARE(test::voxelSet(again.value()), test::voxelSet(m_gpu->voxelize(m_cases[4].mesh, o).value()));
}

QTEST_GUILESS_MAIN(TestGpuVoxelizer)
#include "test_gpuvoxelizer.moc"
