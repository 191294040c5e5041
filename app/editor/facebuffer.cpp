#include "facebuffer.h"

#include "editops.h"

#include <glm/common.hpp>

#include <algorithm>
#include <tuple>

namespace voxsmith {

std::uint32_t FaceBuffer::colourOf(const VoxelGrid &grid, const VoxelAttributes &a)
{
    if (!grid.hasColour())
        return 0xc8c8c8u;
    return std::uint32_t(a.colour.r) | (std::uint32_t(a.colour.g) << 8) | (std::uint32_t(a.colour.b) << 16);
}

void FaceBuffer::blockFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> &out)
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
                        out.push_back({float(p.x), float(p.y), float(p.z), 1.0f, rgba | (f << 24)});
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
                out.push_back({float(p.x), float(p.y), float(p.z), 1.0f, rgba | (f << 24)});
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
    m_faces.clear();
    m_slots.clear();
    m_live = 0;
    m_dirty.clear();
    m_whole = true;
}

void FaceBuffer::rebuild(const VoxelGrid &grid)
{
    clear();
    m_hasColour = grid.hasColour();
    // Surfaces have about two exposed faces a voxel; the rest is room for edits to grow into
    // without moving the whole array.
    m_faces.reserve(std::size_t(exposedEstimate(grid)) * 5 / 2 + 4096);
    m_slots.reserve(grid.blockCount());
    for (const auto &block : grid.blocks()) {
        const std::size_t first = m_faces.size();
        blockFaces(grid, *block, m_faces);
        const std::size_t n = m_faces.size() - first;
        if (n)
            m_slots.emplace(edit::key(block->origin() / 8), Slot{first, n, n});
    }
    m_live = m_faces.size();
}

void FaceBuffer::markDirty(std::size_t first, std::size_t last)
{
    if (m_whole || first >= last)
        return;
    m_dirty.emplace_back(first, last);
}

void FaceBuffer::markUploaded()
{
    m_dirty.clear();
    m_whole = false;
}

void FaceBuffer::hole(std::size_t first, std::size_t last)
{
    std::fill(m_faces.begin() + std::ptrdiff_t(first), m_faces.begin() + std::ptrdiff_t(last), Face{0, 0, 0, 0, 0});
}

void FaceBuffer::rebuildBlock(const VoxelGrid &grid, const glm::ivec3 &origin, std::vector<Face> &scratch)
{
    scratch.clear();
    if (const VoxelBlock *b = grid.findBlock(origin))
        blockFaces(grid, *b, scratch);
    const std::uint64_t k = edit::key(origin / 8);
    auto it = m_slots.find(k);
    if (it == m_slots.end()) {
        if (scratch.empty())
            return;
        // A new slot at the end, with room to grow.
        const std::size_t cap = scratch.size() + scratch.size() / 2 + 6;
        it = m_slots.emplace(k, Slot{m_faces.size(), 0, cap}).first;
        m_faces.resize(m_faces.size() + cap, Face{0, 0, 0, 0, 0});
        markDirty(it->second.offset, it->second.offset + cap);
    }
    Slot &s = it->second;
    m_live -= s.count;
    if (scratch.size() > s.capacity) {
        hole(s.offset, s.offset + s.count);
        markDirty(s.offset, s.offset + s.count);
        s.capacity = scratch.size() + scratch.size() / 2 + 6;
        s.offset = m_faces.size();
        m_faces.resize(m_faces.size() + s.capacity, Face{0, 0, 0, 0, 0});
    }
    const std::size_t oldCount = s.count;
    std::copy(scratch.begin(), scratch.end(), m_faces.begin() + std::ptrdiff_t(s.offset));
    if (oldCount > scratch.size())
        hole(s.offset + scratch.size(), s.offset + oldCount);
    s.count = scratch.size();
    m_live += s.count;
    markDirty(s.offset, s.offset + std::max({oldCount, s.count, std::size_t(1)}));
    if (s.count == 0) {
        // Keep no slot for an empty block; its room stays a hole until the next compaction.
        m_slots.erase(it);
    }
}

void FaceBuffer::update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi)
{
    if (grid.hasColour() != m_hasColour || m_faces.empty()) {
        rebuild(grid); // every face's colour changes
        return;
    }
    const glm::ivec3 blo = VoxelBlock::originOf(lo - 1), bhi = VoxelBlock::originOf(hi + 1);
    const glm::i64vec3 n = glm::i64vec3((bhi - blo) / 8) + std::int64_t(1);
    std::vector<Face> scratch;
    if (std::uint64_t(n.x * n.y * n.z) <= 2 * (grid.blockCount() + m_slots.size())) {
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
        for (const auto &[k, s] : m_slots) {
            const glm::ivec3 o(int(k & 0x1fffff), int((k >> 21) & 0x1fffff), int((k >> 42) & 0x1fffff));
            const glm::ivec3 origin = ((o ^ 0x100000) - 0x100000) * 8; // sign-extend 21 bits
            if (inside(origin) && !grid.findBlock(origin))
                origins.push_back(origin);
        }
        for (const glm::ivec3 &o : origins)
            rebuildBlock(grid, o, scratch);
    }
    // Compact once holes outweigh faces: a full rebuild, uploaded whole.
    if (m_faces.size() > 65536 && m_faces.size() > 2 * m_live + 65536)
        rebuild(grid);
}

std::vector<FaceBuffer::Face> FaceBuffer::sortedFaces() const
{
    std::vector<Face> out;
    out.reserve(m_live);
    for (const Face &f : m_faces)
        if (f.size != 0.0f)
            out.push_back(f);
    std::sort(out.begin(), out.end(), [](const Face &a, const Face &b) {
        return std::tie(a.x, a.y, a.z, a.size, a.rgba) < std::tie(b.x, b.y, b.z, b.size, b.rgba);
    });
    return out;
}

} // namespace voxsmith
