#include "voxelize/solidfill.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <memory>
#include <new>

namespace voxsmith {

QString FillReport::summary() const
{
    QString how;
    switch (method) {
    case InsideMethod::Flood: how = QStringLiteral("flood from outside"); break;
    case InsideMethod::Parity: how = QStringLiteral("ray parity per region"); break;
    default: how = perTile ? QStringLiteral("winding number, per tile where the outside leaks in") : QStringLiteral("winding number per region"); break;
    }
    return reason.isEmpty() ? how : QStringLiteral("%1 (%2)").arg(how, reason);
}

namespace {

constexpr std::uint32_t TouchedBit = 0x80000000u;
constexpr std::uint32_t Unlabelled = 0x7fffffffu;
constexpr std::uint16_t Surface = 0;
// What is known of a block or region: outside, inside, or close enough to 1/2 (next to a
// hole) to be decided voxel by voxel.
constexpr std::uint8_t Out = 0, In = 1, PerVoxel = 2;
constexpr double Sure = 0.25; // a winding number this far from 1/2 decides a whole block
constexpr std::uint16_t OutsideGrid = 0xffffu;
constexpr int Dim = VoxelBlock::Dim;

struct UnionFind
{
    std::vector<std::uint32_t> parent;
    explicit UnionFind(std::size_t n) : parent(n) { for (std::size_t i = 0; i < n; ++i) parent[i] = std::uint32_t(i); }
    std::uint32_t find(std::uint32_t x)
    {
        while (parent[x] != x) {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        return x;
    }
    void unite(std::uint32_t a, std::uint32_t b)
    {
        a = find(a), b = find(b);
        if (a != b)
            parent[std::max(a, b)] = std::min(a, b);
    }
};

/// The empty voxels of one surface block, labelled 1..n by 6-connected component (Surface
/// for the surface voxels, OutsideGrid beyond the grid's dims).
struct LocalLabels
{
    std::array<std::uint8_t, VoxelBlock::Size> small; // 0 surface, 255 outside the grid, else the label
    std::unique_ptr<std::array<std::uint16_t, VoxelBlock::Size>> big; // a block of over 253 components
    std::uint16_t count = 0;
    std::uint16_t label(int v) const
    {
        if (big)
            return (*big)[std::size_t(v)];
        const std::uint8_t l = small[std::size_t(v)];
        return l == 255 ? OutsideGrid : l;
    }
};

constexpr std::uint16_t Todo = 0xfffe;

/// Calls f(q) for each of the six face neighbours q of @p p inside [0, @p dims).
template<typename F>
void forEachFaceNeighbour(const glm::ivec3 &p, const glm::ivec3 &dims, F &&f)
{
    for (int k = 0; k < 3; ++k)
        for (int s = -1; s <= 1; s += 2) {
            glm::ivec3 q = p;
            q[k] += s;
            if (q[k] >= 0 && q[k] < dims[k])
                f(q);
        }
}

void labelBlock(const VoxelBlock &block, const glm::ivec3 &dims, LocalLabels &result)
{
    std::array<std::uint16_t, VoxelBlock::Size> label;
    const glm::ivec3 o = block.origin();
    for (int i = 0; i < VoxelBlock::Size; ++i) {
        const glm::ivec3 p = o + VoxelBlock::localOf(i);
        const bool inGrid = glm::all(glm::greaterThanEqual(p, glm::ivec3(0))) && glm::all(glm::lessThan(p, dims));
        label[std::size_t(i)] = block.isOn(i) ? Surface : (inGrid ? Todo : OutsideGrid);
    }
    std::array<std::uint16_t, VoxelBlock::Size> stack;
    std::uint16_t next = 0;
    for (int seed = 0; seed < VoxelBlock::Size; ++seed) {
        if (label[std::size_t(seed)] != Todo)
            continue;
        ++next;
        int top = 0;
        stack[std::size_t(top++)] = std::uint16_t(seed);
        label[std::size_t(seed)] = next;
        while (top > 0) {
            forEachFaceNeighbour(VoxelBlock::localOf(stack[std::size_t(--top)]), glm::ivec3(Dim), [&](const glm::ivec3 &q) {
                const int j = VoxelBlock::offsetOf(q);
                if (label[std::size_t(j)] == Todo) {
                    label[std::size_t(j)] = next;
                    stack[std::size_t(top++)] = std::uint16_t(j);
                }
            });
        }
    }
    result.count = next;
    if (next > 253) {
        result.big = std::make_unique<std::array<std::uint16_t, VoxelBlock::Size>>(label);
        return;
    }
    for (int v = 0; v < VoxelBlock::Size; ++v)
        result.small[std::size_t(v)] = label[std::size_t(v)] == OutsideGrid ? 255 : std::uint8_t(label[std::size_t(v)]);
}

class Fill
{
public:
    Fill(VoxelGrid &grid, const TriangleMesh &mesh, InsideMethod method, Interrupter &interrupter)
        : m_grid(grid), m_mesh(mesh), m_spec(grid.spec()), m_interrupter(interrupter), m_requested(method)
    {
        m_nb = (m_spec.dims + Dim - 1) / Dim;
    }

