// Tiled, parallel, exact surface voxelization.
//
// 1. Vertices go to index space (voxel i spans [i, i+1]) in double precision.
// 2. Triangles are binned into 32^3 tiles (a counting sort; big triangles are tested against
//    each tile's box so that they only land where they touch).
// 3. Tiles are voxelized in parallel, each into a dense scratch of its own: no locks, no
//    atomics, and a deterministic order of triangles within a tile.
// 4. Each tile's occupied 8^3 blocks are packed and handed to the grid.
#include "voxelize/cpuvoxelizer.h"

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include "voxelize/trianglebox.h"
#include "voxelize/voxelizer.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <new>

namespace voxsmith {

namespace {

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr int TileLog2 = 5;
constexpr int TileDim = 1 << TileLog2;
constexpr int TileVoxels = TileDim * TileDim * TileDim;
constexpr int BlocksPerTileAxis = TileDim / VoxelBlock::Dim;

inline int localIndex(int x, int y, int z) { return (x << (2 * TileLog2)) | (y << TileLog2) | z; }

/// Scratch for one tile, reused by a thread from tile to tile; only touched entries are reset.
struct TileScratch
{
    std::vector<std::uint64_t> bits = std::vector<std::uint64_t>(TileVoxels / 64);
    std::vector<glm::vec4> colourSum = std::vector<glm::vec4>(TileVoxels);
    std::vector<glm::vec3> normalSum = std::vector<glm::vec3>(TileVoxels);
    std::vector<float> weight = std::vector<float>(TileVoxels);
    std::vector<std::uint32_t> hits = std::vector<std::uint32_t>(TileVoxels);
    std::vector<std::uint32_t> firstTri = std::vector<std::uint32_t>(TileVoxels);
    // Dominant colour only (sized on first use): a weighted majority vote per voxel.
    std::vector<glm::vec4> domColour;
    std::vector<std::uint32_t> domKey;
    std::vector<float> domWeight;
    std::vector<int> touched;
    std::vector<std::unique_ptr<VoxelBlock>> output;
    std::vector<VoxelAttributes> dense = std::vector<VoxelAttributes>(VoxelBlock::Size);

    bool isSet(int i) const { return (bits[std::size_t(i >> 6)] >> (i & 63)) & 1u; }
    void mark(int i, std::uint32_t tri)
    {
        std::uint64_t &w = bits[std::size_t(i >> 6)];
        const std::uint64_t m = std::uint64_t(1) << (i & 63);
        if (!(w & m)) {
            w |= m;
            touched.push_back(i);
            colourSum[std::size_t(i)] = glm::vec4(0.0f);
            normalSum[std::size_t(i)] = glm::vec3(0.0f);
            weight[std::size_t(i)] = 0.0f;
            if (!domWeight.empty())
                domWeight[std::size_t(i)] = 0.0f;
            hits[std::size_t(i)] = 0;
            firstTri[std::size_t(i)] = tri;
        }
        ++hits[std::size_t(i)];
    }
};

/// A polygon vertex during clipping: index-space position plus barycentric weights (b1, b2)
/// of the original triangle's second and third vertex.
struct PolyVertex
{
    glm::dvec3 p;
    double b1, b2;
};

/// Sutherland-Hodgman against one axis-aligned plane; keeps the side where sign*(x[axis]-at) <= 0.
int clipPolygon(const PolyVertex *in, int n, PolyVertex *out, int axis, double at, double sign)
{
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const PolyVertex &a = in[i], &b = in[(i + 1) % n];
        const double da = sign * (a.p[axis] - at), db = sign * (b.p[axis] - at);
        if (da <= 0.0)
            out[m++] = a;
        if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
            const double t = da / (da - db);
            out[m++] = PolyVertex{a.p + (b.p - a.p) * t, a.b1 + (b.b1 - a.b1) * t, a.b2 + (b.b2 - a.b2) * t};
        }
    }
    return m;
}

