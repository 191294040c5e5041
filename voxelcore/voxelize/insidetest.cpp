#include "voxelize/insidetest.h"

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <functional>
#include <numbers>

namespace voxsmith {

namespace {
constexpr std::uint32_t LeafSize = 8;

/// Solid angle of triangle (a, b, c) seen from the origin, signed: positive when the origin
/// is behind the triangle's counter-clockwise face (Van Oosterom and Strackee 1983).
double solidAngle(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c)
{
    const double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    const double det = glm::dot(a, glm::cross(b, c));
    const double den = la * lb * lc + glm::dot(a, b) * lc + glm::dot(b, c) * la + glm::dot(c, a) * lb;
    return 2.0 * std::atan2(det, den);
}

bool rayHitsBox(const glm::dvec3 &o, const glm::dvec3 &inv, const glm::dvec3 &lo, const glm::dvec3 &hi)
{
    double t0 = 0.0, t1 = 1e300;
    for (int k = 0; k < 3; ++k) {
        double a = (lo[k] - o[k]) * inv[k], b = (hi[k] - o[k]) * inv[k];
        if (a > b)
            std::swap(a, b);
        t0 = std::max(t0, a), t1 = std::min(t1, b);
        if (t0 > t1)
            return false;
    }
    return true;
}

/// Moller-Trumbore: whether the ray o + t d, t > 0, crosses the triangle.
bool rayHitsTriangle(const glm::dvec3 &o, const glm::dvec3 &d, const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c)
{
    const glm::dvec3 e1 = b - a, e2 = c - a;
    const glm::dvec3 p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (det == 0.0)
        return false;
    const double inv = 1.0 / det;
    const glm::dvec3 s = o - a;
    const double u = glm::dot(s, p) * inv;
    if (u < 0.0 || u > 1.0)
        return false;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) * inv;
    if (v < 0.0 || u + v > 1.0)
        return false;
    return glm::dot(e2, q) * inv > 0.0;
}
} // namespace

InsideTest::InsideTest(std::vector<glm::dvec3> positions, const std::vector<std::uint32_t> &indices) : m_points(std::move(positions))
{
    auto finite = [](const glm::dvec3 &v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
    m_tris.reserve(indices.size() / 3);
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        const std::uint32_t i0 = indices[t], i1 = indices[t + 1], i2 = indices[t + 2];
        if (i0 >= m_points.size() || i1 >= m_points.size() || i2 >= m_points.size())
            continue;
        if (finite(m_points[i0]) && finite(m_points[i1]) && finite(m_points[i2]))
            m_tris.push_back({i0, i1, i2});
    }
}

void InsideTest::buildTree()
{
    if (!m_nodes.empty() || m_tris.empty())
        return;
    std::vector<glm::dvec3> centroids(m_tris.size());
    for (std::size_t i = 0; i < m_tris.size(); ++i)
        centroids[i] = (a(i) + b(i) + c(i)) / 3.0;
    m_nodes.reserve(4 * m_tris.size() / LeafSize + 2);
    m_order.resize(m_tris.size());
    for (std::size_t i = 0; i < m_order.size(); ++i)
        m_order[i] = std::uint32_t(i);
    build(0, std::uint32_t(m_tris.size()), centroids);
    std::vector<Tri> sorted(m_tris.size());
    for (std::size_t i = 0; i < m_order.size(); ++i)
        sorted[i] = m_tris[m_order[i]];
    m_tris = std::move(sorted);
    m_order = {};
}

