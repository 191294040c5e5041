#include "formats/meshformats.h"

#include "formats/voxelmesh.h"
#include "counttext.h"

#include <QDir>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>

#include <glm/geometric.hpp>

#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <cstring>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>

namespace voxsmith {

namespace {

void put32be(std::string &out, std::uint32_t v)
{
    const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
    out.append(b, 4);
}

/// A choice of two values, the first the default, and how the GUI names each.
FormatOption choiceOf(const char *key, const char *label, const char *help, const char *tip, std::array<const char *, 2> values,
                      std::array<const char *, 2> valueLabels)
{
    FormatOption o;
    o.key = QLatin1String(key);
    o.label = QLatin1String(label);
    o.help = QLatin1String(help);
    o.tip = QLatin1String(tip);
    o.values = {QLatin1String(values[0]), QLatin1String(values[1])};
    o.valueLabels = {QLatin1String(valueLabels[0]), QLatin1String(valueLabels[1])};
    o.defaultValue = o.values.front();
    return o;
}

FormatOption mergeOption()
{
    return choiceOf("faces", "Faces", "merged (default: coplanar faces of one colour become one rectangle) or each (one square per voxel face)",
                    "Merged faces make far fewer triangles and the same closed surface.", {"merged", "each"},
                    {"Merged (fewer triangles)", "One per voxel face"});
}

/// The grid in the file's axes, its surface, and the palette of its colours.
struct Surface
{
    std::optional<OrientedGrid> oriented;
    const VoxelGrid &grid() const { return oriented->grid(); } // not a pointer: a Surface moves
    VoxelMesh mesh;
    std::vector<std::uint32_t> palette;             // distinct colours, sorted
    std::map<std::uint32_t, std::uint32_t> slot;    // colour -> palette entry
    int texWidth = 1, texHeight = 1;

    glm::dvec3 world(std::size_t v) const
    {
        const GridSpec &s = grid().spec();
        return s.origin + glm::dvec3(mesh.positions2[v]) * (0.5 * s.voxelSize);
    }
    glm::vec2 uv(std::uint32_t colour, bool flipV) const
    {
        const std::uint32_t e = slot.at(colour);
        const float u = (float(e % std::uint32_t(texWidth)) + 0.5f) / float(texWidth);
        const float v = (float(e / std::uint32_t(texWidth)) + 0.5f) / float(texHeight);
        return {u, flipV ? 1.0f - v : v};
    }
    /// Makes the palette the distinct ones of @p colours, sorted, and the texture that holds them.
    void setPalette(std::vector<std::uint32_t> colours)
    {
        std::sort(colours.begin(), colours.end());
        colours.erase(std::unique(colours.begin(), colours.end()), colours.end());
        palette = std::move(colours);
        slot.clear();
        for (std::size_t i = 0; i < palette.size(); ++i)
            slot[palette[i]] = std::uint32_t(i);
        texWidth = int(std::max<std::size_t>(1, std::min<std::size_t>(256, palette.size())));
        texHeight = int(std::max<std::size_t>(1, (palette.size() + std::size_t(texWidth) - 1) / std::size_t(texWidth)));
    }
    std::string png() const
    {
        std::vector<std::uint32_t> texels(std::size_t(texWidth) * std::size_t(texHeight), 0xff000000u);
        std::copy(palette.begin(), palette.end(), texels.begin());
        return encodePng(texWidth, texHeight, texels);
    }
};

Result<Surface> surfaceOf(const VoxelFormat &format, const VoxelGrid &source, const WriteOptions &options, Interrupter &interrupter)
{
    Result<OrientedGrid> oriented = OrientedGrid::of(format, source, options);
    if (!oriented)
        return oriented.error();
    const QString faces = options.value(QStringLiteral("faces"));
    if (!faces.isEmpty() && faces != QLatin1String("merged") && faces != QLatin1String("each"))
        return makeError(Error::Kind::Input, QStringLiteral("faces is merged or each, not '%1'").arg(faces));
    Surface s;
    s.oriented.emplace(std::move(oriented).value());
    const std::vector<VoxelQuad> quads = voxelQuads(s.grid(), faces != QLatin1String("each"), interrupter);
    s.mesh = triangulate(quads, s.grid(), interrupter);
    if (interrupter.wasInterrupted())
        return makeError(Error::Kind::Cancelled, QStringLiteral("the export was cancelled"));
    if (!s.grid().hasColour())
        for (std::uint32_t &c : s.mesh.colours)
            c = packRgba8(Rgba8{200, 200, 200, 255});
    s.setPalette(s.mesh.colours);
    return s;
}

/// What a mesh export says it wrote ("1,024 triangles, 1 colour").
QString meshNote(std::size_t triangles, std::size_t colours)
{
    return countText(triangles, QStringLiteral("triangle"), QStringLiteral("triangles")) + QStringLiteral(", ") +
           countText(colours, QStringLiteral("colour"), QStringLiteral("colours"));
}

void appendNumber(std::string &out, double v)
{
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 9);
    out.append(buf, r.ptr);
}

} // namespace

