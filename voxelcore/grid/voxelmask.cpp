#include "grid/voxelmask.h"

#include <glm/common.hpp>

#include <limits>
#include <tuple>

namespace voxsmith {

namespace {
int floorDiv8(int v) { return v >= 0 ? v / 8 : -((-v + 7) / 8); }
} // namespace

VoxelMask::Key VoxelMask::keyOf(const glm::ivec3 &cell)
{
    return {8 * floorDiv8(cell.z), 8 * floorDiv8(cell.y), 8 * floorDiv8(cell.x)};
}

int VoxelMask::bitOf(const glm::ivec3 &cell)
{
    const glm::ivec3 l = cell - originOf(keyOf(cell));
    return l.x + 8 * l.y + 64 * l.z;
}

int VoxelMask::popcount(const Bits &b)
{
    int n = 0;
    for (std::uint64_t w : b)
        n += __builtin_popcountll(w);
    return n;
}

VoxelMask::Bits *VoxelMask::block(const Key &key, bool make) const
{
    if (m_cache.bits && m_cache.key == key)
        return m_cache.bits;
    auto &blocks = const_cast<std::map<Key, Bits> &>(m_blocks);
    auto it = make ? blocks.try_emplace(key, Bits{}).first : blocks.find(key);
    if (it == blocks.end())
        return nullptr;
    m_cache.key = key;
    m_cache.bits = &it->second;
    return m_cache.bits;
}

bool VoxelMask::contains(const glm::ivec3 &cell) const
{
    const Bits *bits = block(keyOf(cell), false);
    if (!bits)
        return false;
    const int b = bitOf(cell);
    return ((*bits)[std::size_t(b >> 6)] >> (b & 63)) & 1u;
}

void VoxelMask::insert(const glm::ivec3 &cell)
{
    Bits &bits = *block(keyOf(cell), true);
    const int b = bitOf(cell);
    std::uint64_t &w = bits[std::size_t(b >> 6)];
    const std::uint64_t bit = std::uint64_t(1) << (b & 63);
    if (!(w & bit)) {
        w |= bit;
        ++m_count;
    }
}

void VoxelMask::erase(const glm::ivec3 &cell)
{
    const auto it = m_blocks.find(keyOf(cell));
    if (it == m_blocks.end())
        return;
    const int b = bitOf(cell);
    std::uint64_t &w = it->second[std::size_t(b >> 6)];
    const std::uint64_t bit = std::uint64_t(1) << (b & 63);
    if (w & bit) {
        w &= ~bit;
        --m_count;
        if (popcount(it->second) == 0) {
            m_cache.bits = nullptr;
            m_blocks.erase(it);
        }
    }
}

void VoxelMask::clear()
{
    m_cache.bits = nullptr;
    m_blocks.clear();
    m_count = 0;
}

void VoxelMask::insertBox(const glm::ivec3 &a, const glm::ivec3 &b)
{
    // A block at a time: the box's part of each block it crosses is rows of bits.
    const glm::ivec3 lo = glm::min(a, b), hi = glm::max(a, b);
    const glm::ivec3 first = originOf(keyOf(lo)), last = originOf(keyOf(hi));
    for (int oz = first.z; oz <= last.z; oz += BlockSize)
        for (int oy = first.y; oy <= last.y; oy += BlockSize)
            for (int ox = first.x; ox <= last.x; ox += BlockSize) {
                const glm::ivec3 o(ox, oy, oz);
                const glm::ivec3 l0 = glm::max(lo - o, glm::ivec3(0)), l1 = glm::min(hi - o, glm::ivec3(BlockSize - 1));
                const std::uint64_t row = ((std::uint64_t(1) << (l1.x - l0.x + 1)) - 1) << l0.x;
                std::uint64_t word = 0;
                for (int y = l0.y; y <= l1.y; ++y)
                    word |= row << (8 * y);
                Bits bits{};
                for (int z = l0.z; z <= l1.z; ++z)
                    bits[std::size_t(z)] = word;
                uniteBlock(o, bits);
            }
}

void VoxelMask::unite(const VoxelMask &other)
{
    for (const auto &[key, bits] : other.m_blocks) {
        Bits &mine = m_blocks.try_emplace(key, Bits{}).first->second;
        m_count -= std::uint64_t(popcount(mine));
        for (std::size_t w = 0; w < 8; ++w)
            mine[w] |= bits[w];
        m_count += std::uint64_t(popcount(mine));
    }
}

void VoxelMask::uniteBlock(const glm::ivec3 &origin, const Bits &bits)
{
    if (popcount(bits) == 0)
        return;
    Bits &mine = *block(keyOf(origin), true);
    m_count -= std::uint64_t(popcount(mine));
    for (std::size_t w = 0; w < 8; ++w)
        mine[w] |= bits[w];
    m_count += std::uint64_t(popcount(mine));
}

void VoxelMask::subtract(const VoxelMask &other)
{
    m_cache.bits = nullptr;
    for (const auto &[key, bits] : other.m_blocks) {
        const auto it = m_blocks.find(key);
        if (it == m_blocks.end())
            continue;
        m_count -= std::uint64_t(popcount(it->second));
        for (std::size_t w = 0; w < 8; ++w)
            it->second[w] &= ~bits[w];
        const int left = popcount(it->second);
        m_count += std::uint64_t(left);
        if (!left)
            m_blocks.erase(it);
    }
}

void VoxelMask::intersect(const VoxelMask &other)
{
    m_cache.bits = nullptr;
    for (auto it = m_blocks.begin(); it != m_blocks.end();) {
        const auto o = other.m_blocks.find(it->first);
        m_count -= std::uint64_t(popcount(it->second));
        if (o == other.m_blocks.end()) {
            it = m_blocks.erase(it);
            continue;
        }
        for (std::size_t w = 0; w < 8; ++w)
            it->second[w] &= o->second[w];
        const int left = popcount(it->second);
        m_count += std::uint64_t(left);
        it = left ? std::next(it) : m_blocks.erase(it);
    }
}

VoxelMask VoxelMask::inverted(const glm::ivec3 &dims) const
{
    VoxelMask all;
    all.insertBox(glm::ivec3(0), dims - 1);
    all.subtract(*this);
    return all;
}

VoxelMask VoxelMask::shifted(const glm::ivec3 &offset) const
{
    VoxelMask out;
    if (offset % BlockSize == glm::ivec3(0)) { // whole blocks: the masks move as they are
        for (const auto &[key, bits] : m_blocks)
            out.m_blocks.emplace(keyOf(originOf(key) + offset), bits);
        out.m_count = m_count;
        return out;
    }
    forEach([&](const glm::ivec3 &c) { out.insert(c + offset); });
    return out;
}

std::optional<std::pair<glm::ivec3, glm::ivec3>> VoxelMask::bounds() const
{
    if (empty())
        return std::nullopt;
    glm::ivec3 lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
    forEach([&](const glm::ivec3 &c) {
        lo = glm::min(lo, c);
        hi = glm::max(hi, c);
    });
    return std::make_pair(lo, hi);
}

std::vector<glm::ivec3> VoxelMask::cells() const
{
    std::vector<glm::ivec3> out;
    out.reserve(std::size_t(m_count));
    forEach([&](const glm::ivec3 &c) { out.push_back(c); });
    return out;
}

} // namespace voxsmith
