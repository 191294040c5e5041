#include "grid/voxelblock.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <tuple>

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

VoxelBlock::VoxelBlock(const VoxelBlock &other)
    : m_origin(other.m_origin), m_mask(other.m_mask), m_prefix(other.m_prefix), m_count(other.m_count), m_attrs(other.m_attrs),
      m_shared(other.m_shared ? std::make_unique<Shared>(*other.m_shared) : nullptr)
{
}

VoxelBlock &VoxelBlock::operator=(const VoxelBlock &other)
{
    if (this != &other) {
        VoxelBlock copy(other);
        *this = std::move(copy);
    }
    return *this;
}

const VoxelBlock::Mask &VoxelBlock::noMask()
{
    static const Mask none{};
    return none;
}

const VoxelAttributes &VoxelBlock::noValue()
{
    static const VoxelAttributes none{};
    return none;
}

void VoxelBlock::updatePrefix()
{
    std::uint16_t sum = 0, all = 0;
    for (std::size_t w = 0; w < m_mask.size(); ++w) {
        m_prefix[w] = sum;
        const std::uint64_t own = m_mask[w] & ~(m_shared ? m_shared->mask[w] : 0);
        sum = std::uint16_t(sum + std::popcount(own));
        all = std::uint16_t(all + std::popcount(m_mask[w]));
    }
    m_count = all;
}

void VoxelBlock::dropEmptyShared()
{
    if (m_shared && std::all_of(m_shared->mask.begin(), m_shared->mask.end(), [](std::uint64_t w) { return w == 0; }))
        m_shared.reset();
}

int VoxelBlock::sharedCount() const
{
    return m_shared ? countOf(m_shared->mask) : 0;
}

bool VoxelBlock::isTile() const
{
    return m_shared && m_count == Size && m_attrs.empty();
}

void VoxelBlock::fillTile(const VoxelAttributes &a)
{
    m_mask.fill(~std::uint64_t(0));
    m_attrs.clear();
    m_attrs.shrink_to_fit();
    m_shared = std::make_unique<Shared>();
    m_shared->mask.fill(~std::uint64_t(0));
    m_shared->value = a;
    updatePrefix();
}

int VoxelBlock::fillShared(const Mask &voxels, const VoxelAttributes &a)
{
    if (m_shared && !(m_shared->value == a))
        split();
    if (!m_shared) {
        m_shared = std::make_unique<Shared>();
        m_shared->value = a;
    }
    int added = 0;
    for (std::size_t w = 0; w < m_mask.size(); ++w) {
        const std::uint64_t fresh = voxels[w] & ~m_mask[w];
        m_mask[w] |= fresh;
        m_shared->mask[w] |= fresh;
        added += std::popcount(fresh);
    }
    dropEmptyShared();
    updatePrefix();
    return added;
}

void VoxelBlock::split()
{
    if (!m_shared)
        return;
    std::vector<VoxelAttributes> all;
    all.reserve(std::size_t(m_count));
    forEachOn([&](int, const VoxelAttributes &a) { all.push_back(a); });
    m_shared.reset();
    m_attrs = std::move(all);
    updatePrefix();
}

bool VoxelBlock::collapse()
{
    if (isTile())
        return true;
    if (m_count != Size)
        return false;
    const VoxelAttributes first = *find(0);
    bool same = true;
    forEachOn([&](int, const VoxelAttributes &a) { same = same && a == first; });
    if (!same)
        return false;
    fillTile(first);
    return true;
}

