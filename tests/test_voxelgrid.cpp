// The sparse grid model, its transform and its encodings.
#include "testutil.h"

#include "grid/colour.h"
#include "grid/gridspec.h"
#include "processmemory.h"
#include "grid/voxelgrid.h"
#include "interrupter.h"

#include <QFile>
#include <sys/resource.h>
#include <sys/wait.h>
#include <csignal>
#include <unistd.h>
#include <QTest>

#include <map>
#include <random>

#include <bit>
#include <cmath>

#include <glm/geometric.hpp>

#include <random>

using namespace voxsmith;

class TestVoxelGrid : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void fitKeepsAspect_data();
    void fitKeepsAspect();
    void indexToWorldIsVoxelCentre();
    void setClearAndCount();
    void accessorMatchesGrid();
    void blockOrderFollowsOpenVdb();
    void insertBlockReplaces();
    void adoptBlocksEqualsInsertingEach();
    void copyIsDeep();
    void tilesSplitOnEdit();
    void sharedVoxelsBehaveAsVoxels();
    void activeBounds();
    void memoryFollowsOccupiedVoxels();
    void normalEncoding();
    void srgbRoundTrip();
    void srgbTableMatchesPow();
    void heapGetsLargePages();
    void memoryReserveLetsUnwindingAllocate();
};

void TestVoxelGrid::tilesSplitOnEdit()
{
    GridSpec spec;
    spec.dims = glm::ivec3(32);
    VoxelGrid grid(spec);
    const VoxelAttributes fill{Rgba8{1, 2, 3, 255}, VoxelAttributes::NoNormal, 0};
    auto tile = std::make_unique<VoxelBlock>(glm::ivec3(8, 0, 16));
    tile->fillTile(fill);
    grid.insertBlock(std::move(tile));
    QCOMPARE(grid.voxelCount(), std::uint64_t(512));
    QCOMPARE(grid.tileCount(), std::size_t(1));
    QVERIFY(grid.memoryUsage() < 512 * sizeof(VoxelAttributes));
    // Reading (grid and accessor) does not split it.
    QCOMPARE(grid.voxel({15, 7, 23}), std::optional<VoxelAttributes>(fill));
    VoxelGrid::Accessor acc = grid.accessor();
    QVERIFY(acc.find({8, 0, 16}) && *acc.find({8, 0, 16}) == fill);
    std::uint64_t n = 0;
    grid.forEachVoxel([&](const glm::ivec3 &, const VoxelAttributes &a) { n += a == fill; });
    QCOMPARE(n, std::uint64_t(512));
    QCOMPARE(grid.tileCount(), std::size_t(1));
    // Setting the same value changes nothing; another value or a cleared voxel splits it.
    QVERIFY(!acc.setVoxel({9, 1, 17}, fill));
    QCOMPARE(grid.tileCount(), std::size_t(1));
    const VoxelAttributes paint{Rgba8{9, 9, 9, 255}, VoxelAttributes::NoNormal, 0};
    QVERIFY(!acc.setVoxel({9, 1, 17}, paint));
    QCOMPARE(grid.tileCount(), std::size_t(0));
    QCOMPARE(grid.voxel({9, 1, 17}), std::optional<VoxelAttributes>(paint));
    QCOMPARE(grid.voxel({10, 1, 17}), std::optional<VoxelAttributes>(fill));
    QVERIFY(grid.clearVoxel({10, 1, 17}));
    QCOMPARE(grid.voxelCount(), std::uint64_t(511));
    QVERIFY(!grid.isOn({10, 1, 17}));
    // Put back, the block is 512 equal voxels again and collapses.
    QVERIFY(grid.setVoxel({10, 1, 17}, fill));
    QVERIFY(grid.setVoxel({9, 1, 17}, fill) == false);
    auto copy = std::make_unique<VoxelBlock>(*grid.findBlock({8, 0, 16}));
    QVERIFY(copy->collapse());
    QVERIFY(copy->isTile());
    QCOMPARE(copy->count(), 512);
}

