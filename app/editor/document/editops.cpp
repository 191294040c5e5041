#include "document/editops.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <unordered_map>
#include <unordered_set>

namespace voxsmith::edit {

std::vector<glm::ivec3> brush(const glm::ivec3 &centre, int size, EditorState::Shape shape, int flatAxis)
{
    size = std::clamp(size, 1, EditorState::MaxBrush);
    const int lo = -(size - 1) / 2;
    const double mid = lo + (size - 1) / 2.0; // the brush's centre, in offsets
    const double r2 = size * size / 4.0;
    std::vector<glm::ivec3> out;
    out.reserve(std::size_t(size) * std::size_t(size) * (flatAxis >= 0 ? 1u : std::size_t(size)));
    glm::ivec3 from(lo), to(lo + size - 1);
    if (flatAxis >= 0)
        from[flatAxis] = to[flatAxis] = 0;
    for (int x = from.x; x <= to.x; ++x)
        for (int y = from.y; y <= to.y; ++y)
            for (int z = from.z; z <= to.z; ++z) {
                const glm::ivec3 d(x, y, z);
                if (shape == EditorState::Shape::Sphere) {
                    double s = 0.0;
                    for (int k = 0; k < 3; ++k)
                        if (k != flatAxis)
                            s += (d[k] - mid) * (d[k] - mid);
                    if (s > r2)
                        continue;
                }
                out.push_back(centre + d);
            }
    return out;
}

std::vector<glm::ivec3> mirrored(const std::vector<glm::ivec3> &voxels, int mirror, const glm::ivec3 &dims)
{
    if ((mirror & 7) == 0)
        return voxels;
    std::vector<glm::ivec3> out;
    std::unordered_set<std::uint64_t> seen;
    out.reserve(voxels.size() * 8);
    for (int m = 0; m < 8; ++m) {
        if ((m & ~mirror) != 0)
            continue; // only the planes asked for, and their combinations
        for (glm::ivec3 p : voxels) {
            for (int k = 0; k < 3; ++k)
                if (m & (1 << k))
                    p[k] = dims[k] - 1 - p[k];
            if (seen.insert(key(p)).second)
                out.push_back(p);
        }
    }
    return out;
}

std::vector<glm::ivec3> line(const glm::ivec3 &a, const glm::ivec3 &b)
{
    const glm::ivec3 d = b - a;
    const int n = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    std::vector<glm::ivec3> out;
    out.reserve(std::size_t(n) + 1);
    for (int i = 0; i <= n; ++i) {
        const double t = n == 0 ? 0.0 : double(i) / n;
        out.emplace_back(int(std::lround(a.x + d.x * t)), int(std::lround(a.y + d.y * t)), int(std::lround(a.z + d.z * t)));
    }
    return out;
}

std::vector<glm::ivec3> box(const glm::ivec3 &a, const glm::ivec3 &b, const glm::ivec3 &dims)
{
    const glm::ivec3 lo = glm::max(glm::min(a, b), glm::ivec3(0));
    const glm::ivec3 hi = glm::min(glm::max(a, b), dims - 1);
    std::vector<glm::ivec3> out;
    if (glm::any(glm::greaterThan(lo, hi)))
        return out;
    const glm::i64vec3 n = glm::i64vec3(hi - lo) + std::int64_t(1);
    out.reserve(std::size_t(n.x * n.y * n.z));
    for (int x = lo.x; x <= hi.x; ++x)
        for (int y = lo.y; y <= hi.y; ++y)
            for (int z = lo.z; z <= hi.z; ++z)
                out.emplace_back(x, y, z);
    return out;
}

namespace {
bool within(Rgba8 a, Rgba8 b, int tol)
{
    return std::abs(int(a.r) - int(b.r)) <= tol && std::abs(int(a.g) - int(b.g)) <= tol && std::abs(int(a.b) - int(b.b)) <= tol
        && std::abs(int(a.a) - int(b.a)) <= tol;
}

// The flood fill works on whole 8^3 blocks of bits (VoxelMask's layout: word z, bit x + 8 y):
// within a block it grows the reached cells by one step in every direction with shifts, keeps
// those that may be reached, and repeats until nothing changes; then it hands the cells on
// the block's faces, edges and corners to the blocks beside it. A block is visited again only
// when a neighbour hands it new cells.
using Bits = VoxelMask::Bits;
constexpr std::uint64_t ColumnX0 = 0x0101010101010101ull, ColumnX7 = ColumnX0 << 7;

std::uint64_t xPlus(std::uint64_t w) { return (w << 1) & ~ColumnX0; }   // cell x goes to x + 1
std::uint64_t xMinus(std::uint64_t w) { return (w >> 1) & ~ColumnX7; }  // cell x goes to x - 1

/// One step of growth within the block: 6 neighbours, or the 3x3x3 box (26).
Bits grow(const Bits &b, bool box)
{
    Bits out;
    if (box) {
        Bits xy;
        for (std::size_t z = 0; z < 8; ++z) {
            const std::uint64_t x = b[z] | xPlus(b[z]) | xMinus(b[z]);
            xy[z] = x | (x << 8) | (x >> 8);
        }
        for (std::size_t z = 0; z < 8; ++z)
            out[z] = xy[z] | (z > 0 ? xy[z - 1] : 0) | (z < 7 ? xy[z + 1] : 0);
        return out;
    }
    for (std::size_t z = 0; z < 8; ++z)
        out[z] = b[z] | xPlus(b[z]) | xMinus(b[z]) | (b[z] << 8) | (b[z] >> 8) | (z > 0 ? b[z - 1] : 0) | (z < 7 ? b[z + 1] : 0);
    return out;
}

/// The cells of the block beside this one in direction @p d (each -1, 0 or 1) that touch
/// @p b's cells: the layer on that side, moved across, and (26 neighbours) grown by one along
/// the axes @p d does not cross.
Bits handOn(const Bits &b, const glm::ivec3 &d, bool box)
{
    Bits out{};
    for (int z = 0; z < 8; ++z) {
        if (d.z != 0 && z != (d.z > 0 ? 7 : 0))
            continue;
        std::uint64_t w = b[std::size_t(z)];
        if (d.x > 0)
            w = (w & ColumnX7) >> 7;
        else if (d.x < 0)
            w = (w & ColumnX0) << 7;
        else if (box)
            w |= xPlus(w) | xMinus(w);
        if (d.y > 0)
            w >>= 56;
        else if (d.y < 0)
            w = (w & 0xffu) << 56;
        else if (box)
            w |= (w << 8) | (w >> 8);
        if (!w)
            continue;
        if (d.z != 0) {
            out[std::size_t(d.z > 0 ? 0 : 7)] |= w;
            continue;
        }
        out[std::size_t(z)] |= w;
        if (box) {
            if (z > 0)
                out[std::size_t(z - 1)] |= w;
            if (z < 7)
                out[std::size_t(z + 1)] |= w;
        }
    }
    return out;
}

bool anyBit(const Bits &b)
{
    std::uint64_t any = 0;
    for (std::uint64_t w : b)
        any |= w;
    return any != 0;
}

struct FloodBlock
{
    glm::ivec3 origin{0};
    Bits open{};    // cells the fill may enter
    Bits reached{}; // cells it entered
    bool queued = false;
};

/// The cells of @p block the fill may enter: voxels on, of a colour within the tolerance,
/// in the plane when it keeps to one.
Bits openCells(const VoxelBlock &block, const VoxelAttributes &start, const FloodOptions &options, int planeIndex)
{
    Bits out{};
    const glm::ivec3 o = block.origin();
    block.forEachOn([&](int offset, const VoxelAttributes &a) {
        const glm::ivec3 l = VoxelBlock::localOf(offset);
        if (options.planeAxis >= 0 && o[options.planeAxis] + l[options.planeAxis] != planeIndex)
            return;
        if (options.tolerance >= 0 && !within(a.colour, start.colour, options.tolerance))
            return;
        const int bit = l.x + 8 * l.y + 64 * l.z;
        out[std::size_t(bit >> 6)] |= std::uint64_t(1) << (bit & 63);
    });
    return out;
}
/// The steps to the blocks beside one that the fill may cross into: 6 faces, or with @p box
/// their edges and corners too, none across @p planeAxis (0-2) when the fill keeps to a slice.
std::vector<glm::ivec3> floodSides(bool box, int planeAxis)
{
    std::vector<glm::ivec3> sides;
    for (int x = -1; x <= 1; ++x)
        for (int y = -1; y <= 1; ++y)
            for (int z = -1; z <= 1; ++z) {
                const glm::ivec3 d(x, y, z);
                const int n = std::abs(x) + std::abs(y) + std::abs(z);
                if (n == 0 || (!box && n != 1) || (planeAxis >= 0 && d[planeAxis] != 0))
                    continue;
                sides.push_back(d);
            }
    return sides;
}

/// Grows @p b's reached cells within the block, a step at a time, until they stop.
void growWithin(FloodBlock &b, bool box)
{
    for (;;) {
        Bits next = grow(b.reached, box);
        bool changed = false;
        for (std::size_t w = 0; w < 8; ++w) {
            next[w] &= b.open[w];
            changed = changed || next[w] != b.reached[w];
        }
        if (!changed)
            return;
        b.reached = next;
    }
}

/// Gives @p n the cells of @p given it may enter and has not reached; true when it gained any.
bool receive(FloodBlock &n, const Bits &given)
{
    bool more = false;
    for (std::size_t w = 0; w < 8; ++w) {
        const std::uint64_t add = given[w] & n.open[w] & ~n.reached[w];
        n.reached[w] |= add;
        more = more || add != 0;
    }
    return more;
}
} // namespace

VoxelMask floodMask(const VoxelGrid &grid, const glm::ivec3 &seed, const FloodOptions &options)
{
    VoxelMask out;
    const std::optional<VoxelAttributes> start = grid.voxel(seed);
    if (!start)
        return out;
    const bool box = options.connectivity == 26;
    const int planeIndex = options.planeAxis >= 0 ? seed[options.planeAxis] : 0;
    const std::vector<glm::ivec3> sides = floodSides(box, options.planeAxis);

    std::unordered_map<std::uint64_t, FloodBlock> blocks;
    auto key = [](const glm::ivec3 &o) {
        return (std::uint64_t(std::uint32_t(o.x >> 3) & 0x1fffff) << 42) | (std::uint64_t(std::uint32_t(o.y >> 3) & 0x1fffff) << 21)
            | std::uint64_t(std::uint32_t(o.z >> 3) & 0x1fffff);
    };
    // The state of the block at @p o, made on first use; null where the grid has no block.
    auto state = [&](const glm::ivec3 &o) -> FloodBlock * {
        const auto it = blocks.find(key(o));
        if (it != blocks.end())
            return &it->second;
        const VoxelBlock *block = grid.findBlock(o);
        if (!block)
            return nullptr;
        FloodBlock &b = blocks[key(o)];
        b.origin = o;
        b.open = openCells(*block, *start, options, planeIndex);
        return &b;
    };

    std::vector<glm::ivec3> queue;
    const glm::ivec3 seedOrigin = VoxelBlock::originOf(seed);
    FloodBlock *first = state(seedOrigin);
    const glm::ivec3 l = seed - seedOrigin;
    const int bit = l.x + 8 * l.y + 64 * l.z;
    first->reached[std::size_t(bit >> 6)] |= std::uint64_t(1) << (bit & 63);
    first->queued = true;
    queue.push_back(seedOrigin);
    while (!queue.empty()) {
        const glm::ivec3 o = queue.back();
        queue.pop_back();
        FloodBlock &b = blocks[key(o)];
        b.queued = false;
        growWithin(b, box);
        const Bits reached = b.reached;
        for (const glm::ivec3 &d : sides) {
            const Bits given = handOn(reached, d, box);
            if (!anyBit(given))
                continue;
            FloodBlock *n = state(o + d * VoxelBlock::Dim);
            if (n && receive(*n, given) && !n->queued) {
                n->queued = true;
                queue.push_back(o + d * VoxelBlock::Dim);
            }
        }
    }
    for (const auto &entry : blocks)
        out.uniteBlock(entry.second.origin, entry.second.reached);
    return out;
}

std::vector<glm::ivec3> floodFill(const VoxelGrid &grid, const glm::ivec3 &seed, const FloodOptions &options)
{
    return floodMask(grid, seed, options).cells();
}

std::vector<glm::ivec3> faceRegion(const VoxelGrid &grid, const glm::ivec3 &voxel, int side, const VoxelMask &within)
{
    static constexpr glm::ivec3 Steps[6] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};
    std::vector<glm::ivec3> out;
    if (side < 0 || side > 5)
        return out;
    const glm::ivec3 n = Steps[side];
    const int axis = n.x ? 0 : (n.y ? 1 : 2), u = (axis + 1) % 3, v = (axis + 2) % 3;
    auto open = [&](const glm::ivec3 &p) {
        return grid.isOn(p) && !(grid.spec().contains(p + n) && grid.isOn(p + n)) && (within.empty() || within.contains(p));
    };
    if (!open(voxel))
        return out;
    std::unordered_set<std::uint64_t> seen{key(voxel)};
    out.push_back(voxel);
    for (std::size_t head = 0; head < out.size(); ++head)
        for (int s = 0; s < 4; ++s) {
            glm::ivec3 q = out[head];
            q[s < 2 ? u : v] += s % 2 ? 1 : -1;
            if (grid.spec().contains(q) && open(q) && seen.insert(key(q)).second)
                out.push_back(q);
        }
    return out;
}

