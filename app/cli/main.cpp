// voxsmith-cli: mesh in, voxel file out, no display needed. Its options are a stable interface.
#include "cliinterrupter.h"

#include "gl/glcapabilities.h"
#include "gl/glcontext.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "processmemory.h"
#include "formats/voxelformat.h"
#include "voxelize/voxelizer.h"

#include <QCoreApplication>
#include <QFileInfo>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

using namespace voxsmith;

namespace {

constexpr int ExitOk = 0, ExitFailure = 1, ExitUsage = 2;

const char *usageText =
    "usage: voxsmith-cli voxelize INPUT -o OUTPUT [options]\n"
    "       voxsmith-cli voxelize --sample -o OUTPUT [options]\n"
    "       voxsmith-cli info\n"
    "       voxsmith-cli --help | --version\n"
    "\n"
    "voxelize options:\n"
    "  -o, --output FILE       output file; its extension picks the format (.vdb)\n"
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
    "  --sample                voxelize the built-in sample mesh instead of INPUT\n"
    "\n"
    "Exit status: 0 success, 1 the input or processing failed, 2 usage error.\n";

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

int runVoxelize(const QStringList &args)
{
    QString input, output;
    bool sample = false, stats = false, rasterGiven = false;
    VoxelizeOptions options;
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
        } else if (a == QLatin1String("-r") || a == QLatin1String("--resolution")) {
            bool ok = false;
            if (!value(v))
                return usageError(QStringLiteral("%1 needs a number").arg(a));
            const int n = v.toInt(&ok);
            if (!ok || n < VoxelizeOptions::MinResolution || n > VoxelizeOptions::MaxResolution)
                return usageError(QStringLiteral("resolution must be a whole number from %1 to %2, not '%3'")
                                      .arg(VoxelizeOptions::MinResolution).arg(VoxelizeOptions::MaxResolution).arg(v));
            options.resolution = n;
        } else if (a == QLatin1String("--voxel-size")) {
            bool ok = false;
            if (!value(v))
                return usageError(QStringLiteral("--voxel-size needs a number"));
            const double size = v.toDouble(&ok);
            if (!ok || !(size > 0.0) || !std::isfinite(size))
                return usageError(QStringLiteral("--voxel-size must be a positive number, not '%1'").arg(v));
            options.voxelSize = size;
        } else if (a == QLatin1String("--inside")) {
            if (!value(v) || !parseInsideMethod(v))
                return usageError(QStringLiteral("--inside takes auto, winding, parity or flood"));
            options.inside = *parseInsideMethod(v);
        } else if (a == QLatin1String("--fill-color") || a == QLatin1String("--fill-colour")) {
            if (!value(v) || !parseColour(v))
                return usageError(QStringLiteral("--fill-color takes a colour as #rrggbb or r,g,b, not '%1'").arg(v));
            options.fillColour = parseColour(v);
        } else if (a == QLatin1String("--backend")) {
            if (!value(v) || !parseBackend(v))
                return usageError(QStringLiteral("--backend takes auto, cpu or gpu"));
            options.backend = *parseBackend(v);
        } else if (a == QLatin1String("--raster")) {
            if (!value(v) || !parseRasterMode(v) || v == QLatin1String("best"))
                return usageError(QStringLiteral("--raster takes hardware, software or none"));
            options.raster = *parseRasterMode(v);
            rasterGiven = true;
        } else if (a == QLatin1String("--voxels")) {
            if (!value(v) || !parseVoxelMode(v))
                return usageError(QStringLiteral("--voxels takes conservative or thin"));
            options.voxels = *parseVoxelMode(v);
        } else if (a == QLatin1String("--fill")) {
            if (!value(v) || !parseFillMode(v))
                return usageError(QStringLiteral("--fill takes surface or solid"));
            options.fill = *parseFillMode(v);
        } else if (a == QLatin1String("--color") || a == QLatin1String("--colour")) {
            if (!value(v) || !parseColourMode(v))
                return usageError(QStringLiteral("--color takes mean or dominant"));
            options.colourMode = *parseColourMode(v);
        } else if (a == QLatin1String("--no-color") || a == QLatin1String("--no-colour")) {
            options.colour = false;
        } else if (a == QLatin1String("--normals")) {
            options.normals = true;
        } else if (a == QLatin1String("--stats")) {
            stats = true;
        } else if (a == QLatin1String("--sample")) {
            sample = true;
        } else if (a.startsWith(QLatin1Char('-')) && a.size() > 1) {
            return usageError(QStringLiteral("unknown option '%1'").arg(a));
        } else if (input.isEmpty()) {
            input = a;
        } else {
            return usageError(QStringLiteral("only one input file, got '%1' and '%2'").arg(input, a));
        }
    }
    if (input.isEmpty() && !sample)
        return usageError(QStringLiteral("voxelize needs an input mesh (or --sample)"));
    if (!input.isEmpty() && sample)
        return usageError(QStringLiteral("give either an input mesh or --sample, not both"));
    if (output.isEmpty())
        return usageError(QStringLiteral("voxelize needs an output file: -o OUTPUT"));
    std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(output, VoxelFormat::Write);
    if (!format)
        return usageError(QStringLiteral("cannot tell the output format from '%1': use one of the extensions %2")
                              .arg(output, FormatRegistry::extensions(VoxelFormat::Write).join(QStringLiteral(", "))));
    if (options.fill != FillMode::Solid && (options.inside != InsideMethod::Auto || options.fillColour))
        printErr(QStringLiteral("note: --inside and --fill-color apply to --fill solid"));
    if (rasterGiven && options.backend == Backend::Cpu)
        printErr(QStringLiteral("note: --raster applies to the GPU backend; the CPU backend is exact and has no raster mode"));

    const auto t0 = std::chrono::steady_clock::now();
    CliInterrupter interrupter;
    TriangleMesh mesh;
    if (sample) {
        mesh = meshgen::sample();
    } else {
        Result<TriangleMesh> loaded = MeshImporter::load(input, MeshImporter::Options{options.colour, false}, interrupter);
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
    grid->metadata()[GridMetadata::Source] = sample ? QStringLiteral("built-in sample") : QFileInfo(input).fileName();

    const auto t2 = std::chrono::steady_clock::now();
    if (!format->write(grid.value(), output, interrupter))
        return failure(format->errorString());
    const double writeSeconds = secondsSince(t2);
    const double total = secondsSince(t0);

    const glm::ivec3 d = grid->spec().dims;
    std::printf("%zu triangles -> %llu voxels, grid %dx%dx%d, %.3f s (%s backend) -> %s\n", mesh.triangleCount(),
                static_cast<unsigned long long>(grid->voxelCount()), d.x, d.y, d.z, total, qPrintable(vstats.backend),
                qPrintable(output));
    if (stats) {
        std::printf("  load      %8.3f s  (%zu vertices, %zu textures, %llu degenerate triangles)\n", loadSeconds,
                    mesh.vertexCount(), mesh.textures().size(), static_cast<unsigned long long>(mesh.report().degenerate));
        std::printf("  voxelize  %8.3f s  (setup %.3f, voxelize %.3f, readback %.3f, sparse build %.3f)\n", voxelizeSeconds,
                    vstats.setupSeconds, vstats.voxelizeSeconds, vstats.readbackSeconds, vstats.buildSeconds);
        if (!vstats.fillMethod.isEmpty())
            std::printf("  fill      %8.3f s  (%s; %s; %zu tiles of 8^3)\n", vstats.fillSeconds, qPrintable(vstats.fillMethod),
                        qPrintable(vstats.fillDetail), grid->tileCount());
        if (!vstats.raster.isEmpty())
            std::printf("  gpu       raster %s, %d pass(es), %llu fragments, peak GPU memory %s\n", qPrintable(vstats.raster),
                        vstats.passes, static_cast<unsigned long long>(vstats.fragments), qPrintable(megabytes(double(vstats.peakGpuBytes))));
        std::printf("  write     %8.3f s\n", writeSeconds);
        std::printf("  memory    grid %s, mesh %s, peak process %s\n", qPrintable(megabytes(double(grid->memoryUsage()))),
                    qPrintable(megabytes(double(mesh.memoryUsage()))), qPrintable(megabytes(double(peakResidentBytes()))));
    }
    return ExitOk;
}

} // namespace

int main(int argc, char **argv)
{
    useLargePagesForHeap();
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("voxsmith-cli"));
    QCoreApplication::setApplicationVersion(QStringLiteral(VOXSMITH_VERSION));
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
    if (command == QLatin1String("info")) {
        if (!args.isEmpty())
            return usageError(QStringLiteral("info takes no arguments"));
        return runInfo();
    }
    if (command == QLatin1String("voxelize"))
        return runVoxelize(args);
    return usageError(QStringLiteral("unknown command '%1'").arg(command));
}
