#include "voxelize/trianglebox.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>

namespace voxsmith {

namespace {
inline bool separatedOnAxis(const glm::dvec3 &axis, const glm::dvec3 &v0, const glm::dvec3 &v1,
                            const glm::dvec3 &v2, const glm::dvec3 &h)
{
    const double p0 = glm::dot(axis, v0), p1 = glm::dot(axis, v1), p2 = glm::dot(axis, v2);
    const double r = h.x * std::abs(axis.x) + h.y * std::abs(axis.y) + h.z * std::abs(axis.z);
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
}
} // namespace

bool triangleBoxOverlap(const glm::dvec3 &lo, const glm::dvec3 &size, const glm::dvec3 &a,
                        const glm::dvec3 &b, const glm::dvec3 &c)
{
    const glm::dvec3 h = size * 0.5;
    const glm::dvec3 centre = lo + h;
    const glm::dvec3 v0 = a - centre, v1 = b - centre, v2 = c - centre;
    // Box face normals: the triangle's bounding box against the box.
    for (int i = 0; i < 3; ++i)
        if (std::min({v0[i], v1[i], v2[i]}) > h[i] || std::max({v0[i], v1[i], v2[i]}) < -h[i])
            return false;
    const glm::dvec3 e0 = v1 - v0, e1 = v2 - v1, e2 = v0 - v2;
    // Triangle normal: the plane against the box.
    const glm::dvec3 n = glm::cross(e0, -e2);
    if (separatedOnAxis(n, v0, v1, v2, h))
        return false;
    // Cross products of edges and box axes.
    const glm::dvec3 edges[3] = {e0, e1, e2};
    for (const glm::dvec3 &e : edges) {
        if (separatedOnAxis(glm::dvec3(0.0, -e.z, e.y), v0, v1, v2, h))
            return false;
        if (separatedOnAxis(glm::dvec3(e.z, 0.0, -e.x), v0, v1, v2, h))
            return false;
        if (separatedOnAxis(glm::dvec3(-e.y, e.x, 0.0), v0, v1, v2, h))
            return false;
    }
    return true;
}

TriangleBoxTester::TriangleBoxTester(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c, double size)
{
    m_n = glm::cross(b - a, c - a);
    // The box corners farthest along -n and +n relative to its lower corner.
    const glm::dvec3 crit(m_n.x > 0.0 ? size : 0.0, m_n.y > 0.0 ? size : 0.0, m_n.z > 0.0 ? size : 0.0);
    m_d1 = glm::dot(m_n, crit - a);
    m_d2 = glm::dot(m_n, (glm::dvec3(size) - crit) - a);
    for (int axis = 0; axis < 3; ++axis)
        m_projections[axis] = TriangleProjection(a, b, c, size, axis);
}

void closestPointBarycentric(const glm::dvec3 &p, const glm::dvec3 &a, const glm::dvec3 &b,
                             const glm::dvec3 &c, double &wb, double &wc)
{
    // Ericson, Real-Time Collision Detection, 5.1.5.
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) { wb = 0.0, wc = 0.0; return; }
    const glm::dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) { wb = 1.0, wc = 0.0; return; }
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        const double den = d1 - d3;
        wb = den != 0.0 ? d1 / den : 0.0, wc = 0.0;
        return;
    }
    const glm::dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) { wb = 0.0, wc = 1.0; return; }
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        const double den = d2 - d6;
        wb = 0.0, wc = den != 0.0 ? d2 / den : 0.0;
        return;
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        const double den = (d4 - d3) + (d5 - d6);
        const double w = den != 0.0 ? (d4 - d3) / den : 0.0;
        wb = 1.0 - w, wc = w;
        return;
    }
    const double sum = va + vb + vc;
    if (!(std::abs(sum) > 0.0)) { wb = 0.0, wc = 0.0; return; } // degenerate triangle
    wb = vb / sum, wc = vc / sum;
}

} // namespace voxsmith
