#include "formats/openvdbreader.h"

#include "grid/colour.h"
#include "formats/vdbformat.h"
#include "formats/vdbhelper.h"
#include "grid/voxelblock.h"

#include <tbb/parallel_for.h>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <QFile>
#include <QFileInfo>
#include <QStringList>

#include <algorithm>
#include <cstring>
#include <mutex>
#include <optional>
#include <type_traits>

namespace voxsmith {

namespace {

/// OpenVDB reads on past the end of a file with whatever its lengths then hold: a file cut to
/// 64 bytes made it take 24 GB under AddressSanitizer, and a grid count or string length
/// changed by one byte made it allocate and clear gigabytes for names, grid after grid. So
/// before OpenVDB sees a file, what it reads with lengths is walked, each length checked
/// against the file and each name and count against a cap (MaxName, MaxEntries): the header,
/// the file's metadata, the grid descriptors (each grid's name, type and offsets, as
/// io::Archive::readHeader, MetaMap::readMeta and io::GridDescriptor::read read them) and each
/// grid's metadata and transform type. A file written as a stream has no offsets to walk by
/// (its grids follow one another, the next descriptor after a tree): one grid is walked, more
/// are refused. The trees themselves
/// are OpenVDB's to read, in the .vdb helper. Returns why the file cannot be read, or nothing.
QString badStructure(const QString &path)
{
    // Names of grids, types and metadata are words (OpenVDB's own are under 64 bytes); files
    // from Houdini and Blender hold tens of grids and metadata entries.
    constexpr std::uint32_t MaxName = 1024;
    constexpr std::int32_t MaxEntries = 4096;
    QFile f(path);
    if (!f.open(QIODevice::ReadOnly))
        return QString();
    const qint64 size = f.size();
    if (size < 8)
        return QStringLiteral("not an OpenVDB file");
    const uchar *mapped = f.map(0, size);
    if (!mapped)
        return QString(); // OpenVDB's to read, then
    const char *begin = reinterpret_cast<const char *>(mapped);
    qint64 at = 0;
    QString capped; // why a name or count was refused
    auto take = [&](qint64 n) {
        if (n < 0 || n > size - at)
            return false;
        at += n;
        return true;
    };
    auto int32 = [&](std::int32_t &v) {
        if (size - at < 4)
            return false;
        std::memcpy(&v, begin + at, 4);
        return take(4);
    };
    auto int64 = [&](std::int64_t &v) {
        if (size - at < 8)
            return false;
        std::memcpy(&v, begin + at, 8);
        return take(8);
    };
    auto string = [&](std::uint32_t max) { // openvdb::readString: a 32-bit length, then the bytes
        std::int32_t n = 0;
        if (!int32(n))
            return false;
        if (std::uint32_t(n) > max) {
            capped = QStringLiteral("it holds a name %1 bytes long (names of up to %2 bytes are read)").arg(std::uint32_t(n)).arg(max);
            return false;
        }
        return take(qint64(std::uint32_t(n)));
    };
    auto count = [&](std::int32_t &n, const char *what) {
        if (!int32(n) || n < 0)
            return false;
        if (n > MaxEntries) {
            capped = QStringLiteral("it holds %1 %2 (up to %3 are read)").arg(n).arg(QLatin1String(what)).arg(MaxEntries);
            return false;
        }
        return true;
    };
    auto metadata = [&] { // MetaMap::readMeta: a count, then name, type and sized value each
        std::int32_t entries = 0;
        if (!count(entries, "metadata entries"))
            return false;
        for (std::int32_t i = 0; i < entries; ++i) {
            std::int32_t n = 0;
            if (!string(MaxName) || !string(MaxName) || !int32(n) || !take(qint64(std::uint32_t(n))))
                return false;
        }
        return true;
    };
    auto failed = [&](const QString &why) { return capped.isEmpty() ? why : capped; };
    const QString cut = QStringLiteral("the file ends inside its header");
    if (std::memcmp(begin, " BDV\0\0\0\0", 8) != 0)
        return QStringLiteral("not an OpenVDB file");
    std::int32_t version = 0;
    take(8);
    if (!int32(version))
        return cut;
    if (version < 222) // older headers differ (compression flags, UUIDs); OpenVDB alone reads them
        return QString();
    if (!take(8) || size - at < 1) // library version
        return cut;
    const bool offsets = begin[at] != 0; // false: written to a stream, grids one after another
    if (!take(1) || !take(36) || !metadata()) // UUID, the file's metadata
        return failed(cut);
    std::int32_t grids = 0;
    if (!count(grids, "grids"))
        return failed(cut);
    if (!offsets) {
        // Written to a stream, as our level sets are: each descriptor (its offsets 0) right
        // before its grid, the next after the grid's tree, which only OpenVDB can walk. One
        // grid is walked as far as lengths go; more are refused.
        if (grids > 1)
            return QStringLiteral("it holds %1 grids written as a stream, without the places of its grids, which Voxsmith does not read "
                                  "(the .vdb files Houdini, Blender and OpenVDB's tools save have them)").arg(grids);
        std::int64_t unused = 0;
        if (grids == 1 && !(string(MaxName) && string(MaxName) && string(MaxName) && int64(unused) && int64(unused) && int64(unused)
                            && take(4) && metadata() && string(MaxName)))
            return failed(QStringLiteral("the description of grid 1 runs past the end of the file"));
        return QString();
    }
    for (std::int32_t i = 0; i < grids; ++i) {
        const qint64 start = at;
        std::int64_t gridPos = 0, blockPos = 0, endPos = 0;
        if (!string(MaxName) || !string(MaxName) || !string(MaxName) || !int64(gridPos) || !int64(blockPos) || !int64(endPos))
            return failed(QStringLiteral("the description of grid %1 runs past the end of the file").arg(i + 1));
        // Each grid lies after its descriptor, and the next descriptor after the grid.
        if (gridPos < at || blockPos < gridPos || endPos < blockPos || endPos > size || endPos <= start)
            return QStringLiteral("grid %1 lies outside the file").arg(i + 1);
        at = gridPos;
        if (!take(4) || !metadata() || !string(MaxName)) // compression, the grid's metadata, transform type
            return failed(QStringLiteral("the description of grid %1 runs past its data").arg(i + 1));
        if (at > blockPos)
            return QStringLiteral("the description of grid %1 runs past its data").arg(i + 1);
        at = endPos;
    }
    return QString();
}

void initializeOpenVdb()
{
    // OpenVDB's type registry, on the first read rather than at program start.
    static std::once_flag initialized;
    std::call_once(initialized, [] { openvdb::initialize(); });
}

VdbGridInfo::Role roleOf(const openvdb::GridBase &g)
{
    using Role = VdbGridInfo::Role;
    const std::string type = g.valueType();
    // A document's layers name their sets "layer/density", "layer/Cd", ...: the role is the
    // last part's.
    const QString full = QString::fromStdString(g.getName());
    const QString name = full.mid(full.lastIndexOf(QLatin1Char('/')) + 1);
    if (type == "float" || type == "double" || type == "bool" || type == "mask" || type == "int32" || type == "int64")
        return Role::Shape;
    const bool vec = type == "vec3s" || type == "vec3d";
    if (vec && (name == QLatin1String("Cd") || name.compare(QLatin1String("color"), Qt::CaseInsensitive) == 0
                || name.compare(QLatin1String("colour"), Qt::CaseInsensitive) == 0))
        return Role::Colour;
    if (vec && (name == QLatin1String("normal") || name == QLatin1String("N")))
        return Role::Normal;
    if (type == "vec3i" && name == QLatin1String(VdbFormat::AttributesGrid))
        return Role::Attributes;
    return Role::None;
}

QString className(const openvdb::GridBase &g)
{
    switch (g.getGridClass()) {
    case openvdb::GRID_LEVEL_SET: return QStringLiteral("level set");
    case openvdb::GRID_FOG_VOLUME: return QStringLiteral("fog volume");
    case openvdb::GRID_STAGGERED: return QStringLiteral("staggered");
    default: return QString();
    }
}

VdbFileInfo describe(openvdb::io::File &file)
{
    VdbFileInfo info;
    if (openvdb::MetaMap::Ptr meta = file.getMetadata())
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it)
            if (it->second)
                info.metadata[QString::fromStdString(it->first)] = QString::fromStdString(it->second->str());
    const openvdb::GridPtrVecPtr described = file.readAllGridMetadata(); // held: the loop reads it
    for (const openvdb::GridBase::Ptr &g : *described) {
        VdbGridInfo gi;
        gi.name = QString::fromStdString(g->getName());
        gi.valueType = QString::fromStdString(g->valueType());
        gi.gridClass = className(*g);
        if (const auto count = g->getMetadata<openvdb::Int64Metadata>(openvdb::GridBase::META_FILE_VOXEL_COUNT))
            gi.activeVoxels = std::uint64_t(std::max<openvdb::Int64>(0, count->value()));
        gi.role = roleOf(*g);
        info.grids.push_back(gi);
    }
    return info;
}

/// The transform checks: a uniform, axis-aligned linear map.
QString checkTransform(const openvdb::math::Transform &xf)
{
    const openvdb::Vec3d vs = xf.voxelSize();
    if (!xf.isLinear() || !xf.hasUniformScale() || !(vs.x() > 0.0) || !std::isfinite(vs.x()))
        return QStringLiteral("only grids with a uniform, axis-aligned transform are supported");
    const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
            if (r != c && std::abs(m(r, c)) > 1e-9 * vs.x())
                return QStringLiteral("rotated grids are not supported");
    return QString();
}

/// @brief Calls f(coord) for each voxel of a shape grid: active voxels with active tiles
/// expanded, or for a level set the inside voxels with an outside 6-neighbour. Returns
/// false when the interrupter stopped it.
template<typename GridT, typename F, typename T>
bool forEachShapeVoxel(const GridT &grid, Interrupter &interrupter, std::uint64_t expected, const F &f, const T &tile)
{
    using ValueT = typename GridT::ValueType;
    std::uint64_t n = 0;
    auto tick = [&] {
        return (++n & 0xfffff) != 0 || !interrupter.wasInterrupted(40 + int(60 * std::min<std::uint64_t>(n, expected) / std::max<std::uint64_t>(1, expected)));
    };
    if constexpr (std::is_floating_point_v<ValueT>) {
        if (grid.getGridClass() == openvdb::GRID_LEVEL_SET) {
            auto acc = grid.getConstAccessor();
            static const openvdb::Coord steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
            for (auto it = grid.cbeginValueOn(); it; ++it) {
                openvdb::CoordBBox box;
                it.getBoundingBox(box);
                for (auto c = box.begin(); c; ++c) {
                    if (!(acc.getValue(*c) <= ValueT(0)))
                        continue;
                    bool outside = false;
                    for (const openvdb::Coord &s : steps)
                        outside = outside || acc.getValue(*c + s) > ValueT(0);
                    if (outside)
                        f(*c);
                    if (!tick())
                        return false;
                }
            }
            return true;
        }
    }
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        openvdb::CoordBBox box;
        it.getBoundingBox(box);
        if (!it.isVoxelValue() && tile(box))
            continue;
        for (auto c = box.begin(); c; ++c) {
            f(*c);
            if (!tick())
                return false;
        }
    }
    return true;
}

