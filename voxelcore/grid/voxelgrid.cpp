#include "grid/voxelgrid.h"

#include "interrupter.h"

#include <tbb/parallel_sort.h>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <algorithm>
#include <cassert>

namespace voxsmith {

VoxelGrid::VoxelGrid(const VoxelGrid &other)
    : m_spec(other.m_spec), m_hasColour(other.m_hasColour), m_hasNormals(other.m_hasNormals),
      m_metadata(other.m_metadata), m_index(other.m_index), m_voxelCount(other.m_voxelCount)
{
    m_blocks.reserve(other.m_blocks.size());
    for (const auto &b : other.m_blocks)
        m_blocks.push_back(std::make_unique<VoxelBlock>(*b));
}

VoxelGrid &VoxelGrid::operator=(const VoxelGrid &other)
{
    if (this != &other) {
        VoxelGrid copy(other);
        *this = std::move(copy);
    }
    return *this;
}

std::uint64_t VoxelGrid::keyOf(const glm::ivec3 &o)
{
    // 21 bits per axis of block coordinates, biased: voxel coordinates within +-2^23.
    auto part = [](int v) { return std::uint64_t(std::uint32_t((v >> VoxelBlock::Log2Dim) + (1 << 20)) & 0x1fffffu); };
    return part(o.x) | (part(o.y) << 21) | (part(o.z) << 42);
}

std::size_t VoxelGrid::memoryUsage() const
{
    std::size_t bytes = m_blocks.capacity() * sizeof(void *) + m_index.size() * 32 + m_index.bucket_count() * 8;
    for (const auto &b : m_blocks)
        bytes += b->memoryUsage();
    return bytes;
}

void VoxelGrid::recount()
{
    m_voxelCount = 0;
    for (const auto &b : m_blocks)
        m_voxelCount += std::uint64_t(b->count());
}

std::size_t VoxelGrid::tileCount() const
{
    return std::size_t(std::count_if(m_blocks.begin(), m_blocks.end(), [](const auto &b) { return b->isTile(); }));
}

const VoxelBlock *VoxelGrid::findBlock(const glm::ivec3 &blockOrigin) const
{
    auto it = m_index.find(keyOf(blockOrigin));
    return it == m_index.end() ? nullptr : m_blocks[it->second].get();
}

VoxelBlock *VoxelGrid::findBlockMutable(const glm::ivec3 &blockOrigin)
{
    auto it = m_index.find(keyOf(blockOrigin));
    return it == m_index.end() ? nullptr : m_blocks[it->second].get();
}

VoxelBlock &VoxelGrid::touchBlock(const glm::ivec3 &blockOrigin)
{
    auto [it, inserted] = m_index.try_emplace(keyOf(blockOrigin), std::uint32_t(m_blocks.size()));
    if (inserted)
        m_blocks.push_back(std::make_unique<VoxelBlock>(blockOrigin));
    return *m_blocks[it->second];
}

void VoxelGrid::removeBlock(const glm::ivec3 &blockOrigin)
{
    auto it = m_index.find(keyOf(blockOrigin));
    if (it == m_index.end())
        return;
    const std::uint32_t i = it->second;
    m_index.erase(it);
    if (i + 1 != m_blocks.size()) {
        m_blocks[i] = std::move(m_blocks.back());
        m_index[keyOf(m_blocks[i]->origin())] = i;
    }
    m_blocks.pop_back();
}

bool VoxelGrid::isOn(const glm::ivec3 &ijk) const
{
    const VoxelBlock *b = findBlock(VoxelBlock::originOf(ijk));
    return b && b->isOn(VoxelBlock::offsetOf(ijk));
}

std::optional<VoxelAttributes> VoxelGrid::voxel(const glm::ivec3 &ijk) const
{
    const VoxelBlock *b = findBlock(VoxelBlock::originOf(ijk));
    if (!b)
        return std::nullopt;
    const VoxelAttributes *a = b->find(VoxelBlock::offsetOf(ijk));
    return a ? std::optional<VoxelAttributes>(*a) : std::nullopt;
}

bool VoxelGrid::setVoxel(const glm::ivec3 &ijk, const VoxelAttributes &a)
{
    const bool added = touchBlock(VoxelBlock::originOf(ijk)).set(VoxelBlock::offsetOf(ijk), a);
    m_voxelCount += added;
    return added;
}

void VoxelGrid::overlay(const VoxelGrid &above)
{
    Accessor acc = accessor();
    above.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { acc.setVoxel(p, a); });
    m_hasColour = m_hasColour || above.hasColour();
    m_hasNormals = m_hasNormals || above.hasNormals();
}

