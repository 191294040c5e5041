// MagicaVoxel .vox: https://github.com/ephtracy/voxel-model (MagicaVoxel-file-format-vox.txt
// and -vox-extension.txt). Chunks are id, content bytes, children bytes, content, children;
// integers little-endian; a transform's translation places the centre of its model, which
// is voxel floor(size / 2) on each axis.
#include "formats/voxformat.h"

#include "counttext.h"

#include "formats/palette.h"

#include <QFile>
#include <QFileInfo>

#include <glm/mat3x3.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <cstring>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

namespace voxsmith {

namespace {

constexpr std::int32_t Version = 150;
using IMat3 = glm::mat<3, 3, int, glm::defaultp>;
const QString OriginKey = QStringLiteral("voxsmith_origin");
const QString VoxelSizeKey = QStringLiteral("voxsmith_voxel_size");

void put32(std::string &out, std::int32_t v) { put(out, v); }
void putId(std::string &out, const char *id) { out.append(id, 4); }
void putString(std::string &out, const std::string &s)
{
    put32(out, std::int32_t(s.size()));
    out += s;
}
using Dict = std::vector<std::pair<std::string, std::string>>;
void putDict(std::string &out, const Dict &d)
{
    put32(out, std::int32_t(d.size()));
    for (const auto &[k, v] : d) {
        putString(out, k);
        putString(out, v);
    }
}
/// A chunk without children.
std::string chunk(const char *id, const std::string &content)
{
    std::string out;
    putId(out, id);
    put32(out, std::int32_t(content.size()));
    put32(out, 0);
    out += content;
    return out;
}

struct Model
{
    glm::ivec3 tile{0};
    glm::ivec3 lo{std::numeric_limits<int>::max()}, hi{std::numeric_limits<int>::min()};
    std::uint64_t count = 0;
    std::vector<const VoxelBlock *> blocks;
    /// The model's size in the file: its voxels' box, made even along each axis (one empty
    /// layer more past the top). A reader centres a model at half its size: MagicaVoxel and
    /// Goxel at floor(size / 2), three.js's VOXLoader at size / 2, which for an odd size lands
    /// half a voxel off; at an even size every reader puts every voxel in the same place.
    glm::ivec3 size() const
    {
        const glm::ivec3 box = hi - lo + 1;
        return box + (box & 1);
    }
};

} // namespace

QString VoxFormat::description() const
{
    return QStringLiteral("MagicaVoxel and game engines: up to 255 colours, models of 256 a side placed in one scene");
}

QList<FormatOption> VoxFormat::formatOptions() const
{
    FormatOption palette;
    palette.key = QStringLiteral("palette");
    palette.label = QStringLiteral("Palette");
    palette.help = QStringLiteral("map colours to this palette (a .vox, a palette image such as MagicaVoxel's 256 x 1 .png, or a "
                                  "text file of #rrggbb lines) instead of choosing 255 colours");
    palette.tip = QStringLiteral("Leave empty to let Voxsmith choose at most 255 colours (your exact colours when there are that "
                                 "few). Or choose a palette to map the colours to: a MagicaVoxel file, a palette image such as "
                                 "MagicaVoxel's 256 x 1 picture, or a text file with one colour per line.");
    return {palette};
}

const std::array<Rgba8, 256> &VoxFormat::defaultPalette()
{
    // The spec's table: a 6 x 6 x 6 colour cube (red slowest, blue fastest, from 0xff down in
    // steps of 0x33, black left out), then ramps of red, green, blue and grey through the
    // ten levels that are not multiples of 0x33.
    static const std::array<Rgba8, 256> table = [] {
        std::array<Rgba8, 256> t{};
        int i = 1;
        for (int r = 5; r >= 0; --r)
            for (int g = 5; g >= 0; --g)
                for (int b = 5; b >= 0; --b)
                    if (r || g || b)
                        t[std::size_t(i++)] = Rgba8{std::uint8_t(r * 0x33), std::uint8_t(g * 0x33), std::uint8_t(b * 0x33), 255};
        const std::uint8_t levels[] = {0xee, 0xdd, 0xbb, 0xaa, 0x88, 0x77, 0x55, 0x44, 0x22, 0x11};
        for (int ramp = 0; ramp < 4; ++ramp)
            for (std::uint8_t v : levels)
                t[std::size_t(i++)] = ramp == 0 ? Rgba8{v, 0, 0, 255} : ramp == 1 ? Rgba8{0, v, 0, 255} : ramp == 2 ? Rgba8{0, 0, v, 255} : Rgba8{v, v, v, 255};
        return t;
    }();
    return table;
}

namespace {

/// The models of a scene, by tile (z, y, x): MagicaVoxel's order.
using Models = std::map<std::tuple<int, int, int>, Model>;

/// A layer's models: a LAYR chunk of its name (none for a grid written alone, whose one
/// layer is unnamed) and shown or hidden, and the models in it.
struct LayerModels
{
    std::string name;
    bool hidden = false;
    Models models;
};

std::size_t modelCount(const std::vector<LayerModels> &layers)
{
    std::size_t n = 0;
    for (const LayerModels &l : layers)
        n += l.models.size();
    return n;
}

/// The palette for @p grid: the colours of @p paletteFile (each voxel mapped to its nearest)
/// when one is named, else the grid's colours quantized to 255, or one grey for no colours.
Result<Palette> choosePalette(const VoxelGrid &grid, const QString &paletteFile)
{
    Palette palette;
    if (!paletteFile.isEmpty()) {
        Result<std::vector<Rgba8>> fixed = readPaletteFile(paletteFile, 255);
        if (!fixed)
            return fixed.error();
        palette = mapToPalette(grid, fixed.value(), QStringLiteral("the palette in %1").arg(QFileInfo(paletteFile).fileName()));
    } else if (!grid.hasColour()) {
        palette.colours = {Rgba8{200, 200, 200, 255}};
        palette.exact = true;
        palette.method = QStringLiteral("no colours in the grid");
    } else {
        palette = quantize(grid, 255);
    }
    return palette;
}

/// Models: tiles of 256 from the block-aligned corner @p tile0 of the voxels, so each 8^3 block
/// falls in one tile; each model is its voxels' bounding box.
Models tileModels(const VoxelGrid &grid, const glm::ivec3 &tile0)
{
    Models models;
    for (const auto &b : grid.blocks()) {
        const glm::ivec3 t = (b->origin() - tile0) / VoxFormat::ModelSize;
        Model &m = models[{t.z, t.y, t.x}];
        m.tile = t;
        m.blocks.push_back(b.get());
        m.count += std::uint64_t(b->count());
        const glm::ivec3 o = b->origin();
        b->forEachOn([&](int offset, const VoxelAttributes &) {
            const glm::ivec3 v = o + VoxelBlock::localOf(offset);
            m.lo = glm::min(m.lo, v);
            m.hi = glm::max(m.hi, v);
        });
    }
    return models;
}

/// The scene graph after the models: root transform 0 (with @p root's keys) -> group 1 ->
/// (transform 2 + 2m, at the model's centre less @p shift, in its layer -> shape 3 + 2m ->
/// model m), a LAYR chunk per layer, then the palette.
std::string sceneChunks(const std::vector<LayerModels> &layers, const glm::ivec3 &shift, const Dict &root, const Palette &palette)
{
    std::string scene;
    std::string c;
    const std::size_t count = modelCount(layers);
    put32(c, 0);
    putDict(c, root);
    put32(c, 1), put32(c, -1), put32(c, -1), put32(c, 1); // child, reserved, layer, frames
    putDict(c, {});
    scene += chunk("nTRN", c);
    c.clear();
    put32(c, 1);
    putDict(c, {});
    put32(c, std::int32_t(std::max<std::size_t>(count, 1)));
    for (std::size_t m = 0; m < std::max<std::size_t>(count, 1); ++m)
        put32(c, std::int32_t(2 + 2 * m));
    scene += chunk("nGRP", c);
    std::int32_t index = 0;
    for (std::size_t l = 0; l < layers.size(); ++l)
        for (const auto &[key, m] : layers[l].models) {
            const glm::ivec3 size = m.size();
            const glm::ivec3 t = m.lo - shift + size / 2;
            const QString part = QStringLiteral("part %1 %2 %3").arg(m.tile.x).arg(m.tile.y).arg(m.tile.z);
            const std::string name = layers[l].name.empty()      ? part.toStdString()
                                     : layers[l].models.size() == 1 ? layers[l].name
                                                                    : layers[l].name + " " + part.toStdString();
            c.clear();
            put32(c, 2 + 2 * index);
            putDict(c, {{"_name", name}});
            put32(c, 3 + 2 * index), put32(c, -1), put32(c, std::int32_t(l)), put32(c, 1);
            putDict(c, {{"_t", QStringLiteral("%1 %2 %3").arg(t.x).arg(t.y).arg(t.z).toStdString()}});
            scene += chunk("nTRN", c);
            std::string s;
            put32(s, 3 + 2 * index);
            putDict(s, {});
            put32(s, 1), put32(s, index);
            putDict(s, {});
            scene += chunk("nSHP", s);
            ++index;
        }
    if (count == 0) { // an empty grid: one empty 1^3 model, as MagicaVoxel needs one
        c.clear();
        put32(c, 2);
        putDict(c, {});
        put32(c, 3), put32(c, -1), put32(c, 0), put32(c, 1);
        putDict(c, {});
        scene += chunk("nTRN", c);
        std::string s;
        put32(s, 3);
        putDict(s, {});
        put32(s, 1), put32(s, 0);
        putDict(s, {});
        scene += chunk("nSHP", s);
    }
    for (std::size_t l = 0; l < layers.size(); ++l) {
        c.clear();
        put32(c, std::int32_t(l));
        Dict d;
        if (!layers[l].name.empty())
            d.push_back({"_name", layers[l].name});
        if (layers[l].hidden)
            d.push_back({"_hidden", "1"});
        putDict(c, d);
        put32(c, -1);
        scene += chunk("LAYR", c);
    }
    std::string rgba(256 * 4, '\0');
    for (std::size_t i = 0; i < palette.colours.size() && i < 255; ++i) {
        const Rgba8 p = palette.colours[i];
        rgba[4 * i] = char(p.r), rgba[4 * i + 1] = char(p.g), rgba[4 * i + 2] = char(p.b), rgba[4 * i + 3] = char(255);
    }
    scene += chunk("RGBA", rgba);
    return scene;
}

/// The size of MAIN's children: a SIZE and an XYZI chunk per model, then @p sceneBytes.
std::uint64_t childrenBytes(const std::vector<LayerModels> &layers, std::size_t sceneBytes)
{
    std::uint64_t children = sceneBytes;
    for (const LayerModels &l : layers)
        for (const auto &[key, m] : l.models)
            children += 12 + 12 + 12 + 4 + 4 * m.count;
    if (modelCount(layers) == 0)
        children += 12 + 12 + 12 + 4;
    return children;
}

/// The models' SIZE and XYZI chunks, their voxels' colours as entries of @p palette (all
/// entry 1 when it is null). Throws WriteCancelled when @p interrupter says so.
void writeModels(QIODevice &file, const std::vector<LayerModels> &layers, const Palette *palette, std::uint64_t voxels, Interrupter &interrupter)
{
    std::uint64_t done = 0;
    std::string buffer;
    for (const LayerModels &layer : layers) {
        for (const auto &[key, m] : layer.models) {
            const glm::ivec3 size = m.size();
            std::string c;
            put32(c, size.x), put32(c, size.y), put32(c, size.z);
            buffer = chunk("SIZE", c);
            putId(buffer, "XYZI");
            put32(buffer, std::int32_t(4 + 4 * m.count));
            put32(buffer, 0);
            put32(buffer, std::int32_t(m.count));
            for (const VoxelBlock *b : m.blocks) {
                const glm::ivec3 o = b->origin() - m.lo;
                std::uint32_t lastColour = 0xffffffffu;
                std::uint8_t lastIndex = 1;
                b->forEachOn([&](int offset, const VoxelAttributes &a) {
                    const glm::ivec3 v = o + VoxelBlock::localOf(offset);
                    std::uint8_t ci = 1;
                    if (palette) {
                        const std::uint32_t colour = packRgba8(Rgba8{a.colour.r, a.colour.g, a.colour.b, 0});
                        if (colour != lastColour) {
                            lastColour = colour;
                            lastIndex = std::uint8_t(palette->entryOf(a.colour) + 1);
                        }
                        ci = lastIndex;
                    }
                    const char bytes[4] = {char(v.x), char(v.y), char(v.z), char(ci)};
                    buffer.append(bytes, 4);
                });
                flushWhenFull(file, buffer);
                done += std::uint64_t(b->count());
                if (interrupter.wasInterrupted(10 + int(90 * done / std::max<std::uint64_t>(1, voxels))))
                    throw WriteCancelled{};
            }
            writeAll(file, buffer);
        }
    }
    if (modelCount(layers) == 0) {
        std::string c;
        put32(c, 1), put32(c, 1), put32(c, 1);
        buffer = chunk("SIZE", c);
        std::string x;
        put32(x, 0);
        buffer += chunk("XYZI", x);
        writeAll(file, buffer);
    }
}

std::vector<const VoxelGrid *> layerGrids(const WriteOptions &options)
{
    std::vector<const VoxelGrid *> out;
    for (const WriteLayer &l : options.layers)
        out.push_back(l.grid);
    return out;
}

/// Every layer's voxels in one grid (the upper layer's where two hold one).
VoxelGrid mergedLayers(const std::vector<OrientedGrid> &layers)
{
    VoxelGrid all = layers.front().grid();
    for (std::size_t l = 1; l < layers.size(); ++l)
        all.overlay(layers[l].grid());
    return all;
}

} // namespace

Result<WriteReport> VoxFormat::write(const VoxelGrid &source, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing MagicaVoxel file");
    // A document's layers, each as models of its own in a layer of the scene; else the grid.
    std::vector<OrientedGrid> oriented;
    const bool layered = options.layers.size() > 1;
    for (const VoxelGrid *g : layered ? layerGrids(options) : std::vector<const VoxelGrid *>{&source}) {
        Result<OrientedGrid> o = OrientedGrid::of(*this, *g, options);
        if (!o)
            return o.error();
        oriented.push_back(std::move(o).value());
    }
    // The palette and the scene's box from every layer, the hidden ones too.
    VoxelGrid all;
    if (layered)
        all = mergedLayers(oriented);
    const VoxelGrid &grid = layered ? all : oriented.front().grid();

    WriteReport report;
    const QString paletteFile = options.value(QStringLiteral("palette"));
    const Result<Palette> palette = choosePalette(grid, paletteFile);
    if (!palette)
        return palette.error();
    if (grid.hasColour())
        report.notes << QStringLiteral("palette: ") + palette->summary();

    const auto bounds = grid.activeBounds();
    const glm::ivec3 bmin = bounds ? bounds->first : glm::ivec3(0), bmax = bounds ? bounds->second : glm::ivec3(0);
    std::vector<LayerModels> layers;
    for (std::size_t l = 0; l < oriented.size(); ++l) {
        LayerModels lm;
        if (layered) {
            lm.name = options.layers[l].name.toStdString();
            lm.hidden = !options.layers[l].visible;
        }
        lm.models = tileModels(oriented[l].grid(), (bmin >> 3) << 3);
        layers.push_back(std::move(lm));
    }
    if (interrupter.wasInterrupted(10))
        return makeError(Error::Kind::Cancelled, QStringLiteral("writing %1 was cancelled").arg(path));

    // World voxel coordinates: centred on MagicaVoxel's ground, standing on it.
    const glm::ivec3 shift{(bmin.x + bmax.x + 1) / 2, (bmin.y + bmax.y + 1) / 2, bmin.z};
    const glm::ivec3 extent = bmax - bmin + 1;
    if (bounds && (extent.x > WorldSize || extent.y > WorldSize || extent.z > WorldHeight))
        report.warnings << QStringLiteral("the scene is %1 x %2 x %3 voxels; MagicaVoxel shows at most %4 x %4 x %5, so it will not show "
                                          "all of it (the file holds every voxel; choose a lower resolution for MagicaVoxel)")
                               .arg(extent.x).arg(extent.y).arg(extent.z).arg(WorldSize).arg(WorldHeight);

    const GridSpec &spec = grid.spec();
    const glm::dvec3 worldCorner = spec.origin + glm::dvec3(shift) * spec.voxelSize; // mesh position of world voxel (0,0,0)'s corner
    const Dict root{{"_name", "voxsmith"},
                    {VoxelSizeKey.toStdString(), QString::number(spec.voxelSize, 'g', 17).toStdString()},
                    {UpAxisKey, upAxisName(oriented.front().upAxis()).toStdString()},
                    {OriginKey.toStdString(), QStringLiteral("%1 %2 %3").arg(worldCorner.x, 0, 'g', 17).arg(worldCorner.y, 0, 'g', 17).arg(worldCorner.z, 0, 'g', 17).toStdString()}};
    const std::string scene = sceneChunks(layers, shift, root, palette.value());
    const std::uint64_t children = childrenBytes(layers, scene.size());
    if (children > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
        return makeError(Error::Kind::Limit, QStringLiteral("cannot write %1: %2 voxels are more than a .vox file can hold (2 GiB)").arg(path).arg(grid.voxelCount()));

    const bool single = !grid.hasColour() && paletteFile.isEmpty();
    Result<void> written = writeFile(path, [&](QIODevice &file) {
        std::string head;
        putId(head, "VOX ");
        put32(head, Version);
        putId(head, "MAIN");
        put32(head, 0);
        put32(head, std::int32_t(children));
        writeAll(file, head);
        std::uint64_t voxels = 0;
        for (const OrientedGrid &o : oriented)
            voxels += o.grid().voxelCount();
        writeModels(file, layers, single ? nullptr : &palette.value(), voxels, interrupter);
        writeAll(file, scene);
    });
    if (!written)
        return written.error();
    report.files << path;
    if (layered)
        report.notes << QStringLiteral("%1 layers, %2 of at most %3 a side")
                            .arg(layers.size())
                            .arg(countText(modelCount(layers), QStringLiteral("model"), QStringLiteral("models")))
                            .arg(ModelSize);
    else if (modelCount(layers) > 1)
        report.notes << QStringLiteral("%1 models of at most %2 a side, placed as one scene").arg(modelCount(layers)).arg(ModelSize);
    return report;
}

namespace {

/// Bounds-checked little-endian reading of a byte range; every failure throws BadFile.
struct BadFile
{
    QString why;
};

class Cursor
{
public:
    Cursor(const uchar *data, std::size_t size, std::size_t base = 0) : m_p(data), m_size(size), m_base(base) {}
    std::size_t left() const { return m_size - m_at; }
    std::size_t offset() const { return m_base + m_at; }
    const uchar *here() const { return m_p + m_at; }
    void need(std::size_t n, const char *what) const
    {
        if (n > left())
            throw BadFile{QStringLiteral("%1 at byte %2 runs past the end of its chunk").arg(QLatin1String(what)).arg(offset())};
    }
    std::int32_t i32(const char *what)
    {
        need(4, what);
        std::int32_t v;
        std::memcpy(&v, m_p + m_at, 4);
        m_at += 4;
        return v;
    }
    std::string id()
    {
        need(4, "a chunk id");
        std::string s(reinterpret_cast<const char *>(m_p + m_at), 4);
        m_at += 4;
        return s;
    }
    std::string string(const char *what)
    {
        const std::int32_t n = i32(what);
        if (n < 0)
            throw BadFile{QStringLiteral("%1 at byte %2 has a negative length").arg(QLatin1String(what)).arg(offset())};
        need(std::size_t(n), what);
        std::string s(reinterpret_cast<const char *>(m_p + m_at), std::size_t(n));
        m_at += std::size_t(n);
        return s;
    }
    std::map<std::string, std::string> dict()
    {
        const std::int32_t n = i32("a dictionary");
        if (n < 0 || std::size_t(n) > left() / 8)
            throw BadFile{QStringLiteral("a dictionary at byte %1 claims %2 entries").arg(offset()).arg(n)};
        std::map<std::string, std::string> d;
        for (std::int32_t i = 0; i < n; ++i) {
            std::string k = string("a dictionary key");
            d[k] = string("a dictionary value");
        }
        return d;
    }
    void skip(std::size_t n)
    {
        need(n, "data");
        m_at += n;
    }
    Cursor sub(std::size_t n, const char *what)
    {
        need(n, what);
        Cursor c(m_p + m_at, n, m_base + m_at);
        m_at += n;
        return c;
    }

private:
    const uchar *m_p;
    std::size_t m_size, m_at = 0, m_base;
};

struct VoxModel
{
    glm::ivec3 size{0};
    const uchar *voxels = nullptr; // 4 bytes each
    std::size_t count = 0;
};

struct Node
{
    enum Type { Transform, Group, Shape } type = Transform;
    std::map<std::string, std::string> attributes;
    std::vector<int> children; // transform: one; group: many
    int model = -1;            // shape
    IMat3 rotation{1};
    glm::ivec3 translation{0};
    int layer = -1; // transform: the scene layer it is in, -1 for none
};

/// MagicaVoxel's rotation byte: bits 0-1 the column of row 0's one, bits 2-3 row 1's, bits 4-6 the signs.
IMat3 rotationOf(int r)
{
    const int c0 = r & 3, c1 = (r >> 2) & 3;
    if (c0 > 2 || c1 > 2 || c0 == c1)
        throw BadFile{QStringLiteral("a rotation (%1) is not a rotation").arg(r)};
    const int c2 = 3 - c0 - c1;
    IMat3 m(0);
    // glm is column-major: m[column][row].
    m[c0][0] = (r & 16) ? -1 : 1;
    m[c1][1] = (r & 32) ? -1 : 1;
    m[c2][2] = (r & 64) ? -1 : 1;
    return m;
}

struct Parsed
{
    std::int32_t version = 0;
    std::vector<VoxModel> models;
    std::map<int, Node> nodes;
    std::optional<std::array<Rgba8, 256>> palette; // by colour index
    struct Layer
    {
        std::string name;
        bool hidden = false;
    };
    std::map<int, Layer> layers; // LAYR chunks, by id
};

Parsed parse(const uchar *data, std::size_t size)
{
    Cursor file(data, size);
    if (file.left() < 8 || file.id() != "VOX ")
        throw BadFile{QStringLiteral("it is not a MagicaVoxel file (no 'VOX ' at the start)")};
    Parsed p;
    p.version = file.i32("the version");
    if (file.id() != "MAIN")
        throw BadFile{QStringLiteral("its first chunk is not MAIN")};
    const std::int32_t mainContent = file.i32("MAIN"), mainChildren = file.i32("MAIN");
    if (mainContent < 0 || mainChildren < 0)
        throw BadFile{QStringLiteral("the MAIN chunk has a negative size")};
    file.skip(std::size_t(mainContent));
    if (std::size_t(mainChildren) > file.left())
        throw BadFile{QStringLiteral("the MAIN chunk claims %1 bytes, but the file has %2 after it").arg(mainChildren).arg(file.left())};
    Cursor children = file.sub(std::size_t(mainChildren), "MAIN");
    glm::ivec3 pendingSize(0);
    bool hasSize = false;
    while (children.left() > 0) {
        const std::size_t at = children.offset();
        const std::string id = children.id();
        const std::int32_t n = children.i32("a chunk size"), m = children.i32("a chunk size");
        if (n < 0 || m < 0 || std::size_t(n) + std::size_t(m) > children.left())
            throw BadFile{QStringLiteral("the chunk '%1' at byte %2 claims %3 bytes past the end of the file").arg(QString::fromLatin1(id.data(), 4)).arg(at).arg(std::int64_t(n) + m - std::int64_t(children.left()))};
        Cursor c = children.sub(std::size_t(n), "a chunk");
        children.skip(std::size_t(m));
        if (id == "SIZE") {
            glm::ivec3 s;
            s.x = c.i32("SIZE"), s.y = c.i32("SIZE"), s.z = c.i32("SIZE");
            if (glm::any(glm::lessThan(s, glm::ivec3(1))) || glm::any(glm::greaterThan(s, glm::ivec3(GridSpec::MaxResolution))))
                throw BadFile{QStringLiteral("a model at byte %1 is %2 x %3 x %4 voxels").arg(at).arg(s.x).arg(s.y).arg(s.z)};
            pendingSize = s;
            hasSize = true;
        } else if (id == "XYZI") {
            if (!hasSize)
                throw BadFile{QStringLiteral("the voxels at byte %1 come without a SIZE chunk").arg(at)};
            const std::int32_t count = c.i32("XYZI");
            if (count < 0 || std::size_t(count) > c.left() / 4)
                throw BadFile{QStringLiteral("the model at byte %1 claims %2 voxels in %3 bytes").arg(at).arg(count).arg(c.left())};
            p.models.push_back({pendingSize, c.here(), std::size_t(count)});
            hasSize = false;
        } else if (id == "RGBA") {
            c.need(1024, "the palette");
            std::array<Rgba8, 256> pal{};
            const uchar *q = c.here();
            for (int i = 0; i < 255; ++i)
                pal[std::size_t(i + 1)] = Rgba8{q[4 * i], q[4 * i + 1], q[4 * i + 2], 255};
            p.palette = pal;
        } else if (id == "nTRN" || id == "nGRP" || id == "nSHP") {
            Node node;
            const int nodeId = c.i32("a node id");
            node.attributes = c.dict();
            if (id == "nTRN") {
                node.type = Node::Transform;
                node.children.push_back(c.i32("a transform"));
                c.i32("a transform"); // reserved
                node.layer = c.i32("a transform");
                const std::int32_t frames = c.i32("a transform");
                if (frames < 0 || std::size_t(frames) > c.left() / 4)
                    throw BadFile{QStringLiteral("a transform at byte %1 claims %2 frames").arg(at).arg(frames)};
                for (std::int32_t f = 0; f < frames; ++f) {
                    const auto frame = c.dict();
                    if (f != 0)
                        continue; // the first frame is the model at rest
                    if (auto r = frame.find("_r"); r != frame.end())
                        node.rotation = rotationOf(std::atoi(r->second.c_str()));
                    if (auto t = frame.find("_t"); t != frame.end()) {
                        long x = 0, y = 0, z = 0;
                        if (std::sscanf(t->second.c_str(), "%ld %ld %ld", &x, &y, &z) != 3 || std::labs(x) > 1000000 || std::labs(y) > 1000000 || std::labs(z) > 1000000)
                            throw BadFile{QStringLiteral("a translation at byte %1 ('%2') is not three numbers within a million").arg(at).arg(QString::fromStdString(t->second))};
                        node.translation = {int(x), int(y), int(z)};
                    }
                }
            } else if (id == "nGRP") {
                node.type = Node::Group;
                const std::int32_t k = c.i32("a group");
                if (k < 0 || std::size_t(k) > c.left() / 4)
                    throw BadFile{QStringLiteral("a group at byte %1 claims %2 children").arg(at).arg(k)};
                for (std::int32_t i = 0; i < k; ++i)
                    node.children.push_back(c.i32("a group"));
            } else {
                node.type = Node::Shape;
                const std::int32_t k = c.i32("a shape");
                if (k < 1 || std::size_t(k) > c.left() / 8)
                    throw BadFile{QStringLiteral("a shape at byte %1 claims %2 models").arg(at).arg(k)};
                node.model = c.i32("a shape");
                c.dict();
            }
            if (!p.nodes.emplace(nodeId, std::move(node)).second)
                throw BadFile{QStringLiteral("two scene nodes have the id %1").arg(nodeId)};
        }
        else if (id == "LAYR") {
            const int layerId = c.i32("a layer id");
            const auto d = c.dict();
            Parsed::Layer l;
            if (auto n = d.find("_name"); n != d.end())
                l.name = n->second;
            if (auto h = d.find("_hidden"); h != d.end())
                l.hidden = h->second == "1";
            p.layers[layerId] = l;
        }
        // PACK, MATL, rOBJ, rCAM, NOTE, IMAP and anything newer: nothing to take.
    }
    return p;
}

struct Instance
{
    int model;
    IMat3 rotation;
    glm::ivec3 translation;
    int layer = -1; // the scene layer of the nearest transform above that names one
};

void collect(const Parsed &p, int id, const IMat3 &rot, const glm::ivec3 &trans, int depth, std::vector<Instance> &out, std::size_t &visits,
             int layer = -1)
{
    if (depth > 64)
        throw BadFile{QStringLiteral("the scene graph is deeper than 64 nodes (or loops)")};
    // Groups may share children: a few bytes can describe 2^64 paths. Bound the walk.
    if (++visits > 4000000)
        throw BadFile{QStringLiteral("the scene graph has over 4 million paths to its nodes")};
    const auto it = p.nodes.find(id);
    if (it == p.nodes.end())
        throw BadFile{QStringLiteral("the scene graph names a node %1 that is not there").arg(id)};
    const Node &n = it->second;
    switch (n.type) {
    case Node::Transform: {
        // child = parent * this: rotate, then translate.
        const IMat3 r = rot * n.rotation;
        const glm::ivec3 t = trans + rot * n.translation;
        for (int c : n.children)
            collect(p, c, r, t, depth + 1, out, visits, n.layer >= 0 ? n.layer : layer);
        break;
    }
    case Node::Group:
        for (int c : n.children)
            collect(p, c, rot, trans, depth + 1, out, visits, layer);
        break;
    case Node::Shape:
        if (n.model < 0 || std::size_t(n.model) >= p.models.size())
            throw BadFile{QStringLiteral("a shape names model %1, but the file has %2").arg(n.model).arg(p.models.size())};
        out.push_back({n.model, rot, trans, layer});
        if (out.size() > 1000000)
            throw BadFile{QStringLiteral("the scene places over a million models")};
        break;
    }
}

/// The grid of a scene whose voxels span @p lo .. @p lo + @p dims - 1: a voxel of 1, its corner
/// at the origin, unless the root transform says otherwise (files we wrote).
GridSpec sceneSpec(const Parsed &p, const glm::ivec3 &lo, const glm::ivec3 &dims)
{
    GridSpec spec;
    spec.dims = dims;
    spec.voxelSize = 1.0;
    glm::dvec3 corner(0.0);
    if (auto root = p.nodes.find(0); root != p.nodes.end()) {
        const auto &a = root->second.attributes;
        if (auto s = a.find(VoxelSizeKey.toStdString()); s != a.end()) {
            bool ok = false;
            const double vs = QString::fromStdString(s->second).toDouble(&ok);
            if (ok && vs > 0 && std::isfinite(vs))
                spec.voxelSize = vs;
        }
        if (auto o = a.find(OriginKey.toStdString()); o != a.end()) {
            const QStringList parts = QString::fromStdString(o->second).split(QLatin1Char(' '), Qt::SkipEmptyParts);
            bool ok = parts.size() == 3;
            glm::dvec3 v(0.0);
            for (int i = 0; ok && i < 3; ++i)
                v[i] = parts[i].toDouble(&ok);
            if (ok && std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z))
                corner = v;
        }
    }
    spec.origin = corner + glm::dvec3(lo) * spec.voxelSize;
    return spec;
}

/// One empty layer like @p grid, or one per scene layer that places models in the layers'
/// order (the models of no layer in the first), named as the file says (else @p fileName for
/// one, "Layer N" for more); @p slot gets each layer id's index.
std::vector<ReadLayer> sceneLayers(const Parsed &p, const std::vector<Instance> &instances, bool byLayer, const VoxelGrid &grid, const QString &fileName,
                                   std::map<int, std::size_t> &slot)
{
    std::vector<ReadLayer> out;
    for (const Instance &in : instances)
        slot.emplace(byLayer ? in.layer : -1, 0);
    for (auto &[layer, index] : slot) {
        index = out.size();
        ReadLayer l;
        if (const auto it = p.layers.find(layer); it != p.layers.end()) {
            l.name = QString::fromStdString(it->second.name);
            l.visible = !it->second.hidden;
        }
        if (l.name.isEmpty())
            l.name = slot.size() == 1 ? fileName : QStringLiteral("Layer %1").arg(out.size() + 1);
        l.grid = grid.emptyLike(grid.spec());
        l.grid.metadata() = grid.metadata();
        out.push_back(std::move(l));
    }
    return out;
}

/// World voxel of model voxel @p v: the voxel's centre, relative to the model's pivot, turned and moved.
glm::ivec3 place(const Instance &in, const glm::ivec3 &size, const glm::ivec3 &v)
{
    const glm::ivec3 c2 = 2 * v + 1 - 2 * (size / 2); // twice the centre relative to the pivot
    const glm::ivec3 r = in.rotation * c2;
    // floor(r / 2) for odd r: (r - 1) / 2 rounds toward minus infinity.
    return in.translation + glm::ivec3((r.x - 1) >> 1, (r.y - 1) >> 1, (r.z - 1) >> 1); // r is odd: exact floor(r / 2)
}

/// What lastRead() says of a parsed file: its facts, and what is wrong with it.
void describe(const Parsed &p, ReadReport &out)
{
    out.details.push_back({QStringLiteral("version"), QString::number(p.version)});
    out.details.push_back({QStringLiteral("models"), QString::number(p.models.size())});
    out.details.push_back({QStringLiteral("palette"), p.palette ? QStringLiteral("the file's own") : QStringLiteral("MagicaVoxel's default")});
    if (!p.palette)
        out.warnings << QStringLiteral("the file has no palette (RGBA chunk): its colours are MagicaVoxel's default palette, as MagicaVoxel shows them");
    for (std::size_t i = 0; i < p.models.size(); ++i) {
        const glm::ivec3 s = p.models[i].size;
        if (glm::all(glm::lessThanEqual(s, glm::ivec3(VoxFormat::ModelSize))))
            continue;
        out.warnings << QStringLiteral("model %1 is %2 x %3 x %4 voxels, more than the %5 a side a .vox model holds: its voxel positions "
                                              "(a byte each) wrap at %5, so its voxels past %6 (what Goxel writes for a bigger model) "
                                              "were read where the bytes put them, overlapping those below %5")
                                   .arg(i + 1).arg(s.x).arg(s.y).arg(s.z).arg(VoxFormat::ModelSize).arg(VoxFormat::ModelSize - 1);
    }
}

} // namespace

Result<VoxelGrid> VoxFormat::read(const QString &path, Interrupter &interrupter)
{
    Result<std::vector<ReadLayer>> r = readScene(path, interrupter, false);
    if (!r)
        return r.error();
    return std::move(r->front().grid);
}

Result<std::vector<ReadLayer>> VoxFormat::readLayers(const QString &path, Interrupter &interrupter)
{
    return readScene(path, interrupter, true);
}

Result<std::vector<ReadLayer>> VoxFormat::readScene(const QString &path, Interrupter &interrupter, bool byLayer)
{
    const InterrupterScope scope(interrupter, "Reading MagicaVoxel file");
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly))
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, file.errorString()));
    const qint64 size = file.size();
    uchar *data = size > 0 ? file.map(0, size) : nullptr;
    if (!data)
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, size == 0 ? QStringLiteral("the file is empty") : file.errorString()));
    m_lastRead = {};
    try {
        const Parsed p = parse(data, std::size_t(size));
        describe(p, m_lastRead);
        // Versions 150 and 200 are what MagicaVoxel writes; later ones keep these chunks, so they are read alike.
        std::vector<Instance> instances;
        std::size_t visits = 0;
        if (p.nodes.count(0))
            collect(p, 0, IMat3(1), glm::ivec3(0), 0, instances, visits);
        else // no scene graph: every model at the origin, corner at (0, 0, 0)
            for (std::size_t i = 0; i < p.models.size(); ++i)
                instances.push_back({int(i), IMat3(1), p.models[i].size / 2, -1});
        if (instances.empty())
            throw BadFile{QStringLiteral("it holds no models")};
        glm::ivec3 lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
        std::uint64_t total = 0;
        for (const Instance &in : instances) {
            const VoxModel &m = p.models[std::size_t(in.model)];
            total += m.count;
            if (m.count == 0)
                continue;
            for (int corner = 0; corner < 8; ++corner) {
                const glm::ivec3 v((corner & 1) ? m.size.x - 1 : 0, (corner & 2) ? m.size.y - 1 : 0, (corner & 4) ? m.size.z - 1 : 0);
                const glm::ivec3 w = place(in, m.size, v);
                lo = glm::min(lo, w);
                hi = glm::max(hi, w);
            }
        }
        if (total > MaxReadVoxels)
            throw BadFile{QStringLiteral("it places %1 voxels; Voxsmith reads at most %2").arg(total).arg(MaxReadVoxels)};
        if (total == 0)
            lo = hi = glm::ivec3(0);
        const glm::ivec3 dims = hi - lo + 1;
        if (glm::any(glm::greaterThan(dims, glm::ivec3(GridSpec::MaxResolution))))
            throw BadFile{QStringLiteral("its scene is %1 x %2 x %3 voxels; Voxsmith reads at most %4 a side").arg(dims.x).arg(dims.y).arg(dims.z).arg(GridSpec::MaxResolution)};

        // What the grid will take, before a voxel is made: every voxel placed, and for each
        // placed model the blocks its box can touch (no more than its voxels), at most the grid's.
        std::uint64_t blocks = 0;
        for (const Instance &in : instances) {
            const VoxModel &m = p.models[std::size_t(in.model)];
            const glm::u64vec3 box = glm::u64vec3(glm::max(m.size, glm::ivec3(1)) + 7) / std::uint64_t(8) + std::uint64_t(1);
            blocks += std::min<std::uint64_t>(m.count, box.x * box.y * box.z);
        }
        const glm::u64vec3 gridBlocks = glm::u64vec3(dims + 7) / std::uint64_t(8);
        blocks = std::min(blocks, gridBlocks.x * gridBlocks.y * gridBlocks.z);
        if (const QString over = overBudget(total, blocks); !over.isEmpty())
            throw BadFile{over};

        const GridSpec spec = sceneSpec(p, lo, dims);
        VoxelGrid grid(spec);
        grid.setHasColour(true);
        setModelUpAxis(grid, 2); // MagicaVoxel's, unless we wrote otherwise
        if (auto root = p.nodes.find(0); root != p.nodes.end())
            if (auto u = root->second.attributes.find(UpAxisKey); u != root->second.attributes.end() && u->second == "Y")
                setModelUpAxis(grid, 1);
        grid.metadata()[QStringLiteral("source")] = QFileInfo(path).fileName();
        const std::array<Rgba8, 256> &palette = p.palette ? *p.palette : defaultPalette();
        // One grid, or one per scene layer that places models, in the layers' order (the
        // models of no layer in the first).
        std::map<int, std::size_t> slot;
        std::vector<ReadLayer> out = sceneLayers(p, instances, byLayer, grid, QFileInfo(path).completeBaseName(), slot);
        std::uint64_t done = 0;
        for (const Instance &in : instances) {
            VoxelGrid::Accessor acc = out[slot.at(byLayer ? in.layer : -1)].grid.accessor();
            const VoxModel &m = p.models[std::size_t(in.model)];
            for (std::size_t i = 0; i < m.count; ++i) {
                const uchar *q = m.voxels + 4 * i;
                const glm::ivec3 v(q[0], q[1], q[2]);
                if (q[3] == 0 || v.x >= m.size.x || v.y >= m.size.y || v.z >= m.size.z)
                    continue; // colour 0 is empty; voxels outside their model are not drawn by MagicaVoxel either
                VoxelAttributes a;
                a.colour = palette[q[3]];
                a.samples = 1;
                acc.setVoxel(place(in, m.size, v) - lo, a);
                if ((++done & 0xfffff) == 0 && interrupter.wasInterrupted(int(100 * done / std::max<std::uint64_t>(1, total))))
                    return makeError(Error::Kind::Cancelled, QStringLiteral("reading %1 was cancelled").arg(path));
            }
        }
        for (ReadLayer &l : out)
            l.grid.sortBlocks();
        return out;
    } catch (const BadFile &bad) {
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, bad.why));
    } catch (const std::bad_alloc &) {
        return makeError(Error::Kind::Limit, QStringLiteral("cannot read %1: out of memory").arg(path));
    }
}

Result<std::vector<Rgba8>> VoxFormat::readPalette(const QString &path)
{
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly) || file.size() == 0)
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, file.errorString()));
    uchar *data = file.map(0, file.size());
    if (!data)
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, file.errorString()));
    try {
        const Parsed p = parse(data, std::size_t(file.size()));
        const std::array<Rgba8, 256> &pal = p.palette ? *p.palette : defaultPalette();
        return std::vector<Rgba8>(pal.begin() + 1, pal.end());
    } catch (const BadFile &bad) {
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, bad.why));
    }
}

VOXSMITH_REGISTER_FORMAT(VoxFormat, 20)

} // namespace voxsmith