    Result<FillReport> run(std::optional<Rgba8> colour)
    {
        const auto t0 = std::chrono::steady_clock::now();
        m_grid.sortBlocks();
        chooseMethod();
        if (cancelled())
            return cancelledError();
        labelUntouched();
        labelTouched();
        if (cancelled())
            return cancelledError();
        connect();
        classify();
        if (cancelled())
            return cancelledError();
        write(fillAttributes(colour));
        m_report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return m_report;
    }

    /// After run(): the cells whose centres are inside. The fill's interior is (its voxels
    /// share the fill value, surface voxels have their own), and of the surface voxels those
    /// whose own centre the inside test puts inside: the winding number (ray parity where the
    /// fill used it; the winding number too after a flood, which has no test of a point).
    Result<VoxelMask> insideCells()
    {
        const auto t0 = std::chrono::steady_clock::now();
        if (!m_test)
            makeTest();
        m_test->buildTree();
        const bool parity = m_report.method == InsideMethod::Parity;
        const auto &blocks = m_grid.blocks();
        std::vector<VoxelMask::Bits> bits(blocks.size());
        std::atomic<std::uint64_t> evaluations{0};
        // In batches, asking the interrupter between them (on this thread).
        constexpr std::size_t Batch = 512;
        for (std::size_t first = 0; first < blocks.size(); first += Batch) {
            if (cancelled(int(100 * first / blocks.size())))
                return cancelledError();
            tbb::parallel_for(first, std::min(first + Batch, blocks.size()), [&](std::size_t i) {
                const VoxelBlock &b = *blocks[i];
                VoxelMask::Bits &out = bits[i];
                if (b.isTile()) {
                    out.fill(~std::uint64_t(0));
                    return;
                }
                std::uint64_t n = 0;
                b.forEachOn([&](int v, const VoxelAttributes &) {
                    const glm::ivec3 cell = b.origin() + VoxelBlock::localOf(v);
                    if (!b.isShared(v)) { // a surface voxel: its own centre decides
                        ++n;
                        const glm::dvec3 centre = glm::dvec3(cell) + 0.5;
                        if (!(parity ? m_test->parityInside(centre) : m_test->windingInside(centre)))
                            return;
                    }
                    const int bit = VoxelMask::bitOf(cell);
                    out[std::size_t(bit >> 6)] |= std::uint64_t(1) << (bit & 63);
                });
                evaluations += n;
            });
        }
        VoxelMask inside;
        for (std::size_t i = 0; i < blocks.size(); ++i)
            inside.uniteBlock(blocks[i]->origin(), bits[i]);
        m_report.evaluations += evaluations.load();
        m_report.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return inside;
    }

    const FillReport &report() const { return m_report; }

private:
    static Error cancelledError() { return makeError(Error::Kind::Cancelled, QStringLiteral("voxelization was cancelled")); }
    bool cancelled(int percent = -1) { return m_interrupter.wasInterrupted(percent); }

