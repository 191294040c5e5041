// The solid fill: inside tests, regions, tiles, on closed, open, flipped and soup meshes.
#include "testutil.h"

#include "mesh/meshgen.h"
#include "voxelize/cpuvoxelizer.h"
#include "voxelize/insidetest.h"
#include "voxelize/solidfill.h"
#include "voxelize/voxelizer.h"

#include <QTest>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>

using namespace voxsmith;
using namespace voxsmith::test;

namespace {

constexpr double Pi = std::numbers::pi;

TriangleMesh translated(TriangleMesh m, const glm::dvec3 &by)
{
    for (auto &p : m.positions())
        p += glm::vec3(by);
    return m;
}

TriangleMesh flipped(TriangleMesh m)
{
    for (std::size_t t = 0; t + 2 < m.indices().size(); t += 3)
        std::swap(m.indices()[t + 1], m.indices()[t + 2]);
    return m;
}

/// Removes the triangles whose centroid @p drop selects.
TriangleMesh without(const TriangleMesh &m, const std::function<bool(const glm::dvec3 &)> &drop)
{
    TriangleMesh out;
    out.positions() = m.positions();
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const glm::dvec3 c = (glm::dvec3(m.positions()[m.indices()[3 * t]]) + glm::dvec3(m.positions()[m.indices()[3 * t + 1]])
                              + glm::dvec3(m.positions()[m.indices()[3 * t + 2]])) / 3.0;
        if (!drop(c))
            out.indices().insert(out.indices().end(), {m.indices()[3 * t], m.indices()[3 * t + 1], m.indices()[3 * t + 2]});
    }
    return out;
}

struct Solid
{
    VoxelGrid surface, solid;
    QString method;
};

Solid voxelizeBoth(const TriangleMesh &mesh, const GridSpec &spec, InsideMethod inside = InsideMethod::Auto)
{
    VoxelizeOptions o;
    o.grid = spec;
    o.colour = false;
    Result<VoxelGrid> surface = CpuVoxelizer::voxelize(mesh, o);
    o.fill = FillMode::Solid;
    o.inside = inside;
    VoxelizeStats stats;
    NullInterrupter none;
    Result<VoxelGrid> solid = CpuVoxelizer::voxelize(mesh, o, none, &stats);
    if (!surface || !solid)
        qFatal("voxelizing failed: %s", qPrintable(!surface ? surface.error().message : solid.error().message));
    return {std::move(surface).value(), std::move(solid).value(), stats.fillMethod};
}

/// Checks @p s against a shape given by its signed distance (mesh units, negative inside):
/// every surface voxel is kept, every voxel whose centre is more than @p margin voxels inside
/// is on and every one more than @p margin outside is off unless on the surface, except where
/// @p unsure says the answer is a matter of degree (next to a hole). Returns the number of
/// solid voxels whose centre is inside the shape, or 0 on a mismatch.
std::uint64_t checkAgainstShape(const Solid &s, const std::function<double(const glm::dvec3 &)> &sd, double margin,
                                const std::function<bool(const glm::dvec3 &)> &unsure = {})
{
    const GridSpec &spec = s.solid.spec();
    const VoxelSet solid = voxelSet(s.solid), surface = voxelSet(s.surface);
    for (std::uint64_t k : surface)
        if (!solid.count(k)) {
            const glm::ivec3 v = unpack(k);
            qWarning("surface voxel %d %d %d is missing from the solid", v.x, v.y, v.z);
            return 0;
        }
    std::uint64_t inside = 0, wrongIn = 0, wrongOut = 0;
    glm::ivec3 firstWrong(-1);
    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x) {
                const glm::ivec3 v(x, y, z);
                const glm::dvec3 c = spec.indexToWorld(v);
                const double d = sd(c) / spec.voxelSize;
                const bool on = solid.count(pack(v)) > 0;
                inside += on && d < 0.0;
                if (unsure && unsure(c))
                    continue;
                if (d < -margin && !on)
                    ++wrongOut, firstWrong = v;
                if (d > margin && on && !surface.count(pack(v)))
                    ++wrongIn, firstWrong = v;
            }
    if (wrongIn || wrongOut) {
        qWarning("%llu voxels inside left empty, %llu outside filled; for example %d %d %d", (unsigned long long)wrongOut,
                 (unsigned long long)wrongIn, firstWrong.x, firstWrong.y, firstWrong.z);
        return 0;
    }
    return inside;
}

