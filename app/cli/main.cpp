// voxsmith-cli: mesh in, voxel file out, no display needed. Its options are a stable interface.
#include "cliinterrupter.h"

#include "gl/glcapabilities.h"
#include "gl/glcontext.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "processmemory.h"
#include "counttext.h"
#include "formats/vdbformat.h"
#include "formats/voxelformat.h"
#include "voxelize/voxelizer.h"

#include <QCoreApplication>
#include <QUtf8StringView>
#include <QDir>
#include <QFileInfo>
#include <QHash>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLocale>
#include <QSet>

#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <optional>
#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>
#include <unordered_set>

using namespace voxsmith;

namespace {

/// A voxelize option flag and the key of the options' text form it sets; %1 in the error is
/// the flag as given, %2 the value.
struct OptionFlag
{
    const char *flag, *key, *error;
    const char *refused = nullptr; ///< a value the key takes but the flag does not
};

const OptionFlag *optionFlag(const QString &a)
{
    static const OptionFlag flags[] = {
        {"--backend", "backend", "%1 takes auto, cpu or gpu, not '%2'"},
        {"--raster", "raster", "%1 takes hardware, software or none, not '%2'", "best"},
        {"--voxels", "voxels", "%1 takes conservative or thin, not '%2'"},
        {"--fill", "fill", "%1 takes surface or solid, not '%2'"},
        {"--inside", "inside", "%1 takes auto, winding, parity or flood, not '%2'"},
        {"--color", "colourMode", "%1 takes mean or dominant, not '%2'"},
        {"--colour", "colourMode", "%1 takes mean or dominant, not '%2'"},
        {"--fill-color", "interior", "%1 takes a colour as #rrggbb or r,g,b, not '%2'"},
        {"--fill-colour", "interior", "%1 takes a colour as #rrggbb or r,g,b, not '%2'"},
    };
    for (const OptionFlag &f : flags)
        if (a == QLatin1String(f.flag))
            return &f;
    return nullptr;
}


constexpr int ExitOk = 0, ExitFailure = 1, ExitUsage = 2;

const char *usageText =
    "Usage: voxsmith-cli voxelize INPUT... -o OUTPUT [options]\n"
    "   or: voxsmith-cli voxelize --sample -o OUTPUT [options]\n"
    "   or: voxsmith-cli convert INPUT -o OUTPUT [--from-up y|z] [format options]\n"
    "   or: voxsmith-cli formats\n"
    "   or: voxsmith-cli info [FILE... [--json]]\n"
    "   or: voxsmith-cli --help | --version\n"
    "\n"
    "voxelize options:\n"
    "  -o, --output PATH       output file; its extension picks the format (see 'formats'); with\n"
    "                          several inputs or a folder, the folder to write into\n"
    "  --format EXT            the output format when OUTPUT is a folder (default vdb)\n"
    "  --layers                several inputs into one OUTPUT, a layer per input, on one grid\n"
    "                          that holds them all where their coordinates put them (.vdb and\n"
    "                          .vox keep the layers; other formats get them merged)\n"
    "  -j, --jobs N            meshes converted at once, in a batch (default 1: each conversion\n"
    "                          already uses every core)\n"
    "  -r, --resolution N      voxels along the longest side of the mesh, 16 to 4096 (default 256)\n"
    "  --voxel-size S          voxels S wide in mesh units, instead of --resolution\n"
    "  --backend B             auto (default), cpu or gpu\n"
    "  --raster M              GPU raster mode: hardware, software or none (default: best available)\n"
    "  --voxels V              conservative (default: every voxel a triangle touches) or thin\n"
    "  --fill F                surface (default) or solid: also every voxel inside the mesh\n"
    "  --inside M              how --fill solid finds the inside: auto (default: the exact test\n"
    "                          for the mesh), winding (winding number), parity (ray parity) or\n"
    "                          flood (what the outside cannot reach)\n"
    "  --fill-color C          colour of the inside voxels, #rrggbb or r,g,b (default: the\n"
    "                          surface's mean colour)\n"
    "  --color M               mean (default: the area-weighted mean) or dominant (the colour\n"
    "                          covering the most area: no colour is invented; CPU backend)\n"
    "  --no-color              skip colours (written files then have no Cd grid)\n"
    "  --normals               also compute normals (a 'normal' grid in .vdb files)\n"
    "  --stats                 print time per stage and memory\n"
    "  --allow-outside-files   read the files a mesh names (materials, textures, glTF buffers)\n"
    "                          from any folder (default: the mesh's folder and below only)\n"
    "  --sample                voxelize the built-in sample mesh instead of INPUT\n"
    "\n"
    "info without FILE reports the GPU; with FILE... what each voxel file holds (grid, voxel size,\n"
    "origin, up axis, voxels, colours, layers, models or grids, metadata, warnings):\n"
    "  --json                  as JSON: an array of one object per file\n"
    "\n"
    "convert options:\n"
    "  --from-up y|z           the up axis of an input that does not say: a .vdb from a program\n"
    "                          other than Voxsmith, Blender, Houdini, Maya or Unreal (default y)\n"
    "\n"
    "format options (voxelize and convert; 'voxsmith-cli formats' lists which format takes which):\n"
    "  --up y|z                the file's up axis (default: the model's own; Z for .vox and .stl,\n"
    "                          Y for .glb). Z up: Blender (.vdb and .ply are not turned on import),\n"
    "                          MagicaVoxel, 3D printing; Y up: Houdini, Maya, Unity, glTF.\n"
    "                          A Y-up model written Z up turns as Blender turns it: (x, y, z) -> (x, -z, y)\n"
    "  --vdb fog|levelset      .vdb: a fog volume with colours (default) or a narrow-band level set\n"
    "  --vdb-layers merged|separate  .vdb of layers: a grid set per layer (default for layers) or merged\n"
    "  --palette FILE          .vox: map colours to this palette (.vox, palette image or #rrggbb lines)\n"
    "  --ply mesh|points       .ply: the voxels' surface (default) or a point cloud of voxel centres\n"
    "  --faces merged|each     .obj, .ply, .glb, .stl: merge coplanar faces of one colour (default) or not\n"
    "  --contacts keep|bridge  .stl: where voxels meet only along an edge or at a corner, keep that\n"
    "                          (default: counted in a warning) or add a voxel there (a manifold)\n"
    "\n"
    "Exit status: 0 success, 1 the input or processing failed (in a batch: any mesh), 2 usage error.\n";

void printErr(const QString &s) { std::fprintf(stderr, "%s\n", qPrintable(s)); }
int usageError(const QString &why)
{
    printErr(QStringLiteral("error: ") + why);
    std::fprintf(stderr, "Try 'voxsmith-cli --help'.\n");
    return ExitUsage;
}
int failure(const QString &why)
{
    printErr(QStringLiteral("error: ") + why);
    return ExitFailure;
}

double secondsSince(std::chrono::steady_clock::time_point t)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

QString megabytes(double bytes) { return QString::number(bytes / (1024.0 * 1024.0), 'f', 1) + QStringLiteral(" MiB"); }

int runInfo()
{
    std::printf("Voxsmith %s\n", VOXSMITH_VERSION);
    auto ctx = HeadlessGLContext::create();
    if (!ctx) {
        std::printf("OpenGL: not available without a display: %s\n", qPrintable(ctx.error().message));
        std::printf("GPU backend: unavailable (the CPU backend is used)\n");
        return ExitOk;
    }
    const GLCapabilities caps = GLCapabilities::query();
    std::printf("OpenGL vendor: %s\n", qPrintable(caps.vendor));
    std::printf("OpenGL renderer: %s\n", qPrintable(caps.renderer));
    std::printf("OpenGL version: %s (GLSL %s)\n", qPrintable(caps.version), qPrintable(caps.glsl));
    std::printf("EGL platform: %s\n", qPrintable(ctx.value()->platform()));
    std::printf("Hardware conservative rasterization: %s\n",
                caps.hasHardwareConservativeRaster()
                    ? (caps.nvConservativeRaster ? "yes (GL_NV_conservative_raster)" : "yes (GL_INTEL_conservative_rasterization)")
                    : qPrintable(QStringLiteral("no (") + caps.hardwareRasterUnavailableReason() + QStringLiteral(")")));
    std::printf("Max 3D texture size: %d\n", caps.max3DTextureSize);
    std::printf("Max viewport: %d x %d\n", caps.maxViewport[0], caps.maxViewport[1]);
    std::printf("Max shader storage block: %s\n", qPrintable(megabytes(double(caps.maxShaderStorageBlockSize))));
    if (caps.dedicatedMemoryKiB >= 0)
        std::printf("GPU memory: %s dedicated, %s available\n", qPrintable(megabytes(caps.dedicatedMemoryKiB * 1024.0)),
                    qPrintable(megabytes(caps.availableMemoryKiB * 1024.0)));
    std::printf("GPU backend: %s\n", caps.isAtLeast45() ? "available" : "unavailable (needs OpenGL 4.5)");
    return ExitOk;
}

/// What `info FILE` says of one voxel file, as JSON (printed as text or as it is).
Result<QJsonObject> describeFile(const QString &path)
{
    const std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(path, VoxelFormat::Read);
    if (!format)
        return makeError(Error::Kind::Input, QStringLiteral("%1 is not a voxel file Voxsmith reads (it reads .%2)")
                                                 .arg(path, FormatRegistry::extensions(VoxelFormat::Read).join(QStringLiteral(", ."))));
    CliInterrupter interrupter;
    Result<std::vector<ReadLayer>> layers = format->readLayers(path, interrupter);
    if (!layers)
        return layers.error();
    const VoxelGrid merged = visibleLayersMerged(layers.value());
    const GridSpec &spec = merged.spec();
    QJsonObject out;
    out[QStringLiteral("file")] = path;
    out[QStringLiteral("format")] = format->shortName();
    out[QStringLiteral("formatName")] = format->name();
    out[QStringLiteral("size")] = QJsonArray{spec.dims.x, spec.dims.y, spec.dims.z};
    out[QStringLiteral("voxelSize")] = spec.voxelSize;
    out[QStringLiteral("origin")] = QJsonArray{spec.origin.x, spec.origin.y, spec.origin.z};
    out[QStringLiteral("upAxis")] = upAxisName(modelUpAxis(merged));
    out[QStringLiteral("upAxisDeclared")] = hasDeclaredUpAxis(merged); // false: the file does not say, Y assumed
    out[QStringLiteral("voxels")] = double(merged.voxelCount());
    if (merged.hasColour()) {
        std::unordered_set<std::uint32_t> colours;
        merged.forEachVoxel([&](const glm::ivec3 &, const VoxelAttributes &a) { colours.insert(packRgba8(a.colour)); });
        out[QStringLiteral("colours")] = double(colours.size());
    } else {
        out[QStringLiteral("colours")] = 0;
    }
    QJsonArray layerList;
    for (const ReadLayer &l : layers.value()) {
        QJsonObject o;
        o[QStringLiteral("name")] = l.name;
        o[QStringLiteral("visible")] = l.visible;
        o[QStringLiteral("locked")] = l.locked;
        o[QStringLiteral("voxels")] = double(l.grid.voxelCount());
        if (!l.source.isEmpty())
            o[QStringLiteral("source")] = l.source;
        layerList.append(o);
    }
    out[QStringLiteral("layers")] = layerList;
    QJsonObject details;
    for (const auto &[label, value] : format->lastRead().details)
        details[label] = value;
    if (format->shortName() == QLatin1String("vdb")) {
        const Result<VdbFileInfo> info = VdbFormat::inspect(path);
        if (!info)
            return info.error();
        QJsonArray grids;
        for (const VdbGridInfo &g : info->grids) {
            QJsonObject o;
            o[QStringLiteral("name")] = g.name;
            o[QStringLiteral("type")] = g.valueType;
            if (!g.gridClass.isEmpty())
                o[QStringLiteral("class")] = g.gridClass;
            o[QStringLiteral("voxels")] = double(g.activeVoxels);
            grids.append(o);
        }
        out[QStringLiteral("grids")] = grids;
        details[QStringLiteral("saved by")] = info->isDocument() ? QStringLiteral("Voxsmith, as a document") : QStringLiteral("an export or another program");
    }
    out[QStringLiteral("details")] = details;
    QJsonObject metadata;
    for (auto it = merged.metadata().cbegin(); it != merged.metadata().cend(); ++it)
        metadata[it.key()] = it.value();
    out[QStringLiteral("metadata")] = metadata;
    out[QStringLiteral("warnings")] = QJsonArray::fromStringList(format->lastRead().warnings);
    return out;
}

/// @p info (describeFile()) as lines of text.
QString fileInfoText(const QJsonObject &info)
{
    QLocale c(QLocale::English);
    c.setNumberOptions(QLocale::DefaultNumberOptions);
    auto number = [&](const QJsonValue &v) { return c.toString(qulonglong(v.toDouble())); };
    auto count = [&](const QJsonValue &v, const char *one, const char *many) {
        return countText(std::uint64_t(v.toDouble()), QLatin1String(one), QLatin1String(many));
    };
    const QJsonArray size = info[QStringLiteral("size")].toArray(), origin = info[QStringLiteral("origin")].toArray();
    QStringList lines;
    lines << QStringLiteral("%1: %2").arg(info[QStringLiteral("file")].toString(), info[QStringLiteral("formatName")].toString());
    auto row = [&](const QString &label, const QString &value) { lines << QStringLiteral("  %1 %2").arg(label + QLatin1Char(':'), -12).arg(value); };
    row(QStringLiteral("grid"), QStringLiteral("%1 x %2 x %3 voxels of %4, origin (%5, %6, %7)")
                                    .arg(size[0].toInt()).arg(size[1].toInt()).arg(size[2].toInt())
                                    .arg(info[QStringLiteral("voxelSize")].toDouble(), 0, 'g', 9)
                                    .arg(origin[0].toDouble(), 0, 'g', 9).arg(origin[1].toDouble(), 0, 'g', 9).arg(origin[2].toDouble(), 0, 'g', 9));
    row(QStringLiteral("up axis"), info[QStringLiteral("upAxis")].toString()
                                       + (info[QStringLiteral("upAxisDeclared")].toBool() ? QString() : QStringLiteral(" (assumed: the file does not say)")));
    row(QStringLiteral("voxels"), number(info[QStringLiteral("voxels")]));
    row(QStringLiteral("colours"), info[QStringLiteral("colours")].toDouble() > 0 ? number(info[QStringLiteral("colours")]) : QStringLiteral("none"));
    const QJsonArray layers = info[QStringLiteral("layers")].toArray();
    if (layers.size() > 1) {
        QStringList each;
        for (const QJsonValue &v : layers) {
            const QJsonObject l = v.toObject();
            QStringList flags;
            if (!l[QStringLiteral("visible")].toBool())
                flags << QStringLiteral("hidden");
            if (l[QStringLiteral("locked")].toBool())
                flags << QStringLiteral("locked");
            each << QStringLiteral("%1%2 (%3)").arg(l[QStringLiteral("name")].toString(), flags.isEmpty() ? QString() : QStringLiteral(", ") + flags.join(QStringLiteral(", ")),
                                                    count(l[QStringLiteral("voxels")], "voxel", "voxels"));
        }
        row(QStringLiteral("layers"), QStringLiteral("%1: %2").arg(layers.size()).arg(each.join(QStringLiteral("; "))));
    }
    const QJsonObject details = info[QStringLiteral("details")].toObject();
    for (auto it = details.begin(); it != details.end(); ++it)
        row(it.key(), it.value().toString());
    if (info.contains(QStringLiteral("grids"))) {
        QStringList each;
        for (const QJsonValue &v : info[QStringLiteral("grids")].toArray()) {
            const QJsonObject g = v.toObject();
            each << QStringLiteral("%1 (%2%3, %4)").arg(g[QStringLiteral("name")].toString(), g[QStringLiteral("type")].toString(),
                                                       g.contains(QStringLiteral("class")) ? QStringLiteral(", ") + g[QStringLiteral("class")].toString() : QString(),
                                                       count(g[QStringLiteral("voxels")], "voxel", "voxels"));
        }
        row(QStringLiteral("grids"), each.join(QStringLiteral(", ")));
    }
    const QJsonObject metadata = info[QStringLiteral("metadata")].toObject();
    for (const char *key : {"source", "source_path", "voxsmith_backend", "voxsmith_raster"})
        if (metadata.contains(QLatin1String(key)))
            row(QLatin1String(key), metadata[QLatin1String(key)].toString());
    for (const QJsonValue &w : info[QStringLiteral("warnings")].toArray())
        lines << QStringLiteral("  warning: ") + w.toString();
    return lines.join(QLatin1Char('\n'));
}

/// `info FILE... [--json]`: what each file holds; exit 1 if any could not be read.
int runFileInfo(QStringList args)
{
    const bool json = args.removeAll(QStringLiteral("--json")) > 0;
    for (const QString &a : args)
        if (a.startsWith(QLatin1Char('-')))
            return usageError(QStringLiteral("info takes files and --json, not '%1'").arg(a));
    if (args.isEmpty())
        return usageError(QStringLiteral("info --json needs a file"));
    QJsonArray all;
    bool failed = false;
    for (const QString &path : args) {
        const Result<QJsonObject> info = describeFile(path);
        if (!info) {
            printErr(QStringLiteral("error: ") + info.error().message);
            failed = true;
            continue;
        }
        if (json)
            all.append(info.value());
        else
            std::printf("%s\n", qPrintable(fileInfoText(info.value())));
    }
    if (json)
        std::printf("%s", QJsonDocument(all).toJson(QJsonDocument::Indented).constData());
    return failed ? ExitFailure : ExitOk;
}

/// Says in the grid's metadata which way is up in the mesh it came from (the voxelizer names
/// the mesh).
void describeSource(VoxelGrid &grid, const QString &input)
{
    setModelUpAxis(grid, input.isEmpty() ? 2 : MeshImporter::upAxisOf(input)); // the sample stands on Z
}

/// "--KEY VALUE" pairs for the output format, checked against what it takes.
struct FormatArgs
{
    QMap<QString, QString> values;
    QString firstUnknown;
};

/// Checks @p given against @p format's options; an empty string when they are fine.
QString checkFormatOptions(const VoxelFormat &format, const QMap<QString, QString> &given)
{
    const QList<FormatOption> options = format.writeOptions();
    for (auto it = given.cbegin(); it != given.cend(); ++it) {
        const auto o = std::find_if(options.begin(), options.end(), [&](const FormatOption &f) { return f.key == it.key(); });
        if (o == options.end()) {
            QStringList keys;
            for (const FormatOption &f : options)
                keys << QStringLiteral("--") + f.key;
            return QStringLiteral("%1 files take no --%2 (they take %3)").arg(format.name(), it.key(), keys.join(QStringLiteral(", ")));
        }
        if (!o->accepts(it.value()))
            return QStringLiteral("--%1 takes %2, not '%3'").arg(it.key(), o->values.join(QStringLiteral(", ")), it.value());
    }
    return {};
}

/// Every format option key any format knows, so that the parser can tell them from typos.
QStringList formatOptionKeys()
{
    QStringList keys;
    for (const auto &f : FormatRegistry::all())
        for (const FormatOption &o : f->writeOptions())
            if (!keys.contains(o.key))
                keys << o.key;
    return keys;
}

void printReport(const WriteReport &report, const QString &prefix = QString())
{
    for (const QString &n : report.notes)
        printErr(prefix + QStringLiteral("note: ") + n);
    for (const QString &w : report.warnings)
        printErr(prefix + QStringLiteral("warning: ") + w);
}

/// Stops on Ctrl+C (CliInterrupter's handler) without printing progress: batch jobs run at once.
class QuietInterrupter final : public Interrupter
{
public:
    bool wasInterrupted(int) override { return CliInterrupter::cancelRequested(); }
};

struct Conversion
{
    QString input, output;
    bool ok = false;
    QString error;
    QStringList messages;
    double seconds = 0.0;
    std::uint64_t voxels = 0;
};

/// One mesh to one file: load, voxelize, write. Messages are collected, not printed.
void convertMesh(Conversion &c, const VoxelizeOptions &options, const MeshImporter::Options &import, const QMap<QString, QString> &formatValues,
                 Interrupter &interrupter)
{
    const auto t0 = std::chrono::steady_clock::now();
    std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(c.output, VoxelFormat::Write);
    Result<TriangleMesh> loaded = MeshImporter::load(c.input, import, interrupter);
    if (!loaded) {
        c.error = loaded.error().message;
        return;
    }
    QStringList notes;
    Result<VoxelGrid> grid = Voxelizer::run(loaded.value(), options, interrupter, nullptr, &notes);
    for (const QString &n : notes)
        c.messages << QStringLiteral("note: ") + n;
    if (!grid) {
        c.error = grid.error().message;
        return;
    }
    describeSource(grid.value(), c.input);
    WriteOptions wo;
    wo.values = formatValues;
    wo.mesh = &loaded.value();
    Result<WriteReport> written = format->write(grid.value(), c.output, wo, interrupter);
    if (!written) {
        c.error = written.error().message;
        return;
    }
    for (const QString &w : written->warnings)
        c.messages << QStringLiteral("warning: ") + w;
    c.ok = true;
    c.voxels = grid->voxelCount();
    c.seconds = secondsSince(t0);
}

/// @brief A batch's meshes: the files named, and the mesh files (by extension) directly in
/// the folders named, in name order. Entries of those folders named like meshes that are not
/// readable regular files (a folder, a pipe, a device, a file one may not read) go to
/// @p skipped, each with the reason.
QStringList batchMeshes(const QStringList &inputs, QStringList *skipped)
{
    QStringList meshes;
    for (const QString &in : inputs) {
        const QFileInfo fi(in);
        if (!fi.isDir()) {
            meshes << in;
            continue;
        }
        const QFileInfoList entries = QDir(in).entryInfoList(QDir::AllEntries | QDir::System | QDir::NoDotAndDotDot, QDir::Name);
        for (const QFileInfo &e : entries) {
            if (!MeshImporter::isMeshFile(e.filePath()))
                continue;
            if (!e.isFile())
                *skipped << QStringLiteral("%1: not a regular file").arg(e.filePath());
            else if (!e.isReadable())
                *skipped << QStringLiteral("%1: cannot be read (permission denied)").arg(e.filePath());
            else
                meshes << e.filePath();
        }
    }
    return meshes;
}

/// @brief A conversion per mesh into @p outDir, each output named after its mesh with @p ext
/// (a.obj and a.ply: a.vdb and a.ply.vdb); refused, before any work, when an output would
/// replace an input or is not a regular file.
Result<std::vector<Conversion>> planBatch(const QStringList &meshes, const QString &outDir, const QString &ext)
{
    std::vector<Conversion> work(std::size_t(meshes.size()));
    // The inputs by where they really are (links followed), found once: each output is
    // checked against the ones at its own place, not against every input.
    QHash<QString, QStringList> inputsAt;
    for (const QString &m : meshes)
        inputsAt[QFileInfo(m).canonicalFilePath()] << m;
    QSet<QString> taken;
    for (int i = 0; i < meshes.size(); ++i) {
        const QFileInfo fi(meshes[i]);
        QString name = fi.completeBaseName() + QLatin1Char('.') + ext;
        if (taken.contains(name)) // a.obj and a.ply: a.vdb and a.ply.vdb
            name = fi.fileName() + QLatin1Char('.') + ext;
        taken.insert(name);
        work[std::size_t(i)].input = meshes[i];
        work[std::size_t(i)].output = QDir(outDir).filePath(name);
        // Checked before any work: a mesh written over by its own voxels (meshes/ -o meshes/
        // --format obj), or an output that is a device or pipe, fails the whole batch at once.
        const QString at = QFileInfo(work[std::size_t(i)].output).canonicalFilePath(); // empty for a new name
        if (Result<void> ok = checkOutputPath(work[std::size_t(i)].output, at.isEmpty() ? QStringList() : inputsAt.value(at)); !ok)
            return ok.error();
    }
    return work;
}

/// @brief Runs @p work on @p jobs threads, printing a line per conversion as it ends.
void runConversions(std::vector<Conversion> &work, int jobs, const VoxelizeOptions &options, const MeshImporter::Options &import,
                    const QMap<QString, QString> &formatValues)
{
    std::atomic<std::size_t> next{0}, finished{0};
    std::mutex printMutex;
    auto worker = [&] {
        QuietInterrupter quiet;
        for (std::size_t i = next++; i < work.size(); i = next++) {
            Conversion &c = work[i];
            if (CliInterrupter::cancelRequested()) {
                c.error = QStringLiteral("cancelled");
                continue;
            }
            try {
                convertMesh(c, options, import, formatValues, quiet);
            } catch (const std::bad_alloc &) {
                c.error = QStringLiteral("out of memory");
                keepMemoryReserve(); // for the next mesh
            } catch (const std::exception &e) {
                c.error = QString::fromUtf8(e.what());
            }
            std::lock_guard lock(printMutex);
            const std::size_t n = ++finished;
            const QString tag = QStringLiteral("[%1/%2] %3").arg(n).arg(work.size()).arg(QFileInfo(c.input).fileName());
            for (const QString &m : c.messages)
                printErr(tag + QStringLiteral(": ") + m);
            if (c.ok)
                std::fprintf(stderr, "%s -> %s: %llu voxels, %.2f s\n", qPrintable(tag), qPrintable(QFileInfo(c.output).fileName()),
                             static_cast<unsigned long long>(c.voxels), c.seconds);
            else
                std::fprintf(stderr, "error: %s: %s\n", qPrintable(tag), qPrintable(c.error));
        }
    };
    std::vector<std::thread> threads;
    for (int t = 1; t < std::min<int>(jobs, int(work.size())); ++t)
        threads.emplace_back(worker);
    worker();
    for (std::thread &t : threads)
        t.join();
}

int runBatch(const QStringList &inputs, const QString &outDir, const QString &ext, int jobs, const VoxelizeOptions &options,
             const MeshImporter::Options &import, const QMap<QString, QString> &formatValues)
{
    QStringList skipped;
    const QStringList meshes = batchMeshes(inputs, &skipped);
    for (const QString &why : skipped)
        printErr(QStringLiteral("warning: skipped ") + why);
    if (meshes.isEmpty())
        return failure(QStringLiteral("no meshes to convert in %1").arg(inputs.join(QStringLiteral(", "))));
    if (!QDir().mkpath(outDir))
        return failure(QStringLiteral("cannot create the output folder %1").arg(outDir));
    Result<std::vector<Conversion>> planned = planBatch(meshes, outDir, ext);
    if (!planned)
        return failure(planned.error().message);
    std::vector<Conversion> &work = planned.value();
    CliInterrupter sigint; // Ctrl+C stops every job cleanly
    runConversions(work, jobs, options, import, formatValues);
    std::size_t failed = 0;
    for (const Conversion &c : work)
        failed += !c.ok;
    std::printf("%zu meshes: %zu converted, %zu failed -> %s\n", work.size(), work.size() - failed, failed, qPrintable(outDir));
    for (const Conversion &c : work)
        if (!c.ok)
            std::printf("  failed: %s: %s\n", qPrintable(c.input), qPrintable(c.error));
    return failed ? ExitFailure : ExitOk;
}

/// @brief What `voxelize` was asked: inputs, output, options.
struct VoxelizeArgs
{
    QStringList inputs;
    QString output, formatExt;
    bool sample = false, stats = false, rasterGiven = false, anyFolder = false, layers = false;
    int jobs = 1;
    VoxelizeOptions options;
    QMap<QString, QString> formatValues;
};

/// @brief How `voxelize` reads its meshes: textures when it keeps colour, the files a mesh
/// names from any folder with --allow-outside-files.
MeshImporter::Options importOptions(const VoxelizeArgs &a)
{
    MeshImporter::Options o;
    o.loadTextures = a.options.colour;
    o.anyFolder = a.anyFolder;
    return o;
}

/// @brief Reads `voxelize`'s arguments into @p parsed. Returns the exit status of a usage error
/// (said on stderr), or nothing when they are good.
bool isNumberFlag(const QString &a)
{
    for (const char *f : {"-j", "--jobs", "-r", "--resolution", "--voxel-size"})
        if (a == QLatin1String(f))
            return true;
    return false;
}

/// @brief -j/--jobs, -r/--resolution and --voxel-size with their value @p v (null when the
/// command line ends first) into @p parsed; a usage error's exit status if @p v is refused.
std::optional<int> parseNumberFlag(const QString &a, const QString *v, VoxelizeArgs &parsed)
{
    bool ok = false;
    if (a == QLatin1String("-j") || a == QLatin1String("--jobs")) {
        if (!v || (parsed.jobs = v->toInt(&ok), !ok) || parsed.jobs < 1 || parsed.jobs > 256)
            return usageError(QStringLiteral("%1 takes a number of jobs from 1 to 256").arg(a));
    } else if (a == QLatin1String("-r") || a == QLatin1String("--resolution")) {
        if (!v)
            return usageError(QStringLiteral("%1 needs a number").arg(a));
        const int n = v->toInt(&ok);
        if (!ok || n < VoxelizeOptions::MinResolution || n > VoxelizeOptions::MaxResolution)
            return usageError(QStringLiteral("resolution must be a whole number from %1 to %2, not '%3'")
                                  .arg(VoxelizeOptions::MinResolution).arg(VoxelizeOptions::MaxResolution).arg(*v));
        parsed.options.resolution = n;
    } else {
        if (!v)
            return usageError(QStringLiteral("--voxel-size needs a number"));
        const double size = v->toDouble(&ok);
        if (!ok || !(size > 0.0) || !std::isfinite(size))
            return usageError(QStringLiteral("--voxel-size must be a positive number, not '%1'").arg(*v));
        parsed.options.voxelSize = size;
    }
    return std::nullopt;
}

/// @brief What the arguments must say together (an input or --sample, an output); notes
/// for options that do not apply.
std::optional<int> checkVoxelizeArgs(const VoxelizeArgs &parsed)
{
    const VoxelizeOptions &options = parsed.options;
    if (parsed.inputs.isEmpty() && !parsed.sample)
        return usageError(QStringLiteral("voxelize needs an input mesh (or --sample)"));
    if (!parsed.inputs.isEmpty() && parsed.sample)
        return usageError(QStringLiteral("give either an input mesh or --sample, not both"));
    if (parsed.output.isEmpty())
        return usageError(QStringLiteral("voxelize needs an output: -o OUTPUT"));
    if (options.fill != FillMode::Solid && (options.inside != InsideMethod::Auto || options.fillColour))
        printErr(QStringLiteral("note: --inside and --fill-color apply to --fill solid"));
    if (parsed.rasterGiven && options.backend == Backend::Cpu)
        printErr(QStringLiteral("note: --raster applies to the GPU backend; the CPU backend is exact and has no raster mode"));
    return std::nullopt;
}

std::optional<int> parseVoxelizeArgs(const QStringList &args, VoxelizeArgs &parsed)
{
    QStringList &inputs = parsed.inputs;
    QString &output = parsed.output, &formatExt = parsed.formatExt;
    bool &sample = parsed.sample, &stats = parsed.stats, &rasterGiven = parsed.rasterGiven, &anyFolder = parsed.anyFolder;
    VoxelizeOptions &options = parsed.options;
    QMap<QString, QString> &formatValues = parsed.formatValues;
    const QStringList formatKeys = formatOptionKeys();
    for (int i = 0; i < args.size(); ++i) {
        const QString &a = args[i];
        auto value = [&](QString &out) -> bool {
            if (i + 1 >= args.size())
                return false;
            out = args[++i];
            return true;
        };
        QString v;
        if (a == QLatin1String("-o") || a == QLatin1String("--output")) {
            if (!value(output))
                return usageError(QStringLiteral("%1 needs a file name").arg(a));
        } else if (a == QLatin1String("--format")) {
            if (!value(formatExt))
                return usageError(QStringLiteral("--format needs an extension, e.g. vox"));
            formatExt = formatExt.toLower();
            if (formatExt.startsWith(QLatin1Char('.')))
                formatExt.remove(0, 1);
        } else if (isNumberFlag(a)) {
            const bool given = value(v);
            if (const std::optional<int> refused = parseNumberFlag(a, given ? &v : nullptr, parsed))
                return refused;
        } else if (const OptionFlag *f = optionFlag(a)) {
            // The options' one text form (setOptionFromText), with the CLI's words for a bad value.
            const bool given = value(v);
            if (!given || (f->refused && v == QLatin1String(f->refused)) || !setOptionFromText(options, QString::fromLatin1(f->key), v))
                return usageError(QString::fromLatin1(f->error).arg(a, given ? v : QString()));
            rasterGiven = rasterGiven || a == QLatin1String("--raster");
        } else if (a == QLatin1String("--no-color") || a == QLatin1String("--no-colour")) {
            options.colour = false;
        } else if (a == QLatin1String("--normals")) {
            options.normals = true;
        } else if (a == QLatin1String("--stats")) {
            stats = true;
        } else if (a == QLatin1String("--allow-outside-files")) {
            anyFolder = true;
        } else if (a == QLatin1String("--layers")) {
            parsed.layers = true;
        } else if (a == QLatin1String("--sample")) {
            sample = true;
        } else if (a.startsWith(QLatin1String("--")) && formatKeys.contains(a.mid(2))) {
            if (!value(v))
                return usageError(QStringLiteral("%1 needs a value").arg(a));
            formatValues[a.mid(2)] = v;
        } else if (a.startsWith(QLatin1Char('-')) && a.size() > 1) {
            return usageError(QStringLiteral("unknown option '%1'").arg(a));
        } else {
            inputs << a;
        }
    }
    return checkVoxelizeArgs(parsed);
}

/// @brief Prints --stats's stage lines for one conversion.
void printVoxelizeStats(const TriangleMesh &mesh, const VoxelGrid &grid, const VoxelizeStats &vstats, const VoxelFormat &format,
                        double loadSeconds, double voxelizeSeconds, double writeSeconds)
{
    std::printf("  load      %8.3f s  (%zu vertices, %zu textures, %llu degenerate triangles)\n", loadSeconds,
                mesh.vertexCount(), mesh.textures().size(), static_cast<unsigned long long>(mesh.report().degenerate));
    std::printf("  voxelize  %8.3f s  (setup %.3f, voxelize %.3f, readback %.3f, sparse build %.3f)\n", voxelizeSeconds,
                vstats.setupSeconds, vstats.voxelizeSeconds, vstats.readbackSeconds, vstats.buildSeconds);
    if (!vstats.fillMethod.isEmpty())
        std::printf("  fill      %8.3f s  (%s; %s; %zu tiles of 8^3)\n", vstats.fillSeconds, qPrintable(vstats.fillMethod),
                    qPrintable(vstats.fillDetail), grid.tileCount());
    if (!vstats.raster.isEmpty())
        std::printf("  gpu       raster %s, %d pass(es), %llu fragments, peak GPU memory %s\n", qPrintable(vstats.raster),
                    vstats.passes, static_cast<unsigned long long>(vstats.fragments), qPrintable(megabytes(double(vstats.peakGpuBytes))));
    std::printf("  write     %8.3f s  (%s)\n", writeSeconds, qPrintable(format.name()));
    std::printf("  memory    grid %s, mesh %s, peak process %s\n", qPrintable(megabytes(double(grid.memoryUsage()))),
                qPrintable(megabytes(double(mesh.memoryUsage()))), qPrintable(megabytes(double(peakResidentBytes()))));
}

/// @brief Voxelizes one mesh (or the sample) into @p a.output with @p format: load,
/// voxelize, write, then the summary line (and --stats).
int voxelizeOne(const VoxelizeArgs &a, VoxelFormat &format)
{
    const QString input = a.inputs.value(0);
    const bool sample = a.sample;
    const VoxelizeOptions &options = a.options;
    const auto t0 = std::chrono::steady_clock::now();
    CliInterrupter interrupter;
    TriangleMesh mesh;
    if (sample) {
        mesh = meshgen::sample();
    } else {
        Result<TriangleMesh> loaded = MeshImporter::load(input, importOptions(a), interrupter);
        if (!loaded)
            return failure(loaded.error().message);
        mesh = std::move(loaded).value();
    }
    const double loadSeconds = secondsSince(t0);
    for (const QString &w : mesh.report().warnings)
        printErr(QStringLiteral("warning: ") + w);

    VoxelizeStats vstats;
    QStringList notes;
    const auto t1 = std::chrono::steady_clock::now();
    Result<VoxelGrid> grid = Voxelizer::run(mesh, options, interrupter, &vstats, &notes);
    const double voxelizeSeconds = secondsSince(t1);
    for (const QString &n : notes)
        printErr(QStringLiteral("note: ") + n);
    if (!grid)
        return failure(grid.error().message);
    describeSource(grid.value(), sample ? QString() : input);

    const auto t2 = std::chrono::steady_clock::now();
    WriteOptions wo;
    wo.values = a.formatValues;
    wo.mesh = &mesh;
    Result<WriteReport> written = format.write(grid.value(), a.output, wo, interrupter);
    if (!written)
        return failure(written.error().message);
    printReport(written.value());
    const double writeSeconds = secondsSince(t2);
    const double total = secondsSince(t0);

    const glm::ivec3 d = grid->spec().dims;
    std::printf("%zu triangles -> %llu voxels, grid %dx%dx%d, %.3f s (%s backend) -> %s\n", mesh.triangleCount(),
                static_cast<unsigned long long>(grid->voxelCount()), d.x, d.y, d.z, total, qPrintable(vstats.backend),
                qPrintable(written->files.join(QStringLiteral(", "))));
    if (a.stats)
        printVoxelizeStats(mesh, grid.value(), vstats, format, loadSeconds, voxelizeSeconds, writeSeconds);
    return ExitOk;
}

/// @brief `voxelize --layers`: every input voxelized on one grid fitted to all their boxes
/// (each where its coordinates put it), written as one file with a layer per input.
/// Layers written to a fog .vdb keep a grid set each unless asked to merge them (the GUI's
/// default is merged: there the user chooses in the export dialog).
void keepLayersInVdb(const VoxelFormat &format, WriteOptions &wo)
{
    if (dynamic_cast<const VdbFormat *>(&format) && wo.value(QStringLiteral("vdb")) != QLatin1String("levelset") &&
        !wo.values.contains(QStringLiteral("vdb-layers")))
        wo.values[QStringLiteral("vdb-layers")] = QStringLiteral("separate");
}

int voxelizeLayers(const VoxelizeArgs &a, VoxelFormat &format)
{
    const auto t0 = std::chrono::steady_clock::now();
    CliInterrupter interrupter;
    std::vector<TriangleMesh> meshes;
    Bounds all;
    for (const QString &in : a.inputs) {
        Result<TriangleMesh> loaded = MeshImporter::load(in, importOptions(a), interrupter);
        if (!loaded)
            return failure(loaded.error().message);
        for (const QString &w : loaded->report().warnings)
            printErr(QStringLiteral("warning: %1: %2").arg(QFileInfo(in).fileName(), w));
        const Bounds b = loaded->bounds();
        all.extend(b.min);
        all.extend(b.max);
        meshes.push_back(std::move(loaded).value());
    }
    VoxelizeOptions options = a.options;
    options.grid = options.voxelSize > 0.0 ? GridSpec::fitVoxelSize(all, options.voxelSize) : GridSpec::fit(all, options.resolution);
    if (glm::any(glm::greaterThan(options.grid->dims, glm::ivec3(VoxelizeOptions::MaxResolution))))
        return failure(QStringLiteral("the meshes together make a grid of %1 x %2 x %3 voxels; at most %4 fit along a side")
                           .arg(options.grid->dims.x).arg(options.grid->dims.y).arg(options.grid->dims.z).arg(VoxelizeOptions::MaxResolution));
    std::vector<VoxelGrid> grids;
    std::vector<WriteLayer> layers;
    for (std::size_t i = 0; i < meshes.size(); ++i) {
        QStringList notes;
        Result<VoxelGrid> g = Voxelizer::run(meshes[i], options, interrupter, nullptr, &notes);
        for (const QString &n : notes)
            printErr(QStringLiteral("note: %1: %2").arg(QFileInfo(a.inputs[int(i)]).fileName(), n));
        if (!g)
            return failure(QStringLiteral("%1: %2").arg(a.inputs[int(i)], g.error().message));
        describeSource(g.value(), a.inputs[int(i)]);
        grids.push_back(std::move(g).value());
    }
    VoxelGrid merged = grids.front();
    for (std::size_t i = 1; i < grids.size(); ++i)
        merged.overlay(grids[i]);
    merged.sortBlocks();
    for (std::size_t i = 0; i < grids.size(); ++i)
        layers.push_back({QFileInfo(a.inputs[int(i)]).completeBaseName(), true, &grids[i], false, QFileInfo(a.inputs[int(i)]).absoluteFilePath()});
    WriteOptions wo;
    wo.values = a.formatValues;
    wo.layers = layers;
    keepLayersInVdb(format, wo);
    Result<WriteReport> written = format.write(merged, a.output, wo, interrupter);
    if (!written)
        return failure(written.error().message);
    printReport(written.value());
    const glm::ivec3 d = merged.spec().dims;
    std::printf("%s -> %zu layers, %s, grid %dx%dx%d, %.3f s -> %s\n", qPrintable(countText(meshes.size(), QStringLiteral("mesh"), QStringLiteral("meshes"))),
                grids.size(), qPrintable(countText(merged.voxelCount(), QStringLiteral("voxel"), QStringLiteral("voxels"))), d.x, d.y, d.z, secondsSince(t0),
                qPrintable(written->files.join(QStringLiteral(", "))));
    return ExitOk;
}

int runVoxelize(const QStringList &args)
{
    VoxelizeArgs a;
    if (const std::optional<int> refused = parseVoxelizeArgs(args, a))
        return *refused;
    const QStringList &inputs = a.inputs;
    const QString &output = a.output, &formatExt = a.formatExt;
    if (a.layers) {
        if (a.sample || inputs.isEmpty())
            return usageError(QStringLiteral("--layers takes the meshes to put in layers, one per input"));
        for (const QString &in : inputs)
            if (QFileInfo(in).isDir())
                return usageError(QStringLiteral("--layers takes mesh files, not the folder '%1'").arg(in));
        std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(output, VoxelFormat::Write);
        if (!format || !formatExt.isEmpty())
            return usageError(QStringLiteral("with --layers, -o is one file whose extension picks the format (%1)")
                                  .arg(FormatRegistry::extensions(VoxelFormat::Write).join(QStringLiteral(", "))));
        if (const QString why = checkFormatOptions(*format, a.formatValues); !why.isEmpty())
            return usageError(why);
        if (Result<void> ok = checkOutputPath(output, inputs); !ok)
            return failure(ok.error().message);
        return voxelizeLayers(a, *format);
    }
    // A batch: several inputs, a folder of meshes, or a folder to write into (-o out/).
    const bool batch = inputs.size() > 1 || (inputs.size() == 1 && QFileInfo(inputs.first()).isDir()) || QFileInfo(output).isDir()
        || output.endsWith(QLatin1Char('/'));
    if (batch) {
        if (!formatExt.isEmpty() && !FormatRegistry::forPath(QStringLiteral("x.") + formatExt, VoxelFormat::Write))
            return usageError(QStringLiteral("--format %1: use one of %2").arg(formatExt, FormatRegistry::extensions(VoxelFormat::Write).join(QStringLiteral(", "))));
        if (formatExt.isEmpty() && FormatRegistry::forPath(output, VoxelFormat::Write) && !QFileInfo(output).isDir())
            return usageError(QStringLiteral("with several inputs, -o is a folder (and --format picks the format), not the file '%1'").arg(output));
        if (QFileInfo(output).exists() && !QFileInfo(output).isDir())
            return usageError(QStringLiteral("with several inputs, -o is a folder; %1 is a file").arg(output));
        const QString ext = formatExt.isEmpty() ? QStringLiteral("vdb") : formatExt;
        const QString why = checkFormatOptions(*FormatRegistry::forPath(QStringLiteral("x.") + ext, VoxelFormat::Write), a.formatValues);
        if (!why.isEmpty())
            return usageError(why);
        return runBatch(inputs, output, ext, a.jobs, a.options, importOptions(a), a.formatValues);
    }
    if (!formatExt.isEmpty())
        return usageError(QStringLiteral("--format is for a batch (several inputs or a folder); for one file, the output's extension picks the format"));
    std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(output, VoxelFormat::Write);
    if (!format)
        return usageError(QStringLiteral("cannot tell the output format from '%1': use one of the extensions %2")
                              .arg(output, FormatRegistry::extensions(VoxelFormat::Write).join(QStringLiteral(", "))));
    if (const QString why = checkFormatOptions(*format, a.formatValues); !why.isEmpty())
        return usageError(why);
    // The output is checked before any work: a bad one fails at once, not after voxelizing.
    if (Result<void> ok = checkOutputPath(output, {inputs.value(0)}); !ok)
        return failure(ok.error().message);
    return voxelizeOne(a, *format);
}

int runConvert(const QStringList &args)
{
    QString input, output, fromUp;
    QMap<QString, QString> formatValues;
    const QStringList formatKeys = formatOptionKeys();
    for (int i = 0; i < args.size(); ++i) {
        const QString &a = args[i];
        if (a == QLatin1String("-o") || a == QLatin1String("--output")) {
            if (i + 1 >= args.size())
                return usageError(QStringLiteral("%1 needs a file name").arg(a));
            output = args[++i];
        } else if (a == QLatin1String("--from-up")) {
            if (i + 1 >= args.size() || (args[i + 1] != QLatin1String("y") && args[i + 1] != QLatin1String("z")))
                return usageError(QStringLiteral("--from-up takes y or z"));
            fromUp = args[++i];
        } else if (a.startsWith(QLatin1String("--")) && formatKeys.contains(a.mid(2))) {
            if (i + 1 >= args.size())
                return usageError(QStringLiteral("%1 needs a value").arg(a));
            formatValues[a.mid(2)] = args[++i];
        } else if (a.startsWith(QLatin1Char('-')) && a.size() > 1) {
            return usageError(QStringLiteral("unknown option '%1'").arg(a));
        } else if (input.isEmpty()) {
            input = a;
        } else {
            return usageError(QStringLiteral("convert takes one input, got '%1' and '%2'").arg(input, a));
        }
    }
    if (input.isEmpty() || output.isEmpty())
        return usageError(QStringLiteral("convert needs an input and an output: convert INPUT -o OUTPUT"));
    std::unique_ptr<VoxelFormat> reader = FormatRegistry::forPath(input, VoxelFormat::Read);
    if (!reader)
        return usageError(QStringLiteral("cannot read '%1': convert reads %2 (meshes go through 'voxelize')")
                              .arg(input, FormatRegistry::extensions(VoxelFormat::Read).join(QStringLiteral(", "))));
    std::unique_ptr<VoxelFormat> writer = FormatRegistry::forPath(output, VoxelFormat::Write);
    if (!writer)
        return usageError(QStringLiteral("cannot tell the output format from '%1': use one of the extensions %2")
                              .arg(output, FormatRegistry::extensions(VoxelFormat::Write).join(QStringLiteral(", "))));
    if (const QString why = checkFormatOptions(*writer, formatValues); !why.isEmpty())
        return usageError(why);
    if (Result<void> ok = checkOutputPath(output, {input}); !ok)
        return failure(ok.error().message);
    const auto t0 = std::chrono::steady_clock::now();
    CliInterrupter interrupter;
    // Layers where the input has them (a .vox scene's, a document's), for the formats that keep them.
    Result<std::vector<ReadLayer>> layers = reader->readLayers(input, interrupter);
    if (!layers)
        return failure(layers.error().message);
    // A file that does not say which way is up (another program's .vdb): the user's word, else Y.
    if (!hasDeclaredUpAxis(layers->front().grid)) {
        if (!fromUp.isEmpty())
            for (ReadLayer &l : layers.value())
                setModelUpAxis(l.grid, fromUp == QLatin1String("z") ? 2 : 1);
        else if (dynamic_cast<const VdbFormat *>(reader.get()))
            std::fprintf(stderr, "warning: %s does not say which axis is up: read as Y up (--from-up z reads it Z up, as Blender "
                                 "writes)\n", qPrintable(input));
    }
    Result<VoxelGrid> grid = layers->size() == 1 ? Result<VoxelGrid>(std::move(layers->front().grid)) : Result<VoxelGrid>(visibleLayersMerged(layers.value()));
    WriteOptions wo;
    wo.values = formatValues;
    if (layers->size() > 1) {
        for (const ReadLayer &l : layers.value())
            wo.layers.push_back({l.name, l.visible, &l.grid, l.locked, l.source});
        keepLayersInVdb(*writer, wo);
    }
    Result<WriteReport> written = writer->write(grid.value(), output, wo, interrupter);
    if (!written)
        return failure(written.error().message);
    printReport(written.value());
    const glm::ivec3 d = grid->spec().dims;
    std::printf("%s (%s) -> %s (%s): %llu voxels, grid %dx%dx%d, %.3f s\n", qPrintable(input), qPrintable(reader->name()),
                qPrintable(written->files.join(QStringLiteral(", "))), qPrintable(writer->name()),
                static_cast<unsigned long long>(grid->voxelCount()), d.x, d.y, d.z, secondsSince(t0));
    return ExitOk;
}

int runFormats()
{
    std::printf("Voxel formats (voxsmith-cli picks one by the file's extension):\n");
    for (const auto &f : FormatRegistry::all()) {
        const int caps = f->capabilities();
        std::printf("\n  %-8s %s: %s\n", qPrintable(QStringLiteral(".") + f->extensions().join(QStringLiteral(", ."))), qPrintable(f->name()),
                    qPrintable(f->description()));
        std::printf("           %s\n", (caps & VoxelFormat::Read) && (caps & VoxelFormat::Write) ? "read and write"
                                       : (caps & VoxelFormat::Write)                                 ? "write"
                                                                                                     : "read");
        if (caps & VoxelFormat::Write)
            for (const FormatOption &o : f->writeOptions())
                std::printf("           --%s %s: %s\n", qPrintable(o.key), o.values.isEmpty() ? "FILE" : qPrintable(o.values.join(QLatin1Char('|'))),
                            qPrintable(o.help));
    }
    std::printf("\nMeshes (input of 'voxelize'): %s\n", qPrintable(MeshImporter::nameFilters().join(QLatin1Char(' '))));
    return ExitOk;
}

} // namespace

