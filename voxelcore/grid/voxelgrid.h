// The sparse voxel grid: what voxelizers produce, views show, edits change and formats write.
#pragma once

#include "grid/gridspec.h"
#include "grid/voxelblock.h"

#include <QMap>
#include <QString>

#include <memory>
#include <optional>
#include <unordered_map>
#include <vector>

namespace voxsmith {

class Interrupter;

/// @brief A sparse grid of voxels, stored as 8^3 blocks that exist only where voxels are on.
/// Memory grows with the number of occupied voxels (about 12 bytes each plus a small
/// per-block cost), never with the grid's volume.
class VoxelGrid
{
public:
    VoxelGrid() = default;
    explicit VoxelGrid(const GridSpec &spec) : m_spec(spec) {}
    VoxelGrid(const VoxelGrid &other);
    VoxelGrid &operator=(const VoxelGrid &other);
    VoxelGrid(VoxelGrid &&) noexcept = default;
    VoxelGrid &operator=(VoxelGrid &&) noexcept = default;

    const GridSpec &spec() const { return m_spec; }
    void setSpec(const GridSpec &spec) { m_spec = spec; }
    /// @brief A grid with no voxels on @p spec, with this one's colour and normal flags and
    /// metadata: where this one's voxels go when they are turned, flipped or resized.
    VoxelGrid emptyLike(const GridSpec &spec) const;

    /// @brief Whether voxel colours carry information (false: colour was not computed).
    bool hasColour() const { return m_hasColour; }
    void setHasColour(bool on) { m_hasColour = on; }
    /// @brief Whether voxel normals were computed.
    bool hasNormals() const { return m_hasNormals; }
    void setHasNormals(bool on) { m_hasNormals = on; }

    /// @brief Free-form provenance (source file, backend, raster mode...), written to files.
    QMap<QString, QString> &metadata() { return m_metadata; }
    const QMap<QString, QString> &metadata() const { return m_metadata; }

    std::uint64_t voxelCount() const { return m_voxelCount; }
    std::size_t blockCount() const { return m_blocks.size(); }
    /// @brief How many blocks are tiles (512 voxels with one value; see VoxelBlock::isTile()).
    std::size_t tileCount() const;
    bool isEmpty() const { return m_voxelCount == 0; }
    /// @brief Bytes held by blocks and the block index.
    std::size_t memoryUsage() const;

    bool isOn(const glm::ivec3 &ijk) const;
    /// @brief The attributes of voxel @p ijk, or nothing when it is off.
    std::optional<VoxelAttributes> voxel(const glm::ivec3 &ijk) const;
    /// @brief Turns a voxel on (or overwrites it). Returns true when it was off.
    bool setVoxel(const glm::ivec3 &ijk, const VoxelAttributes &a);
    /// @brief Turns a voxel off. Returns true when it was on.
    bool clearVoxel(const glm::ivec3 &ijk);
    void clear();
    /// @brief Puts every voxel of @p above (same spec) over this grid's, and takes its colour
    /// and normals where it has them: two layers merged, the upper one winning. Blocks are
    /// left unsorted (sortBlocks()).
    void overlay(const VoxelGrid &above);