std::string encodePng(int width, int height, const std::vector<std::uint32_t> &texels)
{
    std::string raw;
    raw.reserve(std::size_t(height) * (1 + 4 * std::size_t(width)));
    for (int y = 0; y < height; ++y) {
        raw += '\0'; // filter: none
        raw.append(reinterpret_cast<const char *>(texels.data() + std::size_t(y) * std::size_t(width)), 4 * std::size_t(width));
    }
    uLongf size = compressBound(uLong(raw.size()));
    std::string z(size, '\0');
    if (compress2(reinterpret_cast<Bytef *>(z.data()), &size, reinterpret_cast<const Bytef *>(raw.data()), uLong(raw.size()), 6) != Z_OK)
        throw std::runtime_error("cannot compress the palette image");
    z.resize(size);
    std::string png("\x89PNG\r\n\x1a\n", 8);
    auto chunk = [&](const char *type, const std::string &data) {
        put32be(png, std::uint32_t(data.size()));
        std::string body(type, 4);
        body += data;
        png += body;
        put32be(png, std::uint32_t(crc32(0, reinterpret_cast<const Bytef *>(body.data()), uInt(body.size()))));
    };
    std::string ihdr;
    put32be(ihdr, std::uint32_t(width));
    put32be(ihdr, std::uint32_t(height));
    ihdr += char(8), ihdr += char(6), ihdr += char(0), ihdr += char(0), ihdr += char(0); // 8-bit RGBA
    chunk("IHDR", ihdr);
    chunk("IDAT", z);
    chunk("IEND", {});
    return png;
}

// ---- OBJ ---------------------------------------------------------------------------------

QList<FormatOption> VoxelMeshFormat::formatOptions() const { return {mergeOption()}; }

ObjVoxelFormat::ObjVoxelFormat()
    : VoxelMeshFormat(QStringLiteral("Wavefront OBJ mesh"), QStringLiteral("obj"),
                      QStringLiteral("any 3D package: the voxels' outer faces as one closed mesh, with a palette texture"))
{
}