/// How many voxel centres of @p spec the shape holds.
std::uint64_t centresInside(const GridSpec &spec, const std::function<double(const glm::dvec3 &)> &sd)
{
    std::uint64_t n = 0;
    for (int z = 0; z < spec.dims.z; ++z)
        for (int y = 0; y < spec.dims.y; ++y)
            for (int x = 0; x < spec.dims.x; ++x)
                n += sd(spec.indexToWorld({x, y, z})) < 0.0;
    return n;
}

double sphereSd(const glm::dvec3 &p, const glm::dvec3 &c, double r) { return glm::length(p - c) - r; }

} // namespace

class TestSolidFill : public QObject
{
    Q_OBJECT

private Q_SLOTS:
    void topology()
    {
        const TriangleMesh box = meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0));
        MeshTopology t = InsideTest::topology(box.positions(), box.indices());
        QCOMPARE(t.edges, std::uint64_t(18));
        QVERIFY(t.windingExact());
        const TriangleMesh open = without(box, [](const glm::dvec3 &c) { return c.z > 0.99; });
        t = InsideTest::topology(open.positions(), open.indices());
        QCOMPARE(t.openEdges, std::uint64_t(4));
        QVERIFY(!t.parityExact());
        TriangleMesh half = box;
        std::swap(half.indices()[1], half.indices()[2]); // one triangle flipped
        t = InsideTest::topology(half.positions(), half.indices());
        QCOMPARE(t.openEdges, std::uint64_t(0));
        QCOMPARE(t.misorientedEdges, std::uint64_t(3));
        QVERIFY(t.parityExact() && !t.windingExact());
        // The sphere's poles are many vertices at one point: welded, it is closed.
        const TriangleMesh sphere = meshgen::sphere(1.0, 24, 12);
        QVERIFY(InsideTest::topology(sphere.positions(), sphere.indices()).windingExact());
    }

    void windingNumberAndParity()
    {
        TriangleMesh two = meshgen::sphere(1.0, 48, 24);
        meshgen::append(two, translated(meshgen::sphere(1.0, 48, 24), glm::dvec3(1.0, 0.0, 0.0)));
        std::vector<glm::dvec3> p(two.positions().begin(), two.positions().end());
        InsideTest test(p, two.indices());
        // Without the tree every triangle counts exactly: integers.
        QVERIFY(std::abs(test.windingNumber(glm::dvec3(0.5, 0, 0)) - 2.0) < 1e-9);
        QVERIFY(std::abs(test.windingNumber(glm::dvec3(1.9, 0.1, 0.1)) - 1.0) < 1e-9);
        QVERIFY(!test.parityInside(glm::dvec3(0.5, 0, 0)) && test.parityInside(glm::dvec3(-0.5, 0, 0)));
        test.buildTree();
        // Far nodes count as dipoles: a few hundredths off at most, far from the 1/2 that decides.
        QVERIFY(std::abs(test.windingNumber(glm::dvec3(-0.5, 0, 0)) - 1.0) < 0.02);
        QVERIFY(std::abs(test.windingNumber(glm::dvec3(0.5, 0, 0)) - 2.0) < 0.02);
        QVERIFY(std::abs(test.windingNumber(glm::dvec3(3.0, 2.0, 1.0))) < 0.02);
        QVERIFY(std::abs(test.windingNumber(glm::dvec3(1.9, 0.1, 0.1)) - 1.0) < 0.02);
        QVERIFY(test.parityInside(glm::dvec3(-0.5, 0, 0)));
        QVERIFY(!test.parityInside(glm::dvec3(0.5, 0, 0))); // parity empties the overlap
        QVERIFY(!test.parityInside(glm::dvec3(3.0, 2.0, 1.0)));
        // Flipped faces: the winding number turns negative, parity does not care.
        TriangleMesh f = flipped(meshgen::sphere(1.0, 48, 24));
        std::vector<glm::dvec3> q(f.positions().begin(), f.positions().end());
        InsideTest flippedTest(q, f.indices());
        flippedTest.buildTree();
        QVERIFY(std::abs(flippedTest.windingNumber(glm::dvec3(0.1, 0.2, 0.0)) + 1.0) < 0.02);
        QVERIFY(flippedTest.parityInside(glm::dvec3(0.1, 0.2, 0.0)));
    }

    void closedShapes_data()
    {
        QTest::addColumn<QString>("shape");
        QTest::addColumn<int>("resolution");
        QTest::addColumn<double>("offset");
        for (const char *shape : {"cube", "sphere", "torus"})
            for (int n : {24, 57, 96})
                for (double offset : {0.0, 0.37})
                    QTest::addRow("%s-%d-%.2f", shape, n, offset) << QString::fromLatin1(shape) << n << offset;
    }

    void closedShapes()
    {
        QFETCH(QString, shape);
        QFETCH(int, resolution);
        QFETCH(double, offset);
        TriangleMesh mesh;
        std::function<double(const glm::dvec3 &)> sd;
        double volume = 0.0;
        const glm::dvec3 c(0.1 + offset, -0.2 * offset, 0.05);
        if (shape == QLatin1String("cube")) {
            const glm::dvec3 lo = c - glm::dvec3(1.0, 0.8, 0.6), hi = c + glm::dvec3(1.0, 0.8, 0.6);
            mesh = meshgen::box(lo, hi);
            sd = [=](const glm::dvec3 &p) {
                const glm::dvec3 q = glm::abs(p - c) - (hi - lo) * 0.5;
                return glm::length(glm::max(q, 0.0)) + std::min(std::max({q.x, q.y, q.z}), 0.0);
            };
            volume = 2.0 * 1.6 * 1.2;
        } else if (shape == QLatin1String("sphere")) {
            mesh = translated(meshgen::sphere(1.0, 192, 96), c);
            sd = [=](const glm::dvec3 &p) { return sphereSd(p, c, 1.0); };
            volume = 4.0 / 3.0 * Pi;
        } else {
            mesh = translated(meshgen::torus(1.0, 0.35, 192, 64), c);
            sd = [=](const glm::dvec3 &p) {
                const glm::dvec3 q = p - c;
                return glm::length(glm::dvec2(std::hypot(q.x, q.y) - 1.0, q.z)) - 0.35;
            };
            volume = 2.0 * Pi * Pi * 1.0 * 0.35 * 0.35;
        }
        const Solid s = voxelizeBoth(mesh, paddedGrid(mesh, resolution, 2));
        QVERIFY2(s.method.startsWith(QLatin1String("winding number per region")), qPrintable(s.method));
        const std::uint64_t inside = checkAgainstShape(s, sd, 0.75);
        QVERIFY(inside > 0);
        // The filled voxels are the centres inside (to the tessellation's few hundredths of a
        // voxel), and at 96 the volume too: coarser grids of a box cut its sides mid-voxel.
        const std::uint64_t centres = centresInside(s.solid.spec(), sd);
        QVERIFY2(std::abs(double(inside) - double(centres)) < 0.01 * double(centres),
                 qPrintable(QStringLiteral("%1 voxels inside, %2 centres inside").arg(inside).arg(centres)));
        const double expected = volume / std::pow(s.solid.spec().voxelSize, 3.0);
        if (resolution >= 96)
            QVERIFY2(std::abs(double(inside) - expected) < 0.01 * expected,
                     qPrintable(QStringLiteral("%1 voxels inside, volume %2 voxels").arg(inside).arg(expected)));
    }

    void methodsAgreeOnClosedMeshes()
    {
        const TriangleMesh mesh = meshgen::torus(1.0, 0.4, 96, 32);
        const GridSpec spec = paddedGrid(mesh, 64, 1);
        const VoxelSet winding = voxelSet(voxelizeBoth(mesh, spec, InsideMethod::Winding).solid);
        QVERIFY(winding == voxelSet(voxelizeBoth(mesh, spec, InsideMethod::Parity).solid));
        QVERIFY(winding == voxelSet(voxelizeBoth(mesh, spec, InsideMethod::Flood).solid));
        QVERIFY(winding == voxelSet(voxelizeBoth(mesh, spec, InsideMethod::Auto).solid));
    }

    void hollowBallKeepsItsCavity()
    {
        TriangleMesh ball = meshgen::sphere(1.0, 128, 64);
        meshgen::append(ball, flipped(meshgen::sphere(0.6, 96, 48)));
        const Solid s = voxelizeBoth(ball, paddedGrid(ball, 64, 2));
        const std::uint64_t inside = checkAgainstShape(s, [](const glm::dvec3 &p) {
            const double r = glm::length(p);
            return std::max(r - 1.0, 0.6 - r);
        }, 0.75);
        QVERIFY(inside > 0);
        const double expected = 4.0 / 3.0 * Pi * (1.0 - 0.216) / std::pow(s.solid.spec().voxelSize, 3.0);
        QVERIFY(std::abs(double(inside) - expected) / expected < 0.015);
        QVERIFY(!s.solid.isOn(s.solid.spec().voxelAt(glm::dvec3(0.0))));
        // Flood from outside cannot know: it fills the cavity.
        const Solid flood = voxelizeBoth(ball, paddedGrid(ball, 64, 2), InsideMethod::Flood);
        QVERIFY(flood.solid.isOn(flood.solid.spec().voxelAt(glm::dvec3(0.0))));
    }

    void overlappingSpheresAreFilled()
    {
        TriangleMesh two = meshgen::sphere(1.0, 128, 64);
        meshgen::append(two, translated(meshgen::sphere(1.0, 128, 64), glm::dvec3(1.0, 0.0, 0.0)));
        const Solid s = voxelizeBoth(two, paddedGrid(two, 64, 2));
        QVERIFY2(s.method.contains(QLatin1String("winding")), qPrintable(s.method));
        QVERIFY(checkAgainstShape(s, [](const glm::dvec3 &p) {
            return std::min(sphereSd(p, glm::dvec3(0.0), 1.0), sphereSd(p, glm::dvec3(1.0, 0.0, 0.0), 1.0));
        }, 0.75) > 0);
        QVERIFY(s.solid.isOn(s.solid.spec().voxelAt(glm::dvec3(0.5, 0.0, 0.0))));
        // Parity, asked for, empties the overlap: the reason auto does not pick it here.
        const Solid p = voxelizeBoth(two, paddedGrid(two, 64, 2), InsideMethod::Parity);
        QVERIFY(!p.solid.isOn(p.solid.spec().voxelAt(glm::dvec3(0.5, 0.0, 0.0))));
    }

    void flippedFacesUseParity()
    {
        const TriangleMesh sphere = meshgen::sphere(1.0, 96, 48);
        TriangleMesh half = sphere;
        for (std::size_t t = 0; t < half.triangleCount(); t += 2)
            std::swap(half.indices()[3 * t + 1], half.indices()[3 * t + 2]);
        const GridSpec spec = paddedGrid(sphere, 48, 2);
        const Solid s = voxelizeBoth(half, spec);
        QVERIFY2(s.method.startsWith(QLatin1String("ray parity")), qPrintable(s.method));
        QVERIFY(voxelSet(s.solid) == voxelSet(voxelizeBoth(sphere, spec).solid));
    }

    void cubeWithAMissingFace()
    {
        const TriangleMesh box = meshgen::box(glm::dvec3(-1.0), glm::dvec3(1.0));
        const TriangleMesh open = without(box, [](const glm::dvec3 &c) { return c.z > 0.99; });
        for (int n : {32, 61}) {
            const Solid s = voxelizeBoth(open, paddedGrid(box, n, 3));
            QVERIFY2(s.method.contains(QLatin1String("open edges")) && s.method.contains(QLatin1String("per tile")), qPrintable(s.method));
            // The open side is where the answer is a matter of degree: look a few voxels in.
            const double vs = s.solid.spec().voxelSize;
            const auto sd = [](const glm::dvec3 &p) {
                const glm::dvec3 q = glm::abs(p) - 1.0;
                return glm::length(glm::max(q, 0.0)) + std::min(std::max({q.x, q.y, q.z}), 0.0);
            };
            const std::uint64_t inside = checkAgainstShape(s, sd, 0.75, [&](const glm::dvec3 &p) { return std::abs(p.z - 1.0) < 3.0 * vs; });
            QVERIFY(inside > 0);
            const double expected = 8.0 / std::pow(vs, 3.0);
            QVERIFY2(std::abs(double(inside) - expected) / expected < 0.03, qPrintable(QString::number(double(inside) / expected)));
            // Flood leaks through the hole and leaves the cube hollow.
            const Solid flood = voxelizeBoth(open, paddedGrid(box, n, 3), InsideMethod::Flood);
            QCOMPARE(flood.solid.voxelCount(), flood.surface.voxelCount());
        }
    }

    void sphereWithAHole()
    {
        const TriangleMesh sphere = meshgen::sphere(1.0, 128, 64);
        // A cap 0.35 wide: about 8 voxels across at 48.
        const TriangleMesh holed = without(sphere, [](const glm::dvec3 &c) { return c.z > 0.0 && std::hypot(c.x, c.y) < 0.175; });
        const Solid s = voxelizeBoth(holed, paddedGrid(sphere, 48, 3));
        QVERIFY2(s.method.contains(QLatin1String("open edges")), qPrintable(s.method));
        const double vs = s.solid.spec().voxelSize;
        const std::uint64_t inside = checkAgainstShape(s, [](const glm::dvec3 &p) { return sphereSd(p, glm::dvec3(0.0), 1.0); }, 0.75,
                                                       [&](const glm::dvec3 &p) { return p.z > 0.8 && std::hypot(p.x, p.y) < 0.175 + 3.0 * vs; });
        QVERIFY(inside > 0);
        const double expected = 4.0 / 3.0 * Pi / std::pow(vs, 3.0);
        QVERIFY(std::abs(double(inside) - expected) / expected < 0.02);
    }

    void insideCellsAreTheCentresInside()
    {
        // What signs a level set: the cells whose own centres are inside, surface voxels
        // included (some of their centres are in, some out), not the solid fill's voxels.
        const TriangleMesh sphere = meshgen::sphere(1.0, 128, 64);
        const TriangleMesh holed = without(sphere, [](const glm::dvec3 &c) { return c.z > 0.0 && std::hypot(c.x, c.y) < 0.175; });
        const GridSpec spec = paddedGrid(sphere, 48, 3);
        VoxelizeOptions o;
        o.grid = spec;
        o.colour = false;
        Result<VoxelGrid> surface = CpuVoxelizer::voxelize(holed, o);
        QVERIFY_OK(surface);
        const VoxelSet shell = voxelSet(surface.value());
        NullInterrupter none;
        const Result<InsideCells> inside = SolidFill::insideCells(surface.value(), holed, InsideMethod::Auto, none);
        QVERIFY_OK(inside);
        QVERIFY2(inside->report.summary().contains(QLatin1String("open edges")), qPrintable(inside->report.summary()));
        QVERIFY(inside->report.interiorVoxels > 0);
        std::vector<glm::dvec3> p(holed.positions().size());
        for (std::size_t i = 0; i < p.size(); ++i)
            p[i] = spec.worldToIndex(glm::dvec3(holed.positions()[i]));
        InsideTest test(p, holed.indices());
        test.buildTree();
        std::uint64_t wrong = 0, surfaceIn = 0, surfaceOut = 0;
        for (int z = 0; z < spec.dims.z; ++z)
            for (int y = 0; y < spec.dims.y; ++y)
                for (int x = 0; x < spec.dims.x; ++x) {
                    const glm::ivec3 v(x, y, z);
                    const bool in = inside->cells.contains(v);
                    const glm::dvec3 c = spec.indexToWorld(v);
                    if (shell.count(pack(v))) {
                        // The quick winding test gives the full sum's answer.
                        const double w = test.windingNumber(glm::dvec3(v) + 0.5);
                        wrong += in != (w > 0.5);
                        wrong += test.windingInside(glm::dvec3(v) + 0.5) != (w > 0.5);
                        (in ? surfaceIn : surfaceOut)++;
                        continue;
                    }
                    if (c.z > 0.8 && std::hypot(c.x, c.y) < 0.175 + 3.0 * spec.voxelSize)
                        continue; // next to the hole, a matter of degree
                    wrong += in != (sphereSd(c, glm::dvec3(0.0), 1.0) < 0.0);
                }
        QCOMPARE(wrong, std::uint64_t(0));
        QVERIFY(surfaceIn > 100 && surfaceOut > 100);
        const double expected = double(centresInside(spec, [](const glm::dvec3 &c) { return sphereSd(c, glm::dvec3(0.0), 1.0); }));
        QVERIFY2(std::abs(double(inside->cells.count()) - expected) / expected < 0.01, qPrintable(QString::number(double(inside->cells.count()) / expected)));
    }

    void triangleSoup()
    {
        // The torus as a soup: no shared vertices, triangles shuffled, some twice, each shrunk
        // towards its centroid by a thousandth of a voxel (gaps the conservative shell closes).
        const TriangleMesh torus = meshgen::torus(1.0, 0.4, 96, 32);
        const GridSpec spec = paddedGrid(torus, 48, 2);
        const double shrink = 1e-3 * spec.voxelSize;
        std::vector<std::size_t> order(torus.triangleCount());
        for (std::size_t i = 0; i < order.size(); ++i)
            order[i] = i;
        std::mt19937 rng(7);
        std::shuffle(order.begin(), order.end(), rng);
        TriangleMesh soup;
        for (std::size_t k = 0; k < order.size(); ++k) {
            const std::size_t t = order[k];
            glm::dvec3 v[3];
            for (int i = 0; i < 3; ++i)
                v[i] = glm::dvec3(torus.positions()[torus.indices()[3 * t + std::size_t(i)]]);
            const glm::dvec3 c = (v[0] + v[1] + v[2]) / 3.0;
            for (int copy = 0; copy < (k % 17 == 0 ? 2 : 1); ++copy)
                for (int i = 0; i < 3; ++i) {
                    const glm::dvec3 d = v[i] - c;
                    soup.indices().push_back(std::uint32_t(soup.positions().size()));
                    soup.positions().emplace_back(c + d * (1.0 - shrink / std::max(glm::length(d), 1e-12)));
                }
        }
        const Solid s = voxelizeBoth(soup, spec);
        QVERIFY2(s.method.contains(QLatin1String("open edges")), qPrintable(s.method));
        const Solid clean = voxelizeBoth(torus, spec);
        const VoxelSet a = voxelSet(s.solid), b = voxelSet(clean.solid);
        const std::size_t differ = difference(a, b).size() + difference(b, a).size();
        QVERIFY2(double(differ) < 0.002 * double(b.size()), qPrintable(QStringLiteral("%1 of %2 voxels differ").arg(differ).arg(b.size())));
    }

    void tilesStoreTheInterior()
    {
        const TriangleMesh torus = meshgen::torus(1.0, 0.4, 192, 64);
        VoxelizeOptions o;
        o.resolution = 256;
        o.fill = FillMode::Solid;
        o.fillColour = Rgba8{10, 200, 30, 255};
        Result<VoxelGrid> g = CpuVoxelizer::voxelize(torus, o);
        QVERIFY(g);
        QVERIFY(g->tileCount() > 1000);
        // Sparse: the tiles cost about 200 bytes each, not 12 a voxel.
        const double tileVoxels = double(g->tileCount()) * 512.0;
        QVERIFY(double(g->memoryUsage()) < 14.0 * (double(g->voxelCount()) - tileVoxels) + 250.0 * double(g->tileCount()));
        // Interior voxels take the fill colour, no normal, no samples.
        const std::optional<VoxelAttributes> centre = g->voxel(g->spec().voxelAt(glm::dvec3(1.0, 0.0, 0.0)));
        QVERIFY(centre);
        QCOMPARE(centre->colour, (Rgba8{10, 200, 30, 255}));
        QCOMPARE(centre->samples, 0u);
        QCOMPARE(centre->normal, VoxelAttributes::NoNormal);
        // Every tile is 512 voxels of one value; expanding them changes no voxel.
        VoxelGrid expanded(g->spec());
        for (const auto &b : g->blocks()) {
            auto copy = std::make_unique<VoxelBlock>(*b);
            copy->split();
            QVERIFY(!copy->isTile());
            expanded.insertBlock(std::move(copy));
        }
        QCOMPARE(expanded.voxelCount(), g->voxelCount());
        QCOMPARE(expanded.tileCount(), std::size_t(0));
        QVERIFY(voxelSet(expanded) == voxelSet(g.value()));
    }

    void defaultColourIsTheSurfaceMean()
    {
        TriangleMesh box = meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0));
        box.colours().assign(box.positions().size(), glm::vec4(0.2f, 0.4f, 0.8f, 1.0f));
        VoxelizeOptions o;
        o.resolution = 32;
        o.fill = FillMode::Solid;
        Result<VoxelGrid> g = CpuVoxelizer::voxelize(box, o);
        QVERIFY(g);
        const std::optional<VoxelAttributes> surface = g->voxel({0, 0, 0}), centre = g->voxel({16, 16, 16});
        QVERIFY(surface && centre);
        QCOMPARE(centre->colour, surface->colour);
    }

    void thinVoxelsBecomeConservative()
    {
        const TriangleMesh sphere = meshgen::sphere(1.0, 64, 32);
        VoxelizeOptions o;
        o.resolution = 40;
        o.fill = FillMode::Solid;
        o.voxels = VoxelMode::Thin;
        Result<VoxelGrid> thin = CpuVoxelizer::voxelize(sphere, o);
        o.voxels = VoxelMode::Conservative;
        Result<VoxelGrid> conservative = CpuVoxelizer::voxelize(sphere, o);
        QVERIFY(thin && conservative);
        QVERIFY(voxelSet(thin.value()) == voxelSet(conservative.value()));
        QCOMPARE(thin->metadata().value(GridMetadata::Voxels), QStringLiteral("conservative"));
    }

    void voxelSize()
    {
        const TriangleMesh box = meshgen::box(glm::dvec3(0.0), glm::dvec3(2.0, 1.0, 0.5));
        VoxelizeOptions o;
        o.voxelSize = 0.1;
        Result<VoxelGrid> g = CpuVoxelizer::voxelize(box, o);
        QVERIFY(g);
        QCOMPARE(g->spec().voxelSize, 0.1);
        QCOMPARE(g->spec().dims, glm::ivec3(20, 10, 5));
        o.voxelSize = 1e-4;
        Result<VoxelGrid> tooFine = CpuVoxelizer::voxelize(box, o);
        QVERIFY(!tooFine);
        QVERIFY2(tooFine.error().message.contains(QLatin1String("at most 4096")), qPrintable(tooFine.error().message));
    }

    void cancelledFillLeavesTheGridAlone()
    {
        const TriangleMesh torus = meshgen::torus(1.0, 0.4, 96, 32);
        VoxelizeOptions o;
        o.resolution = 64;
        Result<VoxelGrid> surface = CpuVoxelizer::voxelize(torus, o);
        QVERIFY(surface);
        VoxelGrid g = surface.value();
        FlagInterrupter stop;
        stop.cancel();
        Result<FillReport> r = SolidFill::fill(g, torus, InsideMethod::Auto, std::nullopt, stop);
        QVERIFY(!r);
        QCOMPARE(r.error().kind, Error::Kind::Cancelled);
        QVERIFY(voxelSet(g) == voxelSet(surface.value()));
    }
};

QTEST_GUILESS_MAIN(TestSolidFill)
#include "test_solidfill.moc"