std::vector<PaletteEntry> palette(const VoxelGrid &grid, int maxEntries)
{
    struct Bin
    {
        std::uint64_t n = 0, r = 0, g = 0, b = 0, a = 0;
    };
    std::unordered_map<std::uint32_t, Bin> bins;
    for (const auto &b : grid.blocks()) {
        const VoxelBlock &block = *b; // const: reading shared voxels must not split them
        auto add = [&](const VoxelAttributes &v, std::uint64_t weight) {
            const Rgba8 c = v.colour;
            Bin &bin = bins[(std::uint32_t(c.r >> 3) << 10) | (std::uint32_t(c.g >> 3) << 5) | std::uint32_t(c.b >> 3)];
            bin.n += weight;
            bin.r += c.r * weight, bin.g += c.g * weight, bin.b += c.b * weight, bin.a += c.a * weight;
        };
        for (const VoxelAttributes &v : block.attributes())
            add(v, 1);
        if (const int shared = block.sharedCount()) // one value for a solid's interior voxels
            add(block.sharedValue(), std::uint64_t(shared));
    }
    std::vector<PaletteEntry> out;
    out.reserve(bins.size());
    for (const auto &entry : bins) {
        const auto &bin = entry.second; // a lambda may not capture a structured binding in clang 14
        auto mean = [&](std::uint64_t s) { return std::uint8_t((s + bin.n / 2) / bin.n); };
        out.push_back({Rgba8{mean(bin.r), mean(bin.g), mean(bin.b), mean(bin.a)}, bin.n});
    }
    std::sort(out.begin(), out.end(), [](const PaletteEntry &x, const PaletteEntry &y) {
        if (x.count != y.count)
            return x.count > y.count;
        return std::tie(x.colour.r, x.colour.g, x.colour.b) < std::tie(y.colour.r, y.colour.g, y.colour.b);
    });
    if (out.size() > std::size_t(std::max(0, maxEntries)))
        out.resize(std::size_t(std::max(0, maxEntries)));
    return out;
}

} // namespace voxsmith::edit

