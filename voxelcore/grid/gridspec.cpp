#include "grid/gridspec.h"

#include <algorithm>
#include <cmath>

namespace voxsmith {

GridSpec GridSpec::fitVoxelSize(const Bounds &bounds, double voxelSize)
{
    GridSpec spec;
    spec.voxelSize = voxelSize;
    const glm::dvec3 ext = bounds.isEmpty() ? glm::dvec3(0.0) : bounds.extent();
    glm::dvec3 span;
    for (int a = 0; a < 3; ++a) {
        const double need = ext[a] / voxelSize;
        // Clamped in double first: a tiny voxel size must not overflow the int.
        const double n = std::clamp(std::ceil(need - 1e-9 * std::max(1.0, need)), 1.0, double(1 << 30));
        spec.dims[a] = int(n);
        span[a] = n * voxelSize;
    }
    const glm::dvec3 centre = bounds.isEmpty() ? glm::dvec3(0.0) : (bounds.min + bounds.max) * 0.5;
    spec.origin = centre - span * 0.5;
    return spec;
}

GridSpec GridSpec::fit(const Bounds &bounds, int resolution)
{
    GridSpec spec;
    resolution = std::clamp(resolution, MinResolution, MaxResolution);
    const glm::dvec3 ext = bounds.extent();
    const double longest = std::max({ext.x, ext.y, ext.z});
    // A single point (or an empty mesh) still gets a valid one-voxel-wide grid.
    spec.voxelSize = longest > 0.0 ? longest / double(resolution) : 1.0;
    glm::dvec3 span;
    for (int a = 0; a < 3; ++a) {
        // The relative slack keeps 128.0000000001 from becoming 129 voxels.
        const double need = ext[a] / spec.voxelSize;
        int n = int(std::ceil(need - 1e-9 * std::max(1.0, need)));
        n = std::clamp(n, 1, resolution);
        spec.dims[a] = n;
        span[a] = n * spec.voxelSize;
    }
    const glm::dvec3 centre = bounds.isEmpty() ? glm::dvec3(0.0) : (bounds.min + bounds.max) * 0.5;
    spec.origin = centre - span * 0.5;
    // Along the longest axis the grid spans the box exactly; keep its ends bit-exact.
    for (int a = 0; a < 3; ++a)
        if (!bounds.isEmpty() && spec.dims[a] == resolution && ext[a] == longest)
            spec.origin[a] = bounds.min[a];
    return spec;
}

glm::ivec3 GridSpec::voxelAt(const glm::dvec3 &p) const
{
    const glm::dvec3 q = worldToIndex(p);
    return glm::ivec3(int(std::floor(q.x)), int(std::floor(q.y)), int(std::floor(q.z)));
}

} // namespace voxsmith