void TestVoxelGrid::sharedVoxelsBehaveAsVoxels()
{
    // Random edits on a block whose voxels partly share one value, against a plain map.
    std::mt19937 rng(11);
    const VoxelAttributes fill{Rgba8{7, 7, 7, 255}, VoxelAttributes::NoNormal, 0};
    for (int round = 0; round < 40; ++round) {
        VoxelBlock block(glm::ivec3(0));
        std::map<int, VoxelAttributes> ref;
        std::uniform_int_distribution<int> offset(0, VoxelBlock::Size - 1), op(0, 9), colour(0, 3);
        for (int step = 0; step < 600; ++step) {
            const int o = offset(rng);
            const VoxelAttributes a = colour(rng) == 0 ? fill : VoxelAttributes{Rgba8{std::uint8_t(colour(rng)), 1, 2, 255}, 5, 1};
            switch (op(rng)) {
            case 0: case 1: case 2: case 3:
                QCOMPARE(block.set(o, a), !ref.count(o));
                ref[o] = a;
                break;
            case 4: case 5:
                QCOMPARE(block.clear(o), ref.erase(o) == 1);
                break;
            case 6: {
                VoxelBlock::Mask m{};
                for (int k = 0; k < 40; ++k) {
                    const int v = offset(rng);
                    m[std::size_t(v >> 6)] |= std::uint64_t(1) << (v & 63);
                }
                int added = 0;
                for (int v = 0; v < VoxelBlock::Size; ++v)
                    if ((m[std::size_t(v >> 6)] >> (v & 63)) & 1u)
                        added += ref.emplace(v, fill).second;
                QCOMPARE(block.fillShared(m, fill), added);
                break;
            }
            case 7:
                block.compact(8);
                break;
            case 8:
                if (step % 50 == 0)
                    block.split();
                break;
            default: {
                const VoxelBlock copy = block; // deep: the copy does not follow the original
                QCOMPARE(copy.count(), block.count());
                break;
            }
            }
            QCOMPARE(block.count(), int(ref.size()));
        }
        for (int v = 0; v < VoxelBlock::Size; ++v) {
            const VoxelAttributes *a = block.find(v);
            QCOMPARE(a != nullptr, ref.count(v) == 1);
            if (a)
                QCOMPARE(*a, ref[v]);
        }
        std::vector<std::pair<int, VoxelAttributes>> seen;
        block.forEachOn([&](int v, const VoxelAttributes &a) { seen.emplace_back(v, a); });
        QCOMPARE(seen.size(), ref.size());
        std::size_t i = 0;
        for (const auto &[v, a] : ref) {
            QCOMPARE(seen[i].first, v);
            QCOMPARE(seen[i].second, a);
            ++i;
        }
        QVERIFY(block.sharedCount() <= block.count());
    }
    // A grid of shared voxels costs the surface, not the interior.
    VoxelBlock full(glm::ivec3(0));
    VoxelBlock::Mask all;
    all.fill(~std::uint64_t(0));
    full.set(3, VoxelAttributes{Rgba8{1, 2, 3, 255}, 9, 4});
    QCOMPARE(full.fillShared(all, fill), 511);
    QCOMPARE(full.count(), 512);
    QCOMPARE(full.attributes().size(), std::size_t(1));
    QVERIFY(full.memoryUsage() < 512);
    QVERIFY(!full.isTile());
    QVERIFY(full.clear(3));
    QVERIFY(full.set(3, fill));
    QVERIFY(full.collapse() && full.isTile());
}

void TestVoxelGrid::fitKeepsAspect_data()
{
    QTest::addColumn<glm::dvec3>("extent");
    QTest::addColumn<int>("n");
    QTest::addColumn<glm::ivec3>("dims");
    QTest::newRow("2:1:1 at 256") << glm::dvec3(2, 1, 1) << 256 << glm::ivec3(256, 128, 128);
    QTest::newRow("cube at 64") << glm::dvec3(3, 3, 3) << 64 << glm::ivec3(64, 64, 64);
    QTest::newRow("flat plane") << glm::dvec3(1, 0, 0.5) << 100 << glm::ivec3(100, 1, 50);
    QTest::newRow("odd ratio") << glm::dvec3(0.3, 1.0, 0.7) << 10 << glm::ivec3(3, 10, 7);
}

void TestVoxelGrid::fitKeepsAspect()
{
    QFETCH(glm::dvec3, extent);
    QFETCH(int, n);
    QFETCH(glm::ivec3, dims);
    Bounds b;
    b.extend(glm::dvec3(-1.25, 2.0, 7.0));
    b.extend(glm::dvec3(-1.25, 2.0, 7.0) + extent);
    const GridSpec spec = GridSpec::fit(b, n);
    QCOMPARE(spec.dims, dims);
    // The grid covers the box on every axis.
    for (int a = 0; a < 3; ++a) {
        QVERIFY(spec.origin[a] <= b.min[a] + 1e-12);
        QVERIFY(spec.origin[a] + spec.dims[a] * spec.voxelSize >= b.max[a] - 1e-12);
    }
}

