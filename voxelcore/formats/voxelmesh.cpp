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
        auto edge = [&](const glm::ivec3 &from, const glm::ivec3 &to, int along) {
            ring.push_back(from);
            const int lo = std::min(from[along], to[along]), hi = std::max(from[along], to[along]);
            auto first = std::upper_bound(points.begin(), points.end(), linePoint(from, along, lo));
            auto last = std::lower_bound(first, points.end(), linePoint(from, along, hi));
            if (first == last)
                return;
            const std::size_t start = ring.size();
            for (auto p = first; p != last; ++p) {
                glm::ivec3 x = from;
                x[along] = int(*p & 0xfffff) - LineBias;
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
