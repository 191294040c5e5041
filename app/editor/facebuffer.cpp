#include "facebuffer.h"

#include "editops.h"

#include <glm/common.hpp>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <tuple>
#include <unordered_set>

namespace voxsmith {

std::uint32_t FaceBuffer::colourOf(const VoxelGrid &grid, const VoxelAttributes &a)
{
    if (!grid.hasColour())
        return 0xc8c8c8u;
    return std::uint32_t(a.colour.r) | (std::uint32_t(a.colour.g) << 8) | (std::uint32_t(a.colour.b) << 16);
}

void FaceBuffer::mergeRuns(std::vector<Face> &faces, std::size_t first, const glm::ivec3 &o)
{
    // Each face's index by side and place in the block, then every row along u in order.
    std::array<std::int16_t, Sides * 512> at;
    at.fill(-1);
    std::array<int, Sides> perSide{};
    for (std::size_t i = first; i < faces.size(); ++i) {
        const Face &f = faces[i];
        at[std::size_t(f.side() * 512 + VoxelBlock::offsetOf(glm::ivec3(int(f.x), int(f.y), int(f.z)) - o))] = std::int16_t(i - first);
        ++perSide[std::size_t(f.side())];
    }
    thread_local std::vector<Face> runs;
    runs.clear();
    for (int side = 0; side < Sides; ++side) {
        if (!perSide[std::size_t(side)])
            continue;
        const int axis = 2 - side / 2, u = (axis + 1) % 3, v = (axis + 2) % 3;
        auto index = [&](int a, int b, int c) {
            glm::ivec3 l;
            l[axis] = a, l[v] = b, l[u] = c;
            return at[std::size_t(side * 512 + VoxelBlock::offsetOf(l))];
        };
        for (int a = 0; a < 8; ++a)
            for (int b = 0; b < 8; ++b)
                for (int c = 0; c < 8; ++c) {
                    const int i = index(a, b, c);
                    if (i < 0)
                        continue;
                    Face run = faces[first + std::size_t(i)];
                    int length = 1;
                    while (c + 1 < 8 && length < MaxRun) {
                        const int j = index(a, b, c + 1);
                        if (j < 0 || faces[first + std::size_t(j)].colour() != run.colour())
                            break;
                        const Face &next = faces[first + std::size_t(j)];
                        for (int cv = 0; cv < 2; ++cv)
                            run.occlusion |= ((next.occlusion >> cornerBit(1, cv)) & 3u) << cornerBit(length + 1, cv);
                        ++length;
                        ++c;
                    }
                    run.rgba = (run.rgba & 0x07ffffffu) | (std::uint32_t(length - 1) << 27);
                    runs.push_back(run);
                }
    }
    faces.resize(first);
    faces.insert(faces.end(), runs.begin(), runs.end());
}

void FaceBuffer::blockFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> &out)
{
    const std::size_t first = out.size();
    singleFaces(grid, block, out);
    mergeRuns(out, first, block.origin());
}

void FaceBuffer::singleFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> &out)
{
    const glm::ivec3 o = block.origin();
    const VoxelBlock *nb[6];
    for (int i = 0; i < 6; ++i)
        nb[i] = grid.findBlock(o + FaceSteps[i] * 8);
    auto on = [&](glm::ivec3 l) {
        for (int a = 0; a < 3; ++a)
            if (l[a] < 0 || l[a] > 7) {
                const VoxelBlock *b = nb[(2 - a) * 2 + (l[a] < 0 ? 0 : 1)];
                l[a] &= 7;
                return b && b->isOn(VoxelBlock::offsetOf(l));
            }
        return block.isOn(VoxelBlock::offsetOf(l));
    };
    // Any voxel within one step of the block, across edges and corners too (occlusion).
    auto onNear = [&](const glm::ivec3 &l) {
        const int outside = int(l.x < 0 || l.x > 7) + int(l.y < 0 || l.y > 7) + int(l.z < 0 || l.z > 7);
        return outside <= 1 ? on(l) : grid.isOn(o + l);
    };
    auto occlusion = [&](const glm::ivec3 &l, std::uint32_t side) { return occlusionOf(l, int(side), onNear); };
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
                    if (!on(l + step)) {
                        const glm::ivec3 p = o + l;
                        out.push_back({float(p.x), float(p.y), float(p.z), 1.0f, rgba | (f << 24), occlusion(l, f)});
                    }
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
                out.push_back({float(p.x), float(p.y), float(p.z), 1.0f, rgba | (f << 24), occlusion(l, f)});
    });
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