    std::uint64_t cellIndex(const glm::ivec3 &b) const
    {
        return std::uint64_t(b.x) + std::uint64_t(m_nb.x) * (std::uint64_t(b.y) + std::uint64_t(m_nb.y) * std::uint64_t(b.z));
    }
    glm::ivec3 cellOf(std::uint64_t i) const
    {
        return {int(i % std::uint64_t(m_nb.x)), int((i / std::uint64_t(m_nb.x)) % std::uint64_t(m_nb.y)),
                int(i / (std::uint64_t(m_nb.x) * std::uint64_t(m_nb.y)))};
    }

    void chooseMethod()
    {
        m_report.topology = InsideTest::topology(m_mesh.positions(), m_mesh.indices());
        const MeshTopology &t = m_report.topology;
        InsideMethod m = m_requested;
        if (m == InsideMethod::Auto) {
            if (t.windingExact()) {
                m = InsideMethod::Winding;
                m_report.reason = QStringLiteral("closed, consistently oriented mesh");
            } else if (t.parityExact()) {
                m = InsideMethod::Parity;
                m_report.reason = QStringLiteral("closed mesh with %1 edges where neighbouring faces disagree in orientation").arg(t.misorientedEdges);
            } else {
                m = InsideMethod::Winding;
                m_report.reason = QStringLiteral("the mesh has %1 open edges").arg(t.openEdges);
            }
        } else {
            m_report.reason = QStringLiteral("chosen");
        }
        m_report.method = m;
        if (m != InsideMethod::Flood)
            makeTest();
    }

    /// The inside test on the mesh in the grid's index space.
    void makeTest()
    {
        std::vector<glm::dvec3> p(m_mesh.positions().size());
        for (std::size_t i = 0; i < p.size(); ++i)
            p[i] = m_spec.worldToIndex(glm::dvec3(m_mesh.positions()[i]));
        m_test = std::make_unique<InsideTest>(std::move(p), m_mesh.indices());
    }

    /// Blocks without surface voxels: 6-connected components by breadth-first search.
    void labelUntouched()
    {
        const std::uint64_t total = std::uint64_t(m_nb.x) * std::uint64_t(m_nb.y) * std::uint64_t(m_nb.z);
        m_cell.assign(total, Unlabelled);
        const auto &blocks = m_grid.blocks();
        for (std::size_t i = 0; i < blocks.size(); ++i) {
            const glm::ivec3 b = blocks[i]->origin() / Dim;
            if (glm::all(glm::greaterThanEqual(b, glm::ivec3(0))) && glm::all(glm::lessThan(b, m_nb)))
                m_cell[cellIndex(b)] = TouchedBit | std::uint32_t(i);
        }
        std::vector<std::uint64_t> queue;
        for (std::uint64_t seed = 0; seed < total; ++seed) {
            if (m_cell[seed] != Unlabelled)
                continue;
            const std::uint32_t comp = std::uint32_t(m_compRep.size());
            m_compRep.push_back(seed);
            m_compExterior.push_back(0);
            m_cell[seed] = comp;
            queue.assign(1, seed);
            while (!queue.empty()) {
                const std::uint64_t c = queue.back();
                queue.pop_back();
                const glm::ivec3 b = cellOf(c);
                // A block on the grid's edge borders the outside (the last one may reach past it).
                if (glm::any(glm::equal(b, glm::ivec3(0))) || glm::any(glm::equal(b, m_nb - 1)))
                    m_compExterior[comp] = 1;
                forEachFaceNeighbour(b, m_nb, [&](const glm::ivec3 &q) {
                    const std::uint64_t n = cellIndex(q);
                    if (m_cell[n] == Unlabelled) {
                        m_cell[n] = comp;
                        queue.push_back(n);
                    }
                });
            }
        }
        m_components = std::uint32_t(m_compRep.size());
    }

