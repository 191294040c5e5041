#include "grid/voxelblock.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace voxsmith {

std::uint32_t encodeNormal(const glm::vec3 &n)
{
    const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
    if (!(l1 > 0.0f) || !std::isfinite(l1))
        return VoxelAttributes::NoNormal;
    float u = n.x / l1, v = n.y / l1;
    if (n.z < 0.0f) {
        const float pu = (1.0f - std::abs(v)) * (u >= 0.0f ? 1.0f : -1.0f);
        const float pv = (1.0f - std::abs(u)) * (v >= 0.0f ? 1.0f : -1.0f);
        u = pu, v = pv;
    }
    auto q = [](float x) { return std::uint32_t(std::uint16_t(std::int16_t(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f)))); };
    return q(u) | (q(v) << 16);
}

glm::vec3 decodeNormal(std::uint32_t code)
{
    if (code == VoxelAttributes::NoNormal)
        return glm::vec3(0.0f);
    const float u = float(std::int16_t(code & 0xffffu)) / 32767.0f;
    const float v = float(std::int16_t(code >> 16)) / 32767.0f;
    glm::vec3 n(u, v, 1.0f - std::abs(u) - std::abs(v));
    if (n.z < 0.0f) {
        const float x = (1.0f - std::abs(n.y)) * (n.x >= 0.0f ? 1.0f : -1.0f);
        const float y = (1.0f - std::abs(n.x)) * (n.y >= 0.0f ? 1.0f : -1.0f);
        n.x = x, n.y = y;
    }
    return glm::normalize(n);
}

void VoxelBlock::updatePrefix()
{
    std::uint16_t sum = 0;
    for (std::size_t w = 0; w < m_mask.size(); ++w) {
        m_prefix[w] = sum;
        sum = std::uint16_t(sum + std::popcount(m_mask[w]));
    }
}

void VoxelBlock::fillTile(const VoxelAttributes &a)
{
    m_mask.fill(~std::uint64_t(0));
    m_attrs.assign(1, a);
    m_attrs.shrink_to_fit();
    m_tile = true;
    updatePrefix();
}

void VoxelBlock::split()
{
    if (!m_tile)
        return;
    m_tile = false;
    m_attrs.assign(Size, m_attrs.front());
}

bool VoxelBlock::collapse()
{
    if (m_tile)
        return true;
    if (m_attrs.size() != std::size_t(Size) || std::any_of(m_attrs.begin(), m_attrs.end(), [&](const VoxelAttributes &a) { return !(a == m_attrs.front()); }))
        return false;
    fillTile(m_attrs.front());
    return true;
}

bool VoxelBlock::set(int offset, const VoxelAttributes &a)
{
    if (m_tile) {
        if (a == m_attrs.front())
            return false;
        split();
    }
    const int r = rank(offset);
    if (isOn(offset)) {
        m_attrs[std::size_t(r)] = a;
        return false;
    }
    m_mask[std::size_t(offset >> 6)] |= std::uint64_t(1) << (offset & 63);
    m_attrs.insert(m_attrs.begin() + r, a);
    for (std::size_t w = std::size_t(offset >> 6) + 1; w < m_prefix.size(); ++w)
        ++m_prefix[w];
    return true;
}

bool VoxelBlock::clear(int offset)
{
    if (!isOn(offset))
        return false;
    split();
    const int r = rank(offset);
    m_mask[std::size_t(offset >> 6)] &= ~(std::uint64_t(1) << (offset & 63));
    m_attrs.erase(m_attrs.begin() + r);
    for (std::size_t w = std::size_t(offset >> 6) + 1; w < m_prefix.size(); ++w)
        --m_prefix[w];
    return true;
}

void VoxelBlock::assign(const Mask &mask, const VoxelAttributes *dense)
{
    m_tile = false;
    m_mask = mask;
    m_attrs.clear();
    int n = 0;
    for (std::uint64_t w : mask)
        n += std::popcount(w);
    m_attrs.reserve(std::size_t(n));
    for (int w = 0; w < Size / 64; ++w)
        for (std::uint64_t bits = mask[std::size_t(w)]; bits; bits &= bits - 1)
            m_attrs.push_back(dense[w * 64 + std::countr_zero(bits)]);
    updatePrefix();
}

void VoxelBlock::assignPacked(const Mask &mask, std::vector<VoxelAttributes> packed)
{
    m_tile = false;
    m_mask = mask;
    m_attrs = std::move(packed);
    std::size_t n = 0;
    for (std::uint64_t w : mask)
        n += std::size_t(std::popcount(w));
    m_attrs.resize(n); // a caller's mismatch must not leave the block inconsistent
    updatePrefix();
}

} // namespace voxsmith
