// Where a voxel grid sits in mesh space: origin, voxel size and dimensions.
#pragma once

#include "mesh/trianglemesh.h"

#include <glm/common.hpp>
#include <glm/vec3.hpp>

#include <cstdint>

namespace voxsmith {

/// @brief The index-to-world transform of a grid and its extent in voxels.
///
/// Voxel (i, j, k) covers the box origin + [i, i+1] x [j, j+1] x [k, k+1] times voxelSize.
struct GridSpec
{
    glm::dvec3 origin{0.0};  ///< world position of the corner of voxel (0, 0, 0)
    double voxelSize = 1.0;  ///< edge length of a voxel in mesh units
    glm::ivec3 dims{0};      ///< voxels along x, y, z

    /// @brief Fits a grid to @p bounds with @p resolution voxels along its longest side.
    /// The other sides get as many voxels as they need (a 2:1:1 box at 256 is 256x128x128);
    /// where a side needs less than its voxels span, the box is centred in them.
    static GridSpec fit(const Bounds &bounds, int resolution);
    /// @brief Fits a grid of voxels @p voxelSize wide (mesh units) to @p bounds, centred.
    /// The dims may exceed MaxResolution; callers check.
    static GridSpec fitVoxelSize(const Bounds &bounds, double voxelSize);

    /// @brief Centre of voxel (i, j, k) in mesh coordinates.
    glm::dvec3 indexToWorld(const glm::ivec3 &ijk) const { return origin + (glm::dvec3(ijk) + 0.5) * voxelSize; }
    /// @brief Continuous index coordinates of a world point (voxel i spans [i, i+1]).
    glm::dvec3 worldToIndex(const glm::dvec3 &p) const { return (p - origin) / voxelSize; }
    /// @brief The voxel containing world point @p p (not clamped to the grid).
    glm::ivec3 voxelAt(const glm::dvec3 &p) const;
    bool contains(const glm::ivec3 &ijk) const
    {
        return ijk.x >= 0 && ijk.y >= 0 && ijk.z >= 0 && ijk.x < dims.x && ijk.y < dims.y && ijk.z < dims.z;
    }
    std::uint64_t voxelCapacity() const { return std::uint64_t(dims.x) * std::uint64_t(dims.y) * std::uint64_t(dims.z); }
    bool isValid() const { return dims.x > 0 && dims.y > 0 && dims.z > 0 && voxelSize > 0.0; }
    friend bool operator==(const GridSpec &, const GridSpec &) = default;

    static constexpr int MinResolution = 1;
    static constexpr int MaxResolution = 8192;
};

} // namespace voxsmith
