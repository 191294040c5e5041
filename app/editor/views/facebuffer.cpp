#include "views/facebuffer.h"

#include "document/editops.h"

#include <glm/common.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <tuple>
#include <unordered_set>

namespace voxsmith {

std::uint32_t FaceBuffer::colourOf(const VoxelGrid &grid, const VoxelAttributes &a)
{
    if (!grid.hasColour())
        return 0xc8c8c8u;
    return std::uint32_t(a.colour.r) | (std::uint32_t(a.colour.g) << 8) | (std::uint32_t(a.colour.b) << 16);
}

void FaceBuffer::mergeFaces(const std::vector<VoxelFace> &faces, const glm::ivec3 &o, std::vector<Face> (&out)[Sides])
{
    // Each face's index by side, plane and place in the plane (u + 8 v); then, plane by
    // plane (only those that hold faces), rectangles grown greedily: as wide as the colour goes
    // along u, then as high along v as whole rows of that colour and the occlusion's room allow.
    std::array<std::array<std::int16_t, 64>, Sides * 8> planes;
    std::array<std::uint8_t, Sides * 8> perPlane{};
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const VoxelFace &f = faces[i];
        const glm::ivec3 l = f.voxel - o;
        const int axis = 2 - f.side / 2, u = (axis + 1) % 3, v = (axis + 2) % 3;
        const std::size_t p = std::size_t(f.side * 8 + l[axis]);
        if (perPlane[p]++ == 0)
            planes[p].fill(-1);
        planes[p][std::size_t(l[u] + 8 * l[v])] = std::int16_t(i);
    }
    for (int side = 0; side < Sides; ++side) {
        for (int a = 0; a < 8; ++a) {
            if (!perPlane[std::size_t(side * 8 + a)])
                continue;
            std::array<std::int16_t, 64> &plane = planes[std::size_t(side * 8 + a)]; // -1: none or taken
            auto colourAt = [&](int i, int j) { return faces[std::size_t(plane[std::size_t(i + 8 * j)])].colour; };
            for (int j = 0; j < 8; ++j)
                for (int i = 0; i < 8; ++i) {
                    if (plane[std::size_t(i + 8 * j)] < 0)
                        continue;
                    const std::uint32_t colour = colourAt(i, j);
                    int w = 1, h = 1;
                    while (i + w < 8 && (w + 2) * 2 <= MaxCorners && plane[std::size_t(i + w + 8 * j)] >= 0 && colourAt(i + w, j) == colour)
                        ++w;
                    while (j + h < 8 && (w + 1) * (h + 2) <= MaxCorners) {
                        bool row = true;
                        for (int k = i; k < i + w && row; ++k)
                            row = plane[std::size_t(k + 8 * (j + h))] >= 0 && colourAt(k, j + h) == colour;
                        if (!row)
                            break;
                        ++h;
                    }
                    Face r{};
                    const VoxelFace &first = faces[std::size_t(plane[std::size_t(i + 8 * j)])];
                    r.x = float(first.voxel.x), r.y = float(first.voxel.y), r.z = float(first.voxel.z);
                    r.rgba = colour | (std::uint32_t(w - 1) << 24) | (std::uint32_t(h - 1) << 27);
                    // Corner (ci, cj) from the face whose corner it is, nearest the first.
                    for (int cj = 0; cj <= h; ++cj)
                        for (int ci = 0; ci <= w; ++ci) {
                            const int fi = std::min(ci, w - 1), fj = std::min(cj, h - 1);
                            const VoxelFace &f = faces[std::size_t(plane[std::size_t(i + fi + 8 * (j + fj))])];
                            const std::uint32_t level = (f.occlusion >> (2 * ((ci - fi) + 2 * (cj - fj)))) & 3u;
                            const int n = cj * (w + 1) + ci;
                            (n < 16 ? r.occlusion : r.occlusionHigh) |= level << (2 * (n % 16));
                        }
                    for (int dj = 0; dj < h; ++dj)
                        for (int di = 0; di < w; ++di)
                            plane[std::size_t(i + di + 8 * (j + dj))] = -1;
                    out[side].push_back(r);
                }
        }
    }
}

