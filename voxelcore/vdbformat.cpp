#include "vdbformat.h"

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include "colour.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <QFileInfo>
#include <QSaveFile>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <mutex>
#include <ostream>
#include <streambuf>

namespace voxsmith {

namespace {

void initOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

/// A seekable std::streambuf over a QIODevice, so that OpenVDB can write its seekable file
/// layout through QSaveFile (temporary file, atomic rename on commit, write errors kept).
class DeviceStreamBuf final : public std::streambuf
{
public:
    explicit DeviceStreamBuf(QIODevice &device) : m_device(device) { setp(m_buffer, m_buffer + sizeof(m_buffer)); }
    bool failed() const { return m_failed; }

protected:
    int_type overflow(int_type c) override
    {
        if (!flush())
            return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char *s, std::streamsize n) override
    {
        if (n <= epptr() - pptr()) {
            std::memcpy(pptr(), s, std::size_t(n));
            pbump(int(n));
            return n;
        }
        if (!flush())
            return 0;
        if (!write(s, n))
            return 0;
        return n;
    }
    int sync() override { return flush() ? 0 : -1; }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override
    {
        if (!flush())
            return pos_type(off_type(-1));
        const qint64 target = dir == std::ios_base::beg ? qint64(off)
            : dir == std::ios_base::cur                ? m_device.pos() + qint64(off)
                                                       : m_device.size() + qint64(off);
        if (target < 0 || !m_device.seek(target))
            return pos_type(off_type(-1));
        return pos_type(off_type(target));
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode which) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, which);
    }

private:
    bool write(const char *data, qint64 n)
    {
        while (n > 0 && !m_failed) {
            const qint64 w = m_device.write(data, n);
            if (w <= 0)
                m_failed = true;
            data += w, n -= w;
        }
        return !m_failed;
    }
    bool flush()
    {
        const qint64 n = pptr() - pbase();
        const bool ok = n == 0 || write(pbase(), n);
        setp(m_buffer, m_buffer + sizeof(m_buffer));
        return ok;
    }

    QIODevice &m_device;
    char m_buffer[1 << 16];
    bool m_failed = false;
};

/// Archive's seekable writer is protected; io::File would write through an std::ofstream whose
/// errors it never checks, so a full disk would go unnoticed.
class SeekableArchive final : public openvdb::io::Archive
{
public:
    void writeTo(std::ostream &os, const openvdb::GridCPtrVec &grids, const openvdb::MetaMap &meta) const
    {
        Archive::write(os, grids, /*seekable=*/true, meta);
    }
};

openvdb::math::Transform::Ptr transformOf(const GridSpec &spec)
{
    auto xf = openvdb::math::Transform::createLinearTransform(spec.voxelSize);
    // OpenVDB's index (i, j, k) is the centre of voxel (i, j, k).
    const glm::dvec3 centre0 = spec.origin + 0.5 * spec.voxelSize;
    xf->postTranslate(openvdb::Vec3d(centre0.x, centre0.y, centre0.z));
    return xf;
}

/// One leaf per block, built in parallel (blocks use OpenVDB's leaf layout, so offsets carry
/// over as they are), then linked into the tree in block order.
template<typename GridT, typename F>
typename GridT::Ptr buildGrid(const VoxelGrid &grid, const openvdb::math::Transform::Ptr &xf, const char *name, F &&value)
{
    using LeafT = typename GridT::TreeType::LeafNodeType;
    using ValueT = typename GridT::ValueType;
    auto out = GridT::create(ValueT(openvdb::zeroVal<ValueT>()));
    out->setTransform(xf);
    out->setName(name);
    const auto &blocks = grid.blocks();
    std::vector<LeafT *> leaves(blocks.size(), nullptr);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, blocks.size(), 64), [&](const auto &r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const glm::ivec3 o = blocks[i]->origin();
            auto *leaf = new LeafT(openvdb::Coord(o.x, o.y, o.z), openvdb::zeroVal<ValueT>(), false);
            blocks[i]->forEachOn([&](int offset, const VoxelAttributes &a) { leaf->setValueOn(openvdb::Index(offset), value(a)); });
            leaves[i] = leaf;
        }
    });
    auto &tree = out->tree();
    for (LeafT *leaf : leaves)
        tree.addLeaf(leaf); // the tree owns it from here on
    return out;
}

} // namespace