/// A voxel of our attributes grid (VdbFormat::AttributesGrid): packed colour, normal code,
/// sample count.
VoxelAttributes exactAttributes(const openvdb::Vec3i &e)
{
    return {unpackRgba8(std::uint32_t(e.x())), std::uint32_t(e.y()), std::uint32_t(e.z())};
}

/// A vector grid sampled as glm::vec3, whichever precision it has.
class VectorSampler
{
public:
    VectorSampler() = default;
    explicit VectorSampler(const openvdb::GridBase::Ptr &g)
    {
        if (auto s = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g)) {
            m_s = s;
            m_sAcc.emplace(s->getConstAccessor());
        } else if (auto d = openvdb::gridPtrCast<openvdb::Vec3DGrid>(g)) {
            m_d = d;
            m_dAcc.emplace(d->getConstAccessor());
        }
    }
    explicit operator bool() const { return m_sAcc || m_dAcc; }
    glm::vec3 operator()(const openvdb::Coord &c)
    {
        if (m_sAcc) {
            const openvdb::Vec3s v = m_sAcc->getValue(c);
            return {v.x(), v.y(), v.z()};
        }
        const openvdb::Vec3d v = m_dAcc->getValue(c);
        return {float(v.x()), float(v.y()), float(v.z())};
    }

