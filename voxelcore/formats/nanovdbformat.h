// NanoVDB .nvdb files, for GPU renderers.
#pragma once

#include "formats/voxelformat.h"

namespace voxsmith {

/// @brief Writes NanoVDB files (.nvdb) with NanoVDB's own GridBuilder (header-only, no
/// OpenVDB needed): a "density" float fog volume (1 in every voxel) and, with colours, a
/// "Cd" Vec3f grid of linear RGB, both with the .vdb export's transform (index (i, j, k)
/// is the centre of voxel (i, j, k), in mesh units), uncompressed.
class NanoVdbFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("NanoVDB"); }
    QString shortName() const override { return QStringLiteral("nvdb"); }
    QStringList extensions() const override { return {QStringLiteral("nvdb")}; }
    int capabilities() const override { return Write; }
    QString description() const override;
    using VoxelFormat::write;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;
};

} // namespace voxsmith
