#include "formats/voxelmesh.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <map>
#include <unordered_map>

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
            // Runs along u within a row, then runs with the same span and colour stacked along v.
            struct Open { std::size_t quad; };
            std::unordered_map<std::uint64_t, std::size_t> open, next; // (u0, u1, colour) -> quad, for the row above
            int curLayer = 0, curV = 0;
            bool first = true;
            auto spanKey = [](int u0, int u1, std::uint32_t c) { return (std::uint64_t(std::uint32_t(u0 + Bias)) << 42) ^ (std::uint64_t(std::uint32_t(u1 + Bias)) << 21) ^ (std::uint64_t(c) * 0x9e3779b97f4a7c15ull); };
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
                    // A new row: the open spans are those of the row just finished, if it is v - 1.
                    const bool adjacent = !first && layer == curLayer && v == curV + 1;
                    open.swap(next);
                    next.clear();
                    if (!adjacent)
                        open.clear();
                    curLayer = layer, curV = v, first = false;
                }
                const std::uint64_t k = spanKey(u0, u1, colour);
                auto it = open.find(k);
                if (it != open.end() && quads[it->second].u0 == u0 && quads[it->second].u1 == u1 && quads[it->second].colour == colour) {
                    quads[it->second].v1 = v + 1;
                    next[k] = it->second;
                    open.erase(it);
                } else {
                    quads.push_back({std::uint8_t(axis), std::int8_t(sign), layer, u0, v, u1, v + 1, colour});
                    next[k] = quads.size() - 1;
                }
                i = j;
            }
        }
    return quads;
}

namespace {

struct LineKey
{
    std::uint8_t axis; // the line runs along this axis
    int a, b;          // the other two coordinates, in axis order
    bool operator==(const LineKey &) const = default;
};
struct LineHash
{
    std::size_t operator()(const LineKey &k) const
    {
        return std::size_t((std::uint64_t(std::uint32_t(k.a)) * 0x9e3779b97f4a7c15ull) ^ (std::uint64_t(std::uint32_t(k.b)) * 0xc2b2ae3d27d4eb4full) ^ k.axis);
    }
};

glm::ivec3 corner(const VoxelQuad &q, int u, int v)
{
    glm::ivec3 p(0);
    p[q.axis] = q.layer;
    p[(q.axis + 1) % 3] = u;
    p[(q.axis + 2) % 3] = v;
    return p;
}

LineKey lineThrough(const glm::ivec3 &p, int axis)
{
    const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    return {std::uint8_t(axis), p[std::min(o1, o2)], p[std::max(o1, o2)]};
}

} // namespace

VoxelMesh triangulate(const std::vector<VoxelQuad> &quads, Interrupter &interrupter)
{
    // Every quad corner, on the two lines of its quad's edges.
    std::unordered_map<LineKey, std::vector<int>, LineHash> lines;
    for (const VoxelQuad &q : quads) {
        const int ua = (q.axis + 1) % 3, va = (q.axis + 2) % 3;
        for (int c = 0; c < 4; ++c) {
            const glm::ivec3 p = corner(q, (c & 1) ? q.u1 : q.u0, (c & 2) ? q.v1 : q.v0);
            lines[lineThrough(p, ua)].push_back(p[ua]);
            lines[lineThrough(p, va)].push_back(p[va]);
        }
    }
    for (auto &[k, v] : lines) {
        std::sort(v.begin(), v.end());
        v.erase(std::unique(v.begin(), v.end()), v.end());
    }
    if (interrupter.wasInterrupted(50))
        return {};

    VoxelMesh mesh;
    struct VertexKey
    {
        glm::ivec3 p;
        std::uint32_t colour;
        bool operator==(const VertexKey &) const = default;
    };
    struct VertexHash
    {
        std::size_t operator()(const VertexKey &k) const
        {
            return std::size_t((std::uint64_t(std::uint32_t(k.p.x)) * 0x9e3779b97f4a7c15ull) ^ (std::uint64_t(std::uint32_t(k.p.y)) * 0xc2b2ae3d27d4eb4full)
                               ^ (std::uint64_t(std::uint32_t(k.p.z)) * 0x165667b19e3779f9ull) ^ (std::uint64_t(k.colour) << 7));
        }
    };
    std::unordered_map<VertexKey, std::uint32_t, VertexHash> vertexIndex;
    auto vertex = [&](const glm::ivec3 &p2, std::uint32_t colour) {
        auto [it, added] = vertexIndex.try_emplace(VertexKey{p2, colour}, std::uint32_t(mesh.positions2.size()));
        if (added) {
            mesh.positions2.push_back(p2);
            mesh.colours.push_back(colour);
        }
        return it->second;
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
            const auto it = lines.find(lineThrough(from, along));
            if (it == lines.end())
                return;
            const std::vector<int> &on = it->second;
            const int lo = std::min(from[along], to[along]), hi = std::max(from[along], to[along]);
            auto first = std::upper_bound(on.begin(), on.end(), lo), last = std::lower_bound(on.begin(), on.end(), hi);
            const std::size_t start = ring.size();
            for (auto p = first; p != last; ++p) {
                glm::ivec3 x = from;
                x[along] = *p;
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
