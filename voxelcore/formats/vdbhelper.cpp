#include "formats/vdbhelper.h"

#include "formats/voxelformat.h"

#include <QFileInfo>

#include <glm/common.hpp>
#include <glm/vector_relational.hpp>

#include <cmath>

namespace voxsmith::vdbhelper {

namespace {

using helperprocess::Reader;
using helperprocess::Writer;
using helperprocess::readHeader;
using helperprocess::writeHeader;

constexpr char InfoMagic[8] = {'V', 'X', 'S', 'V', 'D', 'B', 'I', '1'};
constexpr char GridMagic[8] = {'V', 'X', 'S', 'G', 'R', 'I', 'D', '1'};

Error malformed()
{
    return makeError(Error::Kind::Internal, QStringLiteral("the .vdb helper's answer is malformed"));
}

void writeMap(Writer &w, const QMap<QString, QString> &map)
{
    w.pod(std::uint64_t(map.size()));
    for (auto it = map.cbegin(); it != map.cend(); ++it) {
        w.string(it.key());
        w.string(it.value());
    }
}

QMap<QString, QString> readMap(Reader &r)
{
    QMap<QString, QString> map;
    const std::uint64_t n = r.count(16);
    for (std::uint64_t i = 0; r.ok() && i < n; ++i) {
        const QString key = r.string();
        map[key] = r.string();
    }
    return map;
}

} // namespace

QString helper()
{
    static const QString found = helperprocess::find(FileName);
    return found;
}

std::uint64_t memoryBudget() { return VoxelFormat::readBudget(); }

helperprocess::Limits limits()
{
    helperprocess::Limits l;
    l.memoryBytes = (std::uint64_t(5) << 29) + memoryBudget();
    // 2 s, and 2 s per MiB past the first of the file and of the voxels it makes (8 bytes'
    // worth each, readVdbInProcess()): OpenVDB and the copy into our grid read about 7 MiB/s
    // of our own files (2 under AddressSanitizer). Reading the descriptions alone takes
    // milliseconds.
    l.seconds = 2.0;
    l.secondsPerMiB = 2.0;
    return l;
}

void encode(const Result<VdbFileInfo> &result, Writer &w)
{
    writeHeader(w, InfoMagic, result ? nullptr : &result.error());
    if (!result)
        return;
    const VdbFileInfo &info = result.value();
    writeMap(w, info.metadata);
    w.pod(std::uint64_t(info.grids.size()));
    for (const VdbGridInfo &g : info.grids) {
        w.string(g.name);
        w.string(g.valueType);
        w.string(g.gridClass);
        w.pod(g.activeVoxels);
        w.pod(std::int32_t(g.role));
    }
}

Result<VdbFileInfo> decodeInfo(const char *data, std::size_t size)
{
    Reader r(data, size);
    if (Result<void> header = readHeader(r, InfoMagic, malformed()); !header)
        return header.error();
    VdbFileInfo info;
    info.metadata = readMap(r);
    const std::uint64_t grids = r.count(28);
    for (std::uint64_t i = 0; r.ok() && i < grids; ++i) {
        VdbGridInfo g;
        g.name = r.string();
        g.valueType = r.string();
        g.gridClass = r.string();
        g.activeVoxels = r.pod<std::uint64_t>();
        const auto role = r.pod<std::int32_t>();
        if (role < 0 || role > int(VdbGridInfo::Role::None))
            r.fail();
        g.role = VdbGridInfo::Role(role);
        info.grids.push_back(g);
    }
    if (!r.ok() || !r.atEnd())
        return malformed();
    return info;
}

void encode(const Result<VoxelGrid> &result, Writer &w)
{
    writeHeader(w, GridMagic, result ? nullptr : &result.error());
    if (!result)
        return;
    const VoxelGrid &grid = result.value();
    const GridSpec &spec = grid.spec();
    w.pod(spec.origin);
    w.pod(spec.voxelSize);
    w.pod(spec.dims);
    w.pod(std::uint8_t(grid.hasColour()));
    w.pod(std::uint8_t(grid.hasNormals()));
    writeMap(w, grid.metadata());
    w.pod(std::uint64_t(grid.blocks().size()));
    for (const auto &b : grid.blocks()) {
        w.pod(b->origin());
        w.pod(b->mask());
        const bool shared = b->sharedCount() > 0;
        w.pod(std::uint8_t(shared));
        if (shared) {
            w.pod(b->sharedMask());
            w.pod(b->sharedValue());
        }
        w.array(b->attributes());
    }
}

Result<VoxelGrid> decodeGrid(const char *data, std::size_t size)
{
    Reader r(data, size);
    if (Result<void> header = readHeader(r, GridMagic, malformed()); !header)
        return header.error();
    GridSpec spec;
    spec.origin = r.pod<glm::dvec3>();
    spec.voxelSize = r.pod<double>();
    spec.dims = r.pod<glm::ivec3>();
    if (!r.ok() || !isSoundSpec(spec))
        return malformed();
    VoxelGrid grid(spec);
    grid.setHasColour(r.pod<std::uint8_t>() != 0);
    grid.setHasNormals(r.pod<std::uint8_t>() != 0);
    grid.metadata() = readMap(r);
    constexpr std::size_t MinBlockBytes = sizeof(glm::ivec3) + sizeof(VoxelBlock::Mask) + 1 + 8;
    const std::uint64_t blocks = r.count(MinBlockBytes);
    for (std::uint64_t i = 0; r.ok() && i < blocks; ++i) {
        const auto origin = r.pod<glm::ivec3>();
        const auto mask = r.pod<VoxelBlock::Mask>();
        VoxelBlock::Mask shared{};
        VoxelAttributes value;
        const bool hasShared = r.pod<std::uint8_t>() != 0;
        if (hasShared) {
            shared = r.pod<VoxelBlock::Mask>();
            value = r.pod<VoxelAttributes>();
        }
        std::vector<VoxelAttributes> own = r.array<VoxelAttributes>();
        VoxelBlock::Mask ownMask{};
        bool subset = true;
        for (std::size_t w = 0; w < mask.size(); ++w) {
            subset = subset && (shared[w] & ~mask[w]) == 0;
            ownMask[w] = mask[w] & ~shared[w];
        }
        // Every block on the grid, at a multiple of 8, with one attribute per voxel it owns.
        if (!r.ok() || !subset || !isPlaced(origin, spec) || own.size() != std::size_t(VoxelBlock::countOf(ownMask)) || grid.findBlock(origin))
            return malformed();
        auto block = std::make_unique<VoxelBlock>(origin);
        block->assignPacked(ownMask, std::move(own));
        if (hasShared)
            block->fillShared(shared, value);
        grid.insertBlock(std::move(block));
    }
    if (!r.ok() || !r.atEnd())
        return malformed();
    return grid;
}

namespace {

helperprocess::Job jobFor(const QString &helper, const QString &path, QStringList options)
{
    helperprocess::Job job;
    job.program = helper;
    job.input = path;
    job.options = std::move(options);
    job.limits = limits();
    job.library = QStringLiteral("OpenVDB");
    return job;
}

/// Runs @p job and decodes its answer with @p decode; an answer that does not decode is said
/// in words, naming the file (helperprocess::badAnswer()).
template<typename T, typename Decode>
Result<T> runAndDecode(const helperprocess::Job &job, Interrupter &interrupter, const Decode &decode)
{
    Result<T> out = malformed();
    const Result<void> ran = helperprocess::run(job, interrupter, [&](const char *data, std::size_t size) { out = decode(data, size); });
    if (!ran)
        return ran.error();
    if (!out && out.error().kind == Error::Kind::Internal && out.error().message == malformed().message)
        return helperprocess::badAnswer(job);
    return out;
}

} // namespace

Result<VdbFileInfo> inspect(const QString &helper, const QString &path, Interrupter &interrupter)
{
    return runAndDecode<VdbFileInfo>(jobFor(helper, path, {QStringLiteral("--inspect")}), interrupter, decodeInfo);
}

Result<VoxelGrid> read(const QString &helper, const QString &path, const QString &shapeGrid, Interrupter &interrupter)
{
    const QStringList options = shapeGrid.isEmpty() ? QStringList() : QStringList{QStringLiteral("--grid"), shapeGrid};
    return runAndDecode<VoxelGrid>(jobFor(helper, path, options), interrupter, decodeGrid);
}

bool isSoundSpec(const GridSpec &spec)
{
    const bool finite = std::isfinite(spec.origin.x) && std::isfinite(spec.origin.y) && std::isfinite(spec.origin.z)
                        && std::isfinite(spec.voxelSize);
    return finite && spec.isValid() && !glm::any(glm::greaterThan(spec.dims, glm::ivec3(GridSpec::MaxResolution)));
}

bool isPlaced(const glm::ivec3 &origin, const GridSpec &spec)
{
    return origin == VoxelBlock::originOf(origin) && glm::all(glm::greaterThanEqual(origin, glm::ivec3(0)))
           && glm::all(glm::lessThan(origin, spec.dims));
}

bool isSound(const VoxelGrid &grid)
{
    if (!isSoundSpec(grid.spec()))
        return false;
    for (const auto &b : grid.blocks())
        if (!isPlaced(b->origin(), grid.spec()))
            return false;
    return true;
}

} // namespace voxsmith::vdbhelper
