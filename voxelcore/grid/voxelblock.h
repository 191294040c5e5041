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
#include <memory>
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
    /// @brief How many voxels @p mask holds.
    static int countOf(const Mask &mask)
    {
        int n = 0;
        for (std::uint64_t w : mask)
            n += std::popcount(w);
        return n;
    }

    VoxelBlock(const VoxelBlock &other);
    VoxelBlock &operator=(const VoxelBlock &other);
    VoxelBlock(VoxelBlock &&) noexcept = default;
    VoxelBlock &operator=(VoxelBlock &&) noexcept = default;

    const glm::ivec3 &origin() const { return m_origin; }
    /// @brief The voxels that are on.
    const Mask &mask() const { return m_mask; }
    /// @brief Attributes of the voxels that are on and not shared (see sharedMask()), in
    /// increasing offset order. forEachOn() and find() give every voxel's.
    const std::vector<VoxelAttributes> &attributes() const { return m_attrs; }
    /// @brief Every voxel's attributes, for changing in place: shared voxels are split into
    /// voxels of their own first (so it has its own name: VoxelGrid::blocks() hands out
    /// non-const blocks).
    std::vector<VoxelAttributes> &mutableAttributes() { split(); return m_attrs; }
    int count() const { return m_count; }
    bool isEmpty() const { return m_count == 0; }

    /// @brief Voxels that hold one value between them (sharedValue()): a solid's interior.
    /// Empty when no voxel shares.
    const Mask &sharedMask() const { return m_shared ? m_shared->mask : noMask(); }
    const VoxelAttributes &sharedValue() const { return m_shared ? m_shared->value : noValue(); }
    int sharedCount() const;
    /// @brief Whether the block is a tile: all 512 voxels on, sharing one value (tileValue()).
    bool isTile() const;
    const VoxelAttributes &tileValue() const { return sharedValue(); }
    /// @brief Makes the block a tile: every voxel on with attributes @p a.
    void fillTile(const VoxelAttributes &a);
    /// @brief Turns the voxels of @p voxels that are off on, sharing @p a (a block shares one
    /// value: with another one already shared, they get voxels of their own). Returns how
    /// many it turned on.
    int fillShared(const Mask &voxels, const VoxelAttributes &a);
    /// @brief Gives every shared voxel its own attributes (no change to what they hold).
    void split();
    /// @brief Makes a block whose 512 voxels are on with equal attributes a tile. Returns
    /// whether it is a tile now.
    bool collapse();
    /// @brief Lets the most common value be shared when at least @p minimum voxels hold it
    /// (a solid read back from a file), a tile when all do. Returns whether anything changed.
    bool compact(int minimum = 64);

    bool isOn(int offset) const { return (m_mask[std::size_t(offset >> 6)] >> (offset & 63)) & 1u; }
    bool isShared(int offset) const { return m_shared && ((m_shared->mask[std::size_t(offset >> 6)] >> (offset & 63)) & 1u); }
    /// @brief Attributes of voxel @p offset, or nullptr when it is off.
    const VoxelAttributes *find(int offset) const
    {
        if (!isOn(offset))
            return nullptr;
        return isShared(offset) ? &m_shared->value : &m_attrs[std::size_t(rank(offset))];
    }
    /// @brief The same, for changing in place; shared voxels are split first.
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
        std::size_t r = 0;
        for (int w = 0; w < Size / 64; ++w) {
            const std::uint64_t shared = m_shared ? m_shared->mask[std::size_t(w)] : 0;
            for (std::uint64_t bits = m_mask[std::size_t(w)]; bits; bits &= bits - 1) {
                const int b = std::countr_zero(bits);
                if ((shared >> b) & 1u)
                    f(w * 64 + b, m_shared->value);
                else
                    f(w * 64 + b, m_attrs[r++]);
            }
        }
    }
    std::size_t memoryUsage() const
    {
        return sizeof(*this) + m_attrs.capacity() * sizeof(VoxelAttributes) + (m_shared ? sizeof(Shared) : 0);
    }

private:
    struct Shared
    {
        Mask mask{};
        VoxelAttributes value;
    };
    static const Mask &noMask();
    static const VoxelAttributes &noValue();
    /// Index in m_attrs of an on, unshared voxel.
    int rank(int offset) const
    {
        const int w = offset >> 6;
        std::uint64_t own = m_mask[std::size_t(w)];
        if (m_shared)
            own &= ~m_shared->mask[std::size_t(w)];
        const std::uint64_t below = own & ((std::uint64_t(1) << (offset & 63)) - 1);
        return m_prefix[std::size_t(w)] + std::popcount(below);
    }
    void updatePrefix();
    void dropEmptyShared();

    glm::ivec3 m_origin;
    Mask m_mask{};
    std::array<std::uint16_t, Size / 64> m_prefix{}; // unshared on voxels before each word
    std::uint16_t m_count = 0;
    std::vector<VoxelAttributes> m_attrs;
    std::unique_ptr<Shared> m_shared;
};

} // namespace voxsmith
