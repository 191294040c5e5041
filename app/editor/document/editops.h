// The geometry of edits, apart from any widget: brush footprints, mirror images, stroke
// interpolation, flood fill and the model's palette. The document and the tools use these.
#pragma once

#include "document/editorstate.h"
#include "grid/voxelgrid.h"
#include "grid/voxelmask.h"

#include <glm/vec3.hpp>

#include <optional>
#include <unordered_set>
#include <vector>

namespace voxsmith::edit {

/// @brief The voxels of a brush of edge @p size centred on @p centre: a cube, or the voxels
/// whose centres lie in the ball of diameter @p size. With @p flatAxis 0-2 the brush is a
/// square or disc in the plane across that axis (a slice view's brush); -1 for a 3D brush.
/// Even sizes extend one voxel further on the positive side.
std::vector<glm::ivec3> brush(const glm::ivec3 &centre, int size, EditorState::Shape shape, int flatAxis = -1);

/// @brief @p voxels plus their mirror images across the centre planes of a grid of @p dims
/// named by @p mirror (bit 0 X, bit 1 Y, bit 2 Z), without duplicates.
std::vector<glm::ivec3> mirrored(const std::vector<glm::ivec3> &voxels, int mirror, const glm::ivec3 &dims);

/// @brief The voxels of a line from @p a to @p b, both included, each a step of one along the
/// longest axis: a fast stroke sampled at two mouse positions leaves no gap between them.
std::vector<glm::ivec3> line(const glm::ivec3 &a, const glm::ivec3 &b);

/// @brief The voxels of the ellipsoid that fills the box from @p lo to @p hi (both included):
/// those whose centres lie in it; with @p hollow only those with a 6-neighbour outside it.
std::vector<glm::ivec3> ellipsoid(const glm::ivec3 &lo, const glm::ivec3 &hi, bool hollow);
/// @brief The same for the cylinder along @p axis that fills the box (an ellipse across it);
/// hollow: its side and both ends, one voxel thick.
std::vector<glm::ivec3> cylinder(const glm::ivec3 &lo, const glm::ivec3 &hi, int axis, bool hollow);

/// @brief The voxels of the box between two corners, both included, clipped to @p dims.
std::vector<glm::ivec3> box(const glm::ivec3 &a, const glm::ivec3 &b, const glm::ivec3 &dims);

struct FloodOptions
{
    int connectivity = 6;   ///< 6 or 26
    int tolerance = -1;     ///< largest per-channel colour difference from the seed; -1 any colour
    int planeAxis = -1;     ///< 0-2: stay in the slice through the seed across this axis
};

/// @brief The occupied voxels connected to @p seed (itself occupied) through occupied voxels,
/// optionally only those whose colour is within the tolerance of the seed's. Empty when the
/// seed is off. The cells come in block order.
std::vector<glm::ivec3> floodFill(const VoxelGrid &grid, const glm::ivec3 &seed, const FloodOptions &options);
/// @brief The same cells as a set. It works on whole 8^3 blocks of bits, visiting a block
/// again only when a neighbour reaches new cells of it: time follows the blocks the region
/// touches.
VoxelMask floodMask(const VoxelGrid &grid, const glm::ivec3 &seed, const FloodOptions &options);

/// @brief The face Extrude pulls: the voxels whose face on side @p side (0-5: -z +z -y +y -x
/// +x, FaceBuffer's order) is open, in the plane of @p voxel's, joined to it through such
/// voxels across their edges (4 neighbours in the plane). With a non-empty @p within only its
/// cells. Empty when @p voxel's face is not open.
std::vector<glm::ivec3> faceRegion(const VoxelGrid &grid, const glm::ivec3 &voxel, int side, const VoxelMask &within = VoxelMask());

struct PaletteEntry
{
    Rgba8 colour;
    std::uint64_t count = 0;
};

/// @brief The colours a grid uses, most used first, at most @p maxEntries. Colours closer than
/// about 1/32 of the range per channel are one entry (their mean), so a textured model lists
/// its main colours instead of every texel.
std::vector<PaletteEntry> palette(const VoxelGrid &grid, int maxEntries);

/// @brief A ray in grid index space: from @p origin along @p dir (unit length) for @p length.
struct Ray
{
    glm::dvec3 origin{0.0};
    glm::dvec3 dir{0.0, 0.0, -1.0};
    double length = 1e9;
};

/// @brief An occupied voxel a ray hits, and the side of it the ray came through.
struct FaceHit
{
    glm::ivec3 voxel;  ///< the occupied voxel hit
    glm::ivec3 normal; ///< a unit axis step from it towards where the ray came from
    /// A surface to draw on, not a voxel: the grid's floor or a slice plane (castRayOrFloor());
    /// `voxel + normal` is the cell on it, `voxel` holds nothing to act on.
    bool surface = false;
    bool operator==(const FaceHit &) const = default;
};

/// @brief The first occupied voxel of @p grid along @p ray (Amanatides & Woo's walk, clipped
/// to the grid's box), voxels whose key() is in @p skip counting as empty; nothing when the
/// ray misses every occupied voxel.
std::optional<FaceHit> castRay(const VoxelGrid &grid, const Ray &ray, const std::unordered_set<std::uint64_t> *skip = nullptr);

/// @brief castRay(), or where it finds nothing, the grid's floor: the face at 0 along
/// @p upAxis, hit from above within the grid's box, as if by a voxel just below layer 0
/// (outside the grid: `voxel + normal` is the cell on the floor). So a new grid, or the
/// ground beside a model, can be drawn on in 3D. Where the ray misses the floor too, with
/// @p planes (the cursor, where the 3D view shows the three slice planes through it), the
/// slice layer it reaches first: `voxel + normal` is then the cell in that slice, on the side
/// the ray comes from (looking across the grid from the side, one draws in the air on a
/// slice). Both are hits with `surface` set.
std::optional<FaceHit> castRayOrFloor(const VoxelGrid &grid, const Ray &ray, int upAxis, const std::unordered_set<std::uint64_t> *skip = nullptr,
                                      const std::optional<glm::ivec3> &planes = std::nullopt);

/// @brief Index of a voxel in 21 bits per axis, for hash sets of voxels.
inline std::uint64_t key(const glm::ivec3 &p)
{
    return std::uint64_t(std::uint32_t(p.x) & 0x1fffff) | (std::uint64_t(std::uint32_t(p.y) & 0x1fffff) << 21)
        | (std::uint64_t(std::uint32_t(p.z) & 0x1fffff) << 42);
}

} // namespace voxsmith::edit