    const VoxelBlock *findBlock(const glm::ivec3 &blockOrigin) const;
    /// @brief Adds a finished block, replacing any block at the same origin. Empty blocks are
    /// dropped. This is how voxelizers and readers fill a grid without per-voxel calls.
    void insertBlock(std::unique_ptr<VoxelBlock> block);
    /// @brief Puts @p block (null or empty: none) at @p blockOrigin and hands back the block
    /// that was there (null where there was none): how undo steps that keep whole blocks
    /// swap them in and out.
    std::unique_ptr<VoxelBlock> exchangeBlock(const glm::ivec3 &blockOrigin, std::unique_ptr<VoxelBlock> block);
    const std::vector<std::unique_ptr<VoxelBlock>> &blocks() const { return m_blocks; }
    /// @brief Counts the voxels again, after blocks were changed in place through blocks()
    /// (the solid fill does, in parallel). Empty blocks must not be left behind.
    void recount();
    /// @brief Puts blocks in a fixed (x, y, z lexicographic) order: iteration and files then
    /// do not depend on the order in which threads produced blocks.
    void sortBlocks();
    /// @brief Fills an empty grid with @p blocks made apart (by tiles or bricks: no two at one
    /// origin), in sortBlocks()'s order, with one parallel sort and one index for them all
    /// instead of a lookup per block; empty blocks are dropped. What a voxelizer's blocks
    /// become: the same grid as insertBlock() for each and sortBlocks(). Stops, the grid left
    /// empty, when @p interrupter says so (it is asked between the steps).
    bool adoptBlocks(std::vector<std::unique_ptr<VoxelBlock>> blocks, Interrupter *interrupter = nullptr);

    /// @brief Bounding box of the occupied voxels, inclusive; nothing when empty.
    std::optional<std::pair<glm::ivec3, glm::ivec3>> activeBounds() const;

    /// @brief Calls f(ijk, attributes) for every voxel that is on.
    template<typename F>
    void forEachVoxel(F &&f) const
    {
        for (const auto &b : m_blocks) {
            const glm::ivec3 o = b->origin();
            b->forEachOn([&](int offset, const VoxelAttributes &a) { f(o + VoxelBlock::localOf(offset), a); });
        }
    }

    /// @brief Fast coherent access: remembers the last block it touched, like OpenVDB's
    /// ValueAccessor. Invalidated by insertBlock(), clear() and sortBlocks().
    class Accessor
    {
    public:
        explicit Accessor(VoxelGrid &grid) : m_grid(&grid) {}
        bool isOn(const glm::ivec3 &ijk);
        const VoxelAttributes *find(const glm::ivec3 &ijk);
        bool setVoxel(const glm::ivec3 &ijk, const VoxelAttributes &a);
        bool clearVoxel(const glm::ivec3 &ijk);

    private:
        VoxelBlock *block(const glm::ivec3 &ijk, bool create);
        VoxelGrid *m_grid;
        glm::ivec3 m_origin{0x7fffffff};
        VoxelBlock *m_block = nullptr;
    };
    Accessor accessor() { return Accessor(*this); }

    /// @brief The same for reading only (OpenVDB's ConstAccessor): it remembers the last block
    /// looked at, also where there was none. Threads may read one grid at once, each with its
    /// own, while nothing changes the grid.
    class ConstAccessor
    {
    public:
        explicit ConstAccessor(const VoxelGrid &grid) : m_grid(&grid) {}
        const VoxelAttributes *find(const glm::ivec3 &ijk)
        {
            const glm::ivec3 o = VoxelBlock::originOf(ijk);
            if (o != m_origin) {
                m_origin = o;
                m_block = m_grid->findBlock(o);
            }
            return m_block ? m_block->find(VoxelBlock::offsetOf(ijk)) : nullptr;
        }

    private:
        const VoxelGrid *m_grid;
        glm::ivec3 m_origin{0x7fffffff};
        const VoxelBlock *m_block = nullptr;
    };
    ConstAccessor constAccessor() const { return ConstAccessor(*this); }

private:
    static std::uint64_t keyOf(const glm::ivec3 &blockOrigin);
    VoxelBlock *findBlockMutable(const glm::ivec3 &blockOrigin);
    VoxelBlock &touchBlock(const glm::ivec3 &blockOrigin);
    void removeBlock(const glm::ivec3 &blockOrigin);
    void reindex();

    GridSpec m_spec;
    bool m_hasColour = false;
    bool m_hasNormals = false;
    QMap<QString, QString> m_metadata;
    std::vector<std::unique_ptr<VoxelBlock>> m_blocks;
    std::unordered_map<std::uint64_t, std::uint32_t> m_index;
    std::uint64_t m_voxelCount = 0;
};

} // namespace voxsmith