namespace voxsmith::edit {

std::optional<FaceHit> castRay(const VoxelGrid &grid, const Ray &ray, const std::unordered_set<std::uint64_t> *skip)
{
    if (!grid.spec().isValid() || grid.isEmpty())
        return std::nullopt;
    const glm::dvec3 origin = ray.origin, dir = ray.dir;
    // Clip the ray to the grid box, then walk voxels.
    const glm::dvec3 ext(grid.spec().dims);
    double t0 = 0.0, t1 = ray.length;
    int entryAxis = -1;
    for (int k = 0; k < 3; ++k) {
        if (std::abs(dir[k]) < 1e-12) {
            if (origin[k] < 0.0 || origin[k] > ext[k])
                return std::nullopt;
            continue;
        }
        double ta = (0.0 - origin[k]) / dir[k], tb = (ext[k] - origin[k]) / dir[k];
        if (ta > tb)
            std::swap(ta, tb);
        if (ta > t0)
            t0 = ta, entryAxis = k;
        t1 = std::min(t1, tb);
    }
    if (t0 > t1)
        return std::nullopt;
    const glm::dvec3 p = origin + dir * (t0 + 1e-6);
    glm::ivec3 v = glm::clamp(glm::ivec3(glm::floor(p)), glm::ivec3(0), glm::ivec3(ext) - 1);
    const glm::ivec3 step(dir.x > 0 ? 1 : -1, dir.y > 0 ? 1 : -1, dir.z > 0 ? 1 : -1);
    glm::dvec3 tMax, tDelta;
    for (int k = 0; k < 3; ++k) {
        const double next = step[k] > 0 ? v[k] + 1.0 : double(v[k]);
        tMax[k] = std::abs(dir[k]) < 1e-12 ? 1e300 : (next - p[k]) / dir[k];
        tDelta[k] = std::abs(dir[k]) < 1e-12 ? 1e300 : 1.0 / std::abs(dir[k]);
    }
    // The face of the first voxel is the grid box's side the ray came in by.
    glm::ivec3 normal(0);
    const glm::dvec3 a = glm::abs(dir);
    const int first = entryAxis >= 0 ? entryAxis : (a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2));
    normal[first] = -step[first];
    const int steps = int(ext.x + ext.y + ext.z) + 3;
    for (int i = 0; i < steps; ++i) {
        if (grid.isOn(v) && !(skip && skip->count(key(v))))
            return FaceHit{v, normal};
        const int k = tMax.x < tMax.y ? (tMax.x < tMax.z ? 0 : 2) : (tMax.y < tMax.z ? 1 : 2);
        v[k] += step[k];
        normal = glm::ivec3(0);
        normal[k] = -step[k];
        if (v[k] < 0 || v[k] >= int(ext[k]))
            return std::nullopt;
        tMax[k] += tDelta[k];
    }
    return std::nullopt;
}