private:
    openvdb::Vec3SGrid::ConstPtr m_s;
    openvdb::Vec3DGrid::ConstPtr m_d;
    std::optional<openvdb::Vec3SGrid::ConstAccessor> m_sAcc;
    std::optional<openvdb::Vec3DGrid::ConstAccessor> m_dAcc;
};

/// Reading one .vdb into a grid, in stages (read() runs them). Each stage returns false with
/// error() set: Cancelled when the interrupter stopped it, Input otherwise.
class VdbFileReader
{
public:
    VdbFileReader(const QString &path, Interrupter &interrupter)
        : m_path(path), m_interrupter(interrupter), m_file(QFile::encodeName(path).toStdString())
    {
    }
    const Error &error() const { return m_error; }

    /// Opens the file and reads the shape grid @p shapeName (the file's default when empty);
    /// refuses a grid that is not a shape, has a bad transform or more voxels than we read.
    bool readShape(const QString &shapeName)
    {
        m_file.open(/*delayLoad=*/false);
        m_info = describe(m_file);
        m_name = shapeName.isEmpty() ? m_info.defaultShapeGrid() : shapeName;
        if (m_name.isEmpty())
            return fail(m_info.whyNoShape());
        const auto described = std::find_if(m_info.grids.begin(), m_info.grids.end(), [&](const VdbGridInfo &g) { return g.name == m_name; });
        if (described == m_info.grids.end())
            return fail(QStringLiteral("it has no grid named '%1'").arg(m_name));
        m_valueType = described->valueType;
        if (described->role != VdbGridInfo::Role::Shape)
            return fail(QStringLiteral("grid '%1' holds %2 values; Voxsmith takes voxels from float, double, integer, bool and mask grids")
                            .arg(m_name, m_valueType));
        m_base = m_file.readGrid(m_name.toStdString());
        if (const QString bad = checkTransform(m_base->transform()); !bad.isEmpty())
            return fail(QStringLiteral("grid '%1': %2").arg(m_name, bad));
        m_active = m_base->activeVoxelCount();
        // Leaf voxels cost memory each; tiles (a solid's interior) only per 8^3 block.
        m_leafVoxels = m_base->baseTree().activeLeafVoxelCount();
        if (m_leafVoxels > VdbFormat::MaxReadVoxels || (m_active - std::min(m_active, m_leafVoxels)) / 512 > VdbFormat::MaxReadVoxels / 16)
            return fail(QStringLiteral("grid '%1' has %2 voxels, more than %3").arg(m_name).arg(m_active).arg(VdbFormat::MaxReadVoxels));
        return !m_interrupter.wasInterrupted(40) || cancelled();
    }

