// The 3D view's geometry, built apart from the widget: one entry per exposed voxel face, per side,
// kept per 8^3 block so that an edit rebuilds only the blocks it touched.
#pragma once

#include "grid/voxelgrid.h"
#include "interrupter.h"

#include <glm/vec3.hpp>

#include <cstdint>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

namespace voxsmith {

/// @brief The exposed faces of a grid's voxels (faces whose neighbour is empty), merged into
/// rectangles, in six arrays, one per side (-z +z -y +y -x +x), laid out block by block so that
/// the view uploads each to the GPU as it is and draws only the sides that can face the camera.
/// Each block owns a slot in each array; an edit rewrites the slots of the blocks it touched,
/// and a slot that outgrows its room moves to the end. Unused entries are holes (Hole), which
/// the GPU draws as degenerate triangles, so an array never needs a draw call per block.
class FaceBuffer
{
public:
    /// @brief One exposed voxel face on its own: what the faces show, whatever their grouping.
    struct VoxelFace
    {
        glm::ivec3 voxel;
        int side;                ///< 0-5: -z +z -y +y -x +x
        std::uint32_t colour;    ///< sRGB, red in the low byte
        /// Ambient occlusion of the four corners, two bits each (0: open, 3: in a corner), at
        /// bit 2 * (u + 2 v) for the corner at (u, v) in {0, 1} along the face's axes
        /// u = (axis + 1) % 3 and v = (axis + 2) % 3.
        std::uint32_t occlusion;
        friend bool operator==(const VoxelFace &, const VoxelFace &) = default;
        friend bool operator<(const VoxelFace &a, const VoxelFace &b)
        {
            return std::tie(a.voxel.x, a.voxel.y, a.voxel.z, a.side, a.colour, a.occlusion) <
                   std::tie(b.voxel.x, b.voxel.y, b.voxel.z, b.side, b.colour, b.occlusion);
        }
    };
    /// @brief One entry of a side's array, as the GPU reads it: a rectangle of width() x
    /// height() faces of one colour on one side, inside one block, from the voxel at (x, y, z)
    /// on along u and v. The GPU draws a rectangle as one triangle, so rectangles cut the
    /// triangles a software rasterizer is sent (by about 3 against two a face on scanned
    /// meshes).
    struct Face
    {
        float x, y, z;
        /// Occlusion of corners 16-31 (see occlusion).
        std::uint32_t occlusionHigh;
        /// sRGB colour in the low 24 bits, the width less one in bits 24-26, the height less
        /// one in bits 27-29; both 7 in a hole (no rectangle is 8 x 8).
        std::uint32_t rgba;
        /// Occlusion of the rectangle's corners, two bits each (0: open, 3: in a corner):
        /// corner (i, j), i in [0, width()] along u and j in [0, height()] along v, is number
        /// j * (width() + 1) + i, its bits 2 * number of this word and then occlusionHigh.
        /// For one face that is bit 2 * (u + 2 v), as in VoxelFace.
        std::uint32_t occlusion;
        int width() const { return int((rgba >> 24) & 7u) + 1; }
        int height() const { return int((rgba >> 27) & 7u) + 1; }
        std::uint32_t colour() const { return rgba & 0xffffffu; }
        bool isHole() const { return (rgba & HoleBits) == HoleBits; }
        std::size_t faceCount() const { return isHole() ? 0 : std::size_t(width() * height()); }
        std::uint32_t cornerOcclusion(int i, int j) const
        {
            const int n = j * (width() + 1) + i;
            return ((n < 16 ? occlusion >> (2 * n) : occlusionHigh >> (2 * (n - 16)))) & 3u;
        }
        friend bool operator==(const Face &, const Face &) = default;
    };
    static constexpr std::uint32_t HoleBits = 0x3f000000u;
    static constexpr Face Hole = {0, 0, 0, 0, HoleBits, 0};
    /// @brief The most corners a rectangle's occlusion can hold: (width + 1) (height + 1).
    static constexpr int MaxCorners = 32;
    /// @brief Calls @p f with each VoxelFace of a rectangle of side @p side (none for a hole).
    template<class F>
    static void forEachFaceOf(const Face &rect, int side, F &&f)
    {
        if (rect.isHole())
            return;
        const int axis = 2 - side / 2, u = (axis + 1) % 3, v = (axis + 2) % 3;
        for (int j = 0; j < rect.height(); ++j)
            for (int i = 0; i < rect.width(); ++i) {
                glm::ivec3 p(int(rect.x), int(rect.y), int(rect.z));
                p[u] += i, p[v] += j;
                std::uint32_t occlusion = 0;
                for (int cv = 0; cv < 2; ++cv)
                    for (int cu = 0; cu < 2; ++cu)
                        occlusion |= rect.cornerOcclusion(i + cu, j + cv) << (2 * (cu + 2 * cv));
                f(VoxelFace{p, side, rect.colour(), occlusion});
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

    /// @brief Builds every block's faces, in the grid's block order, with no holes; reports to
    /// @p interrupter and stops early (faces left out) when it says so.
    void rebuild(const VoxelGrid &grid, Interrupter *interrupter = nullptr);
    /// @brief Rebuilds the blocks whose faces can change when voxels in [@p lo, @p hi] change:
    /// those blocks and their neighbours. The result has the same faces as rebuild() would give.
    void update(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi);
    void clear();

    /// @brief The array of one side's faces to draw, holes included.
    const std::vector<Face> &faces(int side) const { return m_parts[side].faces; }
    /// @brief Voxel faces (not rectangles, not holes), of every side or of one.
    std::size_t faceCount() const;
    std::size_t faceCount(int side) const { return m_parts[side].live; }
    /// @brief Rectangles that are not holes, of one side: the triangles drawn for it.
    std::size_t rectangleCount(int side) const { return m_parts[side].rectangles; }
    /// @brief Calls @p f for every voxel face, each on its own (VoxelFace).
    template<class F>
    void forEachFace(F &&f) const
    {
        for (int side = 0; side < Sides; ++side)
            for (const Face &face : m_parts[side].faces)
                if (!face.isHole())
                    forEachFaceOf(face, side, f);
    }
    /// @brief Calls @p f(blockOrigin, first, count, faces) for each block's entries [first,
    /// first + count) of one side's array, which hold @p faces voxel faces (what to draw of the
    /// blocks in a region).
    template<class F>
    void forEachSlot(int side, F &&f) const
    {
        for (const Slot &s : m_parts[side].slots)
            if (s.count)
                f(s.origin, s.offset, s.count, s.faces);
    }
    /// @brief The voxel faces, sorted: equal for two buffers that show the same.
    std::vector<VoxelFace> sortedFaces() const;

    /// @brief Changes of one side's array since the last call to markUploaded(): index ranges
    /// [first, second) of faces(side) to send again, or everything when wholeChanged().
    const std::vector<std::pair<std::size_t, std::size_t>> &dirtyRanges(int side) const { return m_parts[side].dirty; }
    bool wholeChanged() const { return m_whole; }
    void markUploaded();

    /// @brief The faces of one block, given the grid around it, one by one (appended to @p
    /// out), with their corners' occlusion or, without @p withOcclusion, none: a voxel's faces
    /// come one after the other.
    static void voxelFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<VoxelFace> &out, bool withOcclusion = true);
    /// @brief The faces of one block, given the grid around it, in rectangles, side by side
    /// (appended to @p out).
    static void blockFaces(const VoxelGrid &grid, const VoxelBlock &block, std::vector<Face> (&out)[Sides]);
    /// @brief The voxels of @p block that show at least one face (a neighbour is empty).
    static VoxelBlock::Mask exposedVoxels(const VoxelGrid &grid, const VoxelBlock &block);
    /// @brief About how many voxels can show a face: every voxel of its own, and a side's
    /// worth (64) per block whose voxels share a value (a solid's inside shows at most that).
    static std::uint64_t exposedEstimate(const VoxelGrid &grid);
    static std::uint32_t colourOf(const VoxelGrid &grid, const VoxelAttributes &a);

private:
    struct Slot
    {
        std::size_t offset = 0, count = 0, capacity = 0; // entries
        std::size_t faces = 0; // voxel faces in them
        glm::ivec3 origin{0}; // the block's
    };
    struct Part
    {
        std::vector<Face> faces;
        std::vector<Slot> slots; // in the order blocks got them (an emptied block keeps its slot)
        std::unordered_map<std::uint64_t, std::uint32_t> slotIndex; // edit::key(origin / 8) -> slots[]
        std::size_t live = 0, rectangles = 0; // voxel faces, entries that are not holes
        std::vector<std::pair<std::size_t, std::size_t>> dirty;
    };
    /// The origin of the block whose slot key (edit::key of origin / 8) is @p k.
    static glm::ivec3 originOfKey(std::uint64_t k)
    {
        const glm::ivec3 o(int(k & 0x1fffff), int((k >> 21) & 0x1fffff), int((k >> 42) & 0x1fffff));
        return ((o ^ 0x100000) - 0x100000) * 8; // sign-extend 21 bits
    }
    void rebuildBlock(const VoxelGrid &grid, const glm::ivec3 &origin, std::vector<Face> (&scratch)[Sides]);
    /// The blocks at @p origins (more than a few), their faces built on every core.
    void rebuildBlocks(const VoxelGrid &grid, const std::vector<glm::ivec3> &origins);
    /// The blocks whose faces can change when voxels in [@p lo, @p hi] change.
    std::vector<glm::ivec3> touchedBlocks(const VoxelGrid &grid, const glm::ivec3 &lo, const glm::ivec3 &hi) const;
    void writeSlot(Part &part, std::uint64_t key, const std::vector<Face> &faces);
    static Slot *findSlot(Part &part, std::uint64_t key)
    {
        const auto it = part.slotIndex.find(key);
        return it == part.slotIndex.end() ? nullptr : &part.slots[it->second];
    }
    static Slot &addSlot(Part &part, std::uint64_t key, const Slot &slot)
    {
        part.slotIndex.emplace(key, std::uint32_t(part.slots.size()));
        return part.slots.emplace_back(slot);
    }
    void markDirty(Part &part, std::size_t first, std::size_t last);
    static void hole(Part &part, std::size_t first, std::size_t last);
    static void mergeFaces(const std::vector<VoxelFace> &faces, const glm::ivec3 &origin, std::vector<Face> (&out)[Sides]);

    Part m_parts[Sides];
    bool m_hasColour = false;
    bool m_whole = true;
};

} // namespace voxsmith