/// Samples triangle (a, b, c) at a spacing of at most 1/4 voxel: rows parallel to the
/// longest edge, each row's samples at equal spacing along it. Each sample carries the area
/// it stands for, so the weights add up to the triangle's area exactly.
template<typename F>
void sampleTriangle(const PolyVertex &a0, const PolyVertex &b0, const PolyVertex &c0, F &&f)
{
    // Make AB the longest edge.
    const PolyVertex *v[3] = {&a0, &b0, &c0};
    const double l0 = glm::length(b0.p - a0.p), l1 = glm::length(c0.p - b0.p), l2 = glm::length(a0.p - c0.p);
    if (l1 >= l0 && l1 >= l2)
        v[0] = &b0, v[1] = &c0, v[2] = &a0;
    else if (l2 >= l0 && l2 >= l1)
        v[0] = &c0, v[1] = &a0, v[2] = &b0;
    const PolyVertex &A = *v[0], &B = *v[1], &C = *v[2];
    const double base = glm::length(B.p - A.p);
    const double area = 0.5 * glm::length(glm::cross(B.p - A.p, C.p - A.p));
    const double height = base > 0.0 ? 2.0 * area / base : 0.0;
    const int rows = std::max(1, int(std::ceil(4.0 * height)));
    for (int r = 0; r < rows; ++r) {
        const double t0 = double(r) / rows, t1 = double(r + 1) / rows;
        const double t = 0.5 * (t0 + t1);
        const double stripArea = area * ((1.0 - t0) * (1.0 - t0) - (1.0 - t1) * (1.0 - t1));
        const int n = std::max(1, int(std::ceil(4.0 * (1.0 - t) * base)));
        const double w = stripArea / n;
        for (int s = 0; s < n; ++s) {
            const double u = (s + 0.5) / n;
            // P = A + t (C - A) + u (1 - t) (B - A)
            const double wB = u * (1.0 - t), wC = t, wA = 1.0 - wB - wC;
            const glm::dvec3 p = A.p * wA + B.p * wB + C.p * wC;
            f(p, A.b1 * wA + B.b1 * wB + C.b1 * wC, A.b2 * wA + B.b2 * wB + C.b2 * wC, w);
        }
    }
}

class Job
{
public:
    Job(const TriangleMesh &mesh, const VoxelizeOptions &options, const GridSpec &spec)
        : m_mesh(mesh), m_options(options), m_spec(spec), m_inv(1.0 / spec.voxelSize)
    {
        m_uniform = mesh.hasUniformColour(&m_uniformColour);
        m_dominant = options.colour && options.colourMode == ColourMode::Dominant && !m_uniform;
        m_sample = (options.colour && !m_uniform) || options.normals;
    }

    /// Vertex v in index space (voxel units from the grid's origin), worked out where it is
    /// used rather than kept: an array of them took 24 bytes a vertex, more than the mesh's own.
    glm::dvec3 point(std::uint32_t v) const { return (glm::dvec3(m_mesh.positions()[v]) - m_spec.origin) * m_inv; }

    struct Range { std::array<std::int16_t, 3> lo, hi; };

    /// Voxel index range of the triangle (a, b, c): voxel i touches x iff i <= x <= i + 1,
    /// clamped to one voxel beyond the grid (so that it fits 16 bits and a range that leaves
    /// the grid still looks wider than one voxel). Worked out again in each tile rather than
    /// kept: 12 bytes a triangle, as much as the mesh's indices, for about a tenth of the tile
    /// phase's time. @p inside is false for a triangle that misses the grid (or has a
    /// non-finite coordinate).
    Range rangeOf(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c, bool *inside = nullptr) const
    {
        const double g = std::max(0.0, m_options.boxGrow);
        const glm::dvec3 mn = glm::min(a, glm::min(b, c)) - g, mx = glm::max(a, glm::max(b, c)) + g;
        Range r;
        bool in = true;
        for (int k = 0; k < 3; ++k) {
            // Clamp in double before converting: coordinates far outside the grid must not overflow.
            const double top = double(m_spec.dims[k]);
            const double l = std::clamp(std::ceil(mn[k]) - 1.0, -1.0, top), h = std::clamp(std::floor(mx[k]), -1.0, top);
            if (!(l <= h)) { // NaN too: never converted
                r.lo[std::size_t(k)] = 1, r.hi[std::size_t(k)] = 0;
                in = false;
                continue;
            }
            r.lo[std::size_t(k)] = std::int16_t(l), r.hi[std::size_t(k)] = std::int16_t(h);
        }
        if (inside)
            *inside = in;
        return r;
    }

