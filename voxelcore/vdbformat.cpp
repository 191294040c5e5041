#include "vdbformat.h"

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include "colour.h"

#include <openvdb/io/Archive.h>
#include <openvdb/io/DelayedLoadMetadata.h>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <QFileInfo>
#include <QSaveFile>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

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

openvdb::math::Transform::Ptr transformOf(const GridSpec &spec)
{
    auto xf = openvdb::math::Transform::createLinearTransform(spec.voxelSize);
    // OpenVDB's index (i, j, k) is the centre of voxel (i, j, k).
    const glm::dvec3 centre0 = spec.origin + 0.5 * spec.voxelSize;
    xf->postTranslate(openvdb::Vec3d(centre0.x, centre0.y, centre0.z));
    return xf;
}

struct WriteCancelled {};

/// @brief The blocks of a grid in the order OpenVDB's 5-4-3 tree stores its leaves: root
/// children by origin (x, then y, then z), then child-mask order inside each internal node.
class TreeLayout
{
public:
    struct Node4 { openvdb::Index offset; std::size_t begin, end; }; // leaves [begin, end)
    struct Node5 { openvdb::Coord origin; std::vector<Node4> children; };

    explicit TreeLayout(const VoxelGrid &grid)
    {
        struct Keyed { std::array<int, 5> key; const VoxelBlock *block; };
        std::vector<Keyed> keyed;
        keyed.reserve(grid.blocks().size());
        for (const auto &b : grid.blocks()) {
            const glm::ivec3 o = b->origin();
            const openvdb::Coord c(o.x, o.y, o.z);
            keyed.push_back({{c.x() & ~4095, c.y() & ~4095, c.z() & ~4095, int(Node5T::coordToOffset(c)), int(Node4T::coordToOffset(c))}, b.get()});
        }
        tbb::parallel_sort(keyed.begin(), keyed.end(), [](const Keyed &a, const Keyed &b) { return a.key < b.key; });
        leaves.reserve(keyed.size());
        for (std::size_t i = 0; i < keyed.size(); ++i) {
            const auto &k = keyed[i].key;
            if (roots.empty() || roots.back().origin != openvdb::Coord(k[0], k[1], k[2]))
                roots.push_back({openvdb::Coord(k[0], k[1], k[2]), {}});
            auto &children = roots.back().children;
            if (children.empty() || children.back().offset != openvdb::Index(k[3]))
                children.push_back({openvdb::Index(k[3]), i, i});
            children.back().end = i + 1;
            leaves.push_back(keyed[i].block);
        }
    }

    using Node4T = openvdb::FloatTree::RootNodeType::ChildNodeType::ChildNodeType;
    using Node5T = openvdb::FloatTree::RootNodeType::ChildNodeType;
    std::vector<const VoxelBlock *> leaves;
    std::vector<Node5> roots;
};

using LeafMask = openvdb::util::NodeMask<3>;

LeafMask leafMask(const VoxelBlock &block)
{
    static_assert(LeafMask::WORD_COUNT == std::tuple_size_v<VoxelBlock::Mask>);
    LeafMask m;
    for (openvdb::Index w = 0; w < LeafMask::WORD_COUNT; ++w)
        m.getWord<openvdb::Index64>(w) = block.mask()[w];
    return m;
}

/// An std::streambuf appending to a string: one per batch of leaves written in parallel.
class StringStreamBuf final : public std::streambuf
{
public:
    std::string bytes;

protected:
    int_type overflow(int_type c) override
    {
        if (!traits_type::eq_int_type(c, traits_type::eof()))
            bytes.push_back(traits_type::to_char_type(c));
        return traits_type::not_eof(c);
    }
    std::streamsize xsputn(const char *s, std::streamsize n) override
    {
        bytes.append(s, std::size_t(n));
        return n;
    }
};

/// Progress of the buffers pass over all grids of one file, checked between batches.
struct WriteProgress
{
    Interrupter &interrupter;
    std::size_t total = 1, done = 0;
    void advance(std::size_t n)
    {
        done += n;
        if (interrupter.wasInterrupted(int(100 * done / std::max<std::size_t>(1, total))))
            throw WriteCancelled{};
    }
};