bool VdbFormat::write(const VoxelGrid &grid, const QString &path, Interrupter &interrupter)
{
    initOpenVdb();
    interrupter.start("Writing OpenVDB file");
    struct End { Interrupter &i; ~End() { i.end(); } } end{interrupter};
    const QFileInfo target(path);
    if (target.exists() && target.isDir()) {
        setError(QStringLiteral("cannot write %1: it is a folder").arg(path));
        return false;
    }
    QFileInfo dir(target.absolutePath());
    if (!dir.exists()) {
        setError(QStringLiteral("cannot write %1: the folder %2 does not exist").arg(path, dir.filePath()));
        return false;
    }
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly)) {
        setError(QStringLiteral("cannot write %1: %2").arg(path, file.errorString()));
        return false;
    }
    try {
        const auto xf = transformOf(grid.spec());
        openvdb::GridCPtrVec grids;
        auto density = buildGrid<openvdb::FloatGrid>(grid, xf, "density", [](const VoxelAttributes &) { return 1.0f; });
        density->setGridClass(openvdb::GRID_FOG_VOLUME);
        grids.push_back(density);
        if (interrupter.wasInterrupted(30)) {
            file.cancelWriting();
            setError(QStringLiteral("writing %1 was cancelled").arg(path));
            return false;
        }
        if (grid.hasColour()) {
            const auto &lut = srgb8ToLinearTable();
            auto cd = buildGrid<openvdb::Vec3SGrid>(grid, xf, "Cd", [&](const VoxelAttributes &a) {
                return openvdb::Vec3s(lut[a.colour.r], lut[a.colour.g], lut[a.colour.b]);
            });
            cd->setVectorType(openvdb::VEC_INVARIANT);
            grids.push_back(cd);
        }
        if (grid.hasNormals()) {
            auto normal = buildGrid<openvdb::Vec3SGrid>(grid, xf, "normal", [](const VoxelAttributes &a) {
                const glm::vec3 n = decodeNormal(a.normal);
                return openvdb::Vec3s(n.x, n.y, n.z);
            });
            normal->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE);
            grids.push_back(normal);
        }
        if (interrupter.wasInterrupted(60)) {
            file.cancelWriting();
            setError(QStringLiteral("writing %1 was cancelled").arg(path));
            return false;
        }
        openvdb::MetaMap meta;
        for (auto it = grid.metadata().cbegin(); it != grid.metadata().cend(); ++it)
            meta.insertMeta(it.key().toStdString(), openvdb::StringMetadata(it.value().toStdString()));
        meta.insertMeta("voxsmith_version", openvdb::StringMetadata(VOXSMITH_VERSION));
        const glm::ivec3 d = grid.spec().dims;
        meta.insertMeta("voxsmith_dims", openvdb::Vec3IMetadata(openvdb::Vec3i(d.x, d.y, d.z)));
        // OpenVDB's own statistics pass walks every voxel of every grid (a quarter of the
        // write time); the bounds and counts readers look at are known already.
        if (const auto bounds = grid.activeBounds()) {
            for (const auto &g : grids) {
                auto mg = std::const_pointer_cast<openvdb::GridBase>(g);
                mg->insertMeta(openvdb::GridBase::META_FILE_BBOX_MIN, openvdb::Vec3IMetadata(openvdb::Vec3i(bounds->first.x, bounds->first.y, bounds->first.z)));
                mg->insertMeta(openvdb::GridBase::META_FILE_BBOX_MAX, openvdb::Vec3IMetadata(openvdb::Vec3i(bounds->second.x, bounds->second.y, bounds->second.z)));
                mg->insertMeta(openvdb::GridBase::META_FILE_VOXEL_COUNT, openvdb::Int64Metadata(openvdb::Int64(grid.voxelCount())));
            }
        }
        DeviceStreamBuf buf(file);
        std::ostream os(&buf);
        SeekableArchive archive;
        archive.setGridStatsMetadataEnabled(false);
        archive.writeTo(os, grids, meta);
        os.flush();
        if (buf.failed() || !os.good()) {
            const QString why = file.errorString();
            file.cancelWriting();
            setError(QStringLiteral("cannot write %1: %2").arg(path, why.isEmpty() ? QStringLiteral("write error") : why));
            return false;
        }
    } catch (const std::bad_alloc &) {
        file.cancelWriting();
        setError(QStringLiteral("cannot write %1: out of memory").arg(path));
        return false;
    } catch (const std::exception &e) {
        file.cancelWriting();
        setError(QStringLiteral("cannot write %1: %2").arg(path, QString::fromUtf8(e.what())));
        return false;
    }
    if (!file.commit()) {
        setError(QStringLiteral("cannot write %1: %2").arg(path, file.errorString()));
        return false;
    }
    return true;
}

std::unique_ptr<VoxelGrid> VdbFormat::read(const QString &path, Interrupter &interrupter)
{
    initOpenVdb();
    interrupter.start("Reading OpenVDB file");
    struct End { Interrupter &i; ~End() { i.end(); } } end{interrupter};
    const QFileInfo fi(path);
    if (!fi.isFile()) {
        setError(QStringLiteral("cannot read %1: no such file").arg(path));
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
            setError(QStringLiteral("cannot read %1: it has no float grid (looked for 'density')").arg(path));
            return nullptr;
        }
        auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
        const openvdb::math::Transform &xf = density->transform();
        const openvdb::Vec3d vs = xf.voxelSize();
        if (!xf.isLinear() || !xf.hasUniformScale() || !(vs.x() > 0.0) || !std::isfinite(vs.x())) {
            setError(QStringLiteral("cannot read %1: only grids with a uniform, axis-aligned transform are supported").arg(path));
            return nullptr;
        }
        const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c)
                if (r != c && std::abs(m(r, c)) > 1e-9 * vs.x()) {
                    setError(QStringLiteral("cannot read %1: rotated grids are not supported").arg(path));
                    return nullptr;
                }
        const openvdb::Index64 active = density->activeVoxelCount();
        if (active > MaxReadVoxels) {
            setError(QStringLiteral("cannot read %1: %2 voxels is more than %3").arg(path).arg(active).arg(MaxReadVoxels));
            return nullptr;
        }
        if (interrupter.wasInterrupted(40)) {
            setError(QStringLiteral("reading %1 was cancelled").arg(path));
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
            setError(QStringLiteral("cannot read %1: the grid spans %2x%3x%4 voxels, more than %5 along an axis")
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
                    setError(QStringLiteral("reading %1 was cancelled").arg(path));
                    return nullptr;
                }
            }
        }
        grid->sortBlocks();
        return grid;
    } catch (const std::bad_alloc &) {
        setError(QStringLiteral("cannot read %1: out of memory").arg(path));
    } catch (const openvdb::Exception &e) {
        setError(QStringLiteral("cannot read %1: %2").arg(path, QString::fromUtf8(e.what())));
    } catch (const std::exception &e) {
        setError(QStringLiteral("cannot read %1: %2").arg(path, QString::fromUtf8(e.what())));
    }
    return nullptr;
}

} // namespace voxsmith
