#include "mesh/meshgen.h"

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <QSaveFile>

#include <glm/geometric.hpp>
#include <glm/gtc/constants.hpp>

#include <cmath>
#include <cstdio>

namespace voxsmith::meshgen {

namespace {
void addQuad(TriangleMesh &m, std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d)
{
    m.indices().insert(m.indices().end(), {a, b, c, a, c, d});
}

glm::vec4 hue(float h)
{
    const glm::vec3 k = glm::abs(glm::fract(glm::vec3(h) + glm::vec3(1.0f, 2.0f / 3.0f, 1.0f / 3.0f)) * 6.0f - 3.0f);
    const glm::vec3 rgb = glm::clamp(k - 1.0f, 0.0f, 1.0f);
    return glm::vec4(srgbToLinear(rgb.r), srgbToLinear(rgb.g), srgbToLinear(rgb.b), 1.0f);
}
} // namespace

TriangleMesh box(const glm::dvec3 &lo, const glm::dvec3 &hi)
{
    TriangleMesh m;
    for (int i = 0; i < 8; ++i)
        m.positions().emplace_back(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    addQuad(m, 0, 2, 3, 1); // z = lo
    addQuad(m, 4, 5, 7, 6); // z = hi
    addQuad(m, 0, 1, 5, 4); // y = lo
    addQuad(m, 2, 6, 7, 3); // y = hi
    addQuad(m, 0, 4, 6, 2); // x = lo
    addQuad(m, 1, 3, 7, 5); // x = hi
    return m;
}

TriangleMesh torus(double R, double r, int segments, int rings)
{
    TriangleMesh m;
    m.positions().reserve(std::size_t(segments) * std::size_t(rings));
    for (int i = 0; i < segments; ++i) {
        const double u = 2.0 * glm::pi<double>() * i / segments;
        for (int j = 0; j < rings; ++j) {
            const double v = 2.0 * glm::pi<double>() * j / rings;
            m.positions().emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
        }
    }
    m.indices().reserve(std::size_t(segments) * std::size_t(rings) * 6);
    for (int i = 0; i < segments; ++i)
        for (int j = 0; j < rings; ++j) {
            auto id = [&](int a, int b) { return std::uint32_t(((a % segments) * rings) + (b % rings)); };
            addQuad(m, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
        }
    return m;
}

TriangleMesh sphere(double radius, int slices, int stacks)
{
    TriangleMesh m;
    for (int i = 0; i <= stacks; ++i) {
        const double t = glm::pi<double>() * i / stacks;
        for (int j = 0; j < slices; ++j) {
            const double p = 2.0 * glm::pi<double>() * j / slices;
            m.positions().emplace_back(radius * std::sin(t) * std::cos(p), radius * std::sin(t) * std::sin(p), radius * std::cos(t));
        }
    }
    for (int i = 0; i < stacks; ++i)
        for (int j = 0; j < slices; ++j) {
            auto id = [&](int a, int b) { return std::uint32_t(a * slices + (b % slices)); };
            addQuad(m, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
        }
    return m;
}

void append(TriangleMesh &mesh, const TriangleMesh &other)
{
    // Existing triangles without a material list use material 0.
    if (mesh.materials().empty())
        mesh.materials().push_back(Material{});
    mesh.triangleMaterials().resize(mesh.triangleCount(), 0u);
    const std::size_t oldVertices = mesh.positions().size();
    const std::size_t newVertices = oldVertices + other.positions().size();
    // An attribute present on either side is filled with a neutral value on the other.
    if (!mesh.colours().empty() || !other.colours().empty()) {
        mesh.colours().resize(oldVertices, glm::vec4(1.0f));
        mesh.colours().insert(mesh.colours().end(), other.colours().begin(), other.colours().end());
        mesh.colours().resize(newVertices, glm::vec4(1.0f));
    }
    if (!mesh.uvs().empty() || !other.uvs().empty()) {
        mesh.uvs().resize(oldVertices, glm::vec2(0.0f));
        mesh.uvs().insert(mesh.uvs().end(), other.uvs().begin(), other.uvs().end());
        mesh.uvs().resize(newVertices, glm::vec2(0.0f));
    }
    mesh.positions().insert(mesh.positions().end(), other.positions().begin(), other.positions().end());
    for (std::uint32_t i : other.indices())
        mesh.indices().push_back(std::uint32_t(oldVertices) + i);
    const int textureBase = int(mesh.textures().size());
    mesh.textures().insert(mesh.textures().end(), other.textures().begin(), other.textures().end());
    const std::uint32_t materialBase = std::uint32_t(mesh.materials().size());
    for (Material mat : other.materials()) {
        if (mat.texture >= 0)
            mat.texture += textureBase;
        mesh.materials().push_back(std::move(mat));
    }
    if (other.materials().empty())
        mesh.materials().push_back(Material{});
    for (std::size_t t = 0; t < other.triangleCount(); ++t)
        mesh.triangleMaterials().push_back(materialBase + (other.triangleMaterials().empty() ? 0u : other.triangleMaterials()[t]));
}

TriangleMesh sample()
{
    // A (2,3) torus knot: a tube swept along the knot curve, coloured by position along it.
    TriangleMesh knot;
    const int segments = 360, sides = 24;
    const double tube = 0.32;
    auto curve = [](double t) {
        const double r = 2.0 + std::cos(3.0 * t);
        return glm::dvec3(r * std::cos(2.0 * t), r * std::sin(2.0 * t), std::sin(3.0 * t));
    };
    for (int i = 0; i < segments; ++i) {
        const double t = 2.0 * glm::pi<double>() * i / segments;
        const glm::dvec3 p = curve(t);
        const glm::dvec3 tangent = glm::normalize(curve(t + 1e-4) - curve(t - 1e-4));
        const glm::dvec3 nrm = glm::normalize(glm::cross(tangent, glm::dvec3(0, 0, 1)));
        const glm::dvec3 bin = glm::cross(tangent, nrm);
        const glm::vec4 c = hue(float(i) / segments);
        for (int j = 0; j < sides; ++j) {
            const double a = 2.0 * glm::pi<double>() * j / sides;
            knot.positions().push_back(glm::vec3(p + tube * (std::cos(a) * nrm + std::sin(a) * bin)));
            knot.colours().push_back(c);
        }
    }
    for (int i = 0; i < segments; ++i)
        for (int j = 0; j < sides; ++j) {
            auto id = [&](int a, int b) { return std::uint32_t((a % segments) * sides + (b % sides)); };
            addQuad(knot, id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
        }
    knot.materials().push_back(Material{QStringLiteral("knot")});

    TriangleMesh plate = box({-3.4, -3.4, -1.9}, {3.4, 3.4, -1.6});
    Material slate{QStringLiteral("plate"), glm::vec4(srgbToLinear(0.25f), srgbToLinear(0.32f), srgbToLinear(0.42f), 1.0f)};
    plate.materials().push_back(slate);
    TriangleMesh mesh = std::move(knot);
    append(mesh, plate);
    mesh.sourcePath() = QStringLiteral("built-in sample");
    return mesh;
}

Result<void> writeObj(const TriangleMesh &mesh, const QString &path)
{
    QSaveFile f(path);
    if (!f.open(QIODevice::WriteOnly))
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: %2").arg(path, f.errorString()));
    QByteArray out;
    out.reserve(1 << 20);
    char line[128];
    auto flush = [&] { f.write(out); out.clear(); };
    for (const glm::vec3 &p : mesh.positions()) {
        out.append(line, std::snprintf(line, sizeof line, "v %.6f %.6f %.6f\n", p.x, p.y, p.z));
        if (out.size() > (1 << 20))
            flush();
    }
    const auto &idx = mesh.indices();
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        out.append(line, std::snprintf(line, sizeof line, "f %u %u %u\n", idx[3 * t] + 1, idx[3 * t + 1] + 1, idx[3 * t + 2] + 1));
        if (out.size() > (1 << 20))
            flush();
    }
    flush();
    if (!f.commit())
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: %2").arg(path, f.errorString()));
    return {};
}

} // namespace voxsmith::meshgen
