// The exact CPU reference voxelizer: ground truth for every GPU mode.
#pragma once

#include "error.h"
#include "interrupter.h"
#include "mesh/trianglemesh.h"
#include "grid/voxelgrid.h"
#include "voxelize/voxelizeoptions.h"
#include "voxelize/voxelizer.h"

namespace voxsmith {

/// @brief Surface voxelization on the CPU, exact in double precision, parallel with TBB.
///
/// Conservative mode sets a voxel if and only if the closed triangle intersects the closed
/// voxel box (the separating-axis test of Akenine-Moller, set up once per triangle in
/// Schwarz and Seidel's form; see TriangleBoxTester). Thin mode sets the voxels whose three
/// axis-parallel centre segments the closed triangle crosses: a closed mesh's shell then
/// separates inside from outside under 6-connectivity.
///
/// Colour: the mean surface colour (material x vertex colour x bilinear texture) of the parts
/// of triangles inside the voxel, area-weighted, from at least 4 x 4 samples per voxel-sized
/// patch. A voxel touched only by a uniformly coloured surface gets exactly that colour (up
/// to 8-bit sRGB storage). Normals: the area-weighted mean face normal.
class CpuVoxelizer
{
public:
    /// @brief Voxelizes @p mesh. Fails with Error::Cancelled when @p interrupter asks, with
    /// Error::Limit when memory runs out, with Error::Unsupported for modes it lacks.
    static Result<VoxelGrid> voxelize(const TriangleMesh &mesh, const VoxelizeOptions &options,
                                      Interrupter &interrupter, VoxelizeStats *stats = nullptr);
    static Result<VoxelGrid> voxelize(const TriangleMesh &mesh, const VoxelizeOptions &options)
    {
        NullInterrupter none;
        return voxelize(mesh, options, none);
    }

    /// @brief The surface pass Voxelizer::frame() runs: the blocks of @p job's surface.
    static Result<SurfaceVoxels> surface(const SurfaceJob &job);
};

} // namespace voxsmith