    void labelTouched()
    {
        const auto &blocks = m_grid.blocks();
        m_labels.resize(blocks.size());
        tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t i) { labelBlock(*blocks[i], m_spec.dims, m_labels[i]); });
        m_base.resize(blocks.size() + 1);
        std::uint64_t sum = m_components;
        for (std::size_t i = 0; i < blocks.size(); ++i) {
            m_base[i] = std::uint32_t(sum);
            sum += m_labels[i].count;
        }
        if (sum + 1 >= Unlabelled)
            throw std::bad_alloc();
        m_base[blocks.size()] = std::uint32_t(sum);
        m_exterior = std::uint32_t(sum);
        m_nodes = sum + 1;
    }

    std::uint32_t nodeOf(std::size_t block, std::uint16_t label) const { return m_base[block] + label - 1; }

    /// Joins neighbouring regions across block faces, and every region that reaches past the
    /// grid with the outside node.
    void connect()
    {
        m_uf = std::make_unique<UnionFind>(m_nodes);
        for (std::uint32_t c = 0; c < m_components; ++c)
            if (m_compExterior[c])
                m_uf->unite(c, m_exterior);
        const auto &blocks = m_grid.blocks();
        for (std::size_t i = 0; i < blocks.size(); ++i) {
            const LocalLabels &L = m_labels[i];
            if (L.count == 0)
                continue;
            const glm::ivec3 o = blocks[i]->origin();
            // Inside a block its labels are already components; only a block the grid's edge
            // cuts has voxels beside the outside within it.
            for (int v = 0; v < VoxelBlock::Size; ++v) {
                if (L.label(v) != OutsideGrid)
                    continue;
                forEachFaceNeighbour(VoxelBlock::localOf(v), glm::ivec3(Dim), [&](const glm::ivec3 &lq) {
                    const std::uint16_t l = L.label(VoxelBlock::offsetOf(lq));
                    if (l != Surface && l != OutsideGrid)
                        m_uf->unite(nodeOf(i, l), m_exterior);
                });
            }
            // Across each face: the outside, an empty block, or a surface block's labels.
            for (int k = 0; k < 3; ++k)
                for (int s = -1; s <= 1; s += 2) {
                    glm::ivec3 nbOrigin = o;
                    nbOrigin[k] += s * Dim;
                    const bool beyond = nbOrigin[k] < 0 || nbOrigin[k] >= m_spec.dims[k];
                    std::uint32_t cell = 0;
                    if (!beyond) {
                        cell = m_cell[cellIndex(nbOrigin / Dim)];
                        if ((cell & TouchedBit) && s < 0)
                            continue; // that block joins the pair from its side
                    }
                    const int u = (k + 1) % 3, w = (k + 2) % 3;
                    std::uint32_t lastA = Unlabelled, lastB = Unlabelled;
                    for (int a = 0; a < Dim; ++a)
                        for (int c = 0; c < Dim; ++c) {
                            glm::ivec3 lp;
                            lp[k] = s < 0 ? 0 : Dim - 1, lp[u] = a, lp[w] = c;
                            const std::uint16_t l = L.label(VoxelBlock::offsetOf(lp));
                            if (l == Surface || l == OutsideGrid)
                                continue;
                            const std::uint32_t node = nodeOf(i, l);
                            std::uint32_t other;
                            if (beyond) {
                                other = m_exterior;
                            } else if (!(cell & TouchedBit)) {
                                other = cell;
                            } else {
                                glm::ivec3 lq = lp;
                                lq[k] = s < 0 ? Dim - 1 : 0;
                                const std::size_t j = cell & ~TouchedBit;
                                const std::uint16_t m = m_labels[j].label(VoxelBlock::offsetOf(lq));
                                if (m == Surface)
                                    continue;
                                other = m == OutsideGrid ? m_exterior : nodeOf(j, m);
                            }
                            if (node != lastA || other != lastB)
                                m_uf->unite(node, other);
                            lastA = node, lastB = other;
                        }
                }
        }
    }