void FaceBuffer::rebuild(const VoxelGrid &grid)
{
    clear();
    m_hasColour = grid.hasColour();
    for (Part &p : m_parts)
        p.slots.reserve(grid.blockCount());
    // Blocks in chunks on every core; the chunks are joined in order, so the arrays are the
    // same as one thread would make.
    struct Chunk
    {
        std::vector<Face> faces[Sides];
        std::vector<std::array<std::uint32_t, Sides>> counts; // per block, entries per side
        std::array<std::size_t, Sides> live{};               // voxel faces per side
    };
    const auto &blocks = grid.blocks();
    constexpr std::size_t ChunkBlocks = 256;
    std::vector<Chunk> chunks((blocks.size() + ChunkBlocks - 1) / ChunkBlocks);
    tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t c) {
        Chunk &chunk = chunks[c];
        std::vector<Face> scratch;
        const std::size_t end = std::min(blocks.size(), (c + 1) * ChunkBlocks);
        chunk.counts.reserve(end - c * ChunkBlocks);
        for (std::size_t b = c * ChunkBlocks; b < end; ++b) {
            scratch.clear();
            blockFaces(grid, *blocks[b], scratch);
            std::array<std::uint32_t, Sides> n{};
            for (const Face &f : scratch) {
                chunk.faces[f.side()].push_back(f);
                ++n[std::size_t(f.side())];
                chunk.live[std::size_t(f.side())] += std::size_t(f.length());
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
            const std::uint64_t k = edit::key(blocks[c * ChunkBlocks + i]->origin() / 8);
            for (int side = 0; side < Sides; ++side)
                if (const std::size_t n = chunk.counts[i][std::size_t(side)]) {
                    std::size_t faces = 0;
                    for (std::size_t j = offset[side]; j < offset[side] + n; ++j)
                        faces += std::size_t(m_parts[side].faces[j].length());
                    m_parts[side].slots.emplace(k, Slot{offset[side], n, n, faces});
                    offset[side] += n;
                }
        }
    }
    for (Part &p : m_parts)
        p.runs = p.faces.size();
    for (const Chunk &chunk : chunks)
        for (int side = 0; side < Sides; ++side)
            m_parts[side].live += chunk.live[std::size_t(side)];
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
    std::fill(part.faces.begin() + std::ptrdiff_t(first), part.faces.begin() + std::ptrdiff_t(last), Face{0, 0, 0, 0, 0, 0});
}

void FaceBuffer::writeSlot(Part &part, std::uint64_t k, const std::vector<Face> &faces)
{
    auto it = part.slots.find(k);
    if (it == part.slots.end()) {
        if (faces.empty())
            return;
        // A new slot at the end, with room to grow.
        const std::size_t cap = faces.size() + faces.size() / 2 + 2;
        it = part.slots.emplace(k, Slot{part.faces.size(), 0, cap}).first;
        part.faces.resize(part.faces.size() + cap, Face{0, 0, 0, 0, 0, 0});
        markDirty(part, it->second.offset, it->second.offset + cap);
    }
    Slot &s = it->second;
    part.live -= s.faces;
    part.runs -= s.count;
    if (faces.size() > s.capacity) {
        hole(part, s.offset, s.offset + s.count);
        markDirty(part, s.offset, s.offset + s.count);
        s.capacity = faces.size() + faces.size() / 2 + 2;
        s.offset = part.faces.size();
        part.faces.resize(part.faces.size() + s.capacity, Face{0, 0, 0, 0, 0, 0});
    }
    const std::size_t oldCount = s.count;
    std::copy(faces.begin(), faces.end(), part.faces.begin() + std::ptrdiff_t(s.offset));
    if (oldCount > faces.size())
        hole(part, s.offset + faces.size(), s.offset + oldCount);
    s.count = faces.size();
    s.faces = 0;
    for (const Face &f : faces)
        s.faces += std::size_t(f.length());
    part.live += s.faces;
    part.runs += s.count;
    markDirty(part, s.offset, s.offset + std::max({oldCount, s.count, std::size_t(1)}));
    if (s.count == 0) {
        // Keep no slot for an empty block; its room stays a hole until the next compaction.
        part.slots.erase(it);
    }
}

