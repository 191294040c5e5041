// The 3D view's geometry, built apart from the widget: one instance per exposed voxel face,
// kept per 8^3 block so that an edit rebuilds only the blocks it touched.
#pragma once

#include "grid/voxelgrid.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

namespace voxsmith {

/// @brief The exposed faces of a grid's voxels (faces whose neighbour is empty), laid out
/// block by block in one array that the view uploads to the GPU as it is. Each block owns a
/// slot in the array; an edit rewrites the slots of the blocks it touched, and a slot that
/// outgrows its room moves to the end. Unused entries are holes: faces of size 0, which the
/// GPU discards as degenerate, so the array never needs a draw call per block.
class FaceBuffer
{
public:
    struct Face
    {
        float x, y, z, size;
        std::uint32_t rgba; ///< sRGB colour in the low 24 bits, the face (0-5: -z +z -y +y -x +x) in the high 8
        friend bool operator==(const Face &, const Face &) = default;
    };
    static_assert(sizeof(Face) == 20);
    /// @brief The neighbour across each face, in the order of Face::rgba's face index.
    static constexpr glm::ivec3 FaceSteps[6] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};

    /// @brief Builds every block's faces, in the grid's block order, with no holes.
    void rebuild(const VoxelGrid &grid);
    /// @brief Rebuilds the blocks whose faces can change when voxels in [@p lo, @p hi] change:
    /// those blocks and their neighbours. The result has the same faces as rebuild() would give.
    void update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi);
    void clear();

    /// @brief The array to draw, holes included.
    const std::vector<Face> &faces() const { return m_faces; }
    /// @brief Faces that are not holes.
    std::size_t faceCount() const { return m_live; }
    /// @brief The faces that are not holes, sorted: equal for two buffers that show the same.
    std::vector<Face> sortedFaces() const;

    /// @brief Changes since the last call to markUploaded(): index ranges [first, second) of
    /// faces() to send again, or everything when wholeChanged().
    const std::vector<std::pair<std::size_t, std::size_t>> &dirtyRanges() const { return m_dirty; }
    bool wholeChanged() const { return m_whole; }
    void markUploaded();

    /// @brief The faces of one block, given the grid around it (appended to @p out).
    static void blockFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> &out);
    /// @brief About how many voxels can show a face: every voxel of its own, and a side's
    /// worth (64) per block whose voxels share a value (a solid's inside shows at most that).
    static std::uint64_t exposedEstimate(const VoxelGrid &grid);
    static std::uint32_t colourOf(const VoxelGrid &grid, const VoxelAttributes &a);

private:
    struct Slot
    {
        std::size_t offset = 0, count = 0, capacity = 0;
    };
    void rebuildBlock(const VoxelGrid &grid, const glm::ivec3 &origin, std::vector<Face> &scratch);
    void markDirty(std::size_t first, std::size_t last);
    void hole(std::size_t first, std::size_t last);

    std::vector<Face> m_faces;
    std::unordered_map<std::uint64_t, Slot> m_slots; // block origin -> slot
    std::size_t m_live = 0;
    bool m_hasColour = false;
    std::vector<std::pair<std::size_t, std::size_t>> m_dirty;
    bool m_whole = true;
};

} // namespace voxsmith
