#include "formats/voxelmesh.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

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

/// Open addressing from (doubled position, colour) to a vertex index.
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
    std::uint32_t find(std::uint64_t position, std::uint32_t colour, std::uint32_t next, bool &added)
    {
        if (4 * (m_used + 1) > 3 * m_slots.size())
            grow();
        std::uint64_t h = position * 0x9e3779b97f4a7c15ull ^ (std::uint64_t(colour) * 0xc2b2ae3d27d4eb4full);
        h ^= h >> 29;
        for (std::size_t i = std::size_t(h) & m_mask;; i = (i + 1) & m_mask) {
            Slot &s = m_slots[i];
            if (s.index == Empty) {
                s = {position, colour, next};
                ++m_used;
                added = true;
                return next;
            }
            if (s.position == position && s.colour == colour) {
                added = false;
                return s.index;
            }
        }
    }

private:
    static constexpr std::uint32_t Empty = 0xffffffffu;
    struct Slot { std::uint64_t position = 0; std::uint32_t colour = 0; std::uint32_t index = Empty; };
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
                find(s.position, s.colour, s.index, added);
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

VoxelMesh triangulate(const std::vector<VoxelQuad> &quads, Interrupter &interrupter)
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
    VertexIndex index(quads.size() * 2);
    auto vertex = [&](const glm::ivec3 &p2, std::uint32_t colour) {
        bool added = false;
        const std::uint32_t i = index.find(packPosition(p2), colour, std::uint32_t(mesh.positions2.size()), added);
        if (added) {
            mesh.positions2.push_back(p2);
            mesh.colours.push_back(colour);
        }
        return i;
    };
    std::vector<glm::ivec3> ring;
    for (std::size_t qi = 0; qi < quads.size(); ++qi) {
        const VoxelQuad &q = quads[qi];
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
            const std::uint32_t centre = vertex(c00 + c11, q.colour); // twice the centre
            for (std::size_t k = 0; k < ring.size(); ++k)
                emit(centre, vertex(2 * ring[k], q.colour), vertex(2 * ring[(k + 1) % ring.size()], q.colour));
        }
        if ((qi & 0xffff) == 0 && interrupter.wasInterrupted(50 + int(50 * qi / std::max<std::size_t>(1, quads.size()))))
            return {};
    }
    return mesh;
}

} // namespace voxsmith