/// @brief The leaves of one grid, encoded as Tree::writeBuffers() would write them.
///
/// Each leaf is its value mask, then its 512 values through io::writeCompressedValues()
/// (the stream's compression: active values only, Blosc). Leaves are encoded in parallel,
/// 256 to a part, from a scratch buffer, so no OpenVDB leaf (dense 8^3 values) is ever built;
/// the parts hold only the compressed bytes, about as much memory as the grid takes on disk.
/// The per-leaf mask kind and compressed size go to "file_delayed_load", which OpenVDB
/// writes before the tree and uses to seek past leaves.
struct EncodedBuffers
{
    std::vector<std::string> parts;
    openvdb::io::DelayedLoadMetadata delayedLoad;
};

template<typename ValueT, typename F>
EncodedBuffers encodeBuffers(const TreeLayout &layout, std::uint32_t compression, WriteProgress &progress, const F &value)
{
    const auto &leaves = layout.leaves;
    constexpr std::size_t Part = 256, Batch = 32 * Part;
    EncodedBuffers out;
    out.parts.resize((leaves.size() + Part - 1) / Part);
    out.delayedLoad.resizeMask(leaves.size());
    out.delayedLoad.resizeCompressedSize(leaves.size());
    const ValueT background = openvdb::zeroVal<ValueT>();
    for (std::size_t first = 0; first < leaves.size(); first += Batch) {
        const std::size_t last = std::min(leaves.size(), first + Batch);
        tbb::parallel_for(first / Part, (last + Part - 1) / Part, [&](std::size_t p) {
            StringStreamBuf buf;
            std::ostream part(&buf);
            openvdb::io::setDataCompression(part, compression);
            openvdb::io::setGridBackgroundValuePtr(part, &background);
            std::array<ValueT, LeafMask::SIZE> values;
            values.fill(background);
            const LeafMask noChildren;
            for (std::size_t i = p * Part, end = std::min(last, i + Part); i < end; ++i) {
                const VoxelBlock &block = *leaves[i];
                const LeafMask mask = leafMask(block);
                mask.save(part);
                block.forEachOn([&](int offset, const VoxelAttributes &a) { values[std::size_t(offset)] = value(a); });
                const std::size_t start = buf.bytes.size();
                openvdb::io::writeCompressedValues(part, values.data(), LeafMask::SIZE, mask, noChildren, false);
                block.forEachOn([&](int offset, const VoxelAttributes &) { values[std::size_t(offset)] = background; });
                // All inactive values are the background, so the leaf's bytes after its mask
                // are one kind byte (NO_MASK_OR_INACTIVE_VALS) and then the compressed values.
                out.delayedLoad.setMask(i, openvdb::io::DelayedLoadMetadata::MaskType(buf.bytes[start]));
                out.delayedLoad.setCompressedSize(i, openvdb::io::DelayedLoadMetadata::CompressedSizeType(buf.bytes.size() - start - 1));
            }
            out.parts[p] = std::move(buf.bytes);
        });
        progress.advance(last - first);
    }
    return out;
}

