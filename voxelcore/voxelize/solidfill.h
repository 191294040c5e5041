// Solid voxelization: fills the inside of a surface grid, once, for both backends.
#pragma once

#include "error.h"
#include "grid/voxelgrid.h"
#include "grid/voxelmask.h"
#include "interrupter.h"
#include "mesh/trianglemesh.h"
#include "voxelize/insidetest.h"
#include "voxelize/voxelizeoptions.h"

namespace voxsmith {

/// @brief What the fill did, for --stats, the GUI's note and the tests.
struct FillReport
{
    InsideMethod method = InsideMethod::Auto; ///< the test that ran (never Auto)
    bool perTile = false;        ///< the winding number was taken per tile where the outside leaks in
    QString reason;              ///< why, in the user's words ("the mesh has 212 open edges")
    MeshTopology topology;
    std::uint64_t regions = 0;   ///< connected empty regions
    std::uint64_t evaluations = 0; ///< inside tests evaluated (winding numbers or ray votes)
    std::uint64_t interiorVoxels = 0;
    std::uint64_t tiles = 0;     ///< 8^3 blocks stored as one value
    double seconds = 0;
    /// @brief One line: "winding number per region (closed, consistently oriented mesh)".
    QString summary() const;
};

/// @brief The cells whose centres are inside a mesh, and how that was told.
struct InsideCells
{
    VoxelMask cells;
    FillReport report;
};

/// @brief Turns a conservative surface grid into a solid one.
///
/// Inside means: for a closed, consistently oriented mesh, exactly the voxels whose centres
/// have a winding number above 1/2 (so overlapping parts are filled and an enclosed cavity
/// stays empty), plus the surface. How (see docs/INTERNALS.md, "Solid fill"):
///
/// 1. Empty space splits into regions, 6-connected runs of empty voxels: an 8^3 block with
///    no surface voxel is one node (no triangle touches its box), the empty voxels of a
///    surface block are labelled locally, and a union-find joins neighbours and the space
///    outside the grid. A conservative shell touches every voxel a triangle touches, so the
///    segment between two neighbouring empty voxel centres crosses no triangle: within a
///    region the winding number is constant for a closed mesh, and so is every ray's parity.
/// 2. Each region is classified once: by its winding number, by a vote of three rays, or
///    (flood) by whether it reaches outside the grid. Where a mesh has holes the outside
///    leaks in and the winding number varies smoothly across the hole, so the region that
///    reaches outside is classified per 8^3 block instead (per 64^3 cell where nine samples
///    agree), a surface block's part of it by two of its voxels, and voxel by voxel where
///    the winding number is near 1/2 (next to the hole).
/// 3. Inside blocks with no surface become tiles (VoxelBlock::isTile()); a surface block's
///    inside voxels share the fill value: memory and files follow the surface, not the volume.
class SolidFill
{
public:
    /// @brief Fills @p grid, the conservative surface of @p mesh (in the grid's space).
    /// Interior voxels get @p colour (none: the surface voxels' mean colour), no normal and
    /// no samples. Errors: Cancelled (the grid is then unchanged), Limit (memory).
    static Result<FillReport> fill(VoxelGrid &grid, const TriangleMesh &mesh, InsideMethod method,
                                   std::optional<Rgba8> colour, Interrupter &interrupter);
    /// @brief The cells of @p surface's grid whose centres are inside @p mesh by the test
    /// fill() uses: fill()'s interior, and each surface voxel's own centre by the winding
    /// number (ray parity where fill() takes parity). What signs a level set
    /// (VdbFormat's `levelset`). @p surface is filled on the way (it becomes the solid).
    static Result<InsideCells> insideCells(VoxelGrid &surface, const TriangleMesh &mesh, InsideMethod method,
                                           Interrupter &interrupter);
};

} // namespace voxsmith
