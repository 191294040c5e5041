// Exact geometric predicates on triangles and voxel boxes, in double precision.
#pragma once

#include <glm/vec3.hpp>

#include <algorithm>

namespace voxsmith {

/// @brief Whether the closed triangle (a, b, c) and the closed axis-aligned box
/// [lo, lo + size] intersect: the separating-axis test of Akenine-Moller (13 axes).
/// Touching counts as intersecting. Degenerate triangles (segments, points) are handled:
/// their zero-length axes never separate.
bool triangleBoxOverlap(const glm::dvec3 &lo, const glm::dvec3 &size,
                        const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c);

/// @brief The same test as triangleBoxOverlap() for many boxes of one size against one
/// triangle, set up once (Schwarz & Seidel 2010, "Fast parallel surface and solid
/// voxelization on GPUs", 3.1): a plane test through the box's critical corners and three
/// edge functions in each of the three axis projections. These are the 13 separating axes
/// (the box normals are left to the caller's loop bounds), touching counts as overlapping,
/// and degenerate triangles need no special case: their collinear edges bound a band.
/// @brief The triangle's projection along one axis against squares of one size: the three
/// edge functions TriangleBoxTester uses for that axis. On its own it decides boxes whose
/// extent along the axis contains the whole triangle (a triangle one voxel thick that way):
/// then the box and the triangle meet exactly when their projections do.
class TriangleProjection
{
public:
    TriangleProjection() = default;
    /// @param size edge length of the squares (and boxes) that will be tested.
    TriangleProjection(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c, double size, int axis);

    /// @brief Whether the projections overlap for the square with corner (u, v) on axes
    /// (axis + 1) % 3 and (axis + 2) % 3 (the square's own edges are the caller's bounds).
    bool overlaps(double u, double v) const
    {
        for (int i = 0; i < 3; ++i)
            if (m_nu[i] * u + m_nv[i] * v + m_d[i] < 0.0)
                return false;
        return true;
    }

private:
    double m_nu[3] = {}, m_nv[3] = {}, m_d[3] = {};
};

inline TriangleProjection::TriangleProjection(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c, double size, int axis)
{
    const glm::dvec3 v[3] = {a, b, c};
    const glm::dvec3 e[3] = {b - a, c - b, a - c};
    const int u = (axis + 1) % 3, w = (axis + 2) % 3;
    // The normal's component along the axis, from the same cross product as the plane's.
    const double nAxis = e[0][u] * (c - a)[w] - e[0][w] * (c - a)[u];
    const double sign = nAxis >= 0.0 ? 1.0 : -1.0;
    for (int i = 0; i < 3; ++i) {
        m_nu[i] = -e[i][w] * sign;
        m_nv[i] = e[i][u] * sign;
        m_d[i] = -(m_nu[i] * v[i][u] + m_nv[i] * v[i][w]) + std::max(0.0, size * m_nu[i]) + std::max(0.0, size * m_nv[i]);
    }
}

class TriangleBoxTester
{
public:
    /// @param size edge length of the boxes that will be tested.
    TriangleBoxTester(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c, double size);

    /// @brief Whether the triangle's plane meets the box [lo, lo + size].
    bool plane(const glm::dvec3 &lo) const
    {
        const double np = m_n.x * lo.x + m_n.y * lo.y + m_n.z * lo.z;
        return (np + m_d1) * (np + m_d2) <= 0.0;
    }
    /// @brief Whether the projections along @p axis of the triangle and the box overlap;
    /// (u, v) = the box corner on axes (axis + 1) % 3 and (axis + 2) % 3.
    bool projection(int axis, double u, double v) const { return m_projections[axis].overlaps(u, v); }
    /// @brief Plane and all three projections (the box normals are the caller's).
    bool overlapsInRange(const glm::dvec3 &lo) const
    {
        return plane(lo) && projection(0, lo.y, lo.z) && projection(1, lo.z, lo.x) && projection(2, lo.x, lo.y);
    }

private:
    glm::dvec3 m_n;
    double m_d1, m_d2;
    TriangleProjection m_projections[3];
};

/// @brief The point of triangle (a, b, c) closest to @p p, as barycentric weights of b and c.
void closestPointBarycentric(const glm::dvec3 &p, const glm::dvec3 &a, const glm::dvec3 &b,
                             const glm::dvec3 &c, double &wb, double &wc);

} // namespace voxsmith