/// Tree::writeTopology() for the layout: buffer count, root (no tiles), then each internal
/// node's child and value masks and its (all inactive, background) tile values, then the
/// leaves' value masks, depth first.
template<typename ValueT>
void writeTopology(std::ostream &os, const TreeLayout &layout)
{
    const std::int32_t bufferCount = 1;
    os.write(reinterpret_cast<const char *>(&bufferCount), sizeof bufferCount);
    static const ValueT background = openvdb::zeroVal<ValueT>();
    os.write(reinterpret_cast<const char *>(&background), sizeof(ValueT));
    openvdb::io::setGridBackgroundValuePtr(os, &background);
    const openvdb::Index numTiles = 0, numChildren = openvdb::Index(layout.roots.size());
    os.write(reinterpret_cast<const char *>(&numTiles), sizeof numTiles);
    os.write(reinterpret_cast<const char *>(&numChildren), sizeof numChildren);
    if (numChildren == 0)
        return;
    std::vector<ValueT> tiles(TreeLayout::Node5T::NUM_VALUES, background);
    for (const auto &root : layout.roots) {
        os.write(reinterpret_cast<const char *>(root.origin.asPointer()), 3 * sizeof(openvdb::Int32));
        typename TreeLayout::Node5T::NodeMaskType child5, value5;
        for (const auto &n4 : root.children)
            child5.setOn(n4.offset);
        child5.save(os);
        value5.save(os);
        openvdb::io::writeCompressedValues(os, tiles.data(), TreeLayout::Node5T::NUM_VALUES, value5, child5, false);
        for (const auto &n4 : root.children) {
            typename TreeLayout::Node4T::NodeMaskType child4, value4;
            for (std::size_t i = n4.begin; i != n4.end; ++i) {
                const glm::ivec3 o = layout.leaves[i]->origin();
                child4.setOn(TreeLayout::Node4T::coordToOffset(openvdb::Coord(o.x, o.y, o.z)));
            }
            child4.save(os);
            value4.save(os);
            openvdb::io::writeCompressedValues(os, tiles.data(), TreeLayout::Node4T::NUM_VALUES, value4, child4, false);
            for (std::size_t i = n4.begin; i != n4.end; ++i)
                leafMask(*layout.leaves[i]).save(os);
        }
    }
}

/// @brief Writes a .vdb file the way io::Archive::write() does (seekable, no statistics
/// pass), with each grid's tree streamed from the VoxelGrid's blocks instead of an OpenVDB
/// tree. The tests check that OpenVDB, reading the file and writing it again, gives the same
/// bytes. Archive's header and per-grid compression helpers are protected, hence the subclass.
class StreamingWriter final : public openvdb::io::Archive
{
public:
    /// One output grid: an empty OpenVDB grid carrying name, class, metadata and transform,
    /// and the function from voxel attributes to its value.
    template<typename TreeT, typename F>
    struct Channel { typename openvdb::Grid<TreeT>::Ptr grid; F value; };

    template<typename... Channels>
    void write(std::ostream &os, const openvdb::MetaMap &fileMeta, const TreeLayout &layout, WriteProgress &progress,
               const Channels &...channels) const
    {
        openvdb::io::StreamMetadata::Ptr streamMeta = std::make_shared<openvdb::io::StreamMetadata>();
        openvdb::io::setStreamMetadataPtr(os, streamMeta, /*transfer=*/false);
        openvdb::io::setDataCompression(os, compression());
        openvdb::io::setWriteGridStatsMetadata(os, false);
        writeHeader(os, /*seekable=*/true);
        fileMeta.writeMeta(os);
        const std::int32_t gridCount = std::int32_t(sizeof...(Channels));
        os.write(reinterpret_cast<const char *>(&gridCount), sizeof gridCount);
        (writeGrid(os, layout, progress, channels), ...);
    }

private:
    template<typename TreeT, typename F>
    void writeGrid(std::ostream &os, const TreeLayout &layout, WriteProgress &progress, const Channel<TreeT, F> &channel) const
    {
        const auto &grid = *channel.grid;
        openvdb::io::GridDescriptor gd(grid.getName(), grid.type(), grid.saveFloatAsHalf());
        gd.writeHeader(os);
        const std::int64_t offsetPos = std::int64_t(os.tellp());
        gd.writeStreamPos(os); // placeholder, rewritten below
        gd.setGridPos(os.tellp());
        setGridCompression(os, grid);
        const EncodedBuffers buffers = encodeBuffers<typename TreeT::ValueType>(layout, openvdb::io::getDataCompression(os), progress, channel.value);
        openvdb::MetaMap meta(grid);
        meta.insertMeta(openvdb::GridBase::META_FILE_DELAYED_LOAD, buffers.delayedLoad);
        meta.writeMeta(os);
        grid.writeTransform(os);
        writeTopology<typename TreeT::ValueType>(os, layout);
        gd.setBlockPos(os.tellp());
        for (const std::string &part : buffers.parts)
            os.write(part.data(), std::streamsize(part.size()));
        gd.setEndPos(os.tellp());
        os.seekp(offsetPos, std::ios_base::beg);
        gd.writeStreamPos(os);
        gd.seekToEnd(os);
        openvdb::io::setDataCompression(os, compression()); // per-grid flags off again
    }
};