Result<WriteReport> ObjVoxelFormat::write(const VoxelGrid &grid, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing OBJ mesh");
    Result<Surface> surface = surfaceOf(*this, grid, options, interrupter);
    if (!surface)
        return surface.error();
    const Surface &s = surface.value();
    const QFileInfo info(path);
    const QString base = info.completeBaseName();
    const QString mtlPath = info.dir().filePath(base + QStringLiteral(".mtl"));
    const QString pngPath = info.dir().filePath(base + QStringLiteral(".png"));
    // The texture, the material and the mesh as one set: all of them replaced, or none.
    auto png = [&](QIODevice &f) { writeAll(f, s.png()); };
    auto mtl = [&](QIODevice &f) {
        writeAll(f, QStringLiteral("# Voxsmith voxel palette\nnewmtl palette\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd %1.png\n").arg(base).toStdString());
    };
    auto obj = [&](QIODevice &f) {
        std::string out = QStringLiteral("# Voxsmith %1: %2 voxels as %3 triangles, in mesh units, %4 up\nmtllib %5.mtl\no voxels\n")
                              .arg(QStringLiteral(VOXSMITH_VERSION)).arg(grid.voxelCount()).arg(s.mesh.indices.size() / 3)
                              .arg(upAxisName(s.oriented->upAxis())).arg(base).toStdString();
        // A point of the surface is one "v" whatever the colours that meet there (a colour is a
        // texture coordinate), so that the mesh is a manifold by index (VoxelMesh::points).
        std::vector<std::uint32_t> point(s.mesh.positions2.size()); // (numbered as written)
        std::uint32_t written = 0;
        for (std::size_t v = 0; v < s.mesh.positions2.size(); ++v) {
            if (s.mesh.points[v] != v) {
                point[v] = point[s.mesh.points[v]];
                continue;
            }
            point[v] = written++;
            const glm::dvec3 p = s.world(v);
            out += "v ";
            appendNumber(out, p.x), out += ' ', appendNumber(out, p.y), out += ' ', appendNumber(out, p.z);
            out += '\n';
            flushWhenFull(f, out);
        }
        for (std::uint32_t colour : s.palette) {
            const glm::vec2 t = s.uv(colour, true);
            out += "vt ", appendNumber(out, t.x), out += ' ', appendNumber(out, t.y), out += '\n';
        }
        out += "usemtl palette\n";
        // A vertex has one colour, so its texture coordinate is its colour's palette entry.
        std::vector<std::uint32_t> texcoord(s.mesh.colours.size());
        for (std::size_t v = 0; v < texcoord.size(); ++v)
            texcoord[v] = s.slot.at(s.mesh.colours[v]) + 1;
        char buf[96];
        auto number = [](char *at, std::uint32_t v) { return std::to_chars(at, at + 12, v).ptr; };
        for (std::size_t t = 0; t + 2 < s.mesh.indices.size(); t += 3) {
            char *w = buf;
            *w++ = 'f';
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t v = s.mesh.indices[t + std::size_t(k)];
                *w++ = ' ';
                w = number(w, point[v] + 1);
                *w++ = '/';
                w = number(w, texcoord[v]);
            }
            *w++ = '\n';
            out.append(buf, std::size_t(w - buf));
            if (flushWhenFull(f, out) && interrupter.wasInterrupted(int(100 * t / std::max<std::size_t>(1, s.mesh.indices.size()))))
                throw WriteCancelled{};
        }
        writeAll(f, out);
    };
    if (Result<void> r = writeFiles({{pngPath, png}, {mtlPath, mtl}, {path, obj}}); !r)
        return r.error();
    WriteReport report{{path, mtlPath, pngPath}, {}, {}};
    report.notes << meshNote(s.mesh.indices.size() / 3, s.palette.size());
    return report;
}

// ---- PLY ---------------------------------------------------------------------------------

PlyVoxelFormat::PlyVoxelFormat()
    : VoxelMeshFormat(QStringLiteral("Stanford PLY"), QStringLiteral("ply"),
                      QStringLiteral("the voxels' outer faces as one closed mesh with vertex colours, or a point cloud of voxel centres"))
{
}

QList<FormatOption> PlyVoxelFormat::formatOptions() const
{
    return {choiceOf("ply", "Contents", "mesh (default: the closed surface of the voxels) or points (every voxel centre, with colour and normal)",
                     "A surface mesh of the voxels' outer faces, or one point at the centre of every voxel with its colour and normal.",
                     {"mesh", "points"}, {"Surface mesh", "Point cloud of voxel centres"}),
            mergeOption()};
}

