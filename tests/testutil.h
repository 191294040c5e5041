// Helpers shared by the tests: an independent brute-force voxelizer, voxel sets, files.
#pragma once

#include "grid/gridspec.h"
#include "mesh/trianglemesh.h"
#include "grid/voxelgrid.h"

#include <QString>
#include <QStringList>
#include <QTest>

#include <cstdint>
#include <unordered_set>
#include <vector>

namespace voxsmith::test {

using VoxelSet = std::unordered_set<std::uint64_t>;

/// Whether this is a build with AddressSanitizer or MemorySanitizer: their allocators
/// keep freed memory (in quarantine), so memory figures there say nothing about ours (and
/// they bring their own operator new).
#if defined(__SANITIZE_ADDRESS__)
#define VOXSMITH_SANITIZER_BUILD 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define VOXSMITH_SANITIZER_BUILD 1
#endif
#endif
#ifndef VOXSMITH_SANITIZER_BUILD
#define VOXSMITH_SANITIZER_BUILD 0
#endif
inline constexpr bool SanitizerBuild = VOXSMITH_SANITIZER_BUILD;

inline std::uint64_t pack(const glm::ivec3 &v)
{
    return std::uint64_t(std::uint32_t(v.x) & 0x1fffff) | (std::uint64_t(std::uint32_t(v.y) & 0x1fffff) << 21)
        | (std::uint64_t(std::uint32_t(v.z) & 0x1fffff) << 42);
}
inline glm::ivec3 unpack(std::uint64_t k)
{
    return glm::ivec3(int(k & 0x1fffff), int((k >> 21) & 0x1fffff), int((k >> 42) & 0x1fffff));
}

/// The occupied voxels of a grid.
VoxelSet voxelSet(const VoxelGrid &grid);

/// Conservative voxelization by a method independent of the voxelizer's: each triangle is
/// clipped against each candidate voxel box (Sutherland-Hodgman, closed half-spaces); a
/// voxel is set when anything is left. Boxes are grown by @p grow voxels on every side
/// (negative shrinks them), to bracket ties. Slow, for small grids.
VoxelSet bruteForceConservative(const TriangleMesh &mesh, const GridSpec &spec, double grow);

/// Voxels in a but not in b.
std::vector<glm::ivec3> difference(const VoxelSet &a, const VoxelSet &b);

/// Whether 6-connected flood fill over empty voxels from every empty voxel on the grid's
/// border reaches voxel @p inside.
bool reachableFromOutside(const VoxelSet &set, const glm::ivec3 &dims, const glm::ivec3 &inside);

/// A grid fitted to the mesh at resolution n, with @p pad empty voxels around it.
GridSpec paddedGrid(const TriangleMesh &mesh, int n, int pad);

/// Path of a file in Debian's assimp-testmodels.
QString assimpModel(const QString &relative);

/// A fresh, empty folder under the build tree for a test's files.
QString scratchDir(const QString &name);
/// Writes @p bytes to @p path (replacing it); whether every byte was written.
bool writeFile(const QString &path, const QByteArray &bytes);
/// The whole content of @p path, or an empty array if it cannot be read.
QByteArray readFile(const QString &path);
/// A closed box from @p lo to @p hi as an OBJ file (two triangles a side, facing out).
QByteArray boxObj(const glm::dvec3 &lo, const glm::dvec3 &hi);

/// While it lives, files this process writes may not grow beyond @p bytes (RLIMIT_FSIZE,
/// with SIGXFSZ ignored so that writes fail as on a full disk instead of killing the test).
class FileSizeLimit
{
public:
    explicit FileSizeLimit(std::uint64_t bytes);
    ~FileSizeLimit();
    FileSizeLimit(const FileSizeLimit &) = delete;
    FileSizeLimit &operator=(const FileSizeLimit &) = delete;
    bool isSet() const { return m_set; }

private:
    std::uint64_t m_old = 0;
    bool m_set = false;
};

} // namespace voxsmith::test

// Readable QCOMPARE failures for the types the tests compare.
namespace glm {
inline char *toString(const glm::ivec3 &v)
{
    return qstrdup(QStringLiteral("(%1, %2, %3)").arg(v.x).arg(v.y).arg(v.z).toUtf8().constData());
}
inline char *toString(const glm::dvec3 &v)
{
    return qstrdup(QStringLiteral("(%1, %2, %3)").arg(v.x, 0, 'g', 17).arg(v.y, 0, 'g', 17).arg(v.z, 0, 'g', 17).toUtf8().constData());
}
} // namespace glm
namespace voxsmith {
inline char *toString(const Rgba8 &c)
{
    return qstrdup(QStringLiteral("rgba(%1, %2, %3, %4)").arg(c.r).arg(c.g).arg(c.b).arg(c.a).toUtf8().constData());
}
} // namespace voxsmith

/// @brief QVERIFY for a voxsmith::Result: fails with the error's message.
#define QVERIFY_OK(expr)                                                                                               \
    do {                                                                                                               \
        const auto &voxsmithResult_ = (expr);                                                                          \
        QVERIFY2(voxsmithResult_.ok(), qPrintable(voxsmithResult_.ok() ? QString() : voxsmithResult_.error().message)); \
    } while (false)
