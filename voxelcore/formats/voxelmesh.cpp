#include "formats/voxelmesh.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <bit>
#include <bitset>
#include <set>
#include <tuple>

namespace voxsmith {

namespace {

struct Face
{
    std::uint64_t key; // layer, v, u (21 bits each, offset so negatives sort)
    std::uint32_t colour;
    bool operator<(const Face &o) const { return key < o.key; }
};

constexpr int Bias = 1 << 20;
std::uint64_t faceKey(int layer, int v, int u)
{
    return std::uint64_t(layer + Bias) << 42 | std::uint64_t(v + Bias) << 21 | std::uint64_t(u + Bias);
}

} // namespace

std::vector<VoxelQuad> voxelQuads(const VoxelGrid &grid, bool merge, Interrupter &interrupter)
{
    std::vector<VoxelQuad> quads;
    std::vector<Face> faces;
    for (int axis = 0; axis < 3; ++axis)
        for (int sign : {-1, 1}) {
            if (interrupter.wasInterrupted(int(100 * (axis * 2 + (sign > 0)) / 6)))
                return {};
            const int ua = (axis + 1) % 3, va = (axis + 2) % 3;
            glm::ivec3 step(0);
            step[axis] = sign;
            faces.clear();
            for (const auto &b : grid.blocks()) {
                const glm::ivec3 o = b->origin();
                const VoxelBlock *next = grid.findBlock(o + step * VoxelBlock::Dim);
                b->forEachOn([&](int offset, const VoxelAttributes &a) {
                    const glm::ivec3 l = VoxelBlock::localOf(offset);
                    glm::ivec3 n = l + step;
                    bool covered;
                    if (n[axis] >= 0 && n[axis] < VoxelBlock::Dim)
                        covered = b->isOn(VoxelBlock::offsetOf(n));
                    else
                        covered = next && next->isOn(VoxelBlock::offsetOf(n & 7));
                    if (covered)
                        return;
                    const glm::ivec3 v = o + l;
                    faces.push_back({faceKey(v[axis] + (sign > 0 ? 1 : 0), v[va], v[ua]), packRgba8(Rgba8{a.colour.r, a.colour.g, a.colour.b, 255})});
                });
            }
            tbb::parallel_sort(faces.begin(), faces.end());
            auto layerOf = [](std::uint64_t k) { return int(k >> 42) - Bias; };
            auto vOf = [](std::uint64_t k) { return int((k >> 21) & 0x1fffff) - Bias; };
            auto uOf = [](std::uint64_t k) { return int(k & 0x1fffff) - Bias; };
            if (!merge) {
                for (const Face &f : faces) {
                    const int u = uOf(f.key), v = vOf(f.key);
                    quads.push_back({std::uint8_t(axis), std::int8_t(sign), layerOf(f.key), u, v, u + 1, v + 1, f.colour});
                }
                continue;
            }
            // Runs along u within a row, then runs with the same span and colour stacked along v:
            // the rows come in order, and the spans of a row in order of u, so the spans of the
            // row below are matched with a walk, not a lookup.
            struct Span { int u0, u1; std::uint32_t colour; std::size_t quad; };
            std::vector<Span> below, here;
            int curLayer = 0, curV = 0;
            bool first = true;
            std::size_t walk = 0;
            std::size_t i = 0;
            while (i < faces.size()) {
                const int layer = layerOf(faces[i].key), v = vOf(faces[i].key), u0 = uOf(faces[i].key);
                const std::uint32_t colour = faces[i].colour;
                std::size_t j = i + 1;
                int u1 = u0 + 1;
                while (j < faces.size() && faces[j].key == faceKey(layer, v, u1) && faces[j].colour == colour) {
                    ++u1;
                    ++j;
                }
                if (first || layer != curLayer || v != curV) {
                    const bool adjacent = !first && layer == curLayer && v == curV + 1;
                    below.swap(here);
                    here.clear();
                    if (!adjacent)
                        below.clear();
                    walk = 0;
                    curLayer = layer, curV = v, first = false;
                }
                while (walk < below.size() && below[walk].u0 < u0)
                    ++walk;
                if (walk < below.size() && below[walk].u0 == u0 && below[walk].u1 == u1 && below[walk].colour == colour) {
                    quads[below[walk].quad].v1 = v + 1;
                    here.push_back({u0, u1, colour, below[walk].quad});
                    ++walk;
                } else {
                    quads.push_back({std::uint8_t(axis), std::int8_t(sign), layer, u0, v, u1, v + 1, colour});
                    here.push_back({u0, u1, colour, quads.size() - 1});
                }
                i = j;
            }
        }
    return quads;
}

namespace {

glm::ivec3 corner(const VoxelQuad &q, int u, int v)
{
    glm::ivec3 p(0);
    p[q.axis] = q.layer;
    p[(q.axis + 1) % 3] = u;
    p[(q.axis + 2) % 3] = v;
    return p;
}

/// A point on an axis-aligned line: the line (its axis and the other two coordinates) in the
/// high bits, the coordinate along it in the low 20, so that sorting groups lines and orders
/// points along them. Coordinates are biased by 2^19.
constexpr int LineBias = 1 << 19;
std::uint64_t linePoint(const glm::ivec3 &p, int axis, int along)
{
    const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    const int a = p[std::min(o1, o2)], b = p[std::max(o1, o2)];
    return std::uint64_t(axis) << 60 | std::uint64_t(a + LineBias) << 40 | std::uint64_t(b + LineBias) << 20 | std::uint64_t(along + LineBias);
}

/// @name Where voxels meet only along an edge or at a corner, a lattice point is split into
/// one vertex per fan of faces, so that the surface is a manifold by vertex index.
///
/// The 12 unit squares around a lattice point p, in the three planes through it: square
/// (a, du, dv) = 4a + du + 2dv lies in the plane normal to axis a, on the side du of p along
/// u = (a + 1) % 3 and dv along v = (a + 2) % 3. The 8 cells around p are numbered by their side
/// of p along each axis, dx + 2dy + 4dz (cell d spans [p + d - 1, p + d]). A square is a face
/// where the two cells it separates differ. The 6 edges from p are numbered 2e + side (along
/// axis e, towards side 0 or 1). Faces around an edge are paired: there are 0, 2 or 4 of them,
/// and 4 (two voxels meeting along the edge only) pair by voxel, each voxel's two faces there
/// one sheet, unless the two voxels are joined by other voxels around both ends of the edge:
/// there the sheets would meet again at both ends, the edge then in four triangles, so they
/// pair by empty cell instead (the two cannot both be joined at one end: the voxels' join
/// there would cut the empty cells' apart). A fan is a set of faces so linked: a disc.
/// @{
struct FanTable
{
    /// config, edges paired by empty cell (bit 2e + side), square -> the fan's lowest square
    std::vector<std::array<std::uint8_t, 12>> fan = std::vector<std::array<std::uint8_t, 12>>(256 * 64);
    std::array<std::uint8_t, 256> diagonal{}; ///< config -> the edges with four faces
    std::array<bool, 256> split{};            ///< config -> whether its point can be more than one vertex