    /// Where the voxels go: the grid's spec, and the shift from the file's indices to ours.
    bool place()
    {
        openvdb::CoordBBox bbox;
        if (isLevelSet()) {
            // The band reaches outside the surface: the grid is the surface voxels' bounds.
            auto noTiles = [](const openvdb::CoordBBox &) { return false; };
            if (!visited(forEachVoxel([&](const openvdb::Coord &c) { bbox.expand(c); }, noTiles)))
                return false;
        } else {
            bbox = m_base->evalActiveVoxelBoundingBox();
        }
        glm::ivec3 dims(1);
        if (!bbox.empty()) {
            m_shift = glm::ivec3(bbox.min().x(), bbox.min().y(), bbox.min().z());
            // In 64 bits: a box from -2^31 to 2^31 - 1 overflows CoordBBox::dim().
            std::int64_t extent[3];
            for (int a = 0; a < 3; ++a)
                extent[a] = std::int64_t(bbox.max()[a]) - std::int64_t(bbox.min()[a]) + 1;
            if (*std::max_element(extent, extent + 3) > GridSpec::MaxResolution)
                return fail(QStringLiteral("the grid spans %1x%2x%3 voxels, more than %4 along an axis")
                                .arg(extent[0]).arg(extent[1]).arg(extent[2]).arg(GridSpec::MaxResolution));
            dims = glm::ivec3(int(extent[0]), int(extent[1]), int(extent[2]));
        }
        // Our own files keep their grid as written: index 0 stays 0 and the dims are stored.
        if (openvdb::MetaMap::Ptr meta = m_file.getMetadata()) {
            const auto stored = meta->getMetadata<openvdb::Vec3IMetadata>("voxsmith_dims");
            if (stored && m_shift.x >= 0 && m_shift.y >= 0 && m_shift.z >= 0) {
                const openvdb::Vec3i d = stored->value();
                const glm::ivec3 sd(d.x(), d.y(), d.z());
                if (glm::all(glm::greaterThanEqual(sd, m_shift + dims)) && glm::all(glm::lessThanEqual(sd, glm::ivec3(GridSpec::MaxResolution)))) {
                    dims = sd;
                    m_shift = glm::ivec3(0);
                }
            }
        }
        if (glm::any(glm::greaterThan(dims, glm::ivec3(GridSpec::MaxResolution))))
            return fail(QStringLiteral("the grid spans %1x%2x%3 voxels, more than %4 along an axis").arg(dims.x).arg(dims.y).arg(dims.z).arg(GridSpec::MaxResolution));
        const openvdb::math::Transform &xf = m_base->transform();
        m_spec.voxelSize = xf.voxelSize().x();
        m_spec.dims = dims;
        const openvdb::Vec3d c0 = xf.indexToWorld(openvdb::Coord(m_shift.x, m_shift.y, m_shift.z));
        m_spec.origin = glm::dvec3(c0.x(), c0.y(), c0.z()) - 0.5 * m_spec.voxelSize;
        return true;
    }

