#include "testutil.h"

#include <csignal>
#include <sys/resource.h>

#include <QFile>

#include <QDir>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <deque>

namespace voxsmith::test {

VoxelSet voxelSet(const VoxelGrid &grid)
{
    VoxelSet s;
    s.reserve(grid.voxelCount());
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { s.insert(pack(p)); });
    return s;
}

namespace {
bool clippedNonEmpty(std::vector<glm::dvec3> poly, const glm::dvec3 &lo, const glm::dvec3 &hi)
{
    std::vector<glm::dvec3> out;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            out.clear();
            const std::size_t n = poly.size();
            for (std::size_t i = 0; i < n; ++i) {
                const glm::dvec3 &a = poly[i], &b = poly[(i + 1) % n];
                // Inside: lo <= x (side 0) or x <= hi (side 1).
                const double da = side == 0 ? lo[axis] - a[axis] : a[axis] - hi[axis];
                const double db = side == 0 ? lo[axis] - b[axis] : b[axis] - hi[axis];
                if (da <= 0.0)
                    out.push_back(a);
                if ((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) {
                    glm::dvec3 p = a + (b - a) * (da / (da - db));
                    p[axis] = side == 0 ? lo[axis] : hi[axis]; // exactly on the plane
                    out.push_back(p);
                }
            }
            poly.swap(out);
            if (poly.empty())
                return false;
        }
    return true;
}
} // namespace

VoxelSet bruteForceConservative(const TriangleMesh &mesh, const GridSpec &spec, double grow)
{
    VoxelSet set;
    const auto &pos = mesh.positions();
    const auto &idx = mesh.indices();
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        glm::dvec3 v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = spec.worldToIndex(glm::dvec3(pos[idx[3 * t + std::size_t(k)]]));
        const glm::dvec3 mn = glm::min(v[0], glm::min(v[1], v[2])), mx = glm::max(v[0], glm::max(v[1], v[2]));
        glm::ivec3 lo, hi;
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::max(0, int(std::floor(mn[k])) - 1);
            hi[k] = std::min(spec.dims[k] - 1, int(std::floor(mx[k])) + 1);
        }
        for (int x = lo.x; x <= hi.x; ++x)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int z = lo.z; z <= hi.z; ++z)
                    if (clippedNonEmpty({v[0], v[1], v[2]}, glm::dvec3(x, y, z) - grow, glm::dvec3(x + 1, y + 1, z + 1) + grow))
                        set.insert(pack({x, y, z}));
    }
    return set;
}

std::vector<glm::ivec3> difference(const VoxelSet &a, const VoxelSet &b)
{
    std::vector<glm::ivec3> out;
    for (std::uint64_t k : a)
        if (!b.count(k))
            out.push_back(unpack(k));
    return out;
}

bool reachableFromOutside(const VoxelSet &set, const glm::ivec3 &dims, const glm::ivec3 &inside)
{
    const std::size_t n = std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
    std::vector<char> seen(n, 0);
    auto id = [&](const glm::ivec3 &p) { return (std::size_t(p.z) * std::size_t(dims.y) + std::size_t(p.y)) * std::size_t(dims.x) + std::size_t(p.x); };
    std::deque<glm::ivec3> queue;
    for (int x = 0; x < dims.x; ++x)
        for (int y = 0; y < dims.y; ++y)
            for (int z = 0; z < dims.z; ++z) {
                const bool border = x == 0 || y == 0 || z == 0 || x == dims.x - 1 || y == dims.y - 1 || z == dims.z - 1;
                if (border && !set.count(pack({x, y, z}))) {
                    seen[id({x, y, z})] = 1;
                    queue.push_back({x, y, z});
                }
            }
    const glm::ivec3 steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    while (!queue.empty()) {
        const glm::ivec3 p = queue.front();
        queue.pop_front();
        if (p == inside)
            return true;
        for (const glm::ivec3 &s : steps) {
            const glm::ivec3 q = p + s;
            if (q.x < 0 || q.y < 0 || q.z < 0 || q.x >= dims.x || q.y >= dims.y || q.z >= dims.z)
                continue;
            if (seen[id(q)] || set.count(pack(q)))
                continue;
            seen[id(q)] = 1;
            queue.push_back(q);
        }
    }
    return false;
}

GridSpec paddedGrid(const TriangleMesh &mesh, int n, int pad)
{
    GridSpec spec = GridSpec::fit(mesh.bounds(), n);
    spec.origin -= double(pad) * spec.voxelSize;
    spec.dims += 2 * pad;
    return spec;
}

QString assimpModel(const QString &relative)
{
    return QStringLiteral(VOXSMITH_ASSIMP_MODELS "/") + relative;
}

QString scratchDir(const QString &name)
{
    QDir dir(QStringLiteral(VOXSMITH_TEST_BINARY_DIR "/scratch/") + name);
    dir.removeRecursively();
    dir.mkpath(QStringLiteral("."));
    return dir.absolutePath();
}

bool writeFile(const QString &path, const QByteArray &bytes)
{
    QFile f(path);
    return f.open(QIODevice::WriteOnly) && f.write(bytes) == bytes.size() && f.flush();
}

QByteArray readFile(const QString &path)
{
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

QByteArray boxObj(const glm::dvec3 &lo, const glm::dvec3 &hi)
{
    QByteArray obj;
    for (int c = 0; c < 8; ++c) // vertex c: bit 0 x, bit 1 y, bit 2 z (1-based below)
        obj += QStringLiteral("v %1 %2 %3\n").arg((c & 1) ? hi.x : lo.x).arg((c & 2) ? hi.y : lo.y).arg((c & 4) ? hi.z : lo.z).toUtf8();
    obj += "f 1 3 4\nf 1 4 2\nf 5 6 8\nf 5 8 7\nf 1 2 6\nf 1 6 5\nf 3 7 8\nf 3 8 4\nf 1 5 7\nf 1 7 3\nf 2 4 8\nf 2 8 6\n";
    return obj;
}

FileSizeLimit::FileSizeLimit(std::uint64_t bytes)
{
    struct rlimit limit;
    if (getrlimit(RLIMIT_FSIZE, &limit) != 0)
        return;
    m_old = limit.rlim_cur;
    std::signal(SIGXFSZ, SIG_IGN);
    limit.rlim_cur = rlim_t(bytes);
    m_set = setrlimit(RLIMIT_FSIZE, &limit) == 0;
}

FileSizeLimit::~FileSizeLimit()
{
    struct rlimit limit;
    if (m_set && getrlimit(RLIMIT_FSIZE, &limit) == 0) {
        limit.rlim_cur = rlim_t(m_old);
        setrlimit(RLIMIT_FSIZE, &limit);
    }
}

} // namespace voxsmith::test
