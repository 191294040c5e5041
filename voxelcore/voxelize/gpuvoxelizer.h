// The GPU voxelizer: Crassin & Green's rasterizer pipeline with exact conservative voxels.
#pragma once

#include "error.h"
#include "gl/glcapabilities.h"
#include "interrupter.h"
#include "mesh/trianglemesh.h"
#include "grid/voxelgrid.h"
#include "voxelize/voxelizeoptions.h"
#include "voxelize/voxelizer.h"

#include <memory>

namespace voxsmith {

/// @brief Voxelizes with OpenGL 4.5 in the context current on the calling thread (headless
/// EGL for the CLI and tests, the view's context in the GUI).
///
/// A geometry shader projects each triangle along its dominant axis; conservative raster
/// (GL_NV_conservative_raster or GL_INTEL_conservative_rasterization in hardware, edge
/// shifting in software) makes sure every voxel column the triangle touches gets a fragment;
/// the fragment shader tests each voxel of the column with the separating-axis test and
/// accumulates colours from 4 x 4 sub-samples with atomics. The grid is processed in dense
/// bricks sized to the GL limits, each compacted on the GPU into one record per occupied
/// voxel, so GPU memory stays bounded at any resolution and host memory follows the surface.
///
/// Conservative mode gives the CPU reference's voxels, except for ties (voxels a triangle
/// touches within about 1e-4 voxel), which are set: the surface never gets a hole. Colours
/// match the CPU reference to within 0.04 (linear RGB, per channel) on nearly every voxel;
/// both estimate the same area-weighted mean from different samples.
class GpuVoxelizer
{
public:
    GpuVoxelizer();
    /// @brief Frees GL objects; the context they were made in must be current.
    ~GpuVoxelizer();
    GpuVoxelizer(const GpuVoxelizer &) = delete;
    GpuVoxelizer &operator=(const GpuVoxelizer &) = delete;

    /// @brief Voxelizes @p mesh. Errors: Unsupported (GL too old, hardware raster missing,
    /// solid fill), Limit (the GPU cannot hold what is needed), Cancelled, Internal.
    Result<VoxelGrid> voxelize(const TriangleMesh &mesh, const VoxelizeOptions &options,
                               Interrupter &interrupter, VoxelizeStats *stats = nullptr);
    Result<VoxelGrid> voxelize(const TriangleMesh &mesh, const VoxelizeOptions &options)
    {
        NullInterrupter none;
        return voxelize(mesh, options, none);
    }

    /// @brief The surface pass Voxelizer::frame() runs, in the current context.
    Result<SurfaceVoxels> surface(const SurfaceJob &job);

    /// @brief Forces the brick edge (a multiple of 8; 0 = choose from the limits). Tests use
    /// it to compare the tiled path with the single-brick (dense) path.
    void setBrickSize(int voxels) { m_forcedBrick = voxels; }
    /// @brief The brick edge the last voxelize() used.
    int lastBrickSize() const { return m_lastBrick; }

    /// @brief The capabilities of the current context (queried once).
    const GLCapabilities &capabilities();
    /// @brief The raster mode @p requested resolves to here, or an error saying why not.
    Result<RasterMode> resolveRaster(RasterMode requested);

    /// @brief Frees every GL object now (for a widget's aboutToBeDestroyed).
    void releaseGL();

private:
    struct Impl;
    struct Pass;
    std::unique_ptr<Impl> d;
    int m_forcedBrick = 0;
    int m_lastBrick = 0;
};

} // namespace voxsmith