bool VoxelGrid::clearVoxel(const glm::ivec3 &ijk)
{
    const glm::ivec3 o = VoxelBlock::originOf(ijk);
    VoxelBlock *b = findBlockMutable(o);
    if (!b || !b->clear(VoxelBlock::offsetOf(ijk)))
        return false;
    --m_voxelCount;
    if (b->isEmpty())
        removeBlock(o);
    return true;
}

void VoxelGrid::clear()
{
    m_blocks.clear();
    m_index.clear();
    m_voxelCount = 0;
}

void VoxelGrid::insertBlock(std::unique_ptr<VoxelBlock> block)
{
    if (!block)
        return;
    const glm::ivec3 o = block->origin();
    if (VoxelBlock *old = findBlockMutable(o)) {
        m_voxelCount -= std::uint64_t(old->count());
        if (block->isEmpty()) {
            removeBlock(o);
            return;
        }
        m_voxelCount += std::uint64_t(block->count());
        m_blocks[m_index[keyOf(o)]] = std::move(block);
        return;
    }
    if (block->isEmpty())
        return;
    m_voxelCount += std::uint64_t(block->count());
    m_index.emplace(keyOf(o), std::uint32_t(m_blocks.size()));
    m_blocks.push_back(std::move(block));
}

VoxelGrid VoxelGrid::emptyLike(const GridSpec &spec) const
{
    VoxelGrid out(spec);
    out.m_hasColour = m_hasColour;
    out.m_hasNormals = m_hasNormals;
    out.m_metadata = m_metadata;
    return out;
}

std::unique_ptr<VoxelBlock> VoxelGrid::exchangeBlock(const glm::ivec3 &blockOrigin, std::unique_ptr<VoxelBlock> block)
{
    if (block && block->isEmpty())
        block.reset();
    std::unique_ptr<VoxelBlock> old;
    const auto it = m_index.find(keyOf(blockOrigin));
    if (it != m_index.end()) {
        old = std::move(m_blocks[it->second]);
        m_voxelCount -= std::uint64_t(old->count());
        if (block) {
            m_voxelCount += std::uint64_t(block->count());
            m_blocks[it->second] = std::move(block);
            return old;
        }
        removeBlock(blockOrigin); // (its slot is empty now: the last block moves into it)
        return old;
    }
    if (block) {
        m_voxelCount += std::uint64_t(block->count());
        m_index.emplace(keyOf(blockOrigin), std::uint32_t(m_blocks.size()));
        m_blocks.push_back(std::move(block));
    }
    return old;
}

void VoxelGrid::reindex()
{
    m_index.clear();
    m_index.reserve(m_blocks.size());
    for (std::uint32_t i = 0; i < m_blocks.size(); ++i)
        m_index.emplace(keyOf(m_blocks[i]->origin()), i);
}

namespace {
bool originBefore(const std::unique_ptr<VoxelBlock> &a, const std::unique_ptr<VoxelBlock> &b)
{
    const glm::ivec3 &p = a->origin(), &q = b->origin();
    return p.x != q.x ? p.x < q.x : p.y != q.y ? p.y < q.y : p.z < q.z;
}
} // namespace

