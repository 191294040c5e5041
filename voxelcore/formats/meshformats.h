// The voxels as a mesh of cubes' faces (.obj, .ply, .glb) and as points (.ply).
#pragma once

#include "formats/voxelformat.h"

namespace voxsmith {

/// @brief What the voxel mesh formats share: written only, one extension named like the
/// format, the "faces" option (merged or each).
class VoxelMeshFormat : public VoxelFormat
{
public:
    VoxelMeshFormat(QString name, QString shortName, QString description)
        : m_name(std::move(name)), m_short(std::move(shortName)), m_description(std::move(description)) {}
    QString name() const override { return m_name; }
    QString shortName() const override { return m_short; }
    QStringList extensions() const override { return {m_short}; }
    int capabilities() const override { return Write; }
    QString description() const override { return m_description; }
    QList<FormatOption> formatOptions() const override;

private:
    QString m_name, m_short, m_description;
};

/// @brief Wavefront .obj (+ .mtl and a palette .png beside it): one closed surface of the
/// voxels' exposed faces, merged per colour (greedy meshing), in mesh units and place.
/// Colours are vertex colours ("v x y z r g b", which Blender and MeshLab read) and texture
/// coordinates into the palette image.
class ObjVoxelFormat final : public VoxelMeshFormat
{
public:
    ObjVoxelFormat();
    using VoxelFormat::write;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

/// @brief Stanford .ply, binary: the same closed surface with vertex colours, or ("ply"
/// option "points") a point cloud of voxel centres with colours and normals.
class PlyVoxelFormat final : public VoxelMeshFormat
{
public:
    PlyVoxelFormat();
    using VoxelFormat::write;
    QList<FormatOption> formatOptions() const override;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

/// @brief Binary glTF 2.0 (.glb): the same closed surface, coloured by an embedded palette
/// texture (nearest filtering). glTF multiplies vertex colours into the texture, so the
/// file carries the texture alone. glTF is Y up by definition, so that is the default.
class GlbVoxelFormat final : public VoxelMeshFormat
{
public:
    GlbVoxelFormat();
    using VoxelFormat::write;
    int defaultUpAxis(int) const override { return 1; }
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

/// @brief Binary STL, for 3D printing: the same closed surface as triangles without indices
/// or colours, Z up by default (what slicers assume). A slicer welds its corners by position,
/// so where voxels meet only along an edge or at a corner it sees an edge of four triangles:
/// the report counts those contacts, and the "contacts" option "bridge" fills each with a
/// voxel first (bridgeContacts()).
class StlVoxelFormat final : public VoxelMeshFormat
{
public:
    StlVoxelFormat();
    using VoxelFormat::write;
    int defaultUpAxis(int) const override { return 2; }
    QList<FormatOption> formatOptions() const override;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

/// @brief A PNG file of @p width x @p height RGBA texels (packed Rgba8, rows top to bottom).
std::string encodePng(int width, int height, const std::vector<std::uint32_t> &texels);

} // namespace voxsmith