    /// The attribute grids that share the shape's transform (others would put colours on the
    /// wrong voxels).
    void readAttributes()
    {
        for (const VdbGridInfo &g : m_info.grids) {
            using Role = VdbGridInfo::Role;
            const bool wanted = (g.role == Role::Colour && !m_colour) || (g.role == Role::Normal && !m_normal) || (g.role == Role::Attributes && !m_exact);
            // The shape grid's own set: the grids whose names begin as its name does.
            if (!wanted || g.name.left(g.name.lastIndexOf(QLatin1Char('/')) + 1) != m_name.left(m_name.lastIndexOf(QLatin1Char('/')) + 1))
                continue;
            openvdb::GridBase::Ptr attr = m_file.readGrid(g.name.toStdString());
            if (!(attr->transform() == m_base->transform()))
                continue;
            if (g.role == Role::Colour)
                m_colour = VectorSampler(attr);
            else if (g.role == Role::Normal)
                m_normal = VectorSampler(attr);
            else
                m_exact = openvdb::gridPtrCast<openvdb::Vec3IGrid>(attr);
        }
        if (m_exact)
            m_exactAcc.emplace(m_exact->getConstAccessor());
    }

    /// What the grid takes once read, before any voxel is: 12 bytes for each voxel with
    /// attributes of its own and about 200 for each 8^3 block. Active tiles stay one value per
    /// block where the blocks line up and no colour or normal grid gives their voxels values of
    /// their own; otherwise each of their voxels costs as a leaf voxel does (a 9 KB file of
    /// 1023 active 128^3 tiles beside a colour grid would take 26 GB).
    /// The voxels that will hold attributes of their own (leaf voxels, and tiles' voxels
    /// where they are expanded).
    std::uint64_t ownVoxels() const
    {
        const std::uint64_t tileVoxels = m_active - std::min(m_active, m_leafVoxels);
        const bool expandTiles = !isLevelSet() && (m_colour || m_normal || !aligned()); // a level set's tiles: inside, not read
        return m_leafVoxels + (expandTiles ? tileVoxels : 0);
    }