void FaceBuffer::blockFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> (&out)[Sides])
{
    thread_local std::vector<VoxelFace> faces;
    faces.clear();
    voxelFaces(grid, block, faces);
    mergeFaces(faces, block.origin(), out);
}

namespace {
/// Which cells are on in a block and the one-cell ring around it (faces, edges and corners of
/// the 26 blocks beside it): row [x + 1][y + 1] holds z = -1 to 8 in bits 0 to 9. The faces
/// and their occlusion then ask a bit, not the grid.
class PaddedBlock
{
public:
    PaddedBlock(const VoxelGrid &grid, const VoxelBlock &block)
    {
        const VoxelBlock::Mask &m = block.mask(); // word x, bit 8 y + z
        for (int x = 0; x < 8; ++x)
            for (int y = 0; y < 8; ++y)
                m_rows[x + 1][y + 1] = std::uint16_t(((m[std::size_t(x)] >> (8 * y)) & 0xffu) << 1);
        const glm::ivec3 o = block.origin();
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    if (dx == 0 && dy == 0 && dz == 0)
                        continue;
                    const VoxelBlock *nb = grid.findBlock(o + glm::ivec3(dx, dy, dz) * 8);
                    if (!nb)
                        continue;
                    // The padded cells on that side and the neighbour's cells they are.
                    auto range = [](int d, int &lo, int &hi) {
                        lo = d < 0 ? -1 : d > 0 ? 8 : 0;
                        hi = d == 0 ? 7 : lo;
                    };
                    int x0, x1, y0, y1, z0, z1;
                    range(dx, x0, x1), range(dy, y0, y1), range(dz, z0, z1);
                    for (int x = x0; x <= x1; ++x)
                        for (int y = y0; y <= y1; ++y)
                            for (int z = z0; z <= z1; ++z)
                                if (nb->isOn(VoxelBlock::offsetOf(glm::ivec3(x, y, z) & 7)))
                                    m_rows[x + 1][y + 1] |= std::uint16_t(1u << (z + 1));
                }
    }
    /// Whether the cell at @p l (each -1 to 8, local to the block) is on.
    bool on(const glm::ivec3 &l) const { return (m_rows[l.x + 1][l.y + 1] >> (l.z + 1)) & 1u; }
    /// The row at (@p x, @p y) (each -1 to 8): z = -1 to 8 in bits 0 to 9.
    std::uint32_t row(int x, int y) const { return m_rows[x + 1][y + 1]; }

private:
    std::uint16_t m_rows[10][10] = {};
};
} // namespace

void FaceBuffer::voxelFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<VoxelFace> &out, bool withOcclusion)
{
    const glm::ivec3 o = block.origin();
    const VoxelBlock *nb[6];
    for (int i = 0; i < 6; ++i)
        nb[i] = grid.findBlock(o + FaceSteps[i] * 8);
    const PaddedBlock padded(grid, block);
    auto on = [&](const glm::ivec3 &l) { return padded.on(l); };
    auto onNear = on;
    auto occlusion = [&](const glm::ivec3 &l, std::uint32_t side) { return withOcclusion ? occlusionOf(l, int(side), onNear) : 0u; };
    if (block.isTile()) {
        // A tile's faces are all on its sides: none inside, none against a full neighbour.
        const std::uint32_t rgba = colourOf(grid, block.tileValue());
        for (std::uint32_t f = 0; f < 6; ++f) {
            const glm::ivec3 step = FaceSteps[f];
            const int axis = step.x ? 0 : (step.y ? 1 : 2);
            if (nb[f] && nb[f]->isTile())
                continue;
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            for (int a = 0; a < 8; ++a)
                for (int b = 0; b < 8; ++b) {
                    glm::ivec3 l;
                    l[axis] = step[axis] < 0 ? 0 : 7, l[u] = a, l[v] = b;
                    if (!on(l + step))
                        out.push_back({o + l, int(f), rgba, occlusion(l, f)});
                }
        }
        return;
    }
    block.forEachOn([&](int off, const VoxelAttributes &a) {
        const glm::ivec3 l = VoxelBlock::localOf(off);
        const glm::ivec3 p = o + l;
        const std::uint32_t rgba = colourOf(grid, a);
        for (std::uint32_t f = 0; f < 6; ++f)
            if (!on(l + FaceSteps[f]))
                out.push_back({p, int(f), rgba, occlusion(l, f)});
    });
}

