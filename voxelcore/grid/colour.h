// Colour encoding: the grid stores 8-bit sRGB-encoded RGBA, all arithmetic happens in linear RGB.
#pragma once

#include <glm/vec4.hpp>

#include <array>
#include <cmath>
#include <cstdint>

namespace voxsmith {

/// @brief An 8-bit RGBA colour; RGB is sRGB-encoded, alpha is linear.
struct Rgba8
{
    std::uint8_t r = 255, g = 255, b = 255, a = 255;
    friend bool operator==(const Rgba8 &, const Rgba8 &) = default;
};

/// @brief The colour as one word, red in the low byte: how files store it exactly.
inline std::uint32_t packRgba8(Rgba8 c)
{
    return std::uint32_t(c.r) | std::uint32_t(c.g) << 8 | std::uint32_t(c.b) << 16 | std::uint32_t(c.a) << 24;
}
inline Rgba8 unpackRgba8(std::uint32_t w)
{
    return Rgba8{std::uint8_t(w), std::uint8_t(w >> 8), std::uint8_t(w >> 16), std::uint8_t(w >> 24)};
}

/// @brief sRGB transfer function, encoded [0,1] to linear [0,1].
inline float srgbToLinear(float c)
{
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

/// @brief Inverse sRGB transfer function, linear [0,1] to encoded [0,1].
inline float linearToSrgb(float c)
{
    return c <= 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

/// @brief Table from an 8-bit sRGB code to linear float, for fast texture decoding.
const std::array<float, 256> &srgb8ToLinearTable();

/// @brief Encodes one linear channel (clamped to [0,1]) to its 8-bit sRGB code, rounding to
/// nearest in the encoded domain, with pow(): the definition encodeSrgb8() must match.
std::uint8_t encodeSrgb8Exact(float linear);

/// @brief encodeSrgb8Exact() by table lookup, for every voxel (NaN encodes as 0).
std::uint8_t encodeSrgb8(float linear);

/// @brief Encodes a linear RGBA colour (clamped to [0,1]) to Rgba8, rounding to nearest.
Rgba8 encodeRgba8(const glm::vec4 &linear);

/// @brief Decodes an Rgba8 to linear RGBA.
glm::vec4 decodeRgba8(Rgba8 c);

} // namespace voxsmith