    glm::dvec3 cellCentre(std::uint64_t c) const { return glm::dvec3(cellOf(c) * Dim) + double(Dim) * 0.5; }
    glm::dvec3 nodePoint(std::uint32_t node) const
    {
        // An empty block's centre, or the first voxel of a surface block's label.
        return node < m_components ? cellCentre(m_compRep[node]) : nodeEnds(node).first;
    }

    /// The centres of the first and the last voxel (in offset order) of a surface block's node.
    std::pair<glm::dvec3, glm::dvec3> nodeEnds(std::uint32_t node) const
    {
        const std::size_t block = std::size_t(std::upper_bound(m_base.begin(), m_base.end(), node) - m_base.begin()) - 1;
        const std::uint16_t label = std::uint16_t(node - m_base[block] + 1);
        int first = -1, last = -1;
        for (int v = 0; v < VoxelBlock::Size; ++v)
            if (m_labels[block].label(v) == label) {
                if (first < 0)
                    first = v;
                last = v;
            }
        const glm::ivec3 o = m_grid.blocks()[block]->origin();
        return {glm::dvec3(o + VoxelBlock::localOf(std::max(first, 0))) + 0.5, glm::dvec3(o + VoxelBlock::localOf(std::max(last, 0))) + 0.5};
    }

    bool insideAt(const glm::dvec3 &p) const
    {
        return m_report.method == InsideMethod::Parity ? m_test->parityInside(p) : m_test->windingNumber(p) > 0.5;
    }

    void classify()
    {
        // One decision per region, at a point of it.
        m_rootInside.assign(m_nodes, 0);
        std::vector<std::uint32_t> roots;
        std::vector<std::uint32_t> rep(m_nodes, Unlabelled);
        for (std::uint32_t n = 0; n < m_nodes; ++n) {
            const std::uint32_t r = m_uf->find(n);
            if (rep[r] == Unlabelled) {
                rep[r] = n;
                roots.push_back(r);
            }
        }
        const std::uint32_t outside = m_uf->find(m_exterior);
        m_report.regions = roots.size() - (rep[outside] == m_exterior ? 1 : 0); // the outside node alone is no region
        m_perTileRoot = Unlabelled;
        if (m_report.method == InsideMethod::Winding && !m_report.topology.windingExact()) {
            m_perTileRoot = outside;
            m_report.perTile = true;
        }
        // A few regions are quicker to test against every triangle than to build the tree.
        if (m_test && (m_perTileRoot != Unlabelled || roots.size() > 16))
            m_test->buildTree();
        std::atomic<std::uint64_t> evaluations{0};
        tbb::parallel_for(std::size_t(0), roots.size(), [&](std::size_t i) {
            const std::uint32_t r = roots[i];
            if (m_report.method == InsideMethod::Flood) {
                m_rootInside[r] = r != outside;
                return;
            }
            if (r == m_perTileRoot)
                return;
            const std::uint32_t n = rep[r];
            if (n == m_exterior)
                return; // the outside node alone: no voxels to decide
            m_rootInside[r] = insideAt(nodePoint(n));
            ++evaluations;
        });
        m_report.evaluations = evaluations;
        if (m_perTileRoot != Unlabelled)
            classifyPerTile();
    }