Result<WriteReport> PlyVoxelFormat::write(const VoxelGrid &source, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing PLY file");
    const QString kind = options.value(QStringLiteral("ply"));
    if (!kind.isEmpty() && kind != QLatin1String("mesh") && kind != QLatin1String("points"))
        return makeError(Error::Kind::Input, QStringLiteral("a .ply holds a mesh or points, not '%1'").arg(kind));
    if (kind == QLatin1String("points")) {
        const Result<OrientedGrid> oriented = OrientedGrid::of(*this, source, options);
        if (!oriented)
            return oriented.error();
        const VoxelGrid &grid = oriented->grid();
        const GridSpec &spec = grid.spec();
        Result<void> r = writeFile(path, [&](QIODevice &f) {
            std::string out = QStringLiteral("ply\nformat binary_little_endian 1.0\ncomment Voxsmith %1: voxel centres in mesh units, voxel size %2, %4 up\n"
                                             "element vertex %3\nproperty float x\nproperty float y\nproperty float z\n"
                                             "property float nx\nproperty float ny\nproperty float nz\n"
                                             "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n")
                                  .arg(QStringLiteral(VOXSMITH_VERSION)).arg(spec.voxelSize, 0, 'g', 9).arg(grid.voxelCount())
                                  .arg(upAxisName(oriented->upAxis())).toStdString();
            std::uint64_t done = 0;
            for (const auto &b : grid.blocks()) {
                const glm::ivec3 o = b->origin();
                b->forEachOn([&](int offset, const VoxelAttributes &a) {
                    const glm::ivec3 v = o + VoxelBlock::localOf(offset);
                    const glm::dvec3 p = spec.indexToWorld(v);
                    glm::vec3 n(0.0f);
                    if (grid.hasNormals() && a.normal != VoxelAttributes::NoNormal) {
                        n = decodeNormal(a.normal);
                    } else { // the open sides, when the voxelizer gave no normal
                        for (int axis = 0; axis < 3; ++axis)
                            for (int sgn : {-1, 1}) {
                                glm::ivec3 q = v;
                                q[axis] += sgn;
                                if (!grid.isOn(q))
                                    n[axis] += float(sgn);
                            }
                        const float len = std::sqrt(n.x * n.x + n.y * n.y + n.z * n.z);
                        if (len > 0)
                            n /= len;
                    }
                    put(out, float(p.x)), put(out, float(p.y)), put(out, float(p.z));
                    put(out, n.x), put(out, n.y), put(out, n.z);
                    const Rgba8 c = grid.hasColour() ? a.colour : Rgba8{200, 200, 200, 255};
                    out += char(c.r), out += char(c.g), out += char(c.b);
                });
                done += std::uint64_t(b->count());
                if (flushWhenFull(f, out) && interrupter.wasInterrupted(int(100 * done / std::max<std::uint64_t>(1, grid.voxelCount()))))
                    throw WriteCancelled{};
            }
            writeAll(f, out);
        });
        if (!r)
            return r.error();
        return WriteReport{{path}, {}, {countText(grid.voxelCount(), QStringLiteral("point"), QStringLiteral("points"))}};
    }
    Result<Surface> surface = surfaceOf(*this, source, options, interrupter);
    if (!surface)
        return surface.error();
    const Surface &s = surface.value();
    Result<void> r = writeFile(path, [&](QIODevice &f) {
        std::string out = QStringLiteral("ply\nformat binary_little_endian 1.0\ncomment Voxsmith %1: the voxels' surface in mesh units, %4 up\n"
                                         "element vertex %2\nproperty float x\nproperty float y\nproperty float z\n"
                                         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                                         "element face %3\nproperty list uchar uint vertex_indices\nend_header\n")
                              .arg(QStringLiteral(VOXSMITH_VERSION)).arg(s.mesh.positions2.size()).arg(s.mesh.indices.size() / 3)
                              .arg(upAxisName(s.oriented->upAxis())).toStdString();
        for (std::size_t v = 0; v < s.mesh.positions2.size(); ++v) {
            const glm::dvec3 p = s.world(v);
            const Rgba8 c = unpackRgba8(s.mesh.colours[v]);
            put(out, float(p.x)), put(out, float(p.y)), put(out, float(p.z));
            out += char(c.r), out += char(c.g), out += char(c.b);
            flushWhenFull(f, out);
        }
        for (std::size_t t = 0; t + 2 < s.mesh.indices.size(); t += 3) {
            out += char(3);
            put(out, s.mesh.indices[t]), put(out, s.mesh.indices[t + 1]), put(out, s.mesh.indices[t + 2]);
            if (flushWhenFull(f, out) && interrupter.wasInterrupted(int(100 * t / std::max<std::size_t>(1, s.mesh.indices.size()))))
                throw WriteCancelled{};
        }
        writeAll(f, out);
    });
    if (!r)
        return r.error();
    return WriteReport{{path}, {}, {meshNote(s.mesh.indices.size() / 3, s.palette.size())}};
}

