// The 3D view's geometry, built apart from the widget: one entry per exposed voxel face, per side,
// kept per 8^3 block so that an edit rebuilds only the blocks it touched.
#pragma once

#include "grid/voxelgrid.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

namespace voxsmith {

/// @brief The exposed faces of a grid's voxels (faces whose neighbour is empty), in six
/// arrays, one per side (-z +z -y +y -x +x), laid out block by block so that the view uploads
/// each to the GPU as it is and draws only the sides that can face the camera. Each block owns
/// a slot in each array; an edit rewrites the slots of the blocks it touched, and a slot that
/// outgrows its room moves to the end. Unused entries are holes: faces of size 0, which the
/// GPU discards as degenerate, so an array never needs a draw call per block.
class FaceBuffer
{
public:
    /// @brief One entry of a side's array: a run of 1 to MaxRun faces of one colour, next to
    /// each other along the face's first axis u = (axis + 1) % 3, from the voxel at (x, y, z)
    /// on. The GPU draws a run as one triangle, so runs cut the triangles a software
    /// rasterizer is sent by about 1.7 on scanned meshes.
    struct Face
    {
        float x, y, z, size;
        /// sRGB colour in the low 24 bits, the side (0-5: -z +z -y +y -x +x) in bits 24-26,
        /// the run's length less one in bits 27-29.
        std::uint32_t rgba;
        /// Ambient occlusion of the run's corners, two bits each (0: open, 3: in a corner),
        /// at cornerBit(i, v) for the corner at (i, v), i in [0, length()] along u and v in
        /// {0, 1} along (axis + 2) % 3. For one face that is bit 2 * (u + 2 v).
        std::uint32_t occlusion = 0;
        int side() const { return int((rgba >> 24) & 7u); }
        int length() const { return int((rgba >> 27) & 7u) + 1; }
        std::uint32_t colour() const { return rgba & 0xffffffu; }
        bool isHole() const { return size == 0.0f; }
        friend bool operator==(const Face &, const Face &) = default;
    };
    static constexpr int MaxRun = 7;
    static constexpr int cornerBit(int i, int v) { return i < 2 ? 2 * i + 4 * v : 4 * i + 2 * v; }
    /// @brief Calls @p f with each face of a run on its own (length 1, its own corners).
    template<class F>
    static void forEachFaceOf(const Face &run, F &&f)
    {
        const int axis = 2 - run.side() / 2, u = (axis + 1) % 3;
        for (int i = 0; i < run.length(); ++i) {
            Face one = run;
            float *p = &one.x;
            p[u] += float(i) * run.size;
            one.rgba = run.rgba & 0x07ffffffu;
            one.occlusion = 0;
            for (int c = 0; c < 2; ++c)
                for (int v = 0; v < 2; ++v)
                    one.occlusion |= ((run.occlusion >> cornerBit(i + c, v)) & 3u) << cornerBit(c, v);
            f(one);
        }
    }
    static_assert(sizeof(Face) == 24);
    /// @brief The occlusion of a face of voxel @p p on side @p side, from the voxels around
    /// the cell in front of it (@p on answers whether a voxel is set).
    template<class On>
    static std::uint32_t occlusionOf(const glm::ivec3 &p, int side, On &&on)
    {
        const glm::ivec3 n = FaceSteps[side];
        const int axis = n.x ? 0 : (n.y ? 1 : 2);
        glm::ivec3 du(0), dv(0);
        du[(axis + 1) % 3] = 1;
        dv[(axis + 2) % 3] = 1;
        const glm::ivec3 front = p + n;
        std::uint32_t out = 0;
        for (int cv = 0; cv < 2; ++cv)
            for (int cu = 0; cu < 2; ++cu) {
                const glm::ivec3 su = cu ? du : -du, sv = cv ? dv : -dv;
                const bool a = on(front + su), b = on(front + sv);
                const std::uint32_t level = a && b ? 3u : std::uint32_t(a) + std::uint32_t(b) + std::uint32_t(on(front + su + sv));
                out |= level << (2 * (cu + 2 * cv));
            }
        return out;
    }
    static constexpr int Sides = 6;
    /// @brief The neighbour across each face, in the order of Face::rgba's face index.
    static constexpr glm::ivec3 FaceSteps[6] = {{0, 0, -1}, {0, 0, 1}, {0, -1, 0}, {0, 1, 0}, {-1, 0, 0}, {1, 0, 0}};

    /// @brief Builds every block's faces, in the grid's block order, with no holes.
    void rebuild(const VoxelGrid &grid);
    /// @brief Rebuilds the blocks whose faces can change when voxels in [@p lo, @p hi] change:
    /// those blocks and their neighbours. The result has the same faces as rebuild() would give.
    void update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi);
    void clear();

    /// @brief The array of one side's faces to draw, holes included.
    const std::vector<Face> &faces(int side) const { return m_parts[side].faces; }
    /// @brief Voxel faces (not runs, not holes), of every side or of one.
    std::size_t faceCount() const;
    std::size_t faceCount(int side) const { return m_parts[side].live; }
    /// @brief Runs that are not holes, of one side: the triangles drawn for it.
    std::size_t runCount(int side) const { return m_parts[side].runs; }
    /// @brief Calls @p f for every voxel face, each on its own (runs taken apart).
    template<class F>
    void forEachFace(F &&f) const
    {
        for (const Part &p : m_parts)
            for (const Face &face : p.faces)
                if (!face.isHole())
                    forEachFaceOf(face, f);
    }
    /// @brief The voxel faces, sorted: equal for two buffers that show the same.
    std::vector<Face> sortedFaces() const;

    /// @brief Changes of one side's array since the last call to markUploaded(): index ranges
    /// [first, second) of faces(side) to send again, or everything when wholeChanged().
    const std::vector<std::pair<std::size_t, std::size_t>> &dirtyRanges(int side) const { return m_parts[side].dirty; }
    bool wholeChanged() const { return m_whole; }
    void markUploaded();

    /// @brief The faces of one block, given the grid around it, in runs (appended to @p out).
    static void blockFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> &out);
    /// @brief About how many voxels can show a face: every voxel of its own, and a side's
    /// worth (64) per block whose voxels share a value (a solid's inside shows at most that).
    static std::uint64_t exposedEstimate(const VoxelGrid &grid);
    static std::uint32_t colourOf(const VoxelGrid &grid, const VoxelAttributes &a);

private:
    struct Slot
    {
        std::size_t offset = 0, count = 0, capacity = 0; // entries
        std::size_t faces = 0; // voxel faces in them
    };
    struct Part
    {
        std::vector<Face> faces;
        std::unordered_map<std::uint64_t, Slot> slots; // block origin -> slot
        std::size_t live = 0, runs = 0; // voxel faces, entries that are not holes
        std::vector<std::pair<std::size_t, std::size_t>> dirty;
    };
    void rebuildBlock(const VoxelGrid &grid, const glm::ivec3 &origin, std::vector<Face> &scratch);
    void writeSlot(Part &part, std::uint64_t key, const std::vector<Face> &faces);
    void markDirty(Part &part, std::size_t first, std::size_t last);
    static void hole(Part &part, std::size_t first, std::size_t last);
    static void singleFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> &out);
    static void mergeRuns(std::vector<Face> &faces, std::size_t first, const glm::ivec3 &origin);

    Part m_parts[Sides];
    bool m_hasColour = false;
    bool m_whole = true;
};

} // namespace voxsmith