VoxelBlock::Mask FaceBuffer::exposedVoxels(const VoxelGrid &grid, const VoxelBlock &block)
{
    const PaddedBlock padded(grid, block);
    VoxelBlock::Mask out{};
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y) {
            // A voxel whose six neighbours are all on shows no face.
            const std::uint32_t c = padded.row(x, y);
            const std::uint32_t covered = (c >> 1) & (c << 1) & padded.row(x - 1, y) & padded.row(x + 1, y) & padded.row(x, y - 1) & padded.row(x, y + 1);
            const std::uint64_t exposed = ((c & ~covered) >> 1) & 0xffu;
            out[std::size_t(x)] |= exposed << (8 * y);
        }
    return out;
}

std::uint64_t FaceBuffer::exposedEstimate(const VoxelGrid &grid)
{
    std::uint64_t n = 0;
    for (const auto &block : grid.blocks())
        n += std::uint64_t(block->count() - block->sharedCount()) + (block->sharedCount() ? 64 : 0);
    return n;
}

void FaceBuffer::clear()
{
    for (Part &p : m_parts)
        p = Part{};
    m_whole = true;
}

std::size_t FaceBuffer::faceCount() const
{
    std::size_t n = 0;
    for (const Part &p : m_parts)
        n += p.live;
    return n;
}

void FaceBuffer::rebuild(const VoxelGrid &grid, Interrupter *interrupter)
{
    clear();
    m_hasColour = grid.hasColour();
    for (Part &p : m_parts)
        p.slotIndex.reserve(grid.blockCount()), p.slots.reserve(grid.blockCount());
    // Blocks in chunks on every core; the chunks are joined in order, so the arrays are the
    // same as one thread would make.
    struct Chunk
    {
        std::vector<Face> faces[Sides];
        // Per block and side: its entries (rectangles) and the voxel faces in them.
        std::vector<std::array<std::pair<std::uint32_t, std::uint32_t>, Sides>> counts;
    };
    const auto &blocks = grid.blocks();
    constexpr std::size_t ChunkBlocks = 256;
    std::vector<Chunk> chunks((blocks.size() + ChunkBlocks - 1) / ChunkBlocks);
    std::atomic<std::size_t> done{0};
    std::atomic<bool> stop{false};
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        if (stop.load(std::memory_order_relaxed) ||
            (interrupter && interrupter->wasInterrupted(int(100 * done++ / std::max<std::size_t>(1, chunks.size()))))) {
            stop = true;
            return;
        }
        Chunk &chunk = chunks[c];
        const std::size_t end = std::min(blocks.size(), (c + 1) * ChunkBlocks);
        chunk.counts.reserve(end - c * ChunkBlocks);
        for (std::size_t b = c * ChunkBlocks; b < end; ++b) {
            std::array<std::size_t, Sides> before;
            for (int side = 0; side < Sides; ++side)
                before[std::size_t(side)] = chunk.faces[side].size();
            blockFaces(grid, *blocks[b], chunk.faces);
            std::array<std::pair<std::uint32_t, std::uint32_t>, Sides> n{};
            for (int side = 0; side < Sides; ++side) {
                n[std::size_t(side)].first = std::uint32_t(chunk.faces[side].size() - before[std::size_t(side)]);
                for (std::size_t i = before[std::size_t(side)]; i < chunk.faces[side].size(); ++i)
                    n[std::size_t(side)].second += std::uint32_t(chunk.faces[side][i].faceCount());
            }
            chunk.counts.push_back(n);
        }
    });
    // Room for edits to grow into without moving a whole array: a quarter more.
    for (int side = 0; side < Sides; ++side) {
        std::size_t total = 0;
        for (const Chunk &chunk : chunks)
            total += chunk.faces[side].size();
        m_parts[side].faces.reserve(total + total / 4 + 256);
    }
    for (std::size_t c = 0; c < chunks.size(); ++c) {
        Chunk &chunk = chunks[c];
        std::size_t offset[Sides];
        for (int side = 0; side < Sides; ++side) {
            offset[side] = m_parts[side].faces.size();
            m_parts[side].faces.insert(m_parts[side].faces.end(), chunk.faces[side].begin(), chunk.faces[side].end());
            std::vector<Face>().swap(chunk.faces[side]);
        }
        for (std::size_t i = 0; i < chunk.counts.size(); ++i) {
            const glm::ivec3 origin = blocks[c * ChunkBlocks + i]->origin();
            const std::uint64_t k = edit::key(origin / 8);
            for (int side = 0; side < Sides; ++side) {
                const auto [n, faces] = chunk.counts[i][std::size_t(side)];
                if (n) {
                    addSlot(m_parts[side], k, Slot{offset[side], n, n, faces, origin});
                    m_parts[side].live += faces;
                    offset[side] += n;
                }
            }
        }
    }
    for (Part &p : m_parts)
        p.rectangles = p.faces.size();
}