void FaceBuffer::rebuildBlock(const VoxelGrid &grid, const glm::ivec3 &origin, std::vector<Face> &scratch)
{
    scratch.clear();
    if (const VoxelBlock *b = grid.findBlock(origin))
        blockFaces(grid, *b, scratch);
    const std::uint64_t k = edit::key(origin / 8);
    std::vector<Face> side[Sides];
    for (const Face &f : scratch)
        side[f.side()].push_back(f);
    for (int s = 0; s < Sides; ++s)
        writeSlot(m_parts[s], k, side[s]);
}

void FaceBuffer::update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi)
{
    bool empty = true;
    std::size_t slots = 0;
    for (const Part &p : m_parts) {
        empty = empty && p.faces.empty();
        slots = std::max(slots, p.slots.size());
    }
    if (grid.hasColour() != m_hasColour || empty) {
        rebuild(grid); // every face's colour changes
        return;
    }
    const glm::ivec3 blo = VoxelBlock::originOf(lo - 1), bhi = VoxelBlock::originOf(hi + 1);
    const glm::i64vec3 n = glm::i64vec3((bhi - blo) / 8) + std::int64_t(1);
    std::vector<Face> scratch;
    if (std::uint64_t(n.x * n.y * n.z) <= 2 * (grid.blockCount() + slots)) {
        for (int x = blo.x; x <= bhi.x; x += 8)
            for (int y = blo.y; y <= bhi.y; y += 8)
                for (int z = blo.z; z <= bhi.z; z += 8)
                    rebuildBlock(grid, {x, y, z}, scratch);
    } else {
        // A region larger than the grid's blocks: visit the blocks that exist, and the slots
        // of blocks that may have gone.
        auto inside = [&](const glm::ivec3 &o) { return glm::all(glm::greaterThanEqual(o, blo)) && glm::all(glm::lessThanEqual(o, bhi)); };
        std::vector<glm::ivec3> origins;
        for (const auto &b : grid.blocks())
            if (inside(b->origin()))
                origins.push_back(b->origin());
        std::unordered_set<std::uint64_t> gone;
        for (const Part &p : m_parts)
            for (const auto &[k, s] : p.slots) {
                const glm::ivec3 o(int(k & 0x1fffff), int((k >> 21) & 0x1fffff), int((k >> 42) & 0x1fffff));
                const glm::ivec3 origin = ((o ^ 0x100000) - 0x100000) * 8; // sign-extend 21 bits
                if (inside(origin) && !grid.findBlock(origin) && gone.insert(k).second)
                    origins.push_back(origin);
            }
        for (const glm::ivec3 &o : origins)
            rebuildBlock(grid, o, scratch);
    }
    // Compact once holes outweigh faces: a full rebuild, uploaded whole.
    for (const Part &p : m_parts)
        if (p.faces.size() > 16384 && p.faces.size() > 2 * p.runs + 16384) {
            rebuild(grid);
            return;
        }
}

std::vector<FaceBuffer::Face> FaceBuffer::sortedFaces() const
{
    std::vector<Face> out;
    out.reserve(faceCount());
    forEachFace([&](const Face &f) { out.push_back(f); });
    std::sort(out.begin(), out.end(), [](const Face &a, const Face &b) {
        return std::tie(a.x, a.y, a.z, a.size, a.rgba, a.occlusion) < std::tie(b.x, b.y, b.z, b.size, b.rgba, b.occlusion);
    });
    return out;
}

} // namespace voxsmith