void TestVoxelGrid::indexToWorldIsVoxelCentre()
{
    GridSpec spec;
    spec.origin = glm::dvec3(1, 2, 3);
    spec.voxelSize = 0.5;
    spec.dims = glm::ivec3(10);
    QCOMPARE(spec.indexToWorld({0, 0, 0}), glm::dvec3(1.25, 2.25, 3.25));
    QCOMPARE(spec.indexToWorld({4, 1, 9}), glm::dvec3(3.25, 2.75, 7.75));
    QCOMPARE(spec.voxelAt(glm::dvec3(3.25, 2.75, 7.75)), glm::ivec3(4, 1, 9));
    QCOMPARE(spec.voxelAt(glm::dvec3(0.99, 2, 3)), glm::ivec3(-1, 0, 0));
}

void TestVoxelGrid::setClearAndCount()
{
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {64, 64, 64}});
    VoxelAttributes a;
    a.colour = {10, 20, 30, 255};
    QVERIFY(g.setVoxel({1, 2, 3}, a));
    QVERIFY(!g.setVoxel({1, 2, 3}, a)); // overwrite, not a new voxel
    QVERIFY(g.setVoxel({9, 2, 3}, a));
    QVERIFY(g.setVoxel({-5, 2, 3}, a)); // negative coordinates work (editing past the border)
    QCOMPARE(g.voxelCount(), 3u);
    QCOMPARE(g.blockCount(), 3u);
    QCOMPARE(g.voxel({1, 2, 3})->colour, a.colour);
    QVERIFY(!g.voxel({1, 2, 4}));
    QVERIFY(g.clearVoxel({9, 2, 3}));
    QVERIFY(!g.clearVoxel({9, 2, 3}));
    QCOMPARE(g.voxelCount(), 2u);
    QCOMPARE(g.blockCount(), 2u); // the emptied block is gone
    QVERIFY(g.isOn({-5, 2, 3}));
}

void TestVoxelGrid::accessorMatchesGrid()
{
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {128, 128, 128}});
    VoxelGrid ref(g.spec());
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> coord(0, 40);
    VoxelGrid::Accessor acc = g.accessor();
    for (int i = 0; i < 20000; ++i) {
        const glm::ivec3 p(coord(rng), coord(rng), coord(rng));
        VoxelAttributes a;
        a.samples = std::uint32_t(i);
        if (i % 3 == 0) {
            QCOMPARE(acc.clearVoxel(p), ref.clearVoxel(p));
        } else {
            QCOMPARE(acc.setVoxel(p, a), ref.setVoxel(p, a));
        }
    }
    QCOMPARE(g.voxelCount(), ref.voxelCount());
    ref.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const VoxelAttributes *b = acc.find(p);
        QVERIFY(b);
        QCOMPARE(b->samples, a.samples);
    });
    QCOMPARE(test::voxelSet(g), test::voxelSet(ref));
}

void TestVoxelGrid::blockOrderFollowsOpenVdb()
{
    QCOMPARE(VoxelBlock::offsetOf({1, 0, 0}), 64);
    QCOMPARE(VoxelBlock::offsetOf({0, 1, 0}), 8);
    QCOMPARE(VoxelBlock::offsetOf({0, 0, 1}), 1);
    QCOMPARE(VoxelBlock::offsetOf({15, 9, 17}), (7 << 6) | (1 << 3) | 1);
    QCOMPARE(VoxelBlock::originOf({15, -1, 17}), glm::ivec3(8, -8, 16));
    // Attributes stay in offset order whatever order voxels are set in.
    VoxelBlock b({0, 0, 0});
    for (int off : {500, 3, 64, 65, 0, 511}) {
        VoxelAttributes a;
        a.samples = std::uint32_t(off);
        b.set(off, a);
    }
    std::vector<int> seen;
    b.forEachOn([&](int off, const VoxelAttributes &a) {
        QCOMPARE(int(a.samples), off);
        seen.push_back(off);
    });
    QCOMPARE(seen, (std::vector<int>{0, 3, 64, 65, 500, 511}));
    QVERIFY(b.clear(64));
    QCOMPARE(b.find(65)->samples, 65u);
    QVERIFY(!b.find(64));
}