namespace {
/// The cells of the box from @p a to @p b inside the solid @p in (a test on a cell's centre),
/// all or only those with a 6-neighbour outside it.
template<typename In>
std::vector<glm::ivec3> solidInBox(const glm::ivec3 &a, const glm::ivec3 &b, bool hollow, const In &in)
{
    const glm::ivec3 lo = glm::min(a, b), hi = glm::max(a, b);
    std::vector<glm::ivec3> out;
    for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x) {
                const glm::ivec3 p(x, y, z);
                if (!in(p))
                    continue;
                bool shell = !hollow;
                for (int k = 0; k < 6 && !shell; ++k) {
                    glm::ivec3 q = p;
                    q[k / 2] += k % 2 ? 1 : -1;
                    shell = glm::any(glm::lessThan(q, lo)) || glm::any(glm::greaterThan(q, hi)) || !in(q);
                }
                if (shell)
                    out.push_back(p);
            }
    return out;
}
} // namespace

std::vector<glm::ivec3> ellipsoid(const glm::ivec3 &a, const glm::ivec3 &b, bool hollow)
{
    const glm::dvec3 lo(glm::min(a, b)), hi(glm::max(a, b));
    const glm::dvec3 centre = (lo + hi + 1.0) * 0.5, radius = (hi - lo + 1.0) * 0.5;
    return solidInBox(a, b, hollow, [&](const glm::ivec3 &p) {
        const glm::dvec3 d = (glm::dvec3(p) + 0.5 - centre) / radius;
        return glm::dot(d, d) <= 1.0;
    });
}

