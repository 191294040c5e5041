// Level sets for .vdb export (--vdb levelset): OpenVDB's meshToLevelSet from the triangles,
// or topologyToLevelSet from the voxels when no mesh is at hand.
#include "formats/openvdbreader.h"

#include "formats/vdbformat.h"

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/TopologyToLevelSet.h>

#include <QIODevice>

#include <mutex>
#include <sstream>

namespace voxsmith {

namespace {

/// OpenVDB's interrupter protocol, forwarding to ours.
struct Forward
{
    Interrupter &i;
    bool cancelled = false;
    void start(const char * = nullptr) {}
    void end() {}
    bool wasInterrupted(int percent = -1) { return cancelled = cancelled || i.wasInterrupted(percent); }
};

} // namespace

Result<void> writeOpenVdbLevelSet(const VoxelGrid &grid, const std::vector<glm::vec3> *positions, const std::vector<std::uint32_t> *indices,
                                  float halfWidth, QIODevice &device, Interrupter &interrupter)
{
    static std::once_flag initialized;
    std::call_once(initialized, [] { openvdb::initialize(); });
    const GridSpec &spec = grid.spec();
    // Index (i, j, k) is the centre of voxel (i, j, k), as in the fog volumes we write.
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(spec.voxelSize);
    xform->postTranslate(openvdb::Vec3d(spec.origin.x, spec.origin.y, spec.origin.z) + 0.5 * spec.voxelSize);
    Forward forward{interrupter};
    openvdb::FloatGrid::Ptr sdf;
    try {
        if (positions && indices) {
            std::vector<openvdb::Vec3s> points(positions->size());
            for (std::size_t i = 0; i < points.size(); ++i) {
                const openvdb::Vec3d p = xform->worldToIndex(openvdb::Vec3d((*positions)[i].x, (*positions)[i].y, (*positions)[i].z));
                points[i] = openvdb::Vec3s(p);
            }
            std::vector<openvdb::Vec3I> triangles(indices->size() / 3);
            for (std::size_t t = 0; t < triangles.size(); ++t)
                triangles[t] = openvdb::Vec3I((*indices)[3 * t], (*indices)[3 * t + 1], (*indices)[3 * t + 2]);
            openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> mesh(points, triangles);
            sdf = openvdb::tools::meshToVolume<openvdb::FloatGrid>(forward, mesh, *xform, halfWidth, halfWidth);
        } else {
            openvdb::MaskGrid mask(false);
            auto acc = mask.getAccessor();
            grid.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) { acc.setValueOn(openvdb::Coord(v.x, v.y, v.z)); });
            sdf = openvdb::tools::topologyToLevelSet(mask, int(halfWidth), 0, 0, 0, &forward);
            sdf->setTransform(xform);
        }
        if (forward.cancelled || interrupter.wasInterrupted())
            throw WriteCancelled{};
        sdf->setName("surface");
        sdf->setGridClass(openvdb::GRID_LEVEL_SET);
        sdf->insertMeta("voxsmith_source", openvdb::StringMetadata(positions ? "mesh" : "voxels"));
        openvdb::GridPtrVec grids{sdf};
        openvdb::MetaMap meta;
        for (auto it = grid.metadata().cbegin(); it != grid.metadata().cend(); ++it)
            meta.insertMeta(it.key().toStdString(), openvdb::StringMetadata(it.value().toStdString()));
        meta.insertMeta("voxsmith_version", openvdb::StringMetadata(VOXSMITH_VERSION));
        std::ostringstream out(std::ios_base::binary);
        openvdb::io::Stream(out).write(grids, meta);
        const std::string bytes = out.str();
        writeAll(device, bytes);
    } catch (const WriteCancelled &) {
        return makeError(Error::Kind::Cancelled, QStringLiteral("the level set was cancelled"));
    } catch (const std::bad_alloc &) {
        return makeError(Error::Kind::Limit, QStringLiteral("out of memory"));
    } catch (const std::exception &e) {
        return makeError(Error::Kind::Output, QString::fromUtf8(e.what()));
    }
    return {};
}

} // namespace voxsmith
