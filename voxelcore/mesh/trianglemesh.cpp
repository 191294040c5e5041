#include "mesh/trianglemesh.h"

#include <glm/common.hpp>

#include <algorithm>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <cmath>
#include <cstring>

namespace voxsmith {

void Bounds::extend(const glm::dvec3 &p)
{
    min = glm::min(min, p);
    max = glm::max(max, p);
}

Texture::Texture(int width, int height, std::vector<std::uint32_t> texels, QString source)
    : m_source(std::move(source))
{
    if (width <= 0 || height <= 0 || texels.size() != std::size_t(width) * std::size_t(height))
        return;
    m_width = width;
    m_height = height;
    m_texels = std::move(texels);
}

glm::vec4 Texture::sampleLinear(glm::vec2 uv) const
{
    if (isNull())
        return glm::vec4(1.0f);
    const auto &lut = srgb8ToLinearTable();
    // Texel centres sit at half-integers; v = 0 is the bottom row of the image. The texture
    // repeats, so only the fraction of uv counts: taking it first keeps a coordinate such as
    // 1e30 from overflowing the integer texel index (infinity and NaN become NaN here).
    const float u = uv.x - std::floor(uv.x), v = uv.y - std::floor(uv.y);
    const float x = u * float(m_width) - 0.5f;
    const float y = (1.0f - v) * float(m_height) - 0.5f;
    if (!std::isfinite(x) || !std::isfinite(y))
        return glm::vec4(1.0f);
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    auto wrap = [](long long i, int n) { long long m = i % n; return int(m < 0 ? m + n : m); };
    const int x0 = wrap((long long)fx, m_width), x1 = wrap((long long)fx + 1, m_width);
    const int y0 = wrap((long long)fy, m_height), y1 = wrap((long long)fy + 1, m_height);
    auto texel = [&](int tx_, int ty_) {
        const std::uint32_t v = m_texels[std::size_t(ty_) * std::size_t(m_width) + std::size_t(tx_)];
        const auto *b = reinterpret_cast<const std::uint8_t *>(&v);
        return glm::vec4(lut[b[0]], lut[b[1]], lut[b[2]], float(b[3]) / 255.0f);
    };
    const glm::vec4 top = glm::mix(texel(x0, y0), texel(x1, y0), tx);
    const glm::vec4 bottom = glm::mix(texel(x0, y1), texel(x1, y1), tx);
    return glm::mix(top, bottom, ty);
}

const Material &TriangleMesh::materialOf(std::size_t t) const
{
    static const Material white;
    if (m_materials.empty())
        return white;
    const std::uint32_t m = m_triMaterials.empty() ? 0u : m_triMaterials[t];
    return m < m_materials.size() ? m_materials[m] : white;
}

Bounds TriangleMesh::bounds() const
{
    // Over the vertices triangles use (unreferenced ones do not count), in float: min and max
    // are exact, so the result is the same as in double. Parallel: big scans have millions.
    struct Range { glm::vec3 lo{std::numeric_limits<float>::infinity()}, hi{-std::numeric_limits<float>::infinity()}; };
    const Range r = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, m_indices.size(), 1 << 16), Range{},
        [&](const tbb::blocked_range<std::size_t> &range, Range acc) {
            for (std::size_t k = range.begin(); k != range.end(); ++k) {
                const glm::vec3 &p = m_positions[m_indices[k]];
                acc.lo = glm::min(acc.lo, p);
                acc.hi = glm::max(acc.hi, p);
            }
            return acc;
        },
        [](Range a, const Range &b) {
            a.lo = glm::min(a.lo, b.lo);
            a.hi = glm::max(a.hi, b.hi);
            return a;
        });
    Bounds b;
    if (!m_indices.empty()) {
        b.min = glm::dvec3(r.lo);
        b.max = glm::dvec3(r.hi);
    }
    return b;
}

bool TriangleMesh::hasUniformColour(glm::vec4 *colour) const
{
    if (triangleCount() == 0)
        return false;
    const std::uint32_t first = m_triMaterials.empty() ? 0u : m_triMaterials[0];
    for (std::uint32_t m : m_triMaterials)
        if (m != first)
            return false;
    const Material &mat = materialOf(0);
    if (mat.texture >= 0 && !m_uvs.empty() && !m_textures[std::size_t(mat.texture)].isNull())
        return false;
    glm::vec4 c = mat.baseColour;
    if (!m_colours.empty()) {
        const glm::vec4 v0 = m_colours[m_indices[0]];
        for (std::uint32_t i : m_indices)
            if (m_colours[i] != v0)
                return false;
        c *= v0;
    }
    if (colour)
        *colour = c;
    return true;
}

glm::vec4 TriangleMesh::colourAt(std::size_t t, float b1, float b2) const
{
    const Material &mat = materialOf(t);
    glm::vec4 c = mat.baseColour;
    const std::uint32_t i0 = m_indices[3 * t], i1 = m_indices[3 * t + 1], i2 = m_indices[3 * t + 2];
    const float b0 = 1.0f - b1 - b2;
    if (!m_colours.empty())
        c *= m_colours[i0] * b0 + m_colours[i1] * b1 + m_colours[i2] * b2;
    if (mat.texture >= 0 && !m_uvs.empty()) {
        const Texture &tex = m_textures[std::size_t(mat.texture)];
        if (!tex.isNull())
            c *= tex.sampleLinear(m_uvs[i0] * b0 + m_uvs[i1] * b1 + m_uvs[i2] * b2);
    }
    return c;
}

void TriangleMesh::dropNonFiniteTriangles()
{
    auto finite = [](const glm::vec3 &p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); };
    std::vector<char> bad(m_positions.size());
    bool any = false;
    for (std::size_t i = 0; i < m_positions.size(); ++i)
        if (!finite(m_positions[i]))
            bad[i] = 1, any = true;
    if (!any)
        return;
    std::size_t out = 0;
    const std::size_t n = triangleCount();
    for (std::size_t t = 0; t < n; ++t) {
        const std::uint32_t *tri = &m_indices[3 * t];
        if (bad[tri[0]] || bad[tri[1]] || bad[tri[2]]) {
            ++m_report.droppedNonFinite;
            continue;
        }
        if (out != t) {
            std::copy(tri, tri + 3, &m_indices[3 * out]);
            if (!m_triMaterials.empty())
                m_triMaterials[out] = m_triMaterials[t];
        }
        ++out;
    }
    m_indices.resize(3 * out);
    if (!m_triMaterials.empty())
        m_triMaterials.resize(out);
}

std::size_t TriangleMesh::memoryUsage() const
{
    std::size_t bytes = m_positions.capacity() * sizeof(glm::vec3) + m_normals.capacity() * sizeof(glm::vec3)
        + m_uvs.capacity() * sizeof(glm::vec2) + m_colours.capacity() * sizeof(glm::vec4)
        + m_indices.capacity() * 4 + m_triMaterials.capacity() * 4;
    for (const Texture &t : m_textures)
        bytes += t.texels().capacity() * 4;
    return bytes;
}

} // namespace voxsmith
