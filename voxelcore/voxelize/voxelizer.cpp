#include "voxelize/voxelizer.h"

#include "gl/glcontext.h"
#include "voxelize/cpuvoxelizer.h"
#include "voxelize/gpuvoxelizer.h"
#include "voxelize/solidfill.h"

#include <QDir>
#include <QFileInfo>

#include <glm/vector_relational.hpp>

#include <chrono>
#include <cmath>
#include <new>

namespace voxsmith {

const QString GridMetadata::Backend = QStringLiteral("backend");
const QString GridMetadata::Raster = QStringLiteral("raster");
const QString GridMetadata::Renderer = QStringLiteral("renderer");
const QString GridMetadata::Voxels = QStringLiteral("voxels");
const QString GridMetadata::Fill = QStringLiteral("fill");
const QString GridMetadata::Inside = QStringLiteral("inside");
const QString GridMetadata::Colour = QStringLiteral("colour");
const QString GridMetadata::Resolution = QStringLiteral("resolution");
const QString GridMetadata::Source = QStringLiteral("source");

VoxelizeOptions optionsFromMetadata(const QMap<QString, QString> &metadata, VoxelizeOptions base)
{
    // The metadata's keys are the text form's, but for the colour mode (its "colour").
    for (const QString &key : {GridMetadata::Resolution, GridMetadata::Backend, GridMetadata::Raster, GridMetadata::Voxels, GridMetadata::Fill})
        if (metadata.contains(key))
            setOptionFromText(base, key, metadata.value(key));
    if (metadata.contains(GridMetadata::Colour))
        setOptionFromText(base, QStringLiteral("colourMode"), metadata.value(GridMetadata::Colour));
    return base;
}

GridSpec Voxelizer::gridFor(const TriangleMesh &mesh, const VoxelizeOptions &options)
{
    if (options.grid)
        return *options.grid;
    if (options.voxelSize > 0.0)
        return GridSpec::fitVoxelSize(mesh.bounds(), options.voxelSize);
    return GridSpec::fit(mesh.bounds(), options.resolution);
}

Result<GridSpec> Voxelizer::check(const TriangleMesh &mesh, const VoxelizeOptions &options)
{
    if (!options.grid && !(options.voxelSize > 0.0)
        && (options.resolution < VoxelizeOptions::MinResolution || options.resolution > VoxelizeOptions::MaxResolution))
        return makeError(Error::Kind::Limit, QStringLiteral("a resolution of %1 is outside %2 to %3")
                                                 .arg(options.resolution).arg(VoxelizeOptions::MinResolution)
                                                 .arg(VoxelizeOptions::MaxResolution));
    if (!options.grid && !(options.voxelSize >= 0.0 && std::isfinite(options.voxelSize)))
        return makeError(Error::Kind::Input, QStringLiteral("a voxel size must be a positive number"));
    if (mesh.triangleCount() == 0)
        return makeError(Error::Kind::Input, QStringLiteral("the mesh has no triangles"));
    const GridSpec spec = gridFor(mesh, options);
    if (!spec.isValid() || glm::any(glm::greaterThan(spec.dims, glm::ivec3(options.grid ? GridSpec::MaxResolution : VoxelizeOptions::MaxResolution)))) {
        if (options.voxelSize > 0.0 && !options.grid)
            return makeError(Error::Kind::Limit, QStringLiteral("a voxel size of %1 makes a grid of %2 x %3 x %4 voxels; at most %5 fit along a side")
                                                     .arg(options.voxelSize).arg(spec.dims.x).arg(spec.dims.y).arg(spec.dims.z)
                                                     .arg(VoxelizeOptions::MaxResolution));
        return makeError(Error::Kind::Limit, QStringLiteral("the grid %1 x %2 x %3 is not valid").arg(spec.dims.x).arg(spec.dims.y).arg(spec.dims.z));
    }
    return spec;
}

Result<VoxelGrid> Voxelizer::frame(const TriangleMesh &mesh, const VoxelizeOptions &requested, Interrupter &interrupter,
                                   VoxelizeStats *stats, const SurfacePass &surface)
{
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const Result<GridSpec> checked = check(mesh, requested);
    if (!checked)
        return checked.error();
    const GridSpec spec = checked.value();
    // The fill starts from the conservative shell: only it separates inside from outside
    // for every connectivity the fill uses.
    VoxelizeOptions options = requested;
    if (options.fill == FillMode::Solid)
        options.voxels = VoxelMode::Conservative;
    try {
        Result<SurfaceVoxels> pass = surface(SurfaceJob{mesh, options, spec, interrupter, stats});
        if (!pass)
            return pass.error();
        const auto tg = Clock::now();
        VoxelGrid grid(spec);
        grid.setHasColour(options.colour);
        grid.setHasNormals(options.normals);
        if (!grid.adoptBlocks(std::move(pass->blocks), &interrupter))
            return makeError(Error::Kind::Cancelled, QStringLiteral("voxelization was cancelled"));
        grid.metadata() = pass->metadata;
        grid.metadata()[GridMetadata::Voxels] = toString(options.voxels);
        grid.metadata()[GridMetadata::Fill] = toString(options.fill);
        if (options.colour)
            grid.metadata()[GridMetadata::Colour] = toString(options.colourMode);
        grid.metadata()[GridMetadata::Resolution] = QString::number(std::max({spec.dims.x, spec.dims.y, spec.dims.z}));
        grid.metadata()[GridMetadata::Source] = QFileInfo(mesh.sourcePath()).fileName();
        const double assemble = std::chrono::duration<double>(Clock::now() - tg).count();
        if (stats) {
            stats->buildSeconds += assemble;
            stats->fillSeconds = 0;
            stats->fillMethod.clear();
            stats->fillDetail.clear();
        }
        if (options.fill == FillMode::Solid) {
            interrupter.start("Filling the inside");
            Result<FillReport> report = SolidFill::fill(grid, mesh, options.inside, options.fillColour, interrupter);
            interrupter.end();
            if (!report)
                return report.error();
            grid.metadata()[GridMetadata::Inside] = report->summary();
            if (stats) {
                stats->fillSeconds = report->seconds;
                stats->fillMethod = report->summary();
                stats->fillDetail = QStringLiteral("%1 empty regions, %2 inside tests").arg(report->regions).arg(report->evaluations);
            }
        }
        if (stats)
            stats->totalSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
        return grid;
    } catch (const std::bad_alloc &) {
        return makeError(Error::Kind::Limit, QStringLiteral("out of memory voxelizing at %1 x %2 x %3")
                                                 .arg(spec.dims.x).arg(spec.dims.y).arg(spec.dims.z));
    }
}

bool Voxelizer::isSoftwareRenderer(const QString &renderer)
{
    for (const char *s : {"llvmpipe", "softpipe", "swrast", "SwiftShader", "Software Rasterizer"})
        if (renderer.contains(QLatin1String(s), Qt::CaseInsensitive))
            return true;
    return false;
}

Result<GLCapabilities> Voxelizer::probeGpu()
{
    Result<std::unique_ptr<HeadlessGLContext>> ctx = HeadlessGLContext::create();
    if (!ctx)
        return ctx.error();
    return GLCapabilities::query();
}

namespace {
/// Whether the machine has a GPU device node at all. Without one (a container, a CI runner)
/// only a software rasterizer could answer, and making a context just to find that out
/// costs a tenth of a second and 50 MB.
bool mayHaveHardwareGpu()
{
#ifdef __linux__
    if (!QDir(QStringLiteral("/dev/dri")).entryList({QStringLiteral("renderD*"), QStringLiteral("card*")}, QDir::System).isEmpty())
        return true;
    return !QDir(QStringLiteral("/dev")).entryList({QStringLiteral("nvidia*")}, QDir::System).isEmpty();
#else
    return true;
#endif
}
} // namespace

bool Voxelizer::autoUsesGpu(const GLCapabilities *caps)
{
    return caps && mayHaveHardwareGpu() && !isSoftwareRenderer(caps->renderer) && caps->isAtLeast45();
}

Result<VoxelGrid> Voxelizer::run(const TriangleMesh &mesh, const VoxelizeOptions &options,
                                 Interrupter &interrupter, VoxelizeStats *stats, QStringList *notes)
{
    auto note = [&](const QString &n) { if (notes) *notes << n; };
    Result<VoxelGrid> grid = makeError(Error::Kind::Internal, QStringLiteral("no backend ran"));
    bool done = false;
    if (options.fill == FillMode::Solid && options.voxels == VoxelMode::Thin)
        note(QStringLiteral("a solid fill starts from the conservative surface; thin voxels do not apply"));
    if (options.backend == Backend::Auto && options.colour && options.colourMode == ColourMode::Dominant) {
        note(QStringLiteral("dominant colours are computed by the CPU backend; using it"));
    } else if (options.backend == Backend::Auto && !mayHaveHardwareGpu()) {
        note(QStringLiteral("no GPU device (/dev/dri, /dev/nvidia*); using the CPU backend (choose the GPU backend to force the GPU)"));
    } else if (options.backend != Backend::Cpu) {
        Result<std::unique_ptr<HeadlessGLContext>> ctx = HeadlessGLContext::create();
        if (!ctx) {
            if (options.backend == Backend::Gpu)
                return makeError(Error::Kind::Unsupported, QStringLiteral("the GPU backend is unavailable: %1").arg(ctx.error().message));
            note(QStringLiteral("no OpenGL 4.5 context (%1); using the CPU backend").arg(ctx.error().message));
        } else {
            GpuVoxelizer gpu;
            const GLCapabilities &caps = gpu.capabilities();
            if (options.backend == Backend::Auto && isSoftwareRenderer(caps.renderer)) {
                note(QStringLiteral("%1 is a software rasterizer, slower than the CPU backend; using the CPU backend "
                                    "(choose the GPU backend to force it)").arg(caps.renderer));
            } else if (options.backend == Backend::Auto && !caps.isAtLeast45()) {
                note(QStringLiteral("%1 offers OpenGL %2.%3, not 4.5; using the CPU backend").arg(caps.renderer).arg(caps.major).arg(caps.minor));
            } else {
                if (options.voxels == VoxelMode::Thin && options.raster != RasterMode::Best && options.fill != FillMode::Solid)
                    note(QStringLiteral("thin voxels use plain rasterization along all three axes; the raster mode does not apply"));
                grid = gpu.voxelize(mesh, options, interrupter, stats);
                done = true;
            }
        }
    }
    if (!done)
        grid = CpuVoxelizer::voxelize(mesh, options, interrupter, stats);
    if (grid && grid->metadata().contains(GridMetadata::Inside))
        note(QStringLiteral("inside: %1").arg(grid->metadata().value(GridMetadata::Inside)));
    return grid;
}

} // namespace voxsmith