void VoxelGrid::sortBlocks()
{
    std::sort(m_blocks.begin(), m_blocks.end(), originBefore);
    reindex();
}

bool VoxelGrid::adoptBlocks(std::vector<std::unique_ptr<VoxelBlock>> blocks, Interrupter *interrupter)
{
    assert(m_blocks.empty());
    auto stopped = [&] { return interrupter && interrupter->wasInterrupted(-1); };
    std::erase_if(blocks, [](const std::unique_ptr<VoxelBlock> &b) { return !b || b->isEmpty(); });
    if (stopped())
        return false;
    tbb::parallel_sort(blocks.begin(), blocks.end(), originBefore);
    if (stopped())
        return false;
    for (std::size_t i = 1; i < blocks.size(); ++i)
        if (blocks[i - 1]->origin() == blocks[i]->origin()) {
            // Two at one origin (not what a voxelizer makes): the way of insertBlock() then.
            for (auto &b : blocks)
                insertBlock(std::move(b));
            sortBlocks();
            return true;
        }
    m_blocks = std::move(blocks);
    m_voxelCount = 0;
    for (const auto &b : m_blocks)
        m_voxelCount += std::uint64_t(b->count());
    reindex();
    return true;
}

std::optional<std::pair<glm::ivec3, glm::ivec3>> VoxelGrid::activeBounds() const
{
    if (m_voxelCount == 0)
        return std::nullopt;
    // The extreme voxels lie in the blocks with extreme origins: only those are walked.
    glm::ivec3 olo(0x7fffffff), ohi(-0x7fffffff);
    for (const auto &b : m_blocks)
        if (b->count() > 0) {
            olo = glm::min(olo, b->origin());
            ohi = glm::max(ohi, b->origin());
        }
    glm::ivec3 lo(0x7fffffff), hi(-0x7fffffff);
    for (const auto &b : m_blocks) {
        const glm::ivec3 o = b->origin();
        if (b->count() == 0 || !glm::any(glm::equal(o, olo) || glm::equal(o, ohi)))
            continue;
        b->forEachOn([&](int offset, const VoxelAttributes &) {
            const glm::ivec3 p = o + VoxelBlock::localOf(offset);
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        });
    }
    return std::make_pair(lo, hi);
}

VoxelBlock *VoxelGrid::Accessor::block(const glm::ivec3 &ijk, bool create)
{
    const glm::ivec3 o = VoxelBlock::originOf(ijk);
    if (m_block && o == m_origin)
        return m_block;
    VoxelBlock *b = create ? &m_grid->touchBlock(o) : m_grid->findBlockMutable(o);
    if (b) {
        m_origin = o;
        m_block = b;
    }
    return b;
}

bool VoxelGrid::Accessor::isOn(const glm::ivec3 &ijk)
{
    VoxelBlock *b = block(ijk, false);
    return b && b->isOn(VoxelBlock::offsetOf(ijk));
}

const VoxelAttributes *VoxelGrid::Accessor::find(const glm::ivec3 &ijk)
{
    const VoxelBlock *b = block(ijk, false); // const: reading a tile does not split it
    return b ? b->find(VoxelBlock::offsetOf(ijk)) : nullptr;
}

bool VoxelGrid::Accessor::setVoxel(const glm::ivec3 &ijk, const VoxelAttributes &a)
{
    const bool added = block(ijk, true)->set(VoxelBlock::offsetOf(ijk), a);
    m_grid->m_voxelCount += added;
    return added;
}

bool VoxelGrid::Accessor::clearVoxel(const glm::ivec3 &ijk)
{
    VoxelBlock *b = block(ijk, false);
    if (!b || !b->clear(VoxelBlock::offsetOf(ijk)))
        return false;
    --m_grid->m_voxelCount;
    if (b->isEmpty()) {
        m_block = nullptr;
        m_grid->removeBlock(VoxelBlock::originOf(ijk));
    }
    return true;
}

} // namespace voxsmith