std::uint32_t InsideTest::build(std::uint32_t first, std::uint32_t count, std::vector<glm::dvec3> &centroids)
{
    // m_order (the triangles' order in the tree) is rearranged in place; m_tris follows it
    // once the tree is built.
    const std::uint32_t id = std::uint32_t(m_nodes.size());
    m_nodes.emplace_back();
    glm::dvec3 lo(1e300), hi(-1e300), cmin(1e300), cmax(-1e300), weighted(0.0), areaNormal(0.0);
    double area = 0.0;
    for (std::uint32_t i = first; i < first + count; ++i) {
        const std::uint32_t t = m_order[i];
        const glm::dvec3 &ta = a(t), &tb = b(t), &tc = c(t);
        lo = glm::min(lo, glm::min(ta, glm::min(tb, tc)));
        hi = glm::max(hi, glm::max(ta, glm::max(tb, tc)));
        cmin = glm::min(cmin, centroids[t]), cmax = glm::max(cmax, centroids[t]);
        const glm::dvec3 n = 0.5 * glm::cross(tb - ta, tc - ta);
        const double a = glm::length(n);
        areaNormal += n;
        weighted += a * centroids[t];
        area += a;
    }
    Node node;
    node.lo = lo, node.hi = hi;
    node.areaNormal = areaNormal;
    node.centre = area > 0.0 ? weighted / area : 0.5 * (lo + hi);
    for (int c = 0; c < 8; ++c) {
        const glm::dvec3 corner(c & 1 ? hi.x : lo.x, c & 2 ? hi.y : lo.y, c & 4 ? hi.z : lo.z);
        node.radius = std::max(node.radius, glm::length(corner - node.centre));
    }
    if (count <= LeafSize) {
        node.first = first, node.count = count;
        m_nodes[id] = node;
        return id;
    }
    const glm::dvec3 ext = cmax - cmin;
    const int axis = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
    const std::uint32_t half = count / 2;
    std::nth_element(m_order.begin() + first, m_order.begin() + first + half, m_order.begin() + first + count,
                     [&](std::uint32_t x, std::uint32_t y) { return centroids[x][axis] < centroids[y][axis]; });
    node.left = build(first, half, centroids);
    node.right = build(first + half, count - half, centroids);
    m_nodes[id] = node;
    return id;
}

template<typename T, typename Far, typename Term>
T InsideTest::sum(const Far &far, const Term &term) const
{
    if (m_nodes.empty()) {
        // No tree: every triangle, in parallel (for a handful of points).
        return tbb::parallel_reduce(
            tbb::blocked_range<std::size_t>(0, m_tris.size(), 1 << 12), T(0),
            [&](const tbb::blocked_range<std::size_t> &r, T acc) {
                for (std::size_t i = r.begin(); i != r.end(); ++i)
                    acc += term(i);
                return acc;
            },
            std::plus<T>());
    }
    T acc(0);
    std::array<std::uint32_t, 128> stack;
    int top = 0;
    stack[std::size_t(top++)] = 0;
    while (top > 0) {
        const Node &n = m_nodes[stack[std::size_t(--top)]];
        if (far(n, acc))
            continue;
        if (n.count > 0) {
            for (std::uint32_t i = n.first; i < n.first + n.count; ++i)
                acc += term(i);
        } else {
            stack[std::size_t(top++)] = n.left;
            stack[std::size_t(top++)] = n.right;
        }
    }
    return acc;
}

double InsideTest::windingNumber(const glm::dvec3 &p, double beta) const
{
    const auto dipole = [&](const Node &n, double &acc) {
        const glm::dvec3 d = n.centre - p;
        const double dist = glm::length(d);
        if (dist <= beta * n.radius)
            return false;
        acc += glm::dot(d, n.areaNormal) / (dist * dist * dist);
        return true;
    };
    const auto exact = [&](std::size_t i) { return solidAngle(a(i) - p, b(i) - p, c(i) - p); };
    return sum<double>(dipole, exact) / (4.0 * std::numbers::pi);
}

double InsideTest::windingNumber(const glm::dvec3 &p) const
{
    return windingNumber(p, Beta);
}

bool InsideTest::windingInside(const glm::dvec3 &p) const
{
    const double coarse = windingNumber(p, CoarseBeta);
    if (std::abs(coarse - 0.5) >= CoarseMargin)
        return coarse > 0.5;
    return windingNumber(p) > 0.5;
}

int InsideTest::crossings(const glm::dvec3 &p, const glm::dvec3 &dir) const
{
    const glm::dvec3 inv(1.0 / dir.x, 1.0 / dir.y, 1.0 / dir.z);
    const auto missed = [&](const Node &n, int &) { return !rayHitsBox(p, inv, n.lo, n.hi); };
    const auto hit = [&](std::size_t i) { return int(rayHitsTriangle(p, dir, a(i), b(i), c(i))); };
    return sum<int>(missed, hit);
}