    /// Range @p r clipped to [clampLo, clampHi]; false if that is empty.
    static bool voxelRange(const Range &r, glm::ivec3 &lo, glm::ivec3 &hi, const glm::ivec3 &clampLo, const glm::ivec3 &clampHi)
    {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::max(int(r.lo[std::size_t(k)]), clampLo[k]);
            hi[k] = std::min(int(r.hi[std::size_t(k)]), clampHi[k]);
            if (lo[k] > hi[k])
                return false;
        }
        return true;
    }

    /// How many axes range r spans more than one voxel along (wide), the last of
    /// them, and the last axis it spans one voxel only along (-1 if none).
    struct RangeShape { int wide = 0, wideAxis = 0, thinAxis = -1; };
    static RangeShape shapeOf(const Range &r)
    {
        RangeShape shape;
        for (int k = 0; k < 3; ++k) {
            if (r.lo[std::size_t(k)] != r.hi[std::size_t(k)])
                ++shape.wide, shape.wideAxis = k;
            else
                shape.thinAxis = k;
        }
        return shape;
    }

    void bin(Interrupter &interrupter)
    {
        for (int k = 0; k < 3; ++k)
            m_tiles[k] = (m_spec.dims[k] + TileDim - 1) >> TileLog2;
        const std::size_t tileCount = std::size_t(m_tiles.x) * std::size_t(m_tiles.y) * std::size_t(m_tiles.z);
        const std::size_t n = m_mesh.triangleCount();
        // Fixed chunks, merged in order, keep the triangles of each tile in increasing order.
        const std::size_t chunks = std::min<std::size_t>(256, std::max<std::size_t>(1, n / 4096));
        // Per chunk, the tiles each triangle overlaps, in triangle order, 4 bytes each (a
        // (tile, triangle) pair took 8): a triangle's first tile has NewTriangle set, and a
        // triangle with none is one Skip. Tile numbers are under 2^21 (128^3 tiles at 4096).
        constexpr std::uint32_t NewTriangle = 0x80000000u, Skip = 0xffffffffu;
        std::vector<std::vector<std::uint32_t>> pairs(chunks);
        const glm::ivec3 gridHi = m_spec.dims - 1;
        tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
            if (interrupter.wasInterrupted(-1)) {
                m_cancelled = true;
                return;
            }
            auto &out = pairs[c];
            const std::size_t begin = n * c / chunks, end = n * (c + 1) / chunks;
            out.reserve((end - begin) * 2);
            for (std::size_t t = begin; t < end; ++t) {
                glm::ivec3 lo, hi;
                bool inside = false;
                const glm::dvec3 a = point(m_mesh.indices()[3 * t]), b = point(m_mesh.indices()[3 * t + 1]), cc = point(m_mesh.indices()[3 * t + 2]);
                const Range range = rangeOf(a, b, cc, &inside);
                if (!inside || !voxelRange(range, lo, hi, glm::ivec3(0), gridHi)) {
                    out.push_back(Skip);
                    continue;
                }
                const glm::ivec3 tlo = lo >> TileLog2, thi = hi >> TileLog2;
                const glm::ivec3 span = thi - tlo + 1;
                const bool test = span.x * span.y * span.z > 8;
                std::uint32_t mark = NewTriangle;
                for (int z = tlo.z; z <= thi.z; ++z)
                    for (int y = tlo.y; y <= thi.y; ++y)
                        for (int x = tlo.x; x <= thi.x; ++x) {
                            const double g = std::max(0.0, m_options.boxGrow);
                            if (test && !triangleBoxOverlap(glm::dvec3(x, y, z) * double(TileDim) - g, glm::dvec3(TileDim + 2.0 * g), a, b, cc))
                                continue;
                            const std::uint32_t tile = std::uint32_t(x) + std::uint32_t(m_tiles.x) * (std::uint32_t(y) + std::uint32_t(m_tiles.y) * std::uint32_t(z));
                            out.push_back(tile | mark);
                            mark = 0;
                        }
                if (mark)
                    out.push_back(Skip);
            }
        });
        // Calls f(tile, triangle) for chunk c's pairs, in order.
        auto forEachPair = [&](std::size_t c, auto &&f) {
            std::size_t t = n * c / chunks - 1; // unsigned: wraps to the first triangle at the first entry
            for (const std::uint32_t e : pairs[c]) {
                if (e == Skip) {
                    ++t;
                    continue;
                }
                if (e & NewTriangle)
                    ++t;
                f(e & ~NewTriangle, std::uint32_t(t));
            }
        };
        // Counting sort by tile.
        std::vector<std::uint32_t> start(tileCount + 1, 0);
        std::size_t total = 0;
        for (std::size_t c = 0; c < chunks; ++c)
            forEachPair(c, [&](std::uint32_t tile, std::uint32_t) {
                ++start[std::size_t(tile) + 1];
                ++total;
            });
        for (std::size_t i = 1; i <= tileCount; ++i)
            start[i] += start[i - 1];
        m_tileTris.resize(total);
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t c = 0; c < chunks; ++c) {
            forEachPair(c, [&](std::uint32_t tile, std::uint32_t t) { m_tileTris[fill[tile]++] = t; });
            std::vector<std::uint32_t>().swap(pairs[c]); // for the tiles' work next
        }
        for (std::size_t i = 0; i < tileCount; ++i)
            if (start[i + 1] > start[i])
                m_work.push_back({std::uint32_t(i), start[i], start[i + 1]});
        m_pairs = total;
    }

    void run(Interrupter &interrupter)
    {
        tbb::enumerable_thread_specific<TileScratch> scratch;
        std::atomic<std::size_t> done{0};
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, m_work.size(), 1), [&](const auto &r) {
            TileScratch &s = scratch.local();
            if (m_dominant && s.domWeight.empty()) {
                s.domColour.resize(TileVoxels);
                s.domKey.resize(TileVoxels);
                s.domWeight.assign(TileVoxels, 0.0f);
            }
            for (std::size_t w = r.begin(); w != r.end(); ++w) {
                if (m_cancelled.load(std::memory_order_relaxed))
                    return;
                processTile(m_work[w], s);
                const std::size_t d = done.fetch_add(1) + 1;
                if (interrupter.wasInterrupted(int(100 * d / std::max<std::size_t>(1, m_work.size()))))
                    m_cancelled = true;
            }
        });
        for (TileScratch &s : scratch)
            for (auto &b : s.output)
                m_blocks.push_back(std::move(b));
    }

    bool cancelled() const { return m_cancelled; }
    std::vector<std::unique_ptr<VoxelBlock>> &blocks() { return m_blocks; }
    std::uint64_t pairs() const { return m_pairs; }

