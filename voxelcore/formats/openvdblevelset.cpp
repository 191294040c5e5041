// Level sets for .vdb export (--vdb levelset): OpenVDB's meshToLevelSet from the triangles
// (its distance signed by Voxsmith's inside test where the mesh has holes), or
// topologyToLevelSet from the voxels when no mesh is at hand.
#include "formats/openvdbreader.h"

#include "counttext.h"
#include "formats/vdbformat.h"
#include "grid/voxelmask.h"
#include "voxelize/cpuvoxelizer.h"
#include "voxelize/solidfill.h"

#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/TopologyToLevelSet.h>
#include <openvdb/tree/LeafManager.h>

#include <QIODevice>

#include <cmath>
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

/// The cells of @p inside as an OpenVDB mask: a leaf per block, a tile for a full one.
openvdb::MaskGrid::Ptr maskOf(const VoxelMask &inside)
{
    openvdb::MaskGrid::Ptr mask = openvdb::MaskGrid::create(false);
    openvdb::MaskTree &tree = mask->tree();
    inside.forEachBlock([&](const glm::ivec3 &o, const VoxelMask::Bits &bits) {
        const openvdb::Coord origin(o.x, o.y, o.z);
        bool full = true;
        for (std::uint64_t w : bits)
            full = full && w == ~std::uint64_t(0);
        if (full) {
            tree.addTile(1, origin, true, true);
            return;
        }
        auto *leaf = tree.touchLeaf(origin);
        for (int w = 0; w < 8; ++w)
            for (std::uint64_t word = bits[std::size_t(w)]; word; word &= word - 1) {
                const glm::ivec3 c = VoxelMask::cellOf(o, 64 * w + __builtin_ctzll(word));
                leaf->setValueOn(openvdb::Coord(c.x, c.y, c.z));
            }
    });
    return mask;
}

/// A level set whose sign is @p inside's and whose zero surface is the mesh where the mesh
/// bounds @p inside, and @p inside's own faces where it does not (across a hole).
///
/// @p distance is the unsigned distance to the triangles (OpenVDB's, whose own sign floods in
/// through every hole of an open scan). The staircase distance to @p inside's faces
/// (topologyToLevelSet) says where the mesh is the boundary: where the two agree within
/// Agree voxels, the mesh's distance is taken, so the surface lies on the triangles, off the
/// voxel faces; elsewhere (across a hole, or near triangles inside the solid, such as eyes in a
/// head) the staircase's, so the surface closes there and no voxel is nearer zero than it is.
openvdb::FloatGrid::Ptr signByInside(const openvdb::FloatGrid &distance, const VoxelMask &inside, float halfWidth, Forward &forward)
{
    constexpr float Agree = 1.5f;
    const float voxel = float(distance.voxelSize()[0]);
    const float background = voxel * halfWidth;
    openvdb::MaskGrid::Ptr mask = maskOf(inside);
    mask->setTransform(distance.transform().copy());
    openvdb::FloatGrid::Ptr sdf = openvdb::tools::topologyToLevelSet(*mask, int(halfWidth), 0, 0, 0, &forward);
    if (forward.cancelled)
        throw WriteCancelled{};
    sdf->tree().topologyUnion(distance.tree());
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(sdf->tree());
    leaves.foreach([&](openvdb::FloatTree::LeafNodeType &leaf, std::size_t) {
        openvdb::tree::ValueAccessor<const openvdb::FloatTree> d(distance.tree());
        openvdb::tree::ValueAccessor<const openvdb::MaskTree> in(mask->tree());
        for (auto it = leaf.beginValueOn(); it; ++it) {
            const openvdb::Coord c = it.getCoord();
            const float staircase = std::min(std::abs(*it), background);
            const float mesh = d.isValueOn(c) ? std::min(std::abs(d.getValue(c)), background) : background;
            const float magnitude = std::abs(mesh - staircase) <= Agree * voxel ? mesh : staircase;
            it.setValue(in.isValueOn(c) ? -magnitude : magnitude);
            if (magnitude >= background)
                it.setValueOff();
        }
    });
    // The voxels left off take the sign of their side, as a level set's do.
    openvdb::tools::signedFloodFill(sdf->tree());
    openvdb::tools::pruneLevelSet(sdf->tree());
    return sdf;
}

/// For a mesh with holes, the cells of @p spec whose centres are inside it by the solid fill's
/// test; nothing for a closed mesh, which OpenVDB's flood from outside signs exactly.
Result<std::optional<InsideCells>> insideOfOpenMesh(const std::vector<glm::vec3> &positions, const std::vector<std::uint32_t> &indices,
                                                    const GridSpec &spec, Interrupter &interrupter)
{
    const MeshTopology topology = InsideTest::topology(positions, indices);
    if (topology.parityExact())
        return std::optional<InsideCells>();
    TriangleMesh mesh;
    mesh.positions() = positions;
    mesh.indices() = indices;
    VoxelizeOptions o;
    o.grid = spec;
    o.colour = false;
    Result<VoxelGrid> surface = CpuVoxelizer::voxelize(mesh, o, interrupter);
    if (!surface)
        return surface.error();
    Result<InsideCells> inside = SolidFill::insideCells(surface.value(), mesh, InsideMethod::Auto, interrupter);
    if (!inside)
        return inside.error();
    // A sheet's own voxels may have centres on it, where the winding number is one half
    // either way: what the fill finds beyond the surface says whether anything is enclosed.
    if (inside->report.interiorVoxels == 0)
        return makeError(Error::Kind::Input, QStringLiteral("the mesh encloses no voxel (it has %1), so a level set of it has no inside: "
                                                            "a fog volume holds its voxels")
                                                 .arg(countText(topology.openEdges, QStringLiteral("open edge"), QStringLiteral("open edges"))));
    return std::optional<InsideCells>(std::move(inside).value());
}

} // namespace

Result<QString> writeOpenVdbLevelSet(const VoxelGrid &grid, const std::vector<glm::vec3> *positions, const std::vector<std::uint32_t> *indices,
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
    QString note;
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
            Result<std::optional<InsideCells>> inside = insideOfOpenMesh(*positions, *indices, spec, interrupter);
            if (!inside)
                return inside.error();
            if (inside.value()) {
                const InsideCells &cells = *inside.value();
                note = QStringLiteral("the mesh has %1: the level set's inside is what a solid fill finds, and each hole "
                                      "is closed where that inside ends")
                           .arg(countText(cells.report.topology.openEdges, QStringLiteral("open edge"), QStringLiteral("open edges")));
                const openvdb::FloatGrid::Ptr distance = openvdb::tools::meshToVolume<openvdb::FloatGrid>(
                    forward, mesh, *xform, halfWidth, halfWidth, openvdb::tools::UNSIGNED_DISTANCE_FIELD);
                if (forward.cancelled)
                    throw WriteCancelled{};
                sdf = signByInside(*distance, cells.cells, halfWidth, forward);
            } else {
                sdf = openvdb::tools::meshToVolume<openvdb::FloatGrid>(forward, mesh, *xform, halfWidth, halfWidth);
            }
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
    return note;
}

} // namespace voxsmith