    static glm::ivec3 cell(int c) { return {c & 1, (c >> 1) & 1, (c >> 2) & 1}; }
    static int index(const glm::ivec3 &d) { return d.x + 2 * d.y + 4 * d.z; }
    /// The cells on either side of @p square: c0 on side 0 of its plane, c1 on side 1.
    static void cells(int square, glm::ivec3 &c0, glm::ivec3 &c1)
    {
        const int a = square / 4, u = (a + 1) % 3, v = (a + 2) % 3;
        c0 = glm::ivec3(0);
        c0[u] = square & 1;
        c0[v] = (square >> 1) & 1;
        c1 = c0;
        c1[a] = 1;
    }
    /// The faces around edge (@p e, @p side) in @p config, as many as it has.
    static int facesAround(int config, int e, int side, int (&faces)[4])
    {
        int n = 0;
        for (int square = 0; square < 12; ++square) {
            glm::ivec3 c0, c1;
            cells(square, c0, c1);
            if (square / 4 != e && c0[e] == side && ((config >> index(c0)) & 1) != ((config >> index(c1)) & 1))
                faces[n++] = square;
        }
        return n;
    }

    FanTable()
    {
        for (int config = 0; config < 256; ++config)
            for (int e = 0; e < 6; ++e) {
                int faces[4];
                if (facesAround(config, e / 2, e % 2, faces) == 4)
                    diagonal[std::size_t(config)] |= std::uint8_t(1 << e);
            }
        for (int config = 0; config < 256; ++config)
            for (int byEmpty = 0; byEmpty < 64; ++byEmpty) {
                if ((byEmpty & ~diagonal[std::size_t(config)]) != 0)
                    continue;
                std::array<int, 12> parent;
                for (int i = 0; i < 12; ++i)
                    parent[std::size_t(i)] = i;
                auto root = [&](int i) {
                    while (parent[std::size_t(i)] != i)
                        i = parent[std::size_t(i)];
                    return i;
                };
                auto join = [&](int a, int b) {
                    const int ra = root(a), rb = root(b);
                    parent[std::size_t(std::max(ra, rb))] = std::min(ra, rb);
                };
                for (int e = 0; e < 6; ++e) {
                    int faces[4];
                    const int n = facesAround(config, e / 2, e % 2, faces);
                    if (n == 2)
                        join(faces[0], faces[1]);
                    if (n != 4)
                        continue;
                    // The two faces of one voxel (or of one empty cell) are one sheet.
                    const bool on = !((byEmpty >> e) & 1);
                    auto owner = [&](int square) {
                        glm::ivec3 c0, c1;
                        cells(square, c0, c1);
                        return bool((config >> index(c0)) & 1) == on ? c0 : c1;
                    };
                    for (int i = 0; i < 4; ++i)
                        for (int j = i + 1; j < 4; ++j)
                            if (owner(faces[i]) == owner(faces[j]))
                                join(faces[i], faces[j]);
                }
                for (int i = 0; i < 12; ++i)
                    fan[std::size_t(config * 64 + byEmpty)][std::size_t(i)] = std::uint8_t(root(i));
            }
        for (int config = 0; config < 256; ++config) {
            std::set<int> fans;
            for (int square = 0; square < 12; ++square) {
                glm::ivec3 c0, c1;
                cells(square, c0, c1);
                if (((config >> index(c0)) & 1) != ((config >> index(c1)) & 1))
                    fans.insert(fan[std::size_t(config * 64)][std::size_t(square)]);
            }
            split[std::size_t(config)] = diagonal[std::size_t(config)] != 0 || fans.size() > 1;
        }
    }
    static const FanTable &get()
    {
        static const FanTable table;
        return table;
    }
};

/// What a quad's centre takes for a fan: no lattice point's.
constexpr std::uint8_t CentreFan = 12;

/// Whether the two voxels meeting along edge (@p e, @p side) of lattice point @p p are joined
/// by others around both ends of the line of such edges it is on (the voxels along it meeting
/// along edges only): in the layer of cells past each end. Every point of the line so decides
/// alike, whether or not it is a vertex.
bool joinedAtBothEnds(VoxelGrid::ConstAccessor &acc, const glm::ivec3 &p, int e, int side)
{
    glm::ivec3 step(0);
    step[e] = 1;
    // The four cells around the edge, in order around it (the on ones opposite each other).
    const int u = (e + 1) % 3, v = (e + 2) % 3;
    glm::ivec3 around[4];
    const int order[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (int k = 0; k < 4; ++k) {
        glm::ivec3 d(0);
        d[e] = side;
        d[u] = order[k][0];
        d[v] = order[k][1];
        around[k] = p + d - 1;
    }
    const int first = acc.find(around[0]) ? 0 : 1; // the on ones: first and first + 2
    auto on = [&](int k, int shift) { return acc.find(around[k % 4] + shift * step) != nullptr; };
    auto meetAlongTheEdge = [&](int shift) { return on(first, shift) && on(first + 2, shift) && !on(first + 1, shift) && !on(first + 3, shift); };
    auto joined = [&](int shift) { return on(first, shift) && on(first + 2, shift) && (on(first + 1, shift) || on(first + 3, shift)); };
    int below = -1, above = 1;
    while (meetAlongTheEdge(below)) // (the line ends where the voxels end: within the grid)
        --below;
    while (meetAlongTheEdge(above))
        ++above;
    return joined(below) && joined(above);
}

/// The configuration of the 8 cells around lattice point @p p (FanTable).
int configAt(VoxelGrid::ConstAccessor &acc, const glm::ivec3 &p)
{
    int config = 0;
    for (int c = 0; c < 8; ++c)
        if (acc.find(p + FanTable::cell(c) - 1))
            config |= 1 << c;
    return config;
}

/// The fan that the square of @p q at lattice point @p p (a corner of @p q, or a point on its
/// edge) belongs to there.
std::uint8_t fanAt(VoxelGrid::ConstAccessor &acc, const VoxelQuad &q, const glm::ivec3 &p)
{
    const FanTable &table = FanTable::get();
    const int config = configAt(acc, p);
    int byEmpty = 0;
    if (const int diagonal = table.diagonal[std::size_t(config)]; diagonal != 0)
        for (int e = 0; e < 6; ++e)
            if (((diagonal >> e) & 1) && joinedAtBothEnds(acc, p, e / 2, e % 2))
                byEmpty |= 1 << e;
    const int u = (q.axis + 1) % 3, v = (q.axis + 2) % 3;
    const int square = 4 * q.axis + (p[u] < q.u1 ? 1 : 0) + 2 * (p[v] < q.v1 ? 1 : 0);
    return table.fan[std::size_t(config * 64 + byEmpty)][std::size_t(square)];
}
/// The lattice points of @p grid that can be more than one vertex (FanTable::split), sorted:
/// few, where voxels meet along an edge or at a corner only. Each block's points are looked
/// at with the block and the cells around it copied to a dense array, in parallel.
class SplitPoints
{
public:
    explicit SplitPoints(const VoxelGrid &grid)
    {
        const FanTable &table = FanTable::get();
        tbb::enumerable_thread_specific<std::vector<glm::ivec3>> found;
        const auto &blocks = grid.blocks();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size(), 64), [&](const tbb::blocked_range<std::size_t> &r) {
            std::vector<glm::ivec3> &out = found.local();
            std::array<std::uint8_t, 1000> occ; // cells origin - 1 .. origin + 8
            for (std::size_t bi = r.begin(); bi != r.end(); ++bi) {
                const glm::ivec3 o = blocks[bi]->origin();
                const VoxelBlock *near[27];
                for (int n = 0; n < 27; ++n)
                    near[n] = n == 13 ? blocks[bi].get() : grid.findBlock(o + (glm::ivec3(n % 3, n / 3 % 3, n / 9) - 1) * VoxelBlock::Dim);
                // Along each axis, cell i of the array is in the block before (0), this one
                // (1 to 8) or the one after (9), at i - 1 modulo 8 in it.
                static constexpr int side[10] = {0, 1, 1, 1, 1, 1, 1, 1, 1, 2}, local[10] = {7, 0, 1, 2, 3, 4, 5, 6, 7, 0};
                for (int z = 0; z < 10; ++z)
                    for (int y = 0; y < 10; ++y)
                        for (int x = 0; x < 10; ++x) {
                            const VoxelBlock *b = near[side[x] + 3 * side[y] + 9 * side[z]];
                            occ[std::size_t(x + 10 * y + 100 * z)] = b && b->isOn(VoxelBlock::offsetOf({local[x], local[y], local[z]}));
                        }
                for (int k = 0; k < 9; ++k)
                    for (int j = 0; j < 9; ++j)
                        for (int i = 0; i < 9; ++i) {
                            int config = 0;
                            for (int c = 0; c < 8; ++c)
                                config |= occ[std::size_t((i + (c & 1)) + 10 * (j + ((c >> 1) & 1)) + 100 * (k + (c >> 2)))] << c;
                            if (table.split[std::size_t(config)])
                                out.push_back(o + glm::ivec3(i, j, k));
                        }
            }
        });
        for (const auto &v : found)
            m_points.insert(m_points.end(), v.begin(), v.end());
        auto less = [](const glm::ivec3 &a, const glm::ivec3 &b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
        std::sort(m_points.begin(), m_points.end(), less);
        m_points.erase(std::unique(m_points.begin(), m_points.end()), m_points.end());
        for (const glm::ivec3 &p : m_points)
            m_filter[hash(p) % m_filter.size()] = true;
    }
    bool contains(const glm::ivec3 &p) const
    {
        if (!m_filter[hash(p) % m_filter.size()])
            return false;
        return std::binary_search(m_points.begin(), m_points.end(), p, [](const glm::ivec3 &a, const glm::ivec3 &b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); });
    }
    std::size_t size() const { return m_points.size(); }
    const std::vector<glm::ivec3> &points() const { return m_points; }

private:
    static std::size_t hash(const glm::ivec3 &p)
    {
        std::uint64_t h = (std::uint64_t(std::uint32_t(p.x)) * 0x9e3779b97f4a7c15ull) ^ (std::uint64_t(std::uint32_t(p.y)) * 0xc2b2ae3d27d4eb4full) ^
                          (std::uint64_t(std::uint32_t(p.z)) * 0x165667b19e3779f9ull);
        return std::size_t(h ^ (h >> 32));
    }
    std::vector<glm::ivec3> m_points;
    std::bitset<1 << 20> m_filter;
};
/// @}

/// Open addressing from (doubled position, fan, colour) to a vertex index.
class VertexIndex
{
public:
    explicit VertexIndex(std::size_t expected)
    {
        std::size_t n = 16;
        while (n < 2 * expected)
            n <<= 1;
        m_slots.assign(n, Slot{});
        m_mask = n - 1;
    }
    /// The index of the vertex, or @p next when it is new.
    /// (@p colour's alpha, always 255 in a voxel mesh, is not part of the key.)
    std::uint32_t find(std::uint64_t position, std::uint8_t fan, std::uint32_t colour, std::uint32_t next, bool &added)
    {
        if (4 * (m_used + 1) > 3 * m_slots.size())
            grow();
        const std::uint32_t key = (colour & 0x00ffffffu) | std::uint32_t(fan) << 24;
        std::uint64_t h = position * 0x9e3779b97f4a7c15ull ^ (std::uint64_t(key) * 0xc2b2ae3d27d4eb4full);
        h ^= h >> 29;
        for (std::size_t i = std::size_t(h) & m_mask;; i = (i + 1) & m_mask) {
            Slot &s = m_slots[i];
            if (s.index == Empty) {
                s = {position, key, next};
                ++m_used;
                added = true;
                return next;
            }
            if (s.position == position && s.key == key) {
                added = false;
                return s.index;
            }
        }
    }

private:
    static constexpr std::uint32_t Empty = 0xffffffffu;
    struct Slot { std::uint64_t position = 0; std::uint32_t key = 0; std::uint32_t index = Empty; };
    void grow()
    {
        std::vector<Slot> old;
        old.swap(m_slots);
        m_slots.assign(old.size() * 2, Slot{});
        m_mask = m_slots.size() - 1;
        m_used = 0;
        bool added;
        for (const Slot &s : old)
            if (s.index != Empty)
                find(s.position, std::uint8_t(s.key >> 24), s.key | 0xff000000u, s.index, added);
    }
    std::vector<Slot> m_slots;
    std::size_t m_mask = 0, m_used = 0;
};

std::uint64_t packPosition(const glm::ivec3 &p2)
{
    constexpr int Bias = 1 << 20;
    return std::uint64_t(p2.x + Bias) << 42 | std::uint64_t(p2.y + Bias) << 21 | std::uint64_t(p2.z + Bias);
}

/// Where each line's points start and end in the sorted point array: one probe of a flat
/// table instead of a binary search through all of them.
class LineRanges
{
public:
    explicit LineRanges(const std::vector<std::uint64_t> &points)
    {
        std::size_t lines = 0;
        for (std::size_t i = 0; i < points.size(); ++i)
            lines += i == 0 || (points[i] >> 20) != (points[i - 1] >> 20);
        std::size_t n = 16;
        while (n < 2 * lines)
            n <<= 1;
        m_slots.assign(n, Slot{});
        m_mask = n - 1;
        for (std::size_t i = 0; i < points.size();) {
            const std::uint64_t line = points[i] >> 20;
            std::size_t j = i + 1;
            while (j < points.size() && (points[j] >> 20) == line)
                ++j;
            for (std::size_t k = hash(line);; k = (k + 1) & m_mask)
                if (m_slots[k].end == 0) {
                    m_slots[k] = {line, std::uint32_t(i), std::uint32_t(j)};
                    break;
                }
            i = j;
        }
    }
    /// The range of @p line's points, or an empty one.
    std::pair<std::uint32_t, std::uint32_t> find(std::uint64_t line) const
    {
        for (std::size_t k = hash(line);; k = (k + 1) & m_mask) {
            const Slot &s = m_slots[k];
            if (s.end == 0)
                return {0, 0};
            if (s.line == line)
                return {s.begin, s.end};
        }
    }

private:
    struct Slot { std::uint64_t line = 0; std::uint32_t begin = 0, end = 0; };
    std::size_t hash(std::uint64_t line) const
    {
        std::uint64_t h = line * 0x9e3779b97f4a7c15ull;
        return std::size_t(h ^ (h >> 31)) & m_mask;
    }
    std::vector<Slot> m_slots;
    std::size_t m_mask = 0;
};

} // namespace