template<typename TreeT, typename F>
StreamingWriter::Channel<TreeT, F> channel(const openvdb::math::Transform::Ptr &xf, const char *name, F value)
{
    auto g = openvdb::Grid<TreeT>::create(openvdb::zeroVal<typename TreeT::ValueType>());
    g->setTransform(xf);
    g->setName(name);
    return {g, std::move(value)};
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
        if (interrupter.wasInterrupted(0))
            throw WriteCancelled{};
        const auto xf = transformOf(grid.spec());
        const TreeLayout layout(grid);
        WriteProgress progress{interrupter};
        progress.total = layout.leaves.size() * (1 + int(grid.hasColour()) + int(grid.hasNormals()));
        openvdb::MetaMap meta;
        for (auto it = grid.metadata().cbegin(); it != grid.metadata().cend(); ++it)
            meta.insertMeta(it.key().toStdString(), openvdb::StringMetadata(it.value().toStdString()));
        meta.insertMeta("voxsmith_version", openvdb::StringMetadata(VOXSMITH_VERSION));
        const glm::ivec3 d = grid.spec().dims;
        meta.insertMeta("voxsmith_dims", openvdb::Vec3IMetadata(openvdb::Vec3i(d.x, d.y, d.z)));
        // The file_* entries OpenVDB's statistics pass would add (it walks every voxel of every
        // grid); readers look at them, and they are known already.
        const auto bounds = grid.activeBounds();
        auto fileStats = [&](openvdb::GridBase &g) {
            if (!bounds)
                return;
            g.insertMeta(openvdb::GridBase::META_FILE_BBOX_MIN, openvdb::Vec3IMetadata(openvdb::Vec3i(bounds->first.x, bounds->first.y, bounds->first.z)));
            g.insertMeta(openvdb::GridBase::META_FILE_BBOX_MAX, openvdb::Vec3IMetadata(openvdb::Vec3i(bounds->second.x, bounds->second.y, bounds->second.z)));
            g.insertMeta(openvdb::GridBase::META_FILE_VOXEL_COUNT, openvdb::Int64Metadata(openvdb::Int64(grid.voxelCount())));
        };
        auto density = channel<openvdb::FloatTree>(xf, "density", [](const VoxelAttributes &) { return 1.0f; });
        density.grid->setGridClass(openvdb::GRID_FOG_VOLUME);
        fileStats(*density.grid);
        const auto &lut = srgb8ToLinearTable();
        auto cd = channel<openvdb::Vec3STree>(xf, "Cd", [&lut](const VoxelAttributes &a) {
            return openvdb::Vec3s(lut[a.colour.r], lut[a.colour.g], lut[a.colour.b]);
        });
        cd.grid->setVectorType(openvdb::VEC_INVARIANT);
        fileStats(*cd.grid);
        auto normal = channel<openvdb::Vec3STree>(xf, "normal", [](const VoxelAttributes &a) {
            const glm::vec3 n = decodeNormal(a.normal);
            return openvdb::Vec3s(n.x, n.y, n.z);
        });
        normal.grid->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE);
        fileStats(*normal.grid);

        DeviceStreamBuf buf(file);
        std::ostream os(&buf);
        StreamingWriter writer;
        if (grid.hasColour() && grid.hasNormals())
            writer.write(os, meta, layout, progress, density, cd, normal);
        else if (grid.hasColour())
            writer.write(os, meta, layout, progress, density, cd);
        else if (grid.hasNormals())
            writer.write(os, meta, layout, progress, density, normal);
        else
            writer.write(os, meta, layout, progress, density);
        os.flush();
        if (buf.failed() || !os.good()) {
            const QString why = file.errorString();
            file.cancelWriting();
            setError(QStringLiteral("cannot write %1: %2").arg(path, why.isEmpty() ? QStringLiteral("write error") : why));
            return false;
        }
    } catch (const WriteCancelled &) {
        file.cancelWriting();
        setError(QStringLiteral("writing %1 was cancelled").arg(path));
        return false;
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