std::vector<glm::ivec3> cylinder(const glm::ivec3 &a, const glm::ivec3 &b, int axis, bool hollow)
{
    const glm::dvec3 lo(glm::min(a, b)), hi(glm::max(a, b));
    const glm::dvec3 centre = (lo + hi + 1.0) * 0.5, radius = (hi - lo + 1.0) * 0.5;
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    return solidInBox(a, b, hollow, [&](const glm::ivec3 &p) {
        const double du = (p[u] + 0.5 - centre[u]) / radius[u], dv = (p[v] + 0.5 - centre[v]) / radius[v];
        return du * du + dv * dv <= 1.0;
    });
}

std::optional<FaceHit> castRayOrFloor(const VoxelGrid &grid, const Ray &ray, int upAxis, const std::unordered_set<std::uint64_t> *skip,
                                      const std::optional<glm::ivec3> &planes)
{
    if (auto hit = castRay(grid, ray, skip))
        return hit;
    const glm::ivec3 dims = grid.spec().dims;
    if (!grid.spec().isValid())
        return std::nullopt;
    std::optional<FaceHit> best;
    double bestT = ray.length;
    // The cell of layer @p index across @p axis where the ray crosses @p face (a coordinate
    // along the axis), if that is nearer than what was found.
    auto reach = [&](int axis, int index, double face) {
        if (std::abs(ray.dir[axis]) < 1e-9)
            return;
        const double t = (face - ray.origin[axis]) / ray.dir[axis];
        if (t <= 0.0 || t > bestT)
            return;
        glm::ivec3 cell(glm::floor(ray.origin + ray.dir * t));
        cell[axis] = index;
        if (glm::any(glm::lessThan(cell, glm::ivec3(0))) || glm::any(glm::greaterThanEqual(cell, dims)))
            return;
        glm::ivec3 n(0);
        n[axis] = ray.dir[axis] < 0 ? 1 : -1;
        best = FaceHit{cell - n, n, true};
        bestT = t;
    };
    // The floor: the bottom of layer 0, seen from above only (its "voxel" is just below it).
    // It comes first, so that a new grid is drawn on from the floor up.
    if (upAxis >= 0 && upAxis <= 2 && ray.dir[upAxis] < -1e-9 && ray.origin[upAxis] > 0.0)
        reach(upAxis, 0, 0.0);
    // Else the nearest slice layer, where the ray comes into it.
    if (planes && !best)
        for (int axis = 0; axis < 3; ++axis)
            if ((*planes)[axis] >= 0 && (*planes)[axis] < dims[axis])
                reach(axis, (*planes)[axis], ray.dir[axis] < 0 ? (*planes)[axis] + 1.0 : double((*planes)[axis]));
    return best;
}

} // namespace voxsmith::edit
