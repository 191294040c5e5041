// OpenVDB files: the one translation unit of voxelcore that includes OpenVDB headers.
#pragma once

#include "voxelformat.h"

namespace voxsmith {

/// @brief Reads and writes .vdb files.
///
/// Written grids: "density" (FloatGrid fog volume, 1 in occupied voxels, background 0),
/// "Cd" (Vec3SGrid, linear RGB in [0, 1]) when the grid has colour, "normal" (Vec3SGrid)
/// when it has normals. The transform maps index (i, j, k) to the voxel's centre in mesh
/// units. File metadata carries the source file, resolution, backend, raster mode, voxel
/// mode and the Voxsmith version. Reading accepts any file with a scalar "density" grid (or
/// the first float grid) and a uniform linear transform.
class VdbFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("OpenVDB"); }
    QString shortName() const override { return QStringLiteral("vdb"); }
    QStringList extensions() const override { return {QStringLiteral("vdb")}; }
    int capabilities() const override { return Read | Write; }

    using VoxelFormat::read;
    using VoxelFormat::write;
    std::unique_ptr<VoxelGrid> read(const QString &path, Interrupter &interrupter) override;
    bool write(const VoxelGrid &grid, const QString &path, Interrupter &interrupter) override;

    /// @brief The most voxels read() accepts from one file, so a hostile file cannot make it
    /// allocate without bound.
    static constexpr std::uint64_t MaxReadVoxels = 1ull << 31;
};

} // namespace voxsmith
