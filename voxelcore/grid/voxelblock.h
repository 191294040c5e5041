// One 8x8x8 block of a sparse voxel grid: an occupancy mask plus attributes of the voxels that
// are on, packed in mask order, so memory follows the occupied voxels, not the block volume.
// A block whose 512 voxels are all on with the same attributes can be a tile: one value for
// all of them (the interior of a solid fill), split into voxels by the first edit.
#pragma once

#include "grid/colour.h"

#include <glm/vec3.hpp>

#include <array>
#include <bit>
#include <cstdint>
#include <vector>

namespace voxsmith {

/// @brief What a voxel holds besides being on.
struct VoxelAttributes
{
    static constexpr std::uint32_t NoNormal = 0x80008000u;
    Rgba8 colour;                     ///< sRGB-encoded colour, alpha linear
    std::uint32_t normal = NoNormal;  ///< octahedral-encoded unit normal, or NoNormal
    std::uint32_t samples = 0;        ///< how many samples or fragments were merged into it
    friend bool operator==(const VoxelAttributes &, const VoxelAttributes &) = default;
};
static_assert(sizeof(VoxelAttributes) == 12);

/// @brief Encodes a unit vector as two 16-bit signed octahedral coordinates. A zero or
/// non-finite vector encodes as VoxelAttributes::NoNormal.
std::uint32_t encodeNormal(const glm::vec3 &n);
/// @brief Decodes an octahedral normal; NoNormal decodes to the zero vector.
glm::vec3 decodeNormal(std::uint32_t code);

/// @brief An 8^3 block. Offsets follow OpenVDB's leaf layout, (x << 6) | (y << 3) | z, so
/// that export copies blocks into leaf nodes without reordering.
class VoxelBlock
{
public:
    static constexpr int Log2Dim = 3;
    static constexpr int Dim = 1 << Log2Dim;
    static constexpr int Size = Dim * Dim * Dim;
    using Mask = std::array<std::uint64_t, Size / 64>;

    /// @brief An empty block whose voxel (0,0,0) is @p origin (a multiple of 8 on each axis).
    explicit VoxelBlock(const glm::ivec3 &origin) : m_origin(origin) {}

    static int offsetOf(const glm::ivec3 &ijk) { return ((ijk.x & 7) << 6) | ((ijk.y & 7) << 3) | (ijk.z & 7); }
    static glm::ivec3 localOf(int offset) { return {offset >> 6, (offset >> 3) & 7, offset & 7}; }
    static glm::ivec3 originOf(const glm::ivec3 &ijk) { return ijk & glm::ivec3(~(Dim - 1)); }

    const glm::ivec3 &origin() const { return m_origin; }
    const Mask &mask() const { return m_mask; }
    /// @brief Attributes of the voxels that are on, in increasing offset order; a tile's one
    /// value for a tile (see isTile()).
    const std::vector<VoxelAttributes> &attributes() const { return m_attrs; }
    /// @brief The same, for changing in place; a tile is split into voxels first (so it has
    /// its own name: VoxelGrid::blocks() hands out non-const blocks).
    std::vector<VoxelAttributes> &mutableAttributes() { split(); return m_attrs; }
    int count() const { return m_tile ? Size : int(m_attrs.size()); }
    bool isEmpty() const { return m_attrs.empty(); }

    /// @brief Whether the block is a tile: all 512 voxels on, one value (tileValue()) for all.
    bool isTile() const { return m_tile; }
    const VoxelAttributes &tileValue() const { return m_attrs.front(); }
    /// @brief Makes the block a tile: every voxel on with attributes @p a.
    void fillTile(const VoxelAttributes &a);
    /// @brief Stores a tile as 512 voxels of its own (no change for any other block).
    void split();
    /// @brief Makes a block whose voxels are all on with equal attributes a tile. Returns
    /// whether it is a tile now.
    bool collapse();

    bool isOn(int offset) const { return (m_mask[std::size_t(offset >> 6)] >> (offset & 63)) & 1u; }
    /// @brief Attributes of voxel @p offset, or nullptr when it is off.
    const VoxelAttributes *find(int offset) const { return isOn(offset) ? &m_attrs[std::size_t(rank(offset))] : nullptr; }
    /// @brief The same, for changing in place; a tile is split first.
    VoxelAttributes *findMutable(int offset)
    {
        if (!isOn(offset))
            return nullptr;
        split();
        return &m_attrs[std::size_t(rank(offset))];
    }
    /// @brief Turns voxel @p offset on (or overwrites it). Returns true when it was off.
    bool set(int offset, const VoxelAttributes &a);
    /// @brief Turns voxel @p offset off. Returns true when it was on.
    bool clear(int offset);
    /// @brief Replaces the whole block from a mask and attributes given per offset (dense,
    /// Size entries; only those whose mask bit is set are read).
    void assign(const Mask &mask, const VoxelAttributes *dense);
    /// @brief Replaces the whole block from a mask and attributes already in mask order.
    void assignPacked(const Mask &mask, std::vector<VoxelAttributes> packed);

    /// @brief Calls f(offset, attributes) for every voxel that is on, in offset order.
    template<typename F>
    void forEachOn(F &&f) const
    {
        if (m_tile) {
            for (int i = 0; i < Size; ++i)
                f(i, m_attrs.front());
            return;
        }
        std::size_t r = 0;
        for (int w = 0; w < Size / 64; ++w)
            for (std::uint64_t bits = m_mask[std::size_t(w)]; bits; bits &= bits - 1)
                f(w * 64 + std::countr_zero(bits), m_attrs[r++]);
    }
    std::size_t memoryUsage() const { return sizeof(*this) + m_attrs.capacity() * sizeof(VoxelAttributes); }

private:
    int rank(int offset) const
    {
        if (m_tile)
            return 0;
        const int w = offset >> 6;
        const std::uint64_t below = m_mask[std::size_t(w)] & ((std::uint64_t(1) << (offset & 63)) - 1);
        return m_prefix[std::size_t(w)] + std::popcount(below);
    }
    void updatePrefix();

    glm::ivec3 m_origin;
    Mask m_mask{};
    std::array<std::uint16_t, Size / 64> m_prefix{};
    std::vector<VoxelAttributes> m_attrs;
    bool m_tile = false;
};

} // namespace voxsmith
