// The voxels as a mesh of cubes' faces (.obj, .ply, .glb) and as points (.ply).
#pragma once

#include "formats/voxelformat.h"

namespace voxsmith {

/// @brief Wavefront .obj (+ .mtl and a palette .png beside it): one closed surface of the
/// voxels' exposed faces, merged per colour (greedy meshing), in mesh units and place.
/// Colours are vertex colours ("v x y z r g b", which Blender and MeshLab read) and texture
/// coordinates into the palette image.
class ObjVoxelFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("Wavefront OBJ mesh"); }
    QString shortName() const override { return QStringLiteral("obj"); }
    QStringList extensions() const override { return {QStringLiteral("obj")}; }
    int capabilities() const override { return Write; }
    QString description() const override;
    QList<FormatOption> formatOptions() const override;
    using VoxelFormat::write;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

/// @brief Stanford .ply, binary: the same closed surface with vertex colours, or ("ply"
/// option "points") a point cloud of voxel centres with colours and normals.
class PlyVoxelFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("Stanford PLY"); }
    QString shortName() const override { return QStringLiteral("ply"); }
    QStringList extensions() const override { return {QStringLiteral("ply")}; }
    int capabilities() const override { return Write; }
    QString description() const override;
    QList<FormatOption> formatOptions() const override;
    using VoxelFormat::write;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

/// @brief Binary glTF 2.0 (.glb): the same closed surface, coloured by an embedded palette
/// texture (nearest filtering). glTF multiplies vertex colours into the texture, so the
/// file carries the texture alone. glTF is Y up by definition, so that is the default.
class GlbVoxelFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("glTF binary"); }
    QString shortName() const override { return QStringLiteral("glb"); }
    QStringList extensions() const override { return {QStringLiteral("glb")}; }
    int capabilities() const override { return Write; }
    QString description() const override;
    QList<FormatOption> formatOptions() const override;
    int defaultUpAxis(int) const override { return 1; }
    using VoxelFormat::write;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

/// @brief A PNG file of @p width x @p height RGBA texels (packed Rgba8, rows top to bottom).
std::string encodePng(int width, int height, const std::vector<std::uint32_t> &texels);

} // namespace voxsmith
