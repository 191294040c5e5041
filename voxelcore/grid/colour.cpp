#include "grid/colour.h"

#include <algorithm>
#include <bit>

namespace voxsmith {

const std::array<float, 256> &srgb8ToLinearTable()
{
    static const std::array<float, 256> table = [] {
        std::array<float, 256> t{};
        for (int i = 0; i < 256; ++i)
            t[i] = srgbToLinear(float(i) / 255.0f);
        return t;
    }();
    return table;
}

std::uint8_t encodeSrgb8Exact(float linear)
{
    // Round in the encoded domain: decode(code) then encode gives the same code back.
    const float s = linearToSrgb(std::clamp(linear, 0.0f, 1.0f));
    int code = int(std::lround(s * 255.0f));
    code = std::clamp(code, 0, 255);
    return std::uint8_t(code);
}

namespace {

/// @brief encodeSrgb8Exact() without pow(): the smallest linear value of every code, found
/// once by bisection over the float bits, and a bucket table giving a starting code that
/// is at most one or two below the answer.
class SrgbEncoder
{
public:
    static constexpr int Buckets = 4096;

    SrgbEncoder()
    {
        m_lowest[0] = 0.0f;
        for (int k = 1; k < 256; ++k) {
            std::uint32_t lo = std::bit_cast<std::uint32_t>(0.0f), hi = std::bit_cast<std::uint32_t>(1.0f);
            while (lo < hi) { // smallest float in [0, 1] whose code is >= k
                const std::uint32_t mid = lo + (hi - lo) / 2;
                if (encodeSrgb8Exact(std::bit_cast<float>(mid)) >= k)
                    hi = mid;
                else
                    lo = mid + 1;
            }
            m_lowest[std::size_t(k)] = std::bit_cast<float>(lo);
        }
        for (int b = 0; b <= Buckets; ++b) {
            // A little below the bucket's lower edge, so the start never overshoots.
            const float edge = std::max(0.0f, float(b) / float(Buckets) - 1e-6f);
            m_start[std::size_t(b)] = encodeSrgb8Exact(edge);
        }
    }

    std::uint8_t encode(float linear) const
    {
        if (!(linear > 0.0f)) // also NaN
            return 0;
        if (linear >= 1.0f)
            return 255;
        int code = m_start[std::size_t(linear * float(Buckets))];
        while (code < 255 && linear >= m_lowest[std::size_t(code + 1)])
            ++code;
        return std::uint8_t(code);
    }

private:
    std::array<float, 256> m_lowest;
    std::array<std::uint8_t, Buckets + 1> m_start;
};

const SrgbEncoder &srgbEncoder()
{
    static const SrgbEncoder encoder;
    return encoder;
}

} // namespace

std::uint8_t encodeSrgb8(float linear)
{
    return srgbEncoder().encode(linear);
}

Rgba8 encodeRgba8(const glm::vec4 &linear)
{
    const SrgbEncoder &e = srgbEncoder();
    return Rgba8{e.encode(linear.r), e.encode(linear.g), e.encode(linear.b),
                 std::uint8_t(std::lround(std::clamp(linear.a, 0.0f, 1.0f) * 255.0f))};
}

glm::vec4 decodeRgba8(Rgba8 c)
{
    const auto &t = srgb8ToLinearTable();
    return {t[c.r], t[c.g], t[c.b], float(c.a) / 255.0f};
}

} // namespace voxsmith