void FaceBuffer::markDirty(Part &part, std::size_t first, std::size_t last)
{
    if (m_whole || first >= last)
        return;
    part.dirty.emplace_back(first, last);
}

void FaceBuffer::markUploaded()
{
    for (Part &p : m_parts)
        p.dirty.clear();
    m_whole = false;
}

void FaceBuffer::hole(Part &part, std::size_t first, std::size_t last)
{
    std::fill(part.faces.begin() + std::ptrdiff_t(first), part.faces.begin() + std::ptrdiff_t(last), Hole);
}

void FaceBuffer::writeSlot(Part &part, std::uint64_t k, const std::vector<Face> &faces)
{
    Slot *found = findSlot(part, k);
    if (!found) {
        if (faces.empty())
            return;
        // A new slot at the end, with room to grow.
        const std::size_t cap = faces.size() + faces.size() / 2 + 2;
        found = &addSlot(part, k, Slot{part.faces.size(), 0, cap, 0, originOfKey(k)});
        part.faces.resize(part.faces.size() + cap, Hole);
        markDirty(part, found->offset, found->offset + cap);
    }
    Slot &s = *found;
    part.live -= s.faces;
    part.rectangles -= s.count;
    if (faces.size() > s.capacity) {
        hole(part, s.offset, s.offset + s.count);
        markDirty(part, s.offset, s.offset + s.count);
        s.capacity = faces.size() + faces.size() / 2 + 2;
        s.offset = part.faces.size();
        part.faces.resize(part.faces.size() + s.capacity, Hole);
        markDirty(part, s.offset, s.offset + s.capacity); // its room's holes too
    }
    const std::size_t oldCount = s.count;
    std::copy(faces.begin(), faces.end(), part.faces.begin() + std::ptrdiff_t(s.offset));
    if (oldCount > faces.size())
        hole(part, s.offset + faces.size(), s.offset + oldCount);
    s.count = faces.size();
    s.faces = 0;
    for (const Face &f : faces)
        s.faces += f.faceCount();
    part.live += s.faces;
    part.rectangles += s.count;
    markDirty(part, s.offset, s.offset + std::max({oldCount, s.count, std::size_t(1)}));
    // An empty block keeps its slot: its room stays a hole until the next compaction, and
    // voxels put back there (a cut and a paste, an undo) fill it again instead of moving.
}

void FaceBuffer::rebuildBlock(const VoxelGrid &grid, const glm::ivec3 &origin, std::vector<Face> (&scratch)[Sides])
{
    for (auto &side : scratch)
        side.clear();
    if (const VoxelBlock *b = grid.findBlock(origin))
        blockFaces(grid, *b, scratch);
    const std::uint64_t k = edit::key(origin / 8);
    for (int s = 0; s < Sides; ++s)
        writeSlot(m_parts[s], k, scratch[s]);
}