VoxelContacts voxelContacts(const VoxelGrid &grid)
{
    const FanTable &table = FanTable::get();
    VoxelGrid::ConstAccessor acc(grid);
    VoxelContacts out;
    const SplitPoints splits(grid);
    for (const glm::ivec3 &p : splits.points()) {
        const int diagonal = table.diagonal[std::size_t(configAt(acc, p))];
        out.edges += std::size_t(std::popcount(unsigned(diagonal) & 0b101010u)); // each edge from its lower end
        out.corners += diagonal == 0;
    }
    return out;
}

std::size_t bridgeContacts(VoxelGrid &grid, Interrupter &interrupter)
{
    std::size_t added = 0;
    for (int pass = 0; pass < 64; ++pass) {
        const SplitPoints splits(grid);
        if (splits.size() == 0 || interrupter.wasInterrupted())
            break;
        std::vector<std::pair<glm::ivec3, VoxelAttributes>> bridges;
        {
            VoxelGrid::ConstAccessor acc(grid);
            for (const glm::ivec3 &p : splits.points()) {
                // The empty cell beside the most voxels (the lowest of equals), in the colour of
                // the first of them.
                const int config = configAt(acc, p);
                int best = -1, bestCount = 0;
                for (int c = 0; c < 8; ++c) {
                    if ((config >> c) & 1)
                        continue;
                    int count = 0;
                    for (int axis = 0; axis < 3; ++axis)
                        count += (config >> (c ^ (1 << axis))) & 1;
                    if (count > bestCount)
                        best = c, bestCount = count;
                }
                if (best < 0)
                    continue;
                for (int axis = 0; axis < 3; ++axis)
                    if (const VoxelAttributes *a = acc.find(p + FanTable::cell(best ^ (1 << axis)) - 1)) {
                        VoxelAttributes bridge = *a;
                        bridge.samples = 0;
                        bridges.push_back({p + FanTable::cell(best) - 1, bridge});
                        break;
                    }
            }
        }
        std::size_t before = added;
        for (const auto &[cell, a] : bridges)
            if (grid.spec().contains(cell))
                added += grid.setVoxel(cell, a);
        if (added == before)
            break; // (what is left lies at the grid's side: a bigger grid would be needed)
    }
    return added;
}

