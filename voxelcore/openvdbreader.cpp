#include "openvdbreader.h"

#include "colour.h"
#include "vdbformat.h"
#include "voxelblock.h"

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <QFile>
#include <QFileInfo>

#include <mutex>

namespace voxsmith {

namespace {

std::unique_ptr<VoxelGrid> readVdb(const QString &path, Interrupter &interrupter, QString &error)
{
    // OpenVDB's type registry, on the first read rather than at program start.
    static std::once_flag initialized;
    std::call_once(initialized, [] { openvdb::initialize(); });
    auto fail = [&error](const QString &message) { error = message; };
    interrupter.start("Reading OpenVDB file");
    struct End { Interrupter &i; ~End() { i.end(); } } end{interrupter};
    const QFileInfo fi(path);
    if (!fi.isFile()) {
        fail(QStringLiteral("cannot read %1: no such file").arg(path));
        return nullptr;
    }
    try {
        openvdb::io::File file(QFile::encodeName(path).toStdString());
        file.open(/*delayLoad=*/false);
        openvdb::MetaMap::Ptr meta = file.getMetadata();
        openvdb::GridBase::Ptr base;
        if (file.hasGrid("density"))
            base = file.readGrid("density");
        if (!base || !base->isType<openvdb::FloatGrid>()) {
            base.reset();
            openvdb::GridPtrVecPtr all = file.getGrids();
            for (const auto &g : *all)
                if (g->isType<openvdb::FloatGrid>()) {
                    base = g;
                    break;
                }
        }
        if (!base) {
            fail(QStringLiteral("cannot read %1: it has no float grid (looked for 'density')").arg(path));
            return nullptr;
        }
        auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        const openvdb::math::Transform &xf = density->transform();
        const openvdb::Vec3d vs = xf.voxelSize();
        if (!xf.isLinear() || !xf.hasUniformScale() || !(vs.x() > 0.0) || !std::isfinite(vs.x())) {
            fail(QStringLiteral("cannot read %1: only grids with a uniform, axis-aligned transform are supported").arg(path));
            return nullptr;
        }
        const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (r != c && std::abs(m(r, c)) > 1e-9 * vs.x()) {
                    fail(QStringLiteral("cannot read %1: rotated grids are not supported").arg(path));
                    return nullptr;
                }
        const openvdb::Index64 active = density->activeVoxelCount();
        if (active > VdbFormat::MaxReadVoxels) {
            fail(QStringLiteral("cannot read %1: %2 voxels is more than %3").arg(path).arg(active).arg(VdbFormat::MaxReadVoxels));
            return nullptr;
        }
        if (interrupter.wasInterrupted(40)) {
            fail(QStringLiteral("reading %1 was cancelled").arg(path));
            return nullptr;
        }
        openvdb::CoordBBox bbox = density->evalActiveVoxelBoundingBox();
        glm::ivec3 shift(0), dims(1);
        if (!bbox.empty()) {
            shift = glm::ivec3(bbox.min().x(), bbox.min().y(), bbox.min().z());
            const openvdb::Coord ext = bbox.dim();
            dims = glm::ivec3(ext.x(), ext.y(), ext.z());
        }
        // Our own files keep their grid as written: index 0 stays 0 and the dims are stored.
        if (meta) {
            const auto stored = meta->getMetadata<openvdb::Vec3IMetadata>("voxsmith_dims");
            if (stored && shift.x >= 0 && shift.y >= 0 && shift.z >= 0) {
                const openvdb::Vec3i d = stored->value();
                const glm::ivec3 sd(d.x(), d.y(), d.z());
                if (glm::all(glm::greaterThanEqual(sd, shift + dims)) && glm::all(glm::lessThanEqual(sd, glm::ivec3(GridSpec::MaxResolution)))) {
                    dims = sd;
                    shift = glm::ivec3(0);
                }
            }
        }
        if (glm::any(glm::greaterThan(dims, glm::ivec3(GridSpec::MaxResolution)))) {
            fail(QStringLiteral("cannot read %1: the grid spans %2x%3x%4 voxels, more than %5 along an axis")
                         .arg(path).arg(dims.x).arg(dims.y).arg(dims.z).arg(GridSpec::MaxResolution));
            return nullptr;
        }
        GridSpec spec;
        spec.voxelSize = vs.x();
        spec.dims = dims;
        const openvdb::Vec3d c0 = xf.indexToWorld(openvdb::Coord(shift.x, shift.y, shift.z));
        spec.origin = glm::dvec3(c0.x(), c0.y(), c0.z()) - 0.5 * spec.voxelSize;

        openvdb::Vec3SGrid::Ptr cd, normal;
        if (file.hasGrid("Cd"))
            cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("Cd"));
        if (file.hasGrid("normal"))
            normal = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("normal"));
        auto grid = std::make_unique<VoxelGrid>(spec);
        grid->setHasColour(bool(cd));
        grid->setHasNormals(bool(normal));
        if (meta)
            for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it)
                if (it->second && it->first.rfind("voxsmith_", 0) != 0)
                    grid->metadata()[QString::fromStdString(it->first)] = QString::fromStdString(it->second->str());
        auto cdAcc = cd ? std::make_unique<openvdb::Vec3SGrid::ConstAccessor>(cd->getConstAccessor()) : nullptr;
        auto nAcc = normal ? std::make_unique<openvdb::Vec3SGrid::ConstAccessor>(normal->getConstAccessor()) : nullptr;
        VoxelGrid::Accessor acc = grid->accessor();
        std::uint64_t n = 0;
        for (auto it = density->cbeginValueOn(); it; ++it) {
            // Active tiles stand for many voxels; expand them voxel by voxel (bounded above).
            openvdb::CoordBBox box;
            it.getBoundingBox(box);
            for (auto c = box.begin(); c; ++c) {
                VoxelAttributes a;
                a.samples = 1;
                if (cdAcc) {
                    const openvdb::Vec3s v = cdAcc->getValue(*c);
                    a.colour = encodeRgba8(glm::vec4(v.x(), v.y(), v.z(), 1.0f));
                }
                if (nAcc) {
                    const openvdb::Vec3s v = nAcc->getValue(*c);
                    a.normal = encodeNormal(glm::vec3(v.x(), v.y(), v.z()));
                }
                acc.setVoxel(glm::ivec3((*c).x(), (*c).y(), (*c).z()) - shift, a);
                if ((++n & 0xfffff) == 0 && interrupter.wasInterrupted(40 + int(60 * n / std::max<openvdb::Index64>(1, active)))) {
                    fail(QStringLiteral("reading %1 was cancelled").arg(path));
                    return nullptr;
                }
            }
        }
        grid->sortBlocks();
        return grid;
    } catch (const std::bad_alloc &) {
        fail(QStringLiteral("cannot read %1: out of memory").arg(path));
    } catch (const openvdb::Exception &e) {
        fail(QStringLiteral("cannot read %1: %2").arg(path, QString::fromUtf8(e.what())));
    } catch (const std::exception &e) {
        fail(QStringLiteral("cannot read %1: %2").arg(path, QString::fromUtf8(e.what())));
    }
    return nullptr;
}

} // namespace

void installOpenVdbReader()
{
    VdbFormat::setReader(&readVdb);
}

} // namespace voxsmith
