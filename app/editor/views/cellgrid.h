// What the 3D view shows of a grid too big to draw voxel by voxel: cells of 2^k voxels, kept
// up to date block by block as the grid is edited.
#pragma once

#include "grid/voxelgrid.h"
#include "interrupter.h"

#include <glm/vec3.hpp>

#include <optional>
#include <utility>

namespace voxsmith {

/// @brief A grid of cells of scale() voxels (a power of two): a cell is on where a voxel inside
/// it shows a face (a solid's inside stays out), coloured by the first such voxel, taking the
/// grid's blocks in (x, y, z) order and each block's voxels in offset order. An edit rebuilds
/// the cells' blocks over what it touched, and gives the same cells as building them again.
class CellGrid
{
public:
    /// @brief The cells of @p grid at @p scale voxels a cell, built on every core; reports to
    /// @p interrupter and stops early (cells left out) when it says so.
    CellGrid(const VoxelGrid &grid, int scale, Interrupter *interrupter = nullptr);
    int scale() const { return 1 << m_shift; }
    const VoxelGrid &cells() const { return m_cells; }
    /// @brief The cells again after voxels in [@p lo, @p hi] changed. Returns the box of cells
    /// that may have changed, nothing when none can have.
    std::optional<std::pair<glm::ivec3, glm::ivec3>> update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi);
    /// @brief The smallest scale (1, 2, 4, ...) that brings the voxels of @p grid that can show a
    /// face within @p budget faces' worth of cells.
    static int scaleFor(const VoxelGrid &grid, std::uint64_t budget);

private:
    /// The block of cells whose first cell is @p origin, from the grid's voxels (null: no cell on).
    std::unique_ptr<VoxelBlock> buildBlock(const VoxelGrid &grid, const glm::ivec3 &origin) const;
    void rebuild(const VoxelGrid &grid, Interrupter *interrupter = nullptr);

    int m_shift = 1;
    VoxelGrid m_cells;
};

} // namespace voxsmith
