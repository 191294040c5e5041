// binvox: https://www.patrickmin.com/binvox/binvox.html. An ASCII header ("#binvox 1",
// "dim d d d", "translate tx ty tz", "scale s", "data"), then (value, count) byte pairs
// covering the d^3 voxels with index x * d * d + z * d + y.
#include "formats/binvoxformat.h"

#include <QFile>
#include <QFileInfo>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

namespace voxsmith {

QString BinvoxFormat::description() const
{
    return QStringLiteral("occupancy for machine learning (trimesh, ShapeNet tools): a cube grid, no colours");
}

Result<WriteReport> BinvoxFormat::write(const VoxelGrid &source, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing binvox file");
    const Result<OrientedGrid> oriented = OrientedGrid::of(*this, source, options);
    if (!oriented)
        return oriented.error();
    const VoxelGrid &grid = oriented->grid();
    const GridSpec &spec = grid.spec();
    const int d = std::max({spec.dims.x, spec.dims.y, spec.dims.z, 1});
    const int words = (d + 63) / 64; // 64-bit words per y column

    Result<void> written = writeFile(path, [&](QIODevice &file) {
        const std::string head = QStringLiteral("#binvox 1\ndim %1 %1 %1\ntranslate %2 %3 %4\nscale %5\ndata\n")
                                     .arg(d)
                                     .arg(spec.origin.x, 0, 'g', 9).arg(spec.origin.y, 0, 'g', 9).arg(spec.origin.z, 0, 'g', 9)
                                     .arg(double(d) * spec.voxelSize, 0, 'g', 9)
                                     .toStdString();
        writeAll(file, head);
        // One slab of 8 x-layers at a time: bits[x][z][y], from the blocks with that x.
        std::vector<std::uint64_t> bits(std::size_t(8) * std::size_t(d) * std::size_t(words));
        std::vector<const VoxelBlock *> byX;
        std::vector<std::vector<const VoxelBlock *>> slabs(std::size_t((d + 7) / 8));
        for (const auto &b : grid.blocks())
            if (b->origin().x >= 0 && b->origin().x < d)
                slabs[std::size_t(b->origin().x / 8)].push_back(b.get());
        std::string out;
        out.reserve(1 << 20);
        int value = -1, run = 0;
        auto emit = [&](int v, std::uint64_t n) {
            while (n > 0) {
                if (v != value || run == 255) {
                    if (run > 0) {
                        out += char(value);
                        out += char(run);
                    }
                    value = v;
                    run = 0;
                }
                const std::uint64_t take = std::min<std::uint64_t>(n, std::uint64_t(255 - run));
                run += int(take);
                n -= take;
            }
        };
        for (int slab = 0; slab * 8 < d; ++slab) {
            std::fill(bits.begin(), bits.end(), 0);
            for (const VoxelBlock *b : slabs[std::size_t(slab)]) {
                const glm::ivec3 o = b->origin();
                b->forEachOn([&](int offset, const VoxelAttributes &) {
                    const glm::ivec3 v = o + VoxelBlock::localOf(offset);
                    if (v.y < 0 || v.z < 0 || v.y >= d || v.z >= d)
                        return;
                    bits[(std::size_t(v.x & 7) * std::size_t(d) + std::size_t(v.z)) * std::size_t(words) + std::size_t(v.y >> 6)] |= std::uint64_t(1) << (v.y & 63);
                });
            }
            for (int x = slab * 8; x < std::min(d, slab * 8 + 8); ++x)
                for (int z = 0; z < d; ++z) {
                    const std::uint64_t *col = &bits[(std::size_t(x & 7) * std::size_t(d) + std::size_t(z)) * std::size_t(words)];
                    int y = 0;
                    while (y < d) {
                        // The run of equal bits from y: count trailing ones or zeros.
                        const std::uint64_t w = col[y >> 6] >> (y & 63);
                        const int bit = int(w & 1);
                        const int avail = 64 - (y & 63);
                        int n = bit ? std::countr_one(w) : std::countr_zero(w);
                        n = std::min({n, avail, d - y});
                        emit(bit, std::uint64_t(n));
                        y += n;
                    }
                }
            flushWhenFull(file, out);
            if (interrupter.wasInterrupted(int(100 * slab * 8 / d)))
                throw WriteCancelled{};
        }
        if (run > 0) {
            out += char(value);
            out += char(run);
        }
        writeAll(file, out);
    });
    if (!written)
        return written.error();
    WriteReport report{{path}, {}, {}};
    if (spec.dims.x != spec.dims.y || spec.dims.y != spec.dims.z)
        report.notes << QStringLiteral("binvox grids are cubes: %1 x %2 x %3 voxels padded to %4^3").arg(spec.dims.x).arg(spec.dims.y).arg(spec.dims.z).arg(d);
    if (grid.hasColour())
        report.notes << QStringLiteral("binvox files hold no colours");
    return report;
}

namespace {

struct BlockCount
{
    std::uint64_t voxels = 0, blocks = 0;
};

/// The voxels on in @p pairs run-length pairs over a grid of @p d (x slowest, y fastest), and
/// the 8^3 blocks they touch: each row of y (one x and z) marks its runs' blocks in the bits
/// of its column of blocks.
BlockCount countBlocks(const uchar *p, std::size_t pairs, const glm::ivec3 &d)
{
    const std::uint64_t by = std::uint64_t(d.y + 7) / 8, bz = std::uint64_t(d.z + 7) / 8, bx = std::uint64_t(d.x + 7) / 8;
    const std::uint64_t wordsPerColumn = (by + 63) / 64;
    std::vector<std::uint64_t> bits(bx * bz * wordsPerColumn, 0);
    const std::uint64_t total = std::uint64_t(d.x) * std::uint64_t(d.y) * std::uint64_t(d.z);
    BlockCount c;
    std::uint64_t at = 0;
    for (std::size_t i = 0; i < pairs && at < total; ++i) {
        const std::uint64_t count = std::min<std::uint64_t>(p[2 * i + 1], total - at);
        if (p[2 * i] != 0 && count > 0) {
            c.voxels += count;
            if (c.voxels > VoxelFormat::MaxReadVoxels)
                return c; // refused whatever the blocks
            // The run, row by row.
            for (std::uint64_t k = at, end = at + count; k < end;) {
                const std::uint64_t row = k / std::uint64_t(d.y), y0 = k % std::uint64_t(d.y);
                const std::uint64_t y1 = std::min<std::uint64_t>(std::uint64_t(d.y), y0 + (end - k)) - 1;
                const std::uint64_t z = row % std::uint64_t(d.z), x = row / std::uint64_t(d.z);
                std::uint64_t *column = bits.data() + ((x / 8) * bz + z / 8) * wordsPerColumn;
                for (std::uint64_t b = y0 / 8; b <= y1 / 8; ++b)
                    column[b / 64] |= std::uint64_t(1) << (b % 64);
                k += y1 - y0 + 1;
            }
        }
        at += count;
    }
    for (std::uint64_t w : bits)
        c.blocks += std::uint64_t(std::popcount(w));
    return c;
}

} // namespace

Result<VoxelGrid> BinvoxFormat::read(const QString &path, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Reading binvox file");
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly))
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, file.errorString()));
    auto bad = [&](const QString &why) { return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, why)); };
    // The header: at most a few lines of ASCII.
    QByteArray first = file.readLine(256).trimmed();
    if (!first.startsWith("#binvox"))
        return bad(QStringLiteral("it is not a binvox file (no '#binvox' at the start)"));
    const int version = first.mid(7).trimmed().toInt();
    if (version != 1 && version != 2)
        return bad(QStringLiteral("it is binvox version '%1'; Voxsmith reads versions 1 and 2").arg(QString::fromLatin1(first.mid(7).trimmed())));
    std::optional<glm::ivec3> dims;
    glm::dvec3 translate(0.0);
    double scale = 1.0;
    bool data = false;
    for (int line = 0; line < 16 && !data && !file.atEnd(); ++line) {
        const QByteArray l = file.readLine(256).trimmed();
        const QList<QByteArray> f = l.split(' ');
        if (l == "data") {
            data = true;
        } else if (f.value(0) == "dim" && f.size() == 4) {
            bool a, b, c;
            const glm::ivec3 v(f[1].toInt(&a), f[2].toInt(&b), f[3].toInt(&c));
            if (!a || !b || !c || glm::any(glm::lessThan(v, glm::ivec3(1))))
                return bad(QStringLiteral("its dimensions '%1' are not positive whole numbers").arg(QString::fromLatin1(l)));
            if (glm::any(glm::greaterThan(v, glm::ivec3(GridSpec::MaxResolution))))
                return bad(QStringLiteral("it claims %1 x %2 x %3 voxels; Voxsmith reads at most %4 a side").arg(v.x).arg(v.y).arg(v.z).arg(GridSpec::MaxResolution));
            dims = v;
        } else if (f.value(0) == "translate" && f.size() == 4) {
            bool a, b, c;
            translate = {f[1].toDouble(&a), f[2].toDouble(&b), f[3].toDouble(&c)};
            if (!a || !b || !c || !std::isfinite(translate.x) || !std::isfinite(translate.y) || !std::isfinite(translate.z))
                return bad(QStringLiteral("its translation '%1' is not three numbers").arg(QString::fromLatin1(l)));
        } else if (f.value(0) == "scale" && f.size() == 2) {
            bool a;
            scale = f[1].toDouble(&a);
            if (!a || !(scale > 0) || !std::isfinite(scale))
                return bad(QStringLiteral("its scale '%1' is not a positive number").arg(QString::fromLatin1(l)));
        } else {
            return bad(QStringLiteral("its header line '%1' is not one binvox defines").arg(QString::fromLatin1(l.left(40))));
        }
    }
    if (!data || !dims)
        return bad(QStringLiteral("its header has no %1").arg(dims ? QStringLiteral("'data' line") : QStringLiteral("'dim' line")));
    const glm::ivec3 d = *dims;
    // The spec wants a cube; the order is x * (d.z * d.y) + z * d.y + y either way.
    GridSpec spec;
    spec.dims = d;
    spec.voxelSize = scale / double(std::max({d.x, d.y, d.z}));
    spec.origin = translate;
    VoxelGrid grid(spec);
    grid.metadata()[QStringLiteral("source")] = QFileInfo(path).fileName();
    const std::uint64_t total = std::uint64_t(d.x) * std::uint64_t(d.y) * std::uint64_t(d.z);
    const QByteArray rle = file.read(std::min<qint64>(file.size() - file.pos(), qint64(2 * total + 2)));
    const auto *p = reinterpret_cast<const uchar *>(rle.constData());
    const std::size_t pairs = std::size_t(rle.size()) / 2;
    // What the grid will take, before a voxel is made: its voxels and blocks, counted exactly
    // (a bit per block, 16 MiB at most).
    const BlockCount counted = countBlocks(p, pairs, d);
    if (counted.voxels > MaxReadVoxels)
        return bad(QStringLiteral("it has over %1 voxels on; Voxsmith reads at most that many").arg(MaxReadVoxels));
    if (const QString over = overBudget(counted.voxels, counted.blocks); !over.isEmpty())
        return bad(over);
    std::uint64_t at = 0;
    VoxelGrid::Accessor acc = grid.accessor();
    VoxelAttributes a;
    a.colour = Rgba8{200, 200, 200, 255};
    a.samples = 1;
    for (std::size_t i = 0; i < pairs && at < total; ++i) {
        const uchar value = p[2 * i];
        const std::uint64_t count = std::min<std::uint64_t>(p[2 * i + 1], total - at);
        if (value != 0) {
            for (std::uint64_t k = at; k < at + count; ++k) {
                const int y = int(k % std::uint64_t(d.y));
                const int z = int((k / std::uint64_t(d.y)) % std::uint64_t(d.z));
                const int x = int(k / (std::uint64_t(d.y) * std::uint64_t(d.z)));
                acc.setVoxel({x, y, z}, a);
            }
        }
        at += count;
        if ((i & 0xffff) == 0 && interrupter.wasInterrupted(int(100 * at / total)))
            return makeError(Error::Kind::Cancelled, QStringLiteral("reading %1 was cancelled").arg(path));
    }
    if (at < total)
        return bad(QStringLiteral("its data ends after %1 of %2 voxels").arg(at).arg(total));
    grid.sortBlocks();
    return grid;
}

VOXSMITH_REGISTER_FORMAT(BinvoxFormat, 30)

} // namespace voxsmith
