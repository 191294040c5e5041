// Exact geometric predicates on triangles and voxel boxes, in double precision.
#pragma once

#include <glm/vec3.hpp>

namespace voxsmith {

/// @brief Whether the closed triangle (a, b, c) and the closed axis-aligned box
/// [lo, lo + size] intersect: the separating-axis test of Akenine-Moller (13 axes).
/// Touching counts as intersecting. Degenerate triangles (segments, points) are handled:
/// their zero-length axes never separate.
bool triangleBoxOverlap(const glm::dvec3 &lo, const glm::dvec3 &size,
                        const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c);

/// @brief The point of triangle (a, b, c) closest to @p p, as barycentric weights of b and c.
void closestPointBarycentric(const glm::dvec3 &p, const glm::dvec3 &a, const glm::dvec3 &b,
                             const glm::dvec3 &c, double &wb, double &wc);

} // namespace voxsmith