// ---- glTF binary -------------------------------------------------------------------------

GlbVoxelFormat::GlbVoxelFormat()
    : VoxelMeshFormat(QStringLiteral("glTF binary"), QStringLiteral("glb"),
                      QStringLiteral("game engines and the web: the voxels' outer faces as one closed mesh, with a palette texture"))
{
}

namespace {

/// One node of a .glb: a layer's surface (or the whole grid's), named.
struct GlbPart
{
    QString name;
    Surface surface;
    std::shared_ptr<const VoxelGrid> grid; ///< the voxels the surface's grid() may point to (a layer's, less what is above it)
};

/// Gives every part one palette, of all their colours: the file has one texture.
void sharePalette(std::vector<GlbPart> &parts)
{
    std::vector<std::uint32_t> all;
    for (const GlbPart &p : parts)
        all.insert(all.end(), p.surface.palette.begin(), p.surface.palette.end());
    for (GlbPart &p : parts)
        p.surface.setPalette(all);
}

/// The parts of a .glb: with several layers, a node per visible layer that shows voxels
/// (each without the voxels a visible layer above it covers, as the views show them), else
/// the grid's one node.
Result<std::vector<GlbPart>> glbParts(const VoxelFormat &format, const VoxelGrid &grid, const WriteOptions &options, Interrupter &interrupter)
{
    std::vector<GlbPart> parts;
    if (options.layers.size() < 2) {
        Result<Surface> s = surfaceOf(format, grid, options, interrupter);
        if (!s)
            return s.error();
        parts.push_back({QStringLiteral("voxels"), std::move(s).value(), nullptr});
        return parts;
    }
    for (std::size_t l = 0; l < options.layers.size(); ++l) {
        const WriteLayer &layer = options.layers[l];
        if (!layer.visible || layer.grid->isEmpty())
            continue;
        auto shown = std::make_shared<VoxelGrid>(*layer.grid);
        for (std::size_t u = l + 1; u < options.layers.size(); ++u)
            if (options.layers[u].visible)
                options.layers[u].grid->forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) { shown->clearVoxel(v); });
        if (shown->isEmpty())
            continue;
        Result<Surface> s = surfaceOf(format, *shown, options, interrupter);
        if (!s)
            return s.error();
        parts.push_back({layer.name, std::move(s).value(), std::move(shown)});
    }
    sharePalette(parts);
    return parts;
}

/// The glTF arrays that grow with each part.
struct GlbJson
{
    QJsonArray nodes, sceneNodes, meshes, views, accessors;
};

QJsonObject glbView(std::size_t offset, std::size_t length, int target)
{
    QJsonObject o{{QStringLiteral("buffer"), 0}, {QStringLiteral("byteOffset"), qint64(offset)}, {QStringLiteral("byteLength"), qint64(length)}};
    if (target)
        o[QStringLiteral("target")] = target;
    return o;
}

