// A set of grid cells, stored as a bit mask per 8^3 block: what a selection is.
#pragma once

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

namespace voxsmith {

/// @brief A sparse set of cells (voxel indices, occupied or not) of a grid, one bit each in a
/// 512-bit mask per 8^3 block that has any: memory follows the blocks the set touches (64
/// bytes and a map node each), not the grid. Blocks are kept in index order (z, y, x of their
/// origin), so forEach() visits the cells in the same order every time.
class VoxelMask
{
public:
    static constexpr int BlockSize = 8;
    using Bits = std::array<std::uint64_t, 8>; ///< bit (x + 8 y + 64 z) of a block

    bool empty() const { return m_count == 0; }
    /// @brief How many cells are in the set.
    std::uint64_t count() const { return m_count; }
    bool contains(const glm::ivec3 &cell) const;
    void insert(const glm::ivec3 &cell);
    void erase(const glm::ivec3 &cell);
    void clear();
    /// @brief Every cell from @p lo to @p hi, both included.
    void insertBox(const glm::ivec3 &lo, const glm::ivec3 &hi);

    /// @brief This set and @p other's cells; this set less @p other's; the cells of both.
    void unite(const VoxelMask &other);
    void subtract(const VoxelMask &other);
    void intersect(const VoxelMask &other);
    /// @brief The cells of the box from 0 to @p dims - 1 that are not in the set.
    VoxelMask inverted(const glm::ivec3 &dims) const;
    /// @brief The set moved by @p offset.
    VoxelMask shifted(const glm::ivec3 &offset) const;

    /// @brief The bits of the block whose first cell is @p origin (multiples of 8), or null
    /// where the set has none. Safe to call from several threads at once (it keeps no cache).
    const Bits *findBlock(const glm::ivec3 &origin) const
    {
        const auto it = m_blocks.find(keyOf(origin));
        return it == m_blocks.end() ? nullptr : &it->second;
    }
    /// @brief The cell of bit @p bit of a block at @p origin.
    static glm::ivec3 cellOf(const glm::ivec3 &origin, int bit) { return origin + glm::ivec3(bit & 7, (bit >> 3) & 7, bit >> 6); }
    /// @brief The bit of @p cell in its block's Bits (cellOf()'s inverse).
    static int bitOf(const glm::ivec3 &cell);
    /// @brief Adds the cells of @p bits to the block at @p origin (multiples of 8): whole
    /// blocks at a time, for algorithms that work on blocks (the flood fill).
    void uniteBlock(const glm::ivec3 &origin, const Bits &bits);
    /// @brief Calls @p f(origin, bits) for every block that holds cells, in block order.
    template<typename F>
    void forEachBlock(const F &f) const
    {
        for (const auto &[key, bits] : m_blocks)
            f(originOf(key), bits);
    }

    /// @brief The smallest box holding every cell (lo, hi both included); nothing when empty.
    std::optional<std::pair<glm::ivec3, glm::ivec3>> bounds() const;
    /// @brief Calls @p f(cell) for every cell, in block order.
    template<typename F>
    void forEach(const F &f) const
    {
        for (const auto &[key, bits] : m_blocks) {
            const glm::ivec3 o = originOf(key);
            for (int w = 0; w < 8; ++w)
                for (std::uint64_t word = bits[std::size_t(w)]; word; word &= word - 1) {
                    const int i = 64 * w + __builtin_ctzll(word);
                    f(o + glm::ivec3(i & 7, (i >> 3) & 7, i >> 6));
                }
        }
    }
    /// @brief Calls @p f(cell) for the cells whose coordinate along @p axis is @p index (a
    /// slice), visiting only the blocks that cross it.
    template<typename F>
    void forEachInSlice(int axis, int index, const F &f) const
    {
        const int base = index >= 0 ? index / BlockSize * BlockSize : -((-index + BlockSize - 1) / BlockSize) * BlockSize;
        for (const auto &[key, bits] : m_blocks) {
            const glm::ivec3 o = originOf(key);
            if (o[axis] != base)
                continue;
            for (int w = 0; w < 8; ++w)
                for (std::uint64_t word = bits[std::size_t(w)]; word; word &= word - 1) {
                    const int i = 64 * w + __builtin_ctzll(word);
                    const glm::ivec3 c = o + glm::ivec3(i & 7, (i >> 3) & 7, i >> 6);
                    if (c[axis] == index)
                        f(c);
                }
        }
    }
    /// @brief The cells as a list, in forEach()'s order.
    std::vector<glm::ivec3> cells() const;
    /// @brief Bytes the set holds (its blocks and their map nodes, about).
    std::size_t memoryUsage() const { return m_blocks.size() * (sizeof(Bits) + 48); }

    bool operator==(const VoxelMask &other) const { return m_count == other.m_count && m_blocks == other.m_blocks; }

private:
    using Key = std::tuple<int, int, int>; // block origin's z, y, x: index order
    static Key keyOf(const glm::ivec3 &cell);
    static glm::ivec3 originOf(const Key &key) { return {std::get<2>(key), std::get<1>(key), std::get<0>(key)}; }
    static int popcount(const Bits &b);

    /// The block reached last (cells come in runs of one block): a copy starts without it.
    struct Cache
    {
        Key key;
        Bits *bits = nullptr;
        Cache() = default;
        Cache(const Cache &) {}
        Cache &operator=(const Cache &)
        {
            bits = nullptr;
            return *this;
        }
    };
    /// The block of @p key, made when @p make, else null where there is none.
    Bits *block(const Key &key, bool make) const;

    std::map<Key, Bits> m_blocks;
    std::uint64_t m_count = 0;
    mutable Cache m_cache;
};

} // namespace voxsmith
