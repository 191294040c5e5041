// The voxels' exposed faces as one closed surface: quads merged per colour (greedy meshing),
// then triangulated without T-junctions, for .obj, .ply and .glb export.
#pragma once

#include "grid/colour.h"
#include "grid/voxelgrid.h"
#include "interrupter.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <vector>

namespace voxsmith {

/// @brief An axis-aligned rectangle of faces of one colour, in index space: the plane
/// axis = layer, spanning [u0, u1] x [v0, v1] along the axes (axis + 1) % 3 and (axis + 2) % 3.
struct VoxelQuad
{
    std::uint8_t axis = 0;
    std::int8_t sign = 1; ///< outward normal along +axis or -axis
    int layer = 0;
    int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
    std::uint32_t colour = 0; ///< packed Rgba8, alpha 255
};

/// @brief The exposed faces of @p grid's voxels (a face whose neighbour is off), merged
/// into rectangles of one colour when @p merge (greedy meshing: runs along u, then equal runs
/// along v), else one per face. Deterministic order.
std::vector<VoxelQuad> voxelQuads(const VoxelGrid &grid, bool merge, Interrupter &interrupter);

/// @brief Triangles over @p quads, the exposed faces of @p grid's voxels, in index space
/// (vertex = corner of voxels), CCW seen from outside. Where a quad's edge passes another
/// quad's corner (a T-junction), the quad is a fan around its centre through every such
/// corner, so that every edge has a partner: the surface is closed.
///
/// It is a manifold too: where voxels meet only along an edge or at a corner, the point there
/// is one vertex per sheet of faces through it (its fan), each voxel's faces on their own, so
/// that every edge is in two triangles and the triangles around a vertex are one fan.
struct VoxelMesh
{
    std::vector<glm::ivec3> positions2; ///< twice the index-space position (centres are half-integers)
    std::vector<std::uint32_t> colours; ///< per vertex, packed Rgba8
    /// Per vertex, the point of the surface it is, as the first vertex there: vertices of one
    /// position are one point where they are on one fan of faces there, whatever their colour
    /// (a format that keeps colours apart from positions shares them).
    std::vector<std::uint32_t> points;
    std::vector<std::uint32_t> indices; ///< three per triangle
    /// Vertices are shared by quads of one colour only: a vertex has one colour.
};
VoxelMesh triangulate(const std::vector<VoxelQuad> &quads, const VoxelGrid &grid, Interrupter &interrupter);

/// @brief Where @p grid's voxels meet only along an edge (unit edges) or only at a corner:
/// the places a format without vertex indices (STL) cannot keep apart, which a reader that
/// welds by position sees as edges of four triangles or points of two fans.
struct VoxelContacts
{
    std::size_t edges = 0, corners = 0;
    std::size_t total() const { return edges + corners; }
};
VoxelContacts voxelContacts(const VoxelGrid &grid);

/// @brief Adds a voxel at each contact (the empty cell there beside the most voxels, in the
/// colour of one of them), again until none is left: the surface is then a manifold welded by
/// position too. Cells past the grid's sides are not added. Returns how many voxels it added.
std::size_t bridgeContacts(VoxelGrid &grid, Interrupter &interrupter);

} // namespace voxsmith