private:
    struct TileWork { std::uint32_t tile, begin, end; };

    void processTile(const TileWork &w, TileScratch &s)
    {
        const glm::ivec3 tc(int(w.tile % std::uint32_t(m_tiles.x)), int((w.tile / std::uint32_t(m_tiles.x)) % std::uint32_t(m_tiles.y)),
                            int(w.tile / (std::uint32_t(m_tiles.x) * std::uint32_t(m_tiles.y))));
        const glm::ivec3 tileLo = tc * TileDim;
        const glm::ivec3 tileHi = glm::min(tileLo + (TileDim - 1), m_spec.dims - 1);
        s.touched.clear();
        for (std::uint32_t i = w.begin; i < w.end; ++i) {
            const std::uint32_t t = m_tileTris[i];
            if (m_options.voxels == VoxelMode::Thin)
                markThin(t, tileLo, tileHi, s);
            else
                markConservative(t, tileLo, tileHi, s);
        }
        if (s.touched.empty())
            return;
        if (m_sample)
            for (std::uint32_t i = w.begin; i < w.end; ++i)
                sampleInTile(m_tileTris[i], tileLo, tileHi, s);
        emitBlocks(tileLo, s);
    }

    void markConservative(std::uint32_t t, const glm::ivec3 &tileLo, const glm::ivec3 &tileHi, TileScratch &s) const
    {
        const auto &idx = m_mesh.indices();
        const glm::dvec3 a = point(idx[3 * t]), b = point(idx[3 * t + 1]), c = point(idx[3 * t + 2]);
        glm::ivec3 lo, hi;
        const Range range = rangeOf(a, b, c);
        if (!voxelRange(range, lo, hi, tileLo, tileHi))
            return;
        const double grow = m_options.boxGrow;
        if (grow >= 0.0) {
            const RangeShape shape = shapeOf(range);
            if (shape.wide <= 1) {
                // The range, before tile clipping, is one voxel thick across two axes (or a
                // single voxel): the triangle lies inside that column and, being connected,
                // reaches every coordinate between its extremes along the third axis, so it
                // touches every voxel of the range. No test needed; dense meshes are mostly
                // such triangles.
                const int axis = shape.wideAxis;
                glm::ivec3 p = lo;
                for (int k = lo[axis]; k <= hi[axis]; ++k) {
                    p[axis] = k;
                    s.mark(localIndex(p.x - tileLo.x, p.y - tileLo.y, p.z - tileLo.z), t);
                }
                return;
            }
            if (shape.thinAxis >= 0) {
                // One voxel thick along w: every box of the range contains the triangle's whole
                // extent along w, so box and triangle meet exactly when their projections along
                // w do (the box normals hold by the range). One projection, no plane test.
                const int w = shape.thinAxis, u = (w + 1) % 3, v = (w + 2) % 3;
                const TriangleProjection projection(a, b, c, 1.0 + 2.0 * grow, w);
                glm::ivec3 p;
                p[w] = lo[w];
                for (p[u] = lo[u]; p[u] <= hi[u]; ++p[u])
                    for (p[v] = lo[v]; p[v] <= hi[v]; ++p[v])
                        if (projection.overlaps(p[u] - grow, p[v] - grow))
                            s.mark(localIndex(p.x - tileLo.x, p.y - tileLo.y, p.z - tileLo.z), t);
                return;
            }
        }
        const glm::dvec3 n = glm::cross(b - a, c - a);
        const glm::dvec3 an = glm::abs(n);
        const int d = an.x >= an.y && an.x >= an.z ? 0 : (an.y >= an.z ? 1 : 2);
        const double e2 = std::max({glm::dot(b - a, b - a), glm::dot(c - b, c - b), glm::dot(a - c, a - c)});
        // The box normals hold by the loop bounds (lo, hi) for boxes of size 1 or more; shrunk
        // boxes (a negative boxGrow, for tests) need them checked. The tester does the rest.
        const TriangleBoxTester tester(a, b, c, 1.0 + 2.0 * grow);
        const glm::dvec3 triMin = glm::min(a, glm::min(b, c)), triMax = glm::max(a, glm::max(b, c));
        auto boxNormals = [&](const glm::dvec3 &q) {
            return grow >= 0.0 || (glm::all(glm::lessThanEqual(q, triMax)) && glm::all(glm::greaterThanEqual(q + (1.0 + 2.0 * grow), triMin)));
        };
        if (!(an[d] > 1e-12 * e2)) {
            // Degenerate (a segment or a point): the depth is no function of the column, so
            // test the whole (tile-clipped) range.
            for (int x = lo.x; x <= hi.x; ++x)
                for (int y = lo.y; y <= hi.y; ++y)
                    for (int z = lo.z; z <= hi.z; ++z)
                        if (boxNormals(glm::dvec3(x, y, z) - grow) && tester.overlapsInRange(glm::dvec3(x, y, z) - grow))
                            s.mark(localIndex(x - tileLo.x, y - tileLo.y, z - tileLo.z), t);
            return;
        }
        const int u = (d + 1) % 3, v = (d + 2) % 3;
        // Plane depth w(u, v) = base - cu*u - cv*v; |cu|, |cv| <= 1 because d is dominant.
        const double cu = n[u] / n[d], cv = n[v] / n[d];
        const double base = glm::dot(n, a) / n[d];
        const double spanLo = std::min(0.0, cu) + std::min(0.0, cv), spanHi = std::max(0.0, cu) + std::max(0.0, cv);
        const double triLo = std::min({a[d], b[d], c[d]}), triHi = std::max({a[d], b[d], c[d]});
        // Widens the candidate range only; the tests decide. A box grown by g reaches g deeper
        // and g wider on each side across the column, where the plane's depth moves by up to
        // g (|cu| + |cv|).
        const double eps = 1e-9 + std::max(0.0, grow) * (1.0 + std::abs(cu) + std::abs(cv));
        glm::dvec3 q;
        for (int iu = lo[u]; iu <= hi[u]; ++iu)
            for (int iv = lo[v]; iv <= hi[v]; ++iv) {
                // The projection along the dominant axis is the same for the whole column.
                if (!tester.projection(d, iu - grow, iv - grow))
                    continue;
                const double w0 = base - cu * iu - cv * iv;
                const double wlo = std::max(w0 - spanHi, triLo) - eps, whi = std::min(w0 - spanLo, triHi) + eps;
                const int k0 = std::max(int(std::ceil(wlo)) - 1, lo[d]), k1 = std::min(int(std::floor(whi)), hi[d]);
                q[u] = iu - grow, q[v] = iv - grow;
                for (int k = k0; k <= k1; ++k) {
                    q[d] = k - grow;
                    if (tester.plane(q) && tester.projection(u, q[(u + 1) % 3], q[(u + 2) % 3])
                        && tester.projection(v, q[(v + 1) % 3], q[(v + 2) % 3]) && boxNormals(q)) {
                        glm::ivec3 r;
                        r[u] = iu, r[v] = iv, r[d] = k;
                        s.mark(localIndex(r.x - tileLo.x, r.y - tileLo.y, r.z - tileLo.z), t);
                    }
                }
            }
    }

    void markThin(std::uint32_t t, const glm::ivec3 &tileLo, const glm::ivec3 &tileHi, TileScratch &s) const
    {
        const auto &idx = m_mesh.indices();
        const glm::dvec3 a = point(idx[3 * t]), b = point(idx[3 * t + 1]), c = point(idx[3 * t + 2]);
        const glm::dvec3 n = glm::cross(b - a, c - a);
        const glm::dvec3 mn = glm::min(a, glm::min(b, c)), mx = glm::max(a, glm::max(b, c));
        const double nd = glm::dot(n, a);
        for (int d = 0; d < 3; ++d) {
            if (n[d] == 0.0)
                continue; // parallel to this axis: its centre segments cannot cross it
            const int u = (d + 1) % 3, v = (d + 2) % 3;
            // Centres at i + 0.5 within the projected bounds.
            const int u0 = std::max(int(std::ceil(std::max(mn[u] - 0.5, tileLo[u] - 1.0))), tileLo[u]);
            const int u1 = std::min(int(std::floor(std::min(mx[u] - 0.5, tileHi[u] + 1.0))), tileHi[u]);
            const int v0 = std::max(int(std::ceil(std::max(mn[v] - 0.5, tileLo[v] - 1.0))), tileLo[v]);
            const int v1 = std::min(int(std::floor(std::min(mx[v] - 0.5, tileHi[v] + 1.0))), tileHi[v]);
            const double sgn = n[d] > 0.0 ? 1.0 : -1.0;
            // Edge functions in a canonical vertex order: two triangles sharing an edge get
            // exact negatives of each other, so a centre on the edge is never lost by both.
            auto edge = [&](const glm::dvec3 &p, const glm::dvec3 &q, double pu, double pv) {
                const bool swap = q[u] < p[u] || (q[u] == p[u] && q[v] < p[v]);
                const glm::dvec3 &s0 = swap ? q : p, &s1 = swap ? p : q;
                const double e = (s1[u] - s0[u]) * (pv - s0[v]) - (s1[v] - s0[v]) * (pu - s0[u]);
                return sgn * (swap ? -e : e);
            };
            glm::ivec3 r;
            for (int iu = u0; iu <= u1; ++iu)
                for (int iv = v0; iv <= v1; ++iv) {
                    const double pu = iu + 0.5, pv = iv + 0.5;
                    if (edge(a, b, pu, pv) < 0.0 || edge(b, c, pu, pv) < 0.0 || edge(c, a, pu, pv) < 0.0)
                        continue;
                    // The segment crosses the triangle at depth w: in voxel floor(w), and also in
                    // floor(w) - 1 when w is an integer. Within 1e-9 of a boundary rounding could
                    // pick the wrong side, so both sides are candidates and the exact test keeps
                    // those the triangle touches: thin voxels are always conservative voxels.
                    const double w = (nd - n[u] * pu - n[v] * pv) / n[d];
                    const double fk = std::floor(w);
                    const bool nearLow = w - fk <= 1e-9, nearHigh = fk + 1.0 - w <= 1e-9;
                    double ks[3];
                    int nk = 0;
                    if (nearLow)
                        ks[nk++] = fk - 1.0;
                    ks[nk++] = fk;
                    if (nearHigh)
                        ks[nk++] = fk + 1.0;
                    r[u] = iu, r[v] = iv;
                    for (int i = 0; i < nk; ++i) {
                        if (ks[i] < tileLo[d] || ks[i] > tileHi[d])
                            continue;
                        r[d] = int(ks[i]);
                        if (nk > 1 && !triangleBoxOverlap(glm::dvec3(r), glm::dvec3(1.0), a, b, c))
                            continue;
                        s.mark(localIndex(r.x - tileLo.x, r.y - tileLo.y, r.z - tileLo.z), t);
                    }
                }
        }
    }

    void sampleInTile(std::uint32_t t, const glm::ivec3 &tileLo, const glm::ivec3 &tileHi, TileScratch &s) const
    {
        const auto &idx = m_mesh.indices();
        const glm::dvec3 a = point(idx[3 * t]), b = point(idx[3 * t + 1]), c = point(idx[3 * t + 2]);
        glm::ivec3 lo, hi;
        const Range range = rangeOf(a, b, c);
        if (!voxelRange(range, lo, hi, tileLo, tileHi))
            return;
        const glm::dvec3 cr = glm::cross(b - a, c - a);
        const double len = glm::length(cr);
        const glm::vec3 faceNormal = len > 0.0 ? glm::vec3(cr / len) : glm::vec3(0.0f);
        PolyVertex polyA[9], polyB[9];
        polyA[0] = {a, 0.0, 0.0}, polyA[1] = {b, 1.0, 0.0}, polyA[2] = {c, 0.0, 1.0};
        int n = 3;
        const glm::dvec3 mn = glm::min(a, glm::min(b, c)), mx = glm::max(a, glm::max(b, c));
        const glm::dvec3 boxLo(tileLo), boxHi(tileHi + 1);
        PolyVertex *in = polyA, *out = polyB;
        for (int k = 0; k < 3 && n > 0; ++k) {
            if (mn[k] < boxLo[k]) {
                n = clipPolygon(in, n, out, k, boxLo[k], -1.0);
                std::swap(in, out);
            }
            if (n > 0 && mx[k] > boxHi[k]) {
                n = clipPolygon(in, n, out, k, boxHi[k], 1.0);
                std::swap(in, out);
            }
        }
        if (n < 3)
            return;
        const bool colour = m_options.colour && !m_uniform;
        auto accumulate = [&](const glm::dvec3 &p, double b1, double b2, double w) {
            const glm::ivec3 v = glm::ivec3(glm::floor(p)) - tileLo;
            if (v.x < 0 || v.y < 0 || v.z < 0 || v.x >= TileDim || v.y >= TileDim || v.z >= TileDim)
                return;
            const int i = localIndex(v.x, v.y, v.z);
            if (!s.isSet(i))
                return; // thin mode, or a sample on a boundary of an unset voxel
            const float fw = float(w);
            if (colour) {
                const glm::vec4 c = m_mesh.colourAt(t, float(b1), float(b2));
                s.colourSum[std::size_t(i)] += c * fw;
                if (m_dominant) {
                    // Boyer and Moore's majority vote, weighted by area, on 8-bit colours: a
                    // colour covering more than half the voxel's surface always wins, and the
                    // winner is always a colour the surface has.
                    const std::uint32_t key = packRgba8(encodeRgba8(c));
                    float &dw = s.domWeight[std::size_t(i)];
                    if (dw <= 0.0f || s.domKey[std::size_t(i)] == key) {
                        if (dw <= 0.0f)
                            s.domKey[std::size_t(i)] = key, s.domColour[std::size_t(i)] = c;
                        dw += fw;
                    } else {
                        dw -= fw;
                        if (dw < 0.0f)
                            s.domKey[std::size_t(i)] = key, s.domColour[std::size_t(i)] = c, dw = -dw;
                    }
                }
            }
            s.normalSum[std::size_t(i)] += faceNormal * fw;
            s.weight[std::size_t(i)] += fw;
        };
        for (int k = 1; k + 1 < n; ++k)
            sampleTriangle(in[0], in[k], in[k + 1], accumulate);
    }

    VoxelAttributes attributesOf(int i, const glm::ivec3 &tileLo, const TileScratch &s) const
    {
        VoxelAttributes attr;
        attr.samples = s.hits[std::size_t(i)];
        if (!m_options.colour && !m_options.normals)
            return attr;
        const float w = s.weight[std::size_t(i)];
        glm::vec4 colour = m_uniformColour;
        glm::vec3 normal(0.0f);
        if (m_sample && w > 0.0f) {
            if (m_options.colour && !m_uniform)
                colour = m_dominant ? s.domColour[std::size_t(i)] : s.colourSum[std::size_t(i)] / w;
            normal = s.normalSum[std::size_t(i)];
        } else if (m_sample) {
            // Touched, but no sample landed inside (a corner or an edge grazes the voxel):
            // take the surface at the point of the first touching triangle nearest the centre.
            const std::uint32_t t = s.firstTri[std::size_t(i)];
            const auto &idx = m_mesh.indices();
            const glm::dvec3 a = point(idx[3 * t]), b = point(idx[3 * t + 1]), c = point(idx[3 * t + 2]);
            const glm::ivec3 local(i >> (2 * TileLog2), (i >> TileLog2) & (TileDim - 1), i & (TileDim - 1));
            double wb = 0.0, wc = 0.0;
            closestPointBarycentric(glm::dvec3(tileLo + local) + 0.5, a, b, c, wb, wc);
            if (m_options.colour && !m_uniform)
                colour = m_mesh.colourAt(t, float(wb), float(wc));
            normal = glm::vec3(glm::cross(b - a, c - a));
        }
        if (m_options.colour)
            attr.colour = encodeRgba8(colour);
        if (m_options.normals)
            attr.normal = encodeNormal(normal);
        return attr;
    }

    void emitBlocks(const glm::ivec3 &tileLo, TileScratch &s) const
    {
        // Group touched voxels by their 8^3 block, then pack each block once.
        constexpr int Blocks = BlocksPerTileAxis * BlocksPerTileAxis * BlocksPerTileAxis;
        std::array<VoxelBlock::Mask, Blocks> masks{};
        std::array<bool, Blocks> used{};
        for (int i : s.touched) {
            const int x = i >> (2 * TileLog2), y = (i >> TileLog2) & (TileDim - 1), z = i & (TileDim - 1);
            const int blk = ((x >> 3) * BlocksPerTileAxis + (y >> 3)) * BlocksPerTileAxis + (z >> 3);
            const int off = VoxelBlock::offsetOf(glm::ivec3(x, y, z));
            masks[std::size_t(blk)][std::size_t(off >> 6)] |= std::uint64_t(1) << (off & 63);
            used[std::size_t(blk)] = true;
        }
        for (int blk = 0; blk < Blocks; ++blk) {
            if (!used[std::size_t(blk)])
                continue;
            const glm::ivec3 bl(blk / (BlocksPerTileAxis * BlocksPerTileAxis), (blk / BlocksPerTileAxis) % BlocksPerTileAxis,
                                blk % BlocksPerTileAxis);
            const glm::ivec3 local0 = bl * VoxelBlock::Dim;
            const VoxelBlock::Mask &mask = masks[std::size_t(blk)];
            std::size_t count = 0;
            for (std::uint64_t word : mask)
                count += std::size_t(std::popcount(word));
            std::vector<VoxelAttributes> packed;
            packed.reserve(count); // exact: blocks live as long as the grid
            for (int w = 0; w < VoxelBlock::Size / 64; ++w)
                for (std::uint64_t bits = mask[std::size_t(w)]; bits; bits &= bits - 1) {
                    const glm::ivec3 l = local0 + VoxelBlock::localOf(w * 64 + std::countr_zero(bits));
                    packed.push_back(attributesOf(localIndex(l.x, l.y, l.z), tileLo, s));
                }
            auto block = std::make_unique<VoxelBlock>(tileLo + local0);
            block->assignPacked(mask, std::move(packed));
            s.output.push_back(std::move(block));
        }
        for (int i : s.touched)
            s.bits[std::size_t(i >> 6)] = 0;
    }

    const TriangleMesh &m_mesh;
    const VoxelizeOptions &m_options;
    GridSpec m_spec;
    bool m_uniform = false;
    bool m_dominant = false;
    bool m_sample = false;
    glm::vec4 m_uniformColour{1.0f};
    double m_inv; // voxels per mesh unit
    glm::ivec3 m_tiles{0};
    std::vector<std::uint32_t> m_tileTris;
    std::vector<TileWork> m_work;
    std::vector<std::unique_ptr<VoxelBlock>> m_blocks;
    std::atomic<bool> m_cancelled{false};
    std::uint64_t m_pairs = 0;
};

} // namespace

