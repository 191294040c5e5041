// The mesh model every voxelizer reads: plain arrays, no assimp types.
#pragma once

#include "grid/colour.h"

#include <QString>
#include <QStringList>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include <cstdint>
#include <vector>

namespace voxsmith {

/// @brief Axis-aligned bounding box in mesh units.
struct Bounds
{
    glm::dvec3 min{1e300};
    glm::dvec3 max{-1e300};
    bool isEmpty() const { return min.x > max.x || min.y > max.y || min.z > max.z; }
    void extend(const glm::dvec3 &p);
    glm::dvec3 extent() const { return isEmpty() ? glm::dvec3(0) : max - min; }
};

/// @brief A diffuse texture decoded once into memory, sampled bilinearly with wrap-around.
class Texture
{
public:
    Texture() = default;
    /// @brief From RGBA8888 texels, rows top to bottom (sRGB-encoded RGB); the import module
    /// (importmodule.h) decodes image files into this.
    Texture(int width, int height, std::vector<std::uint32_t> texels, QString source);

    bool isNull() const { return m_width == 0; }
    int width() const { return m_width; }
    int height() const { return m_height; }
    const QString &source() const { return m_source; }
    /// @brief The texels, RGBA8888 rows top to bottom (sRGB-encoded RGB).
    const std::vector<std::uint32_t> &texels() const { return m_texels; }

    /// @brief Bilinear sample at texture coordinate uv (OpenGL convention: v = 0 is the bottom
    /// row, coordinates wrap). Returns linear RGBA.
    glm::vec4 sampleLinear(glm::vec2 uv) const;

private:
    int m_width = 0;
    int m_height = 0;
    std::vector<std::uint32_t> m_texels;
    QString m_source;
};

/// @brief A material reduced to what voxel colour needs.
struct Material
{
    QString name;
    glm::vec4 baseColour{1.0f}; ///< linear RGBA
    int texture = -1;           ///< index into TriangleMesh::textures(), or -1
    int uvChannel = 0;          ///< which UV set the texture uses (only set 0 is imported)
};

/// @brief Counts and warnings gathered while a mesh was imported.
struct ImportReport
{
    std::uint64_t droppedPoints = 0;   ///< point primitives, not voxelized
    std::uint64_t droppedLines = 0;    ///< line primitives, not voxelized
    std::uint64_t droppedNonFinite = 0;///< triangles dropped for NaN or infinite coordinates
    std::uint64_t degenerate = 0;      ///< zero-area triangles, kept
    QStringList warnings;              ///< user-facing warnings (missing textures...)
};

/// @brief An indexed triangle mesh with optional per-vertex attributes and per-triangle
/// materials. All arrays indexed by vertex have either positions().size() entries or none.
class TriangleMesh
{
public:
    std::size_t triangleCount() const { return m_indices.size() / 3; }
    std::size_t vertexCount() const { return m_positions.size(); }

    std::vector<glm::vec3> &positions() { return m_positions; }
    const std::vector<glm::vec3> &positions() const { return m_positions; }
    std::vector<glm::vec3> &normals() { return m_normals; }
    const std::vector<glm::vec3> &normals() const { return m_normals; }
    std::vector<glm::vec2> &uvs() { return m_uvs; }
    const std::vector<glm::vec2> &uvs() const { return m_uvs; }
    /// @brief Per-vertex linear RGBA colours, empty when the mesh has none.
    std::vector<glm::vec4> &colours() { return m_colours; }
    const std::vector<glm::vec4> &colours() const { return m_colours; }
    /// @brief Three vertex indices per triangle.
    std::vector<std::uint32_t> &indices() { return m_indices; }
    const std::vector<std::uint32_t> &indices() const { return m_indices; }
    /// @brief Material index per triangle; empty means every triangle uses material 0.
    std::vector<std::uint32_t> &triangleMaterials() { return m_triMaterials; }
    const std::vector<std::uint32_t> &triangleMaterials() const { return m_triMaterials; }
    std::vector<Material> &materials() { return m_materials; }
    const std::vector<Material> &materials() const { return m_materials; }
    std::vector<Texture> &textures() { return m_textures; }
    const std::vector<Texture> &textures() const { return m_textures; }

    ImportReport &report() { return m_report; }
    const ImportReport &report() const { return m_report; }
    QString &sourcePath() { return m_source; }
    const QString &sourcePath() const { return m_source; }

    /// @brief Material of triangle t (a default white material when none is set).
    const Material &materialOf(std::size_t t) const;
    /// @brief Bounding box of the vertices that triangles use.
    Bounds bounds() const;
    /// @brief True when every triangle has the same colour everywhere: one material without
    /// texture and no varying vertex colour. Voxel colours then need no sampling.
    bool hasUniformColour(glm::vec4 *colour = nullptr) const;
    /// @brief Linear RGBA surface colour of triangle t at barycentric coordinates (b1, b2)
    /// (weights of its second and third vertex): material x vertex colour x texture.
    glm::vec4 colourAt(std::size_t t, float b1, float b2) const;
    /// @brief Removes triangles with non-finite coordinates, counting them in the report.
    void dropNonFiniteTriangles();
    /// @brief Memory held by the arrays, in bytes.
    std::size_t memoryUsage() const;

private:
    std::vector<glm::vec3> m_positions;
    std::vector<glm::vec3> m_normals;
    std::vector<glm::vec2> m_uvs;
    std::vector<glm::vec4> m_colours;
    std::vector<std::uint32_t> m_indices;
    std::vector<std::uint32_t> m_triMaterials;
    std::vector<Material> m_materials;
    std::vector<Texture> m_textures;
    ImportReport m_report;
    QString m_source;
};

} // namespace voxsmith