bool VoxelBlock::compact(int minimum)
{
    if (m_shared || m_count < minimum)
        return false;
    std::vector<VoxelAttributes> sorted = m_attrs;
    auto key = [](const VoxelAttributes &a) { return std::tuple(packRgba8(a.colour), a.normal, a.samples); };
    std::sort(sorted.begin(), sorted.end(), [&](const VoxelAttributes &x, const VoxelAttributes &y) { return key(x) < key(y); });
    VoxelAttributes best;
    int bestRun = 0;
    for (std::size_t i = 0; i < sorted.size();) {
        std::size_t j = i;
        while (j < sorted.size() && sorted[j] == sorted[i])
            ++j;
        if (int(j - i) > bestRun)
            bestRun = int(j - i), best = sorted[i];
        i = j;
    }
    if (bestRun < minimum)
        return false;
    if (bestRun == Size) {
        fillTile(best);
        return true;
    }
    auto shared = std::make_unique<Shared>();
    shared->value = best;
    std::vector<VoxelAttributes> own;
    own.reserve(m_attrs.size() - std::size_t(bestRun));
    std::size_t r = 0;
    for (int w = 0; w < Size / 64; ++w)
        for (std::uint64_t bits = m_mask[std::size_t(w)]; bits; bits &= bits - 1) {
            const VoxelAttributes &a = m_attrs[r++];
            if (a == best)
                shared->mask[std::size_t(w)] |= std::uint64_t(1) << std::countr_zero(bits);
            else
                own.push_back(a);
        }
    m_attrs = std::move(own);
    m_shared = std::move(shared);
    updatePrefix();
    return true;
}

bool VoxelBlock::set(int offset, const VoxelAttributes &a)
{
    const std::size_t w = std::size_t(offset >> 6);
    const std::uint64_t bit = std::uint64_t(1) << (offset & 63);
    if (isShared(offset)) {
        if (a == m_shared->value)
            return false;
        // Leaves the shared voxels: a voxel of its own.
        m_shared->mask[w] &= ~bit;
        dropEmptyShared();
        updatePrefix();
        m_attrs.insert(m_attrs.begin() + rank(offset), a);
        return false;
    }
    if (isOn(offset)) {
        m_attrs[std::size_t(rank(offset))] = a;
        return false;
    }
    if (m_shared && a == m_shared->value) {
        m_mask[w] |= bit;
        m_shared->mask[w] |= bit;
        ++m_count;
        return true;
    }
    const int r = rank(offset);
    m_mask[w] |= bit;
    m_attrs.insert(m_attrs.begin() + r, a);
    for (std::size_t k = w + 1; k < m_prefix.size(); ++k)
        ++m_prefix[k];
    ++m_count;
    return true;
}

bool VoxelBlock::clear(int offset)
{
    if (!isOn(offset))
        return false;
    const std::size_t w = std::size_t(offset >> 6);
    const std::uint64_t bit = std::uint64_t(1) << (offset & 63);
    if (isShared(offset)) {
        m_mask[w] &= ~bit;
        m_shared->mask[w] &= ~bit;
        dropEmptyShared();
        --m_count;
        return true;
    }
    const int r = rank(offset);
    m_mask[w] &= ~bit;
    m_attrs.erase(m_attrs.begin() + r);
    for (std::size_t k = w + 1; k < m_prefix.size(); ++k)
        --m_prefix[k];
    --m_count;
    return true;
}

void VoxelBlock::assign(const Mask &mask, const VoxelAttributes *dense)
{
    m_shared.reset();
    m_mask = mask;
    m_attrs.clear();
    m_attrs.reserve(std::size_t(countOf(mask)));
    for (int w = 0; w < Size / 64; ++w)
        for (std::uint64_t bits = mask[std::size_t(w)]; bits; bits &= bits - 1)
            m_attrs.push_back(dense[w * 64 + std::countr_zero(bits)]);
    updatePrefix();
}

void VoxelBlock::assignPacked(const Mask &mask, std::vector<VoxelAttributes> packed)
{
    m_shared.reset();
    m_mask = mask;
    m_attrs = std::move(packed);
    m_attrs.resize(std::size_t(countOf(mask))); // a caller's mismatch must not leave the block inconsistent
    updatePrefix();
}

} // namespace voxsmith