Result<VoxelGrid> CpuVoxelizer::voxelize(const TriangleMesh &mesh, const VoxelizeOptions &options,
                                         Interrupter &interrupter, VoxelizeStats *stats)
{
    return Voxelizer::frame(mesh, options, interrupter, stats, &CpuVoxelizer::surface);
}

Result<SurfaceVoxels> CpuVoxelizer::surface(const SurfaceJob &job)
{
    const VoxelizeOptions &options = job.options;
    const GridSpec &spec = job.spec;
    Interrupter &interrupter = job.interrupter;
    const InterrupterScope scope(interrupter, "Voxelizing on the CPU");
    const auto t0 = Clock::now();
    Job work(job.mesh, options, spec);
    work.bin(interrupter);
    const double setup = secondsSince(t0);
    const auto t1 = Clock::now();
    if (!work.cancelled())
        work.run(interrupter);
    if (work.cancelled())
        return makeError(Error::Kind::Cancelled, QStringLiteral("voxelization was cancelled"));
    SurfaceVoxels out;
    out.blocks = std::move(work.blocks());
    out.metadata[GridMetadata::Backend] = QStringLiteral("cpu");
    if (VoxelizeStats *stats = job.stats) {
        stats->backend = QStringLiteral("cpu");
        stats->raster.clear();
        stats->setupSeconds = setup;
        stats->voxelizeSeconds = secondsSince(t1);
        stats->readbackSeconds = 0;
        stats->buildSeconds = 0;
        stats->fragments = work.pairs();
        stats->passes = 1;
    }
    return out;
}

} // namespace voxsmith
