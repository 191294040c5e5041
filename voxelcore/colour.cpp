#include "colour.h"

#include <algorithm>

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

namespace {
std::uint8_t encodeChannel(float linear)
{
    // Round in the encoded domain: decode(code) then encode gives the same code back.
    const float s = linearToSrgb(std::clamp(linear, 0.0f, 1.0f));
    int code = int(std::lround(s * 255.0f));
    code = std::clamp(code, 0, 255);
    return std::uint8_t(code);
}
} // namespace

Rgba8 encodeRgba8(const glm::vec4 &linear)
{
    return Rgba8{encodeChannel(linear.r), encodeChannel(linear.g), encodeChannel(linear.b),
                 std::uint8_t(std::lround(std::clamp(linear.a, 0.0f, 1.0f) * 255.0f))};
}

glm::vec4 decodeRgba8(Rgba8 c)
{
    const auto &t = srgb8ToLinearTable();
    return {t[c.r], t[c.g], t[c.b], float(c.a) / 255.0f};
}

} // namespace voxsmith
