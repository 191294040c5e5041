#include "meshtovolume.h"

#include "grid/gridspec.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/MeshToVolume.h>

#include <QFile>

#include <chrono>

namespace voxsmith::bench {

namespace {
PeerResult convert(const TriangleMesh &mesh, int resolution, const QString &path, bool fog)
{
    openvdb::initialize();
    using Clock = std::chrono::steady_clock;
    const GridSpec spec = GridSpec::fit(mesh.bounds(), resolution);
    std::vector<openvdb::Vec3s> points(mesh.vertexCount());
    for (std::size_t i = 0; i < points.size(); ++i)
        points[i] = openvdb::Vec3s(mesh.positions()[i].x, mesh.positions()[i].y, mesh.positions()[i].z);
    std::vector<openvdb::Vec3I> triangles(mesh.triangleCount());
    for (std::size_t t = 0; t < triangles.size(); ++t)
        triangles[t] = openvdb::Vec3I(mesh.indices()[3 * t], mesh.indices()[3 * t + 1], mesh.indices()[3 * t + 2]);
    PeerResult r;
    const auto t0 = Clock::now();
    auto xf = openvdb::math::Transform::createLinearTransform(spec.voxelSize);
    openvdb::FloatGrid::Ptr grid = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xf, points, triangles, 3.0f);
    if (fog)
        openvdb::tools::sdfToFogVolume(*grid);
    r.convertSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
    r.activeVoxels = grid->activeVoxelCount();
    const auto t1 = Clock::now();
    openvdb::io::File file(QFile::encodeName(path).toStdString());
    file.write({grid});
    file.close();
    r.writeSeconds = std::chrono::duration<double>(Clock::now() - t1).count();
    return r;
}

} // namespace

PeerResult meshToVolume(const TriangleMesh &mesh, int resolution, const QString &path) { return convert(mesh, resolution, path, false); }
PeerResult meshToFog(const TriangleMesh &mesh, int resolution, const QString &path) { return convert(mesh, resolution, path, true); }

} // namespace voxsmith::bench