VoxelMesh triangulate(const std::vector<VoxelQuad> &quads, const VoxelGrid &grid, Interrupter &interrupter)
{
    // Every quad corner, on the two lines of its quad's edges, sorted along each line.
    std::vector<std::uint64_t> points(quads.size() * 8);
    tbb::parallel_for(std::size_t(0), quads.size(), [&](std::size_t qi) {
        const VoxelQuad &q = quads[qi];
        const int ua = (q.axis + 1) % 3, va = (q.axis + 2) % 3;
        for (int c = 0; c < 4; ++c) {
            const glm::ivec3 p = corner(q, (c & 1) ? q.u1 : q.u0, (c & 2) ? q.v1 : q.v0);
            points[8 * qi + 2 * std::size_t(c)] = linePoint(p, ua, p[ua]);
            points[8 * qi + 2 * std::size_t(c) + 1] = linePoint(p, va, p[va]);
        }
    });
    tbb::parallel_sort(points.begin(), points.end());
    points.erase(std::unique(points.begin(), points.end()), points.end());
    if (interrupter.wasInterrupted(50))
        return {};

    // Each quad edge's corners of other quads, found in parallel: the first of them in the
    // sorted points and how many (they lie between the edge's ends, in order along the line).
    const LineRanges ranges(points);
    struct EdgePoints { std::uint32_t first = 0, count = 0; };
    std::vector<EdgePoints> edgePoints(quads.size() * 4);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, quads.size(), 4096), [&](const tbb::blocked_range<std::size_t> &r) {
        for (std::size_t qi = r.begin(); qi != r.end(); ++qi) {
            const VoxelQuad &q = quads[qi];
            const int ua = (q.axis + 1) % 3, va = (q.axis + 2) % 3;
            const glm::ivec3 c00 = corner(q, q.u0, q.v0), c11 = corner(q, q.u1, q.v1);
            // Edges 0 and 2 run along u (at v0 and v1), 1 and 3 along v (at u1 and u0).
            const glm::ivec3 from[4] = {c00, corner(q, q.u1, q.v0), c11, corner(q, q.u0, q.v1)};
            const int along[4] = {ua, va, ua, va};
            for (int e = 0; e < 4; ++e) {
                const int a = along[e];
                const int lo = a == ua ? q.u0 : q.v0, hi = a == ua ? q.u1 : q.v1;
                const std::uint64_t line = linePoint(from[e], a, 0) >> 20;
                const auto [begin, end] = ranges.find(line);
                if (begin == end)
                    continue;
                const auto b = points.begin() + begin, en = points.begin() + end;
                const auto first = std::upper_bound(b, en, linePoint(from[e], a, lo));
                const auto last = std::lower_bound(first, en, linePoint(from[e], a, hi));
                edgePoints[4 * qi + std::size_t(e)] = {std::uint32_t(first - points.begin()), std::uint32_t(last - first)};
            }
        }
    });
    if (interrupter.wasInterrupted(70))
        return {};

    VoxelMesh mesh;
    mesh.positions2.reserve(quads.size() * 2);
    mesh.colours.reserve(quads.size() * 2);
    mesh.indices.reserve(quads.size() * 6);
    // A closed surface of T triangles has T / 2 + 2 vertices a piece (Euler: V - E + F = 2,
    // with 3T / 2 edges), more where colours split them: room for them at a load of about a
    // half (the tables grow past three quarters). A quad is two triangles, or one per point
    // of its boundary.
    std::size_t triangles = 0;
    for (std::size_t qi = 0; qi < quads.size(); ++qi) {
        std::size_t extra = 0;
        for (int e = 0; e < 4; ++e)
            extra += edgePoints[4 * qi + std::size_t(e)].count;
        triangles += extra == 0 ? 2 : 4 + extra;
    }
    // Points by position and fan, each to its first vertex; the other colours at a point
    // (where colours meet) by position, fan and colour.
    VertexIndex pointIndex(triangles / 2 + 16), otherColours(1024);
    VoxelGrid::ConstAccessor acc(grid);
    const SplitPoints splits(grid);
    const VoxelQuad *quad = nullptr;
    auto add = [&](const glm::ivec3 &p2, std::uint32_t colour, std::uint32_t point) {
        mesh.positions2.push_back(p2);
        mesh.colours.push_back(colour);
        mesh.points.push_back(point);
    };
    // A lattice point of the current quad (its fan there, where it has several), or its centre
    // (a fan's own: no other face has it).
    auto vertex = [&](const glm::ivec3 &p2, std::uint32_t colour, bool centre = false) {
        const std::uint8_t fan = centre ? CentreFan : splits.contains(p2 / 2) ? fanAt(acc, *quad, p2 / 2) : 0;
        const std::uint64_t position = packPosition(p2);
        const std::uint32_t next = std::uint32_t(mesh.positions2.size());
        bool added = false;
        const std::uint32_t first = pointIndex.find(position, fan, 0, next, added);
        if (added)
            add(p2, colour, first);
        if (mesh.colours[first] == colour)
            return first;
        const std::uint32_t other = otherColours.find(position, fan, colour, next, added);
        if (added)
            add(p2, colour, first);
        return other;
    };
    std::vector<glm::ivec3> ring;
    for (std::size_t qi = 0; qi < quads.size(); ++qi) {
        const VoxelQuad &q = quads[qi];
        quad = &q;
        const int ua = (q.axis + 1) % 3, va = (q.axis + 2) % 3;
        // The boundary, counter-clockwise seen from +axis: (u0,v0) -> (u1,v0) -> (u1,v1) -> (u0,v1),
        // with every corner of another quad that lies on an edge.
        ring.clear();
        int e = 0;
        auto edge = [&](const glm::ivec3 &from, const glm::ivec3 &to, int along) {
            ring.push_back(from);
            const EdgePoints ep = edgePoints[4 * qi + std::size_t(e++)];
            if (ep.count == 0)
                return;
            const std::size_t start = ring.size();
            for (std::uint32_t k = 0; k < ep.count; ++k) {
                glm::ivec3 x = from;
                x[along] = int(points[ep.first + k] & 0xfffff) - LineBias;
                ring.push_back(x);
            }
            if (from[along] > to[along])
                std::reverse(ring.begin() + std::ptrdiff_t(start), ring.end());
        };
        const glm::ivec3 c00 = corner(q, q.u0, q.v0), c10 = corner(q, q.u1, q.v0), c11 = corner(q, q.u1, q.v1), c01 = corner(q, q.u0, q.v1);
        edge(c00, c10, ua);
        edge(c10, c11, va);
        edge(c11, c01, ua);
        edge(c01, c00, va);
        const bool flip = q.sign < 0; // seen from -axis the order reverses
        auto emit = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
            mesh.indices.push_back(a);
            if (flip) {
                mesh.indices.push_back(c);
                mesh.indices.push_back(b);
            } else {
                mesh.indices.push_back(b);
                mesh.indices.push_back(c);
            }
        };
        if (ring.size() == 4) {
            const std::uint32_t i0 = vertex(2 * ring[0], q.colour), i1 = vertex(2 * ring[1], q.colour), i2 = vertex(2 * ring[2], q.colour), i3 = vertex(2 * ring[3], q.colour);
            emit(i0, i1, i2);
            emit(i0, i2, i3);
        } else {
            const std::uint32_t centre = vertex(c00 + c11, q.colour, true); // twice the centre
            for (std::size_t k = 0; k < ring.size(); ++k)
                emit(centre, vertex(2 * ring[k], q.colour), vertex(2 * ring[(k + 1) % ring.size()], q.colour));
        }
        if ((qi & 0xffff) == 0 && interrupter.wasInterrupted(50 + int(50 * qi / std::max<std::size_t>(1, quads.size()))))
            return {};
    }
    return mesh;
}

} // namespace voxsmith