bool InsideTest::parityInside(const glm::dvec3 &p) const
{
    // Directions with no simple ratio between components: rays do not run along the
    // axis-aligned edges and faces that voxel-friendly meshes are full of.
    static const glm::dvec3 dirs[3] = {glm::normalize(glm::dvec3(1.0, 0.3137, 0.1729)),
                                       glm::normalize(glm::dvec3(-0.2411, 1.0, 0.4123)),
                                       glm::normalize(glm::dvec3(0.1931, -0.3719, -1.0))};
    int odd = 0;
    for (const glm::dvec3 &d : dirs)
        odd += crossings(p, d) & 1;
    return odd >= 2;
}

std::size_t InsideTest::memoryUsage() const
{
    return m_points.capacity() * sizeof(glm::dvec3) + m_tris.capacity() * sizeof(Tri) + m_nodes.capacity() * sizeof(Node);
}

MeshTopology InsideTest::topology(const std::vector<glm::vec3> &positions, const std::vector<std::uint32_t> &indices)
{
    // Weld by position, to a millionth of the mesh's size: meshes put "one" vertex at several
    // points a rounding error apart (a sphere's poles, seams of separately exported parts).
    const std::size_t nv = positions.size();
    glm::dvec3 lo(1e300), hi(-1e300);
    for (const glm::vec3 &p : positions)
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z))
            lo = glm::min(lo, glm::dvec3(p)), hi = glm::max(hi, glm::dvec3(p));
    const double cell = nv && hi.x >= lo.x ? std::max(1e-6 * glm::length(hi - lo), 1e-30) : 1.0;
    struct Keyed { std::array<std::int64_t, 3> key; std::uint32_t vertex; };
    std::vector<Keyed> keyed(nv);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto &r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const glm::dvec3 q = glm::round((glm::dvec3(positions[i]) - lo) / cell);
            keyed[i] = {{std::isfinite(q.x) ? std::int64_t(q.x) : -1, std::isfinite(q.y) ? std::int64_t(q.y) : -1,
                         std::isfinite(q.z) ? std::int64_t(q.z) : -1}, std::uint32_t(i)};
        }
    });
    tbb::parallel_sort(keyed.begin(), keyed.end(), [](const Keyed &a, const Keyed &b) { return a.key < b.key; });
    std::vector<std::uint32_t> weld(nv);
    std::uint32_t id = 0;
    for (std::size_t i = 0; i < nv; ++i) {
        if (i > 0 && keyed[i].key != keyed[i - 1].key)
            ++id;
        weld[keyed[i].vertex] = id;
    }
    keyed = {};
    // Each face's edges in one word: (low << 32 | high) << 1, plus 1 for high->low. Welded
    // ids are below 2^31 (vertices are counted in 32 bits), so it fits in 64 bits.
    std::vector<std::uint64_t> edges;
    edges.reserve(indices.size());
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i0 = indices[t + std::size_t(k)], i1 = indices[t + std::size_t((k + 1) % 3)];
            if (i0 >= nv || i1 >= nv)
                continue;
            const std::uint32_t a = weld[i0], b = weld[i1];
            if (a == b)
                continue; // a degenerate edge bounds nothing
            const std::uint64_t key = a < b ? (std::uint64_t(a) << 31 | b) : (std::uint64_t(b) << 31 | a);
            edges.push_back(key << 1 | (a < b ? 0u : 1u));
        }
    }
    weld = {};
    tbb::parallel_sort(edges.begin(), edges.end());
    MeshTopology top;
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i;
        int sum = 0;
        for (; j < edges.size() && (edges[j] >> 1) == (edges[i] >> 1); ++j)
            sum += edges[j] & 1u ? -1 : 1;
        ++top.edges;
        if ((j - i) % 2)
            ++top.openEdges;
        else if (sum != 0)
            ++top.misorientedEdges;
        i = j;
    }
    return top;
}

} // namespace voxsmith