    /// The region the outside leaks into, where a mesh has holes: per 64^3 cell of empty
    /// blocks when nine samples agree clearly, else per block (blockState()); each surface
    /// block's part of it by its first and last voxel agreeing clearly; else voxel by voxel.
    void classifyPerTile()
    {
        const std::uint64_t total = m_cell.size();
        m_cellInside.assign(total, 0);
        std::atomic<std::uint64_t> evaluations{0};
        constexpr int Super = 8; // blocks per cell side
        const glm::ivec3 ns = (m_nb + Super - 1) / Super;
        const std::int64_t supers = std::int64_t(ns.x) * ns.y * ns.z;
        tbb::parallel_for(std::int64_t(0), supers, [&](std::int64_t s) {
            const glm::ivec3 sc(int(s % ns.x), int((s / ns.x) % ns.y), int(s / (std::int64_t(ns.x) * ns.y)));
            const glm::ivec3 lo = sc * Super, hi = glm::min(lo + Super, m_nb);
            bool uniform = true;
            for (int z = lo.z; z < hi.z && uniform; ++z)
                for (int y = lo.y; y < hi.y && uniform; ++y)
                    for (int x = lo.x; x < hi.x && uniform; ++x) {
                        const std::uint32_t c = m_cell[cellIndex({x, y, z})];
                        uniform = !(c & TouchedBit) && m_uf->find(c) == m_perTileRoot;
                    }
            if (uniform && m_report.method == InsideMethod::Winding) {
                const glm::dvec3 a = glm::dvec3(lo * Dim), b = glm::dvec3(glm::min(hi * Dim, m_spec.dims));
                int in = 0, out = 0;
                for (int k = 0; k < 9; ++k) {
                    const glm::dvec3 p = k == 8 ? 0.5 * (a + b) : glm::dvec3(k & 1 ? b.x : a.x, k & 2 ? b.y : a.y, k & 4 ? b.z : a.z);
                    const double w = m_test->windingNumber(p);
                    in += w > 0.75, out += w < 0.25;
                }
                evaluations += 9;
                if (in == 9 || out == 9) {
                    for (int z = lo.z; z < hi.z; ++z)
                        for (int y = lo.y; y < hi.y; ++y)
                            for (int x = lo.x; x < hi.x; ++x) {
                                const std::uint64_t c = cellIndex({x, y, z});
                                m_cellInside[c] = in == 9;
                            }
                    return;
                }
            }
            for (int z = lo.z; z < hi.z; ++z)
                for (int y = lo.y; y < hi.y; ++y)
                    for (int x = lo.x; x < hi.x; ++x) {
                        const std::uint64_t c = cellIndex({x, y, z});
                        const std::uint32_t v = m_cell[c];
                        if ((v & TouchedBit) || m_uf->find(v) != m_perTileRoot)
                            continue;
                        m_cellInside[c] = blockState(c, evaluations);
                    }
        });
        const std::uint64_t touchedNodes = m_exterior - m_components;
        m_nodeInside.assign(touchedNodes, 0);
        tbb::parallel_for(std::uint64_t(0), touchedNodes, [&](std::uint64_t t) {
            const std::uint32_t node = std::uint32_t(m_components + t);
            if (m_uf->find(node) != m_perTileRoot)
                return;
            // The region's empty voxels in this block may reach through a hole: its first and
            // last voxel (far apart in the block) must agree clearly, else voxel by voxel.
            const auto [first, last] = nodeEnds(node);
            const std::uint8_t a = stateAt(first), b = stateAt(last);
            evaluations += 2;
            m_nodeInside[t] = a == b ? a : PerVoxel;
        });
        m_report.evaluations += evaluations;
    }

    /// Per tile: the winding number at @p p decides a block when it is clearly off 1/2.
    std::uint8_t stateAt(const glm::dvec3 &p) const
    {
        const double w = m_test->windingNumber(p);
        return std::abs(w - 0.5) < Sure ? PerVoxel : (w > 0.5 ? In : Out);
    }
    /// An empty block near a hole: its centre decides when clearly off 1/2; else its eight
    /// corners and centre when all on one side (no triangle is in the block, and the winding
    /// number is smooth there); else its voxels one by one.
    template<typename Counter>
    std::uint8_t blockState(std::uint64_t c, Counter &evaluations) const
    {
        const glm::dvec3 centre = cellCentre(c);
        const double w = m_test->windingNumber(centre);
        ++evaluations;
        if (std::abs(w - 0.5) >= Sure)
            return w > 0.5 ? In : Out;
        const bool in = w > 0.5;
        for (int k = 0; k < 8; ++k) {
            const glm::dvec3 corner = centre + glm::dvec3(k & 1 ? 4.0 : -4.0, k & 2 ? 4.0 : -4.0, k & 4 ? 4.0 : -4.0);
            ++evaluations;
            if ((m_test->windingNumber(corner) > 0.5) != in)
                return PerVoxel;
        }
        return in ? In : Out;
    }