/// Appends @p part's positions, texture coordinates and indices to @p bin, and its views,
/// accessors, mesh and node to @p j.
void appendPart(const GlbPart &part, std::string &bin, GlbJson &j)
{
    const Surface &s = part.surface;
    const std::size_t nv = s.mesh.positions2.size(), ni = s.mesh.indices.size();
    glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
    const std::size_t posOffset = bin.size();
    for (std::size_t v = 0; v < nv; ++v) {
        const glm::vec3 p(s.world(v));
        lo = glm::min(lo, p), hi = glm::max(hi, p);
        put(bin, p.x), put(bin, p.y), put(bin, p.z);
    }
    const std::size_t uvOffset = bin.size();
    for (std::size_t v = 0; v < nv; ++v) {
        const glm::vec2 t = s.uv(s.mesh.colours[v], false);
        put(bin, t.x), put(bin, t.y);
    }
    const std::size_t indexOffset = bin.size();
    bin.append(reinterpret_cast<const char *>(s.mesh.indices.data()), ni * 4);
    const int firstView = int(j.views.size());
    j.views.append(glbView(posOffset, nv * 12, 34962));
    j.views.append(glbView(uvOffset, nv * 8, 34962));
    j.views.append(glbView(indexOffset, ni * 4, 34963));
    const int firstAccessor = int(j.accessors.size());
    j.accessors.append(QJsonObject{{QStringLiteral("bufferView"), firstView}, {QStringLiteral("componentType"), 5126}, {QStringLiteral("count"), qint64(nv)},
                                   {QStringLiteral("type"), QStringLiteral("VEC3")}, {QStringLiteral("min"), QJsonArray{lo.x, lo.y, lo.z}},
                                   {QStringLiteral("max"), QJsonArray{hi.x, hi.y, hi.z}}});
    j.accessors.append(QJsonObject{{QStringLiteral("bufferView"), firstView + 1}, {QStringLiteral("componentType"), 5126}, {QStringLiteral("count"), qint64(nv)},
                                   {QStringLiteral("type"), QStringLiteral("VEC2")}});
    j.accessors.append(QJsonObject{{QStringLiteral("bufferView"), firstView + 2}, {QStringLiteral("componentType"), 5125}, {QStringLiteral("count"), qint64(ni)},
                                   {QStringLiteral("type"), QStringLiteral("SCALAR")}});
    const QJsonObject attributes{{QStringLiteral("POSITION"), firstAccessor}, {QStringLiteral("TEXCOORD_0"), firstAccessor + 1}};
    j.sceneNodes.append(int(j.nodes.size()));
    j.nodes.append(QJsonObject{{QStringLiteral("mesh"), int(j.meshes.size())}, {QStringLiteral("name"), part.name}});
    j.meshes.append(QJsonObject{{QStringLiteral("name"), part.name},
                                {QStringLiteral("primitives"), QJsonArray{QJsonObject{{QStringLiteral("attributes"), attributes},
                                                                                      {QStringLiteral("indices"), firstAccessor + 2},
                                                                                      {QStringLiteral("material"), 0}}}}});
}

} // namespace

