#include "voxelizer.h"

#include "cpuvoxelizer.h"

namespace voxsmith {

Result<VoxelGrid> Voxelizer::run(const TriangleMesh &mesh, const VoxelizeOptions &options,
                                 Interrupter &interrupter, VoxelizeStats *stats, QStringList *notes)
{
    (void)notes;
    if (options.backend == Backend::Gpu)
        return makeError(Error::Kind::Unsupported, QStringLiteral("the GPU backend is not available in this build"));
    Result<VoxelGrid> grid = CpuVoxelizer::voxelize(mesh, options, interrupter, stats);
    if (grid) {
        grid->metadata()[QStringLiteral("resolution")] = QString::number(options.resolution);
        grid->metadata()[QStringLiteral("source")] = mesh.sourcePath();
    }
    return grid;
}

} // namespace voxsmith