    bool fitsInMemory()
    {
        const std::uint64_t tileVoxels = m_active - std::min(m_active, m_leafVoxels);
        const std::uint64_t ownVoxels = this->ownVoxels();
        const std::uint64_t blocks = m_base->baseTree().leafCount() + tileVoxels / 512;
        const double needed = VoxelFormat::gridBytes(ownVoxels, blocks);
        if (ownVoxels > VdbFormat::MaxReadVoxels || needed > double(vdbhelper::memoryBudget()))
            return fail(QStringLiteral("grid '%1' has %2 active voxels, which would take about %3 GB once read; a grid may take at most half of this machine's memory, %4 GB")
                            .arg(m_name).arg(m_active).arg(needed / 1e9, 0, 'f', 1).arg(double(vdbhelper::memoryBudget()) / 1e9, 0, 'f', 1));
        return true;
    }

    /// The voxels, with their attributes, into a new grid; null when a stage failed.
    std::unique_ptr<VoxelGrid> readVoxels()
    {
        auto grid = std::make_unique<VoxelGrid>(m_spec);
        grid->setHasColour(bool(m_colour));
        grid->setHasNormals(bool(m_normal));
        for (auto it = m_info.metadata.cbegin(); it != m_info.metadata.cend(); ++it)
            if (it.key() != QLatin1String("voxsmith_dims") && it.key() != QLatin1String("voxsmith_version"))
                grid->metadata()[it.key()] = it.value();
        // Another program's file: up is its writer's, where the writer is known.
        if (!hasDeclaredUpAxis(*grid))
            if (const std::optional<int> up = upAxisOfCreator(grid->metadata().value(QStringLiteral("creator"))))
                setModelUpAxis(*grid, *up);
        VoxelGrid::Accessor acc = grid->accessor();
        auto add = [&](const openvdb::Coord &c) { acc.setVoxel(glm::ivec3(c.x(), c.y(), c.z()) - m_shift, attributesAt(c)); };
        std::vector<std::unique_ptr<VoxelBlock>> tiles;
        auto tile = [&](const openvdb::CoordBBox &box) { return takeTile(box, tiles, add); };
        const std::optional<bool> done = forEachVoxel(add, tile);
        for (auto &t : tiles)
            grid->insertBlock(std::move(t));
        if (!visited(done))
            return nullptr;
        grid->sortBlocks();
        // A solid's surface blocks hold its interior value many times over: shared, as the fill
        // made them (the count of voxels does not change).
        tbb::parallel_for(std::size_t(0), grid->blocks().size(), [&](std::size_t i) { grid->blocks()[i]->compact(); });
        return grid;
    }

private:
    bool fail(const QString &message)
    {
        m_error = makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(m_path, message));
        return false;
    }
    bool cancelled()
    {
        m_error = makeError(Error::Kind::Cancelled, QStringLiteral("reading %1 was cancelled").arg(m_path));
        return false;
    }
    /// forEachVoxel()'s answer as a stage's: nothing for a type not handled, false when cancelled.
    bool visited(std::optional<bool> done)
    {
        if (!done)
            return fail(QStringLiteral("grid '%1' has a type this build cannot read (%2)").arg(m_name, m_valueType));
        return *done || cancelled();
    }
    bool isLevelSet() const { return m_base->getGridClass() == openvdb::GRID_LEVEL_SET; }
    bool aligned() const { return glm::all(glm::equal(m_shift & 7, glm::ivec3(0))); }

    /// Every shape voxel, by grid type; tile(box) may take an active tile whole (true).
    /// False when cancelled, nothing for a type not handled.
    template<typename F, typename T>
    std::optional<bool> forEachVoxel(const F &f, const T &tile)
    {
        if (auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(m_base))
            return forEachShapeVoxel(*g, m_interrupter, m_active, f, tile);
        if (auto g = openvdb::gridPtrCast<openvdb::DoubleGrid>(m_base))
            return forEachShapeVoxel(*g, m_interrupter, m_active, f, tile);
        if (auto g = openvdb::gridPtrCast<openvdb::BoolGrid>(m_base))
            return forEachShapeVoxel(*g, m_interrupter, m_active, f, tile);
        if (auto g = openvdb::gridPtrCast<openvdb::MaskGrid>(m_base))
            return forEachShapeVoxel(*g, m_interrupter, m_active, f, tile);
        if (auto g = openvdb::gridPtrCast<openvdb::Int32Grid>(m_base))
            return forEachShapeVoxel(*g, m_interrupter, m_active, f, tile);
        if (auto g = openvdb::gridPtrCast<openvdb::Int64Grid>(m_base))
            return forEachShapeVoxel(*g, m_interrupter, m_active, f, tile);
        return std::nullopt;
    }

    /// The attributes of the voxel at @p c: the exact ones where the file has them, else
    /// sampled from the colour and normal grids.
    VoxelAttributes attributesAt(const openvdb::Coord &c)
    {
        VoxelAttributes a;
        openvdb::Vec3i e;
        if (m_exactAcc && m_exactAcc->probeValue(c, e))
            return exactAttributes(e);
        a.samples = 1;
        if (m_colour)
            a.colour = encodeRgba8(glm::vec4(m_colour(c), 1.0f));
        if (m_normal)
            a.normal = encodeNormal(m_normal(c));
        return a;
    }

    /// The attributes every voxel of the 8^3 block at @p c shares, if they are one value
    /// there: a tile of the exact attribute grid, or no attribute grids at all.
    std::optional<VoxelAttributes> uniformAt(const openvdb::Coord &c)
    {
        if (m_exactAcc) {
            openvdb::Vec3i e;
            const int leafDepth = int(openvdb::Vec3IGrid::TreeType::DEPTH) - 1;
            if (!m_exactAcc->probeValue(c, e) || m_exactAcc->getValueDepth(c) >= leafDepth)
                return std::nullopt;
            return exactAttributes(e);
        }
        if (m_colour || m_normal)
            return std::nullopt;
        VoxelAttributes a;
        a.samples = 1;
        return a;
    }

    /// An active tile stays one value per 8^3 block (a solid's interior) where the blocks line
    /// up with the grid and the attributes are one value there too (into @p tiles); its other
    /// blocks go voxel by voxel through @p add. False: not taken, visit its voxels.
    template<typename Add>
    bool takeTile(const openvdb::CoordBBox &box, std::vector<std::unique_ptr<VoxelBlock>> &tiles, const Add &add)
    {
        if (!aligned() || (box.min().x() & 7) || (box.min().y() & 7) || (box.min().z() & 7) || (box.dim().x() & 7))
            return false;
        if (!uniformAt(box.min()))
            return false;
        for (int x = box.min().x(); x <= box.max().x(); x += 8)
            for (int y = box.min().y(); y <= box.max().y(); y += 8)
                for (int z = box.min().z(); z <= box.max().z(); z += 8) {
                    const openvdb::Coord c(x, y, z);
                    if (const std::optional<VoxelAttributes> a = uniformAt(c)) {
                        auto b = std::make_unique<VoxelBlock>(glm::ivec3(x, y, z) - m_shift);
                        b->fillTile(*a);
                        tiles.push_back(std::move(b));
                    } else {
                        for (auto v = openvdb::CoordBBox(c, c.offsetBy(7)).begin(); v; ++v)
                            add(*v);
                    }
                }
        return true;
    }

    QString m_path;
    Interrupter &m_interrupter;
    openvdb::io::File m_file;
    Error m_error;
    VdbFileInfo m_info;
    QString m_name, m_valueType;
    openvdb::GridBase::Ptr m_base;
    openvdb::Index64 m_active = 0, m_leafVoxels = 0;
    glm::ivec3 m_shift{0};
    GridSpec m_spec;
    VectorSampler m_colour, m_normal;
    openvdb::Vec3IGrid::ConstPtr m_exact;
    std::optional<openvdb::Vec3IGrid::ConstAccessor> m_exactAcc;
};