Result<WriteReport> GlbVoxelFormat::write(const VoxelGrid &grid, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing glTF file");
    Result<std::vector<GlbPart>> made = glbParts(*this, grid, options, interrupter);
    if (!made)
        return made.error();
    const std::vector<GlbPart> &parts = made.value();
    std::size_t triangles = 0;
    for (const GlbPart &p : parts)
        triangles += p.surface.mesh.indices.size() / 3;
    if (triangles == 0)
        return makeError(Error::Kind::Input, QStringLiteral("cannot write %1: there are no voxels, and a glTF mesh needs triangles").arg(path));
    std::string bin;
    GlbJson j;
    for (const GlbPart &part : parts)
        if (!part.surface.mesh.indices.empty())
            appendPart(part, bin, j);
    const Surface &first = parts.front().surface;
    const std::size_t imageOffset = bin.size();
    const std::string png = first.png();
    bin += png;
    while (bin.size() % 4)
        bin += '\0';
    j.views.append(glbView(imageOffset, png.size(), 0));

    QJsonObject gltf;
    gltf[QStringLiteral("asset")] = QJsonObject{{QStringLiteral("version"), QStringLiteral("2.0")}, {QStringLiteral("generator"), QStringLiteral("Voxsmith " VOXSMITH_VERSION)},
                                         {QStringLiteral("extras"), QJsonObject{{QLatin1String(UpAxisKey), upAxisName(first.oriented->upAxis())}}}};
    gltf[QStringLiteral("scene")] = 0;
    gltf[QStringLiteral("scenes")] = QJsonArray{QJsonObject{{QStringLiteral("nodes"), j.sceneNodes}}};
    gltf[QStringLiteral("nodes")] = j.nodes;
    gltf[QStringLiteral("meshes")] = j.meshes;
    gltf[QStringLiteral("materials")] = QJsonArray{QJsonObject{
        {QStringLiteral("name"), QStringLiteral("palette")},
        {QStringLiteral("pbrMetallicRoughness"), QJsonObject{{QStringLiteral("baseColorTexture"), QJsonObject{{QStringLiteral("index"), 0}}},
                                                             {QStringLiteral("metallicFactor"), 0.0},
                                                             {QStringLiteral("roughnessFactor"), 1.0}}}}};
    gltf[QStringLiteral("textures")] = QJsonArray{QJsonObject{{QStringLiteral("sampler"), 0}, {QStringLiteral("source"), 0}}};
    gltf[QStringLiteral("samplers")] = QJsonArray{QJsonObject{{QStringLiteral("magFilter"), 9728}, {QStringLiteral("minFilter"), 9728},
                                                              {QStringLiteral("wrapS"), 33071}, {QStringLiteral("wrapT"), 33071}}};
    gltf[QStringLiteral("images")] = QJsonArray{QJsonObject{{QStringLiteral("bufferView"), int(j.views.size()) - 1}, {QStringLiteral("mimeType"), QStringLiteral("image/png")}}};
    gltf[QStringLiteral("bufferViews")] = j.views;
    gltf[QStringLiteral("accessors")] = j.accessors;
    gltf[QStringLiteral("buffers")] = QJsonArray{QJsonObject{{QStringLiteral("byteLength"), qint64(bin.size())}}};
    std::string json = QJsonDocument(gltf).toJson(QJsonDocument::Compact).toStdString();
    while (json.size() % 4)
        json += ' ';
    const std::uint64_t total = 12 + 8 + json.size() + 8 + bin.size();
    if (total > 0xffffffffull)
        return makeError(Error::Kind::Limit, QStringLiteral("cannot write %1: the mesh is over 4 GiB, more than a .glb file holds; use .ply or a lower resolution").arg(path));
    Result<void> r = writeFile(path, [&](QIODevice &f) {
        std::string head;
        put(head, std::uint32_t(0x46546C67)), put(head, std::uint32_t(2)), put(head, std::uint32_t(total));
        put(head, std::uint32_t(json.size())), put(head, std::uint32_t(0x4E4F534A));
        writeAll(f, head);
        writeAll(f, json);
        std::string binHead;
        put(binHead, std::uint32_t(bin.size())), put(binHead, std::uint32_t(0x004E4942));
        writeAll(f, binHead);
        writeAll(f, bin);
    });
    if (!r)
        return r.error();
    QString note = meshNote(triangles, first.palette.size());
    if (options.layers.size() > 1)
        note += QStringLiteral(", %1").arg(parts.size() == 1 ? QStringLiteral("1 node") : QStringLiteral("%1 nodes, a visible layer each").arg(parts.size()));
    return WriteReport{{path}, {}, {note}};
}

// ---- STL ---------------------------------------------------------------------------------

StlVoxelFormat::StlVoxelFormat()
    : VoxelMeshFormat(QStringLiteral("STL mesh"), QStringLiteral("stl"),
                      QStringLiteral("3D printing: the voxels' outer faces as one closed mesh (binary STL, no colours)"))
{
}

QList<FormatOption> StlVoxelFormat::formatOptions() const
{
    return {choiceOf("contacts", "Voxels meeting at an edge or corner",
                     "keep (default: as they are, counted in a warning) or bridge (a voxel added at each, so that a slicer sees a manifold)",
                     "STL has no shared vertices: where two voxels meet only along an edge or at a corner, a slicer sees an edge of four "
                     "triangles. Bridging adds a voxel at each such place.",
                     {"keep", "bridge"}, {"Keep them (and warn)", "Bridge each with a voxel"}),
            mergeOption()};
}