std::vector<glm::ivec3> FaceBuffer::touchedBlocks(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi) const
{
    std::size_t slots = 0;
    for (const Part &p : m_parts)
        slots = std::max(slots, p.slots.size());
    const glm::ivec3 blo = VoxelBlock::originOf(lo - 1), bhi = VoxelBlock::originOf(hi + 1);
    const glm::i64vec3 n = glm::i64vec3((bhi - blo) / 8) + std::int64_t(1);
    std::vector<glm::ivec3> origins;
    if (std::uint64_t(n.x * n.y * n.z) <= 2 * (grid.blockCount() + slots)) {
        for (int x = blo.x; x <= bhi.x; x += 8)
            for (int y = blo.y; y <= bhi.y; y += 8)
                for (int z = blo.z; z <= bhi.z; z += 8)
                    origins.push_back({x, y, z});
        return origins;
    }
    // A region larger than the grid's blocks: visit the blocks that exist, and the slots of
    // blocks that may have gone.
    auto inside = [&](const glm::ivec3 &o) { return glm::all(glm::greaterThanEqual(o, blo)) && glm::all(glm::lessThanEqual(o, bhi)); };
    for (const auto &b : grid.blocks())
        if (inside(b->origin()))
            origins.push_back(b->origin());
    std::unordered_set<std::uint64_t> gone;
    for (const Part &p : m_parts)
        for (const Slot &s : p.slots)
            if (s.count > 0 && inside(s.origin) && !grid.findBlock(s.origin) && gone.insert(edit::key(s.origin / 8)).second)
                origins.push_back(s.origin);
    return origins;
}

void FaceBuffer::rebuildBlocks(const VoxelGrid &grid, const std::vector<glm::ivec3> &origins)
{
    // The blocks' faces on every core, then written into their slots in order.
    struct Built
    {
        std::vector<Face> faces[Sides];
    };
    std::vector<Built> built(origins.size());
    tbb::parallel_for(std::size_t(0), origins.size(), [&](std::size_t i) {
        if (const VoxelBlock *b = grid.findBlock(origins[i]))
            blockFaces(grid, *b, built[i].faces);
    });
    // Room for the blocks that outgrow theirs, made once (not a copy of the array each time
    // one more block needs to move to its end).
    for (int side = 0; side < Sides; ++side) {
        Part &part = m_parts[side];
        std::size_t extra = 0;
        for (std::size_t i = 0; i < origins.size(); ++i) {
            const std::size_t needed = built[i].faces[side].size();
            const Slot *slot = findSlot(part, edit::key(origins[i] / 8));
            if (needed > (slot ? slot->capacity : 0))
                extra += needed + needed / 2 + 2;
        }
        if (part.faces.size() + extra > part.faces.capacity())
            part.faces.reserve(part.faces.size() + extra + (part.faces.size() + extra) / 4);
    }
    for (std::size_t i = 0; i < origins.size(); ++i) {
        const std::uint64_t k = edit::key(origins[i] / 8);
        for (int side = 0; side < Sides; ++side)
            writeSlot(m_parts[side], k, built[i].faces[side]);
    }
}

void FaceBuffer::update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi)
{
    bool empty = true;
    for (const Part &p : m_parts)
        empty = empty && p.faces.empty();
    if (grid.hasColour() != m_hasColour || empty) {
        rebuild(grid); // every face's colour changes
        return;
    }
    const std::vector<glm::ivec3> origins = touchedBlocks(grid, lo, hi);
    // Most of the grid touched (a move or turn of everything): building it all again is as
    // quick, leaves no holes, and is sent to the GPU in one piece instead of a range a block.
    std::size_t existing = 0;
    for (const glm::ivec3 &o : origins)
        existing += grid.findBlock(o) != nullptr;
    if (existing > grid.blockCount() / 2 && grid.blockCount() > 1024) {
        rebuild(grid);
        return;
    }
    if (origins.size() < 64) {
        std::vector<Face> scratch[Sides];
        for (const glm::ivec3 &o : origins)
            rebuildBlock(grid, o, scratch);
    } else {
        rebuildBlocks(grid, origins);
    }
    // Compact once holes outweigh faces: a full rebuild, uploaded whole.
    for (const Part &p : m_parts)
        if (p.faces.size() > 16384 && p.faces.size() > 2 * p.rectangles + 16384) {
            rebuild(grid);
            return;
        }
}

std::vector<FaceBuffer::VoxelFace> FaceBuffer::sortedFaces() const
{
    std::vector<VoxelFace> out;
    out.reserve(faceCount());
    forEachFace([&](const VoxelFace &f) { out.push_back(f); });
    std::sort(out.begin(), out.end());
    return out;
}

} // namespace voxsmith