/// Reads @p path into a grid, or returns null with @p error set (Cancelled when @p interrupter
/// stopped it, Input otherwise).
std::unique_ptr<VoxelGrid> readVdbFile(const QString &path, const QString &shapeName, Interrupter &interrupter, Error &error)
{
    initializeOpenVdb();
    if (!QFileInfo(path).isFile()) {
        error = makeError(Error::Kind::Input, QStringLiteral("cannot read %1: no such file").arg(path));
        return nullptr;
    }
    interrupter.reading(std::uint64_t(QFileInfo(path).size()));
    if (const QString bad = badStructure(path); !bad.isEmpty()) {
        error = makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, bad));
        return nullptr;
    }
    VdbFileReader reader(path, interrupter);
    std::unique_ptr<VoxelGrid> grid;
    if (reader.readShape(shapeName) && reader.place()) {
        reader.readAttributes();
        if (reader.fitsInMemory()) {
            interrupter.reading(8 * reader.ownVoxels()); // their work, past the file's: time for it
            grid = reader.readVoxels();
        }
    }
    if (!grid)
        error = reader.error();
    return grid;
}

/// Runs @p f, turning OpenVDB's and the standard library's exceptions into @p error: the
/// edge of the module that calls OpenVDB.
template<typename F>
auto guarded(const QString &path, Error &error, F &&f) -> decltype(f())
{
    try {
        return f();
    } catch (const std::bad_alloc &) {
        error = makeError(Error::Kind::Limit, QStringLiteral("cannot read %1: out of memory").arg(path));
    } catch (const openvdb::Exception &e) {
        error = makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, QString::fromUtf8(e.what())));
    } catch (const std::exception &e) {
        error = makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, QString::fromUtf8(e.what())));
    }
    return {};
}

