// Is a point inside a mesh? The generalized winding number (fast, hierarchical) and ray parity.
#pragma once

#include <glm/vec3.hpp>

#include <array>
#include <cstdint>
#include <vector>

namespace voxsmith {

/// @brief What a triangle mesh's edges say about which inside test is exact for it.
struct MeshTopology
{
    std::uint64_t edges = 0;         ///< distinct edges, vertices welded by position
    std::uint64_t openEdges = 0;     ///< edges used by an odd number of faces (holes, gaps)
    std::uint64_t misorientedEdges = 0; ///< even edges whose faces do not cancel (flipped faces)
    /// @brief Every edge's faces cancel: the winding number is an integer off the surface.
    bool windingExact() const { return openEdges == 0 && misorientedEdges == 0; }
    /// @brief Every edge has an even number of faces: any ray's crossing parity is exact.
    bool parityExact() const { return openEdges == 0; }
};

/// @brief Inside tests on a triangle soup, for the solid fill. A bounding volume hierarchy
/// over the triangles serves both:
///
/// - windingNumber(): the generalized winding number (Jacobson et al. 2013), summed as in
///   Barill et al. 2018, "Fast winding numbers for soups and clouds": a node whose triangles
///   are far from the point (beyond Beta times its radius) counts as one dipole, its
///   area-weighted normal at its area-weighted centroid; near nodes are summed exactly
///   (Van Oosterom and Strackee's solid angle). 1 inside a closed, outward-oriented mesh,
///   0 outside, 2 in the overlap of two such parts, and a smooth value between across holes.
/// - parityInside(): the majority of three rays' crossing parities, exact for a closed mesh
///   in any orientation (each ray in a direction no axis-aligned edge lies along).
///
/// Coordinates are whatever the caller uses; the solid fill uses voxel index space.
class InsideTest
{
public:
    /// @brief Keeps the triangles; without buildTree() each query sums every triangle (in
    /// parallel), which is faster for a handful of queries than building the tree.
    InsideTest(std::vector<glm::dvec3> positions, const std::vector<std::uint32_t> &indices);
    /// @brief Builds the hierarchy, for many queries (about half a second a million triangles).
    void buildTree();

    double windingNumber(const glm::dvec3 &p) const;
    /// @brief Whether windingNumber(@p p) is above 1/2, about four times faster for points
    /// near the surface, where the exact near field dominates: first summed with dipoles from
    /// CoarseBeta node radii, and again in full only where that is within CoarseMargin of 1/2.
    /// (On the voxel centres of scans at 256, no answer differed from the full sum's.)
    bool windingInside(const glm::dvec3 &p) const;
    /// @brief How many triangles the ray from @p p along @p dir crosses.
    int crossings(const glm::dvec3 &p, const glm::dvec3 &dir) const;
    bool parityInside(const glm::dvec3 &p) const;

    /// @brief Edge counts with vertices welded by exact position.
    static MeshTopology topology(const std::vector<glm::vec3> &positions, const std::vector<std::uint32_t> &indices);

    std::size_t triangleCount() const { return m_tris.size(); }
    std::size_t memoryUsage() const;

    static constexpr double Beta = 2.0;
    static constexpr double CoarseBeta = 1.0;
    static constexpr double CoarseMargin = 0.3;

private:
    using Tri = std::array<std::uint32_t, 3>; // vertex indices
    const glm::dvec3 &a(std::size_t t) const { return m_points[m_tris[t][0]]; }
    const glm::dvec3 &b(std::size_t t) const { return m_points[m_tris[t][1]]; }
    const glm::dvec3 &c(std::size_t t) const { return m_points[m_tris[t][2]]; }
    struct Node
    {
        glm::dvec3 lo, hi;     ///< bounds of the node's triangles
        glm::dvec3 centre;     ///< area-weighted centroid
        glm::dvec3 areaNormal; ///< sum of the triangles' area vectors (half the cross products)
        double radius = 0;     ///< distance from centre to the farthest bound corner
        std::uint32_t first = 0, count = 0; ///< leaf: triangles [first, first + count)
        std::uint32_t left = 0, right = 0;  ///< inner: children
    };
    double windingNumber(const glm::dvec3 &p, double beta) const;
    std::uint32_t build(std::uint32_t first, std::uint32_t count, std::vector<glm::dvec3> &centroids);
    /// Adds term(triangle) over the triangles: all of them without the tree; with it, depth
    /// first, where far(node, sum) may take a node whole (approximate or skip it: true).
    template<typename T, typename Far, typename Term>
    T sum(const Far &far, const Term &term) const;

    std::vector<glm::dvec3> m_points;
    std::vector<Tri> m_tris;
    std::vector<Node> m_nodes;
    std::vector<std::uint32_t> m_order; // only while building
};

} // namespace voxsmith