void TestVoxelGrid::insertBlockReplaces()
{
    VoxelGrid g;
    auto b = std::make_unique<VoxelBlock>(glm::ivec3(8, 0, 0));
    b->set(0, {});
    b->set(1, {});
    g.insertBlock(std::move(b));
    QCOMPARE(g.voxelCount(), 2u);
    auto c = std::make_unique<VoxelBlock>(glm::ivec3(8, 0, 0));
    c->set(5, {});
    g.insertBlock(std::move(c));
    QCOMPARE(g.voxelCount(), 1u);
    QVERIFY(g.isOn({8, 0, 5}));
    QVERIFY(!g.isOn({8, 0, 0}));
    g.insertBlock(std::make_unique<VoxelBlock>(glm::ivec3(8, 0, 0))); // empty replaces and removes
    QCOMPARE(g.voxelCount(), 0u);
    QCOMPARE(g.blockCount(), 0u);
}

// A voxelizer's blocks, in the order its threads made them: adopted at once, they make the
// grid that inserting each and sorting makes (order, index, count); a cancel leaves it empty.
void TestVoxelGrid::adoptBlocksEqualsInsertingEach()
{
    auto made = [&] {
        std::mt19937 r(11);
        std::vector<std::unique_ptr<VoxelBlock>> blocks;
        for (int x = -4; x < 6; ++x)
            for (int y = 0; y < 5; ++y)
                for (int z = -3; z < 4; ++z) {
                    auto b = std::make_unique<VoxelBlock>(glm::ivec3(8 * x, 8 * y, 8 * z));
                    for (int k = int(r() % 6); k > 0; --k) { // some blocks empty
                        VoxelAttributes a;
                        a.samples = r();
                        b->set(int(r() % 512), a);
                    }
                    blocks.push_back(std::move(b));
                }
        std::shuffle(blocks.begin(), blocks.end(), std::mt19937(3));
        return blocks;
    };
    VoxelGrid inserted, adopted;
    for (auto &b : made())
        inserted.insertBlock(std::move(b));
    inserted.sortBlocks();
    QVERIFY(adopted.adoptBlocks(made()));
    QCOMPARE(adopted.voxelCount(), inserted.voxelCount());
    QCOMPARE(adopted.blockCount(), inserted.blockCount());
    QVERIFY(inserted.voxelCount() > 100 && inserted.blockCount() < 350);
    for (std::size_t i = 0; i < inserted.blocks().size(); ++i) {
        const VoxelBlock &a = *adopted.blocks()[i], &b = *inserted.blocks()[i];
        QCOMPARE(a.origin(), b.origin());
        QCOMPARE(adopted.findBlock(a.origin()), &a); // indexed
        std::vector<std::pair<int, std::uint32_t>> va, vb;
        a.forEachOn([&](int off, const VoxelAttributes &v) { va.emplace_back(off, v.samples); });
        b.forEachOn([&](int off, const VoxelAttributes &v) { vb.emplace_back(off, v.samples); });
        QCOMPARE(va, vb);
    }
    FlagInterrupter stop;
    stop.cancel();
    VoxelGrid cancelled;
    QVERIFY(!cancelled.adoptBlocks(made(), &stop));
    QCOMPARE(cancelled.voxelCount(), 0u);
    QCOMPARE(cancelled.blockCount(), 0u);
}

void TestVoxelGrid::copyIsDeep()
{
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {16, 16, 16}});
    g.setVoxel({1, 1, 1}, {});
    g.metadata()[QStringLiteral("k")] = QStringLiteral("v");
    VoxelGrid h = g;
    h.setVoxel({2, 2, 2}, {});
    QCOMPARE(g.voxelCount(), 1u);
    QCOMPARE(h.voxelCount(), 2u);
    QCOMPARE(h.metadata().value(QStringLiteral("k")), QStringLiteral("v"));
}