Result<VoxelGrid> readDefault(const QString &path, Interrupter &interrupter) { return readVdb(path, QString(), interrupter); }

} // namespace

void installOpenVdbReader()
{
    VdbFormat::setOpenVdb(openVdbFunctions());
}

VdbFormat::OpenVdb openVdbFunctions()
{
    VdbFormat::OpenVdb f;
    f.read = &readDefault;
    f.writeLevelSet = &writeOpenVdbLevelSet;
    f.inspect = [](const QString &path) { return inspectVdb(path); };
    return f;
}

Result<VdbFileInfo> inspectVdbInProcess(const QString &path)
{
    initializeOpenVdb();
    Error error;
    if (!QFileInfo(path).isFile())
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: no such file").arg(path));
    if (const QString bad = badStructure(path); !bad.isEmpty())
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, bad));
    std::optional<VdbFileInfo> info = guarded(path, error, [&]() -> std::optional<VdbFileInfo> {
        openvdb::io::File file(QFile::encodeName(path).toStdString());
        file.open(/*delayLoad=*/false);
        return describe(file);
    });
    if (!info)
        return error;
    return std::move(*info);
}

Result<VoxelGrid> readVdbInProcess(const QString &path, const QString &shapeGrid, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Reading OpenVDB file");
    Error error;
    std::unique_ptr<VoxelGrid> grid = guarded(path, error, [&] { return readVdbFile(path, shapeGrid, interrupter, error); });
    if (!grid)
        return error;
    return std::move(*grid);
}

Result<VdbFileInfo> inspectVdb(const QString &path)
{
    NullInterrupter none;
    return inspectVdb(path, none);
}

Result<VdbFileInfo> inspectVdb(const QString &path, Interrupter &interrupter)
{
    if (const QString helper = vdbhelper::helper(); !helper.isEmpty())
        return vdbhelper::inspect(helper, path, interrupter);
    return inspectVdbInProcess(path);
}

Result<VoxelGrid> readVdb(const QString &path, const QString &shapeGrid, Interrupter &interrupter)
{
    if (const QString helper = vdbhelper::helper(); !helper.isEmpty())
        return vdbhelper::read(helper, path, shapeGrid, interrupter);
    // Read here, the grid gets the checks the helper's answer gets.
    Result<VoxelGrid> grid = readVdbInProcess(path, shapeGrid, interrupter);
    if (grid && !vdbhelper::isSound(grid.value()))
        return makeError(Error::Kind::Internal, QStringLiteral("cannot read %1: OpenVDB's reading of it gave voxels outside its grid "
                                                               "(a fault in Voxsmith, not necessarily in the file)").arg(path));
    return grid;
}

} // namespace voxsmith