Result<WriteReport> StlVoxelFormat::write(const VoxelGrid &source, const QString &path, const WriteOptions &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Writing STL mesh");
    const QString contacts = options.value(QStringLiteral("contacts"));
    if (!contacts.isEmpty() && contacts != QLatin1String("keep") && contacts != QLatin1String("bridge"))
        return makeError(Error::Kind::Input, QStringLiteral("contacts is keep or bridge, not '%1'").arg(contacts));
    std::optional<VoxelGrid> bridged;
    std::size_t added = 0;
    if (contacts == QLatin1String("bridge")) {
        bridged.emplace(source);
        added = bridgeContacts(*bridged, interrupter);
    }
    const VoxelGrid &grid = bridged ? *bridged : source;
    const VoxelContacts left = voxelContacts(grid);
    Result<Surface> surface = surfaceOf(*this, grid, options, interrupter);
    if (!surface)
        return surface.error();
    const Surface &s = surface.value();
    const std::size_t triangles = s.mesh.indices.size() / 3;
    if (triangles > std::numeric_limits<std::uint32_t>::max())
        return makeError(Error::Kind::Limit, QStringLiteral("the surface has %1 triangles; an STL file holds at most %2").arg(triangles).arg(std::numeric_limits<std::uint32_t>::max()));
    Result<void> r = writeFile(path, [&](QIODevice &f) {
        // 80 bytes that must not begin with "solid" (the text form's first word).
        std::string out = QStringLiteral("Voxsmith %1: %2 voxels, in mesh units, %3 up").arg(QStringLiteral(VOXSMITH_VERSION)).arg(grid.voxelCount())
                              .arg(upAxisName(s.oriented->upAxis())).toStdString();
        out.resize(79, ' ');
        out += '\0'; // (for readers that print it as a C string)
        put(out, std::uint32_t(triangles));
        for (std::size_t t = 0; t < triangles; ++t) {
            const glm::dvec3 a = s.world(s.mesh.indices[3 * t]), b = s.world(s.mesh.indices[3 * t + 1]), c = s.world(s.mesh.indices[3 * t + 2]);
            const glm::dvec3 n = glm::cross(b - a, c - a);
            const double len = std::sqrt(glm::dot(n, n));
            const glm::dvec3 unit = len > 0 ? n / len : glm::dvec3(0);
            for (const glm::dvec3 &v : {unit, a, b, c})
                put(out, float(v.x)), put(out, float(v.y)), put(out, float(v.z));
            put(out, std::uint16_t(0));
            if (flushWhenFull(f, out) && interrupter.wasInterrupted(int(100 * t / std::max<std::size_t>(1, triangles))))
                throw WriteCancelled{};
        }
        writeAll(f, out);
    });
    if (!r)
        return r.error();
    WriteReport report{{path}, {}, {countText(triangles, QStringLiteral("triangle"), QStringLiteral("triangles"))}};
    if (added > 0)
        report.notes << QStringLiteral("%1 added where voxels met only along an edge or at a corner")
                            .arg(countText(added, QStringLiteral("voxel"), QStringLiteral("voxels")));
    if (left.total() > 0) {
        QStringList where;
        if (left.edges > 0)
            where << QStringLiteral("along %1").arg(countText(left.edges, QStringLiteral("edge"), QStringLiteral("edges")));
        if (left.corners > 0)
            where << QStringLiteral("at %1").arg(countText(left.corners, QStringLiteral("corner"), QStringLiteral("corners")));
        report.warnings << QStringLiteral("voxels meet only %1: a slicer sees %2 as not manifold%3")
                               .arg(where.join(QStringLiteral(" and ")), left.total() == 1 ? QStringLiteral("that place") : QStringLiteral("those places"),
                                    bridged ? QStringLiteral(" (they lie at the grid's side, where no voxel can be added)")
                                            : QStringLiteral("; bridging them adds a voxel at each"));
    }
    return report;
}

VOXSMITH_REGISTER_FORMAT(ObjVoxelFormat, 40)
VOXSMITH_REGISTER_FORMAT(PlyVoxelFormat, 41)
VOXSMITH_REGISTER_FORMAT(GlbVoxelFormat, 42)
VOXSMITH_REGISTER_FORMAT(StlVoxelFormat, 43)

} // namespace voxsmith