    std::uint8_t untouchedState(std::uint64_t c) const
    {
        const std::uint32_t r = m_uf->find(m_cell[c]);
        return r == m_perTileRoot ? m_cellInside[c] : m_rootInside[r];
    }
    std::uint8_t nodeState(std::uint32_t node) const
    {
        const std::uint32_t r = m_uf->find(node);
        return r == m_perTileRoot ? m_nodeInside[node - m_components] : m_rootInside[r];
    }
    bool voxelInside(const glm::ivec3 &v) const { return m_test->windingNumber(glm::dvec3(v) + 0.5) > 0.5; }

    VoxelAttributes fillAttributes(std::optional<Rgba8> colour) const
    {
        VoxelAttributes a;
        a.samples = 0;
        a.normal = VoxelAttributes::NoNormal;
        if (colour) {
            a.colour = *colour;
        } else if (m_grid.hasColour()) {
            glm::dvec4 sum(0.0);
            std::uint64_t n = 0;
            for (const auto &b : m_grid.blocks())
                b->forEachOn([&](int, const VoxelAttributes &v) { sum += glm::dvec4(decodeRgba8(v.colour)); ++n; });
            a.colour = n ? encodeRgba8(glm::vec4(sum / double(n))) : Rgba8{255, 255, 255, 255};
        } else {
            // No colours computed: the surface's own (uniform) value.
            a.colour = Rgba8{255, 255, 255, 255};
            if (!m_grid.blocks().empty()) {
                const VoxelBlock &first = *m_grid.blocks().front();
                a.colour = first.attributes().front().colour;
            }
        }
        return a;
    }

