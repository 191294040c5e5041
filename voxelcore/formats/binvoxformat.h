// .binvox (Patrick Min's binvox; read by trimesh, ShapeNet's tools and most ML pipelines).
#pragma once

#include "formats/voxelformat.h"

namespace voxsmith {

/// @brief Reads and writes .binvox version 1: a cube grid of occupancy, run-length encoded,
/// y fastest, then z, then x, as the format defines; "translate" and "scale" put voxel
/// (i, j, k)'s centre at translate + (i + 0.5) / dim * scale, which is where it is in the
/// mesh. No colours (the format has none). The cube is the grid's longest side; the other
/// sides are padded with empty voxels.
class BinvoxFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("binvox"); }
    QString shortName() const override { return QStringLiteral("binvox"); }
    QStringList extensions() const override { return {QStringLiteral("binvox")}; }
    int capabilities() const override { return Read | Write; }
    QString description() const override;

    using VoxelFormat::read;
    using VoxelFormat::write;
    Result<VoxelGrid> read(const QString &path, Interrupter &interrupter) override;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

} // namespace voxsmith