int run(int argc, char **argv);

int main(int argc, char **argv)
{
    // Over a file-size limit (ulimit -f) a write fails with "File too large" instead of the
    // process dying of SIGXFSZ.
    std::signal(SIGXFSZ, SIG_IGN);
    voxsmith::keepMemoryReserve(); // out of memory ends in the line below, not an abort
    try {
        return run(argc, argv);
    } catch (const std::bad_alloc &) {
        std::fputs("error: out of memory\n", stderr);
        return ExitFailure;
    }
}

int run(int argc, char **argv)
{
    useLargePagesForHeap();
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("voxsmith-cli"));
    QCoreApplication::setApplicationVersion(QStringLiteral(VOXSMITH_VERSION));
    // Qt 6 takes file names as UTF-8: one in another encoding (Latin-1 from an old archive)
    // would become a different name and then "no such file". Say what it is instead.
    for (int i = 1; i < argc; ++i)
        if (!QUtf8StringView(argv[i]).isValidUtf8()) {
            std::fprintf(stderr, "error: '%s' is not valid UTF-8 (a file name in another encoding?); Voxsmith reads file names in UTF-8 only: rename it, for example with convmv -f latin1 -t utf8\n",
                         qPrintable(QString::fromUtf8(argv[i])));
            return ExitFailure;
        }
    QStringList args = QCoreApplication::arguments().mid(1);
    if (args.isEmpty()) {
        std::fputs(usageText, stderr);
        return ExitUsage;
    }
    const QString command = args.takeFirst();
    if (command == QLatin1String("--help") || command == QLatin1String("-h") || command == QLatin1String("help")) {
        std::fputs(usageText, stdout);
        return ExitOk;
    }
    if (command == QLatin1String("--version")) {
        std::printf("voxsmith-cli %s\n", VOXSMITH_VERSION);
        return ExitOk;
    }
    if (args.contains(QLatin1String("--help")) || args.contains(QLatin1String("-h"))) {
        std::fputs(usageText, stdout);
        return ExitOk;
    }
    if (command == QLatin1String("info"))
        return args.isEmpty() ? runInfo() : runFileInfo(args);
    if (command == QLatin1String("voxelize"))
        return runVoxelize(args);
    if (command == QLatin1String("convert"))
        return runConvert(args);
    if (command == QLatin1String("formats")) {
        if (!args.isEmpty())
            return usageError(QStringLiteral("formats takes no arguments"));
        return runFormats();
    }
    return usageError(QStringLiteral("unknown command '%1'").arg(command));
}