void TestVoxelGrid::activeBounds()
{
    VoxelGrid g;
    QVERIFY(!g.activeBounds());
    g.setVoxel({3, 9, 4}, {});
    g.setVoxel({30, 2, 17}, {});
    const auto b = g.activeBounds();
    QVERIFY(b);
    QCOMPARE(b->first, glm::ivec3(3, 2, 4));
    QCOMPARE(b->second, glm::ivec3(30, 9, 17));

    // Against a walk over every voxel, as voxels come and go (blocks may empty out).
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> c(0, 299);
    std::vector<glm::ivec3> set;
    for (int round = 0; round < 20; ++round) {
        for (int i = 0; i < 50; ++i) {
            set.push_back({c(rng), c(rng), c(rng)});
            g.setVoxel(set.back(), {});
        }
        for (int i = 0; i < 30 && !set.empty(); ++i) {
            const std::size_t k = std::size_t(c(rng)) % set.size();
            g.clearVoxel(set[k]);
            set.erase(set.begin() + std::ptrdiff_t(k));
        }
        glm::ivec3 lo(1 << 30), hi(-(1 << 30));
        g.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        });
        const auto got = g.activeBounds();
        QVERIFY(got);
        QCOMPARE(got->first, lo);
        QCOMPARE(got->second, hi);
    }
}

void TestVoxelGrid::memoryFollowsOccupiedVoxels()
{
    // A plane of voxels in a huge grid: memory follows the plane, not the 4096^3 volume.
    VoxelGrid g(GridSpec{{0, 0, 0}, 1.0, {4096, 4096, 4096}});
    VoxelGrid::Accessor acc = g.accessor();
    for (int x = 0; x < 512; ++x)
        for (int y = 0; y < 512; ++y)
            acc.setVoxel({x, y, 2000}, {});
    QCOMPARE(g.voxelCount(), 512u * 512u);
    const double perVoxel = double(g.memoryUsage()) / double(g.voxelCount());
    QVERIFY2(perVoxel < 32.0, qPrintable(QString::number(perVoxel)));
}

void TestVoxelGrid::normalEncoding()
{
    std::mt19937 rng(3);
    std::normal_distribution<float> d;
    for (int i = 0; i < 1000; ++i) {
        const glm::vec3 n = glm::normalize(glm::vec3(d(rng), d(rng), d(rng)));
        const glm::vec3 m = decodeNormal(encodeNormal(n));
        QVERIFY2(glm::dot(n, m) > 0.99999f, qPrintable(QString::number(glm::dot(n, m))));
    }
    QCOMPARE(encodeNormal(glm::vec3(0.0f)), VoxelAttributes::NoNormal);
    QCOMPARE(decodeNormal(VoxelAttributes::NoNormal), glm::vec3(0.0f));
}

// The table encoder must give exactly what the pow() definition gives: on a stride through
// every float in [0, 1], and on every float within 4096 ulps of each code boundary.
void TestVoxelGrid::srgbTableMatchesPow()
{
    const std::uint32_t one = std::bit_cast<std::uint32_t>(1.0f);
    std::uint64_t checked = 0, wrong = 0;
    auto check = [&](std::uint32_t bits) {
        const float x = std::bit_cast<float>(bits);
        wrong += encodeSrgb8(x) != encodeSrgb8Exact(x);
        ++checked;
    };
    for (std::uint32_t bits = 0; bits <= one; bits += 97)
        check(bits);
    for (int k = 1; k < 256; ++k) {
        std::uint32_t lo = 0, hi = one;
        while (lo < hi) {
            const std::uint32_t mid = lo + (hi - lo) / 2;
            if (encodeSrgb8Exact(std::bit_cast<float>(mid)) >= k)
                hi = mid;
            else
                lo = mid + 1;
        }
        for (std::uint32_t b = lo > 4096 ? lo - 4096 : 0; b <= std::min(one, lo + 4096); ++b)
            check(b);
    }
    QCOMPARE(wrong, std::uint64_t(0));
    QVERIFY(checked > 10'000'000);
    QCOMPARE(encodeSrgb8(std::nanf("")), std::uint8_t(0));
    QCOMPARE(encodeSrgb8(-0.0f), std::uint8_t(0));
    QCOMPARE(encodeSrgb8(7.0f), std::uint8_t(255));
}