    void write(const VoxelAttributes &fill)
    {
        const auto &blocks = m_grid.blocks();
        // Surface blocks: their inside empty voxels.
        std::atomic<std::uint64_t> interior{0}, perVoxel{0};
        tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t i) {
            const LocalLabels &L = m_labels[i];
            if (L.count == 0)
                return;
            std::vector<std::uint8_t> inside(std::size_t(L.count) + 1, Out);
            bool any = false;
            for (std::uint16_t l = 1; l <= L.count; ++l)
                any |= (inside[l] = nodeState(nodeOf(i, l))) != Out;
            if (!any)
                return;
            VoxelBlock::Mask fillMask{};
            std::uint64_t n = 0;
            const glm::ivec3 o = blocks[i]->origin();
            for (int v = 0; v < VoxelBlock::Size; ++v) {
                const std::uint16_t l = L.label(v);
                if (l == Surface || l == OutsideGrid || inside[l] == Out)
                    continue;
                if (inside[l] == PerVoxel) {
                    ++perVoxel;
                    if (!voxelInside(o + VoxelBlock::localOf(v)))
                        continue;
                }
                fillMask[std::size_t(v >> 6)] |= std::uint64_t(1) << (v & 63);
                ++n;
            }
            if (!n)
                return;
            // The inside voxels share the fill value: a surface block costs its surface.
            // (In place: each task changes its own block; the grid recounts below.)
            blocks[i]->fillShared(fillMask, fill);
            interior += n;
        });
        std::vector<LocalLabels>().swap(m_labels);
        m_grid.recount();
        // Empty blocks inside: tiles (or voxels, for a block the grid's edge cuts or one next
        // to a hole, decided voxel by voxel).
        std::vector<std::uint64_t> inner;
        for (std::uint64_t c = 0; c < m_cell.size(); ++c)
            if (!(m_cell[c] & TouchedBit) && untouchedState(c) != Out)
                inner.push_back(c);
        std::vector<std::unique_ptr<VoxelBlock>> made(inner.size());
        std::atomic<std::uint64_t> tiles{0};
        tbb::parallel_for(std::size_t(0), inner.size(), [&](std::size_t k) {
            const std::uint64_t c = inner[k];
            const glm::ivec3 o = cellOf(c) * Dim;
            const bool perVoxelHere = untouchedState(c) == PerVoxel;
            auto b = std::make_unique<VoxelBlock>(o);
            if (!perVoxelHere && glm::all(glm::lessThanEqual(o + Dim, m_spec.dims))) {
                b->fillTile(fill);
                ++tiles;
                interior += VoxelBlock::Size;
            } else {
                VoxelBlock::Mask mask{};
                for (int v = 0; v < VoxelBlock::Size; ++v) {
                    const glm::ivec3 p = o + VoxelBlock::localOf(v);
                    if (!glm::all(glm::lessThan(p, m_spec.dims)))
                        continue;
                    if (perVoxelHere) {
                        ++perVoxel;
                        if (!voxelInside(p))
                            continue;
                    }
                    mask[std::size_t(v >> 6)] |= std::uint64_t(1) << (v & 63);
                }
                interior += std::uint64_t(b->fillShared(mask, fill));
            }
            made[k] = std::move(b);
        });
        for (auto &b : made)
            if (!b->isEmpty())
                m_grid.insertBlock(std::move(b));
        m_report.evaluations += perVoxel;
        m_grid.sortBlocks();
        m_report.interiorVoxels = interior;
        m_report.tiles = tiles.load();
    }

    VoxelGrid &m_grid;
    const TriangleMesh &m_mesh;
    GridSpec m_spec;
    Interrupter &m_interrupter;
    InsideMethod m_requested;
    FillReport m_report;
    std::unique_ptr<InsideTest> m_test;
    glm::ivec3 m_nb{0};
    std::vector<std::uint32_t> m_cell;        // per block: a component, or TouchedBit | block index
    std::vector<std::uint64_t> m_compRep;     // per component: its first cell
    std::vector<std::uint8_t> m_compExterior; // per component: reaches outside the grid
    std::uint32_t m_components = 0;
    std::vector<LocalLabels> m_labels;        // per surface block
    std::vector<std::uint32_t> m_base;        // per surface block: node of its label 1
    std::uint32_t m_exterior = 0;
    std::uint64_t m_nodes = 0;
    std::unique_ptr<UnionFind> m_uf;
    std::vector<std::uint8_t> m_rootInside;
    std::uint32_t m_perTileRoot = Unlabelled;
    std::vector<std::uint8_t> m_cellInside;
    std::vector<std::uint8_t> m_nodeInside;
};

} // namespace

Result<InsideCells> SolidFill::insideCells(VoxelGrid &surface, const TriangleMesh &mesh, InsideMethod method, Interrupter &interrupter)
{
    if (!surface.spec().isValid())
        return makeError(Error::Kind::Input, QStringLiteral("the grid has no size"));
    try {
        Fill f(surface, mesh, method, interrupter);
        const Result<FillReport> filled = f.run(std::nullopt);
        if (!filled)
            return filled.error();
        Result<VoxelMask> cells = f.insideCells();
        if (!cells)
            return cells.error();
        return InsideCells{std::move(cells).value(), f.report()};
    } catch (const std::bad_alloc &) {
        return makeError(Error::Kind::Limit, QStringLiteral("out of memory finding the inside at %1x%2x%3")
                                                 .arg(surface.spec().dims.x).arg(surface.spec().dims.y).arg(surface.spec().dims.z));
    }
}

Result<FillReport> SolidFill::fill(VoxelGrid &grid, const TriangleMesh &mesh, InsideMethod method,
                                   std::optional<Rgba8> colour, Interrupter &interrupter)
{
    if (!grid.spec().isValid())
        return makeError(Error::Kind::Input, QStringLiteral("the grid has no size"));
    try {
        Fill f(grid, mesh, method, interrupter);
        return f.run(colour);
    } catch (const std::bad_alloc &) {
        return makeError(Error::Kind::Limit, QStringLiteral("out of memory filling the inside at %1x%2x%3")
                                                 .arg(grid.spec().dims.x).arg(grid.spec().dims.y).arg(grid.spec().dims.z));
    }
}

} // namespace voxsmith
