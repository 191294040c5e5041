// Meshes made by code: the built-in sample, test shapes and benchmark inputs.
#pragma once

#include "error.h"
#include "mesh/trianglemesh.h"

namespace voxsmith::meshgen {

/// @brief An axis-aligned box, 12 triangles, outward-facing, white.
TriangleMesh box(const glm::dvec3 &min, const glm::dvec3 &max);
/// @brief A torus around the z axis: @p segments x @p rings quads, two triangles each,
/// vertices in row-major order (the benchmark torus is 1000 x 500, R = 1, r = 0.35).
TriangleMesh torus(double majorRadius, double minorRadius, int segments, int rings);
/// @brief A UV sphere.
TriangleMesh sphere(double radius, int slices, int stacks);
/// @brief The built-in sample: a (2,3) torus knot tube with rainbow vertex colours and a
/// two-tone base plate, so that colour, curvature and flat faces all show.
TriangleMesh sample();
/// @brief Appends @p other to @p mesh (materials and attributes merged).
void append(TriangleMesh &mesh, const TriangleMesh &other);
/// @brief Writes positions and faces as a Wavefront OBJ with 6 decimals (no attributes),
/// whole or not at all (an Error of kind Output).
Result<void> writeObj(const TriangleMesh &mesh, const QString &path);

} // namespace voxsmith::meshgen