// After useLargePagesForHeap(), a 20 MiB block comes from the heap, not its own mapping, and
// the kernel has the huge-page advice on it ("hg" in its VmFlags), whatever the system's THP mode.
void TestVoxelGrid::heapGetsLargePages()
{
#ifdef VOXSMITH_ASAN
    // AddressSanitizer replaces glibc's malloc, whose settings this changes; the normal build
    // runs the test.
    QSKIP("AddressSanitizer's allocator replaces glibc's malloc");
#endif
    QVERIFY(useLargePagesForHeap(std::size_t(256) << 20));
    std::vector<char> block(std::size_t(20) << 20, 1);
    const auto at = std::uintptr_t(block.data());
    QFile smaps(QStringLiteral("/proc/self/smaps"));
    QVERIFY(smaps.open(QIODevice::ReadOnly));
    bool inside = false, found = false;
    QByteArray flags, name;
    for (const QByteArray &line : smaps.readAll().split('\n')) {
        const int dash = line.indexOf('-'), space = line.indexOf(' ');
        if (dash > 0 && space > dash && !line.startsWith("VmFlags")) {
            bool ok1 = false, ok2 = false;
            const auto lo = line.left(dash).toULongLong(&ok1, 16), hi = line.mid(dash + 1, space - dash - 1).toULongLong(&ok2, 16);
            if (ok1 && ok2) {
                inside = at >= lo && at < hi;
                if (inside)
                    name = line.simplified().split(' ').value(5);
                continue;
            }
        }
        if (inside && line.startsWith("VmFlags:")) {
            flags = line;
            found = true;
        }
    }
    QVERIFY(found);
    QCOMPARE(name, QByteArray("[heap]"));
    QVERIFY2(flags.split(' ').contains("hg"), flags.constData());
}

void TestVoxelGrid::srgbRoundTrip()
{
    for (int c = 0; c < 256; ++c) {
        const Rgba8 in{std::uint8_t(c), std::uint8_t(255 - c), std::uint8_t(c / 2), std::uint8_t(c)};
        QCOMPARE(encodeRgba8(decodeRgba8(in)), in);
    }
    QCOMPARE(encodeRgba8(glm::vec4(2.0f, -1.0f, 0.0f, 1.0f)), (Rgba8{255, 0, 0, 255}));
}

// Out of address space, code that an exception unwinds through may allocate (OpenVDB's tree
// destructors do: `--vdb levelset` of igea at 2048 under `ulimit -v 2000000` aborted). With the
// reserve, the first failure gives it back and throws, and the unwinding allocation succeeds;
// without it, the process ends in std::terminate. In a child process with an address-space
// limit: exit 0 is the clean catch.
void TestVoxelGrid::memoryReserveLetsUnwindingAllocate()
{
#if defined(__SANITIZE_ADDRESS__)
    QSKIP("AddressSanitizer reserves more address space than the limit this test sets");
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
    QSKIP("AddressSanitizer reserves more address space than the limit this test sets");
#endif
#endif
    auto child = [](bool reserve) {
        const pid_t pid = fork();
        if (pid == 0) {
            rlimit limit{};
            getrlimit(RLIMIT_AS, &limit);
            std::uint64_t used = 0;
            if (QFile status(QStringLiteral("/proc/self/status")); status.open(QIODevice::ReadOnly))
                for (const QByteArray &line : status.readAll().split('\n'))
                    if (line.startsWith("VmSize:"))
                        used = line.mid(7).trimmed().split(' ').value(0).toULongLong() * 1024;
            limit.rlim_cur = rlim_t(used + (std::uint64_t(512) << 20));
            setrlimit(RLIMIT_AS, &limit);
            if (reserve)
                keepMemoryReserve(std::size_t(64) << 20);
            struct AllocatesWhenUnwound
            {
                ~AllocatesWhenUnwound()
                {
                    std::vector<char> v(std::size_t(32) << 20);
                    v[0] = 1;
                }
            };
            std::vector<std::unique_ptr<char[]>> hog; // still held while the exception passes
            try {
                AllocatesWhenUnwound a;
                for (;;)
                    hog.emplace_back(new char[std::size_t(8) << 20]);
            } catch (const std::bad_alloc &) {
                _exit(0);
            }
            _exit(2);
        }
        int status = 0;
        waitpid(pid, &status, 0);
        return status;
    };
    const int with = child(true);
    QVERIFY2(WIFEXITED(with) && WEXITSTATUS(with) == 0, qPrintable(QString::number(with)));
    const int without = child(false);
    QVERIFY2(WIFSIGNALED(without) && WTERMSIG(without) == SIGABRT, qPrintable(QString::number(without))); // what the reserve prevents
}

QTEST_GUILESS_MAIN(TestVoxelGrid)
#include "test_voxelgrid.moc"
