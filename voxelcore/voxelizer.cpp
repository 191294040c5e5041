#include "voxelizer.h"

#include "cpuvoxelizer.h"
#include "glcontext.h"
#include "gpuvoxelizer.h"

#include <QDir>

namespace voxsmith {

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
    if (options.backend == Backend::Auto && !mayHaveHardwareGpu()) {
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
                if (options.voxels == VoxelMode::Thin && options.raster != RasterMode::Best)
                    note(QStringLiteral("thin voxels use plain rasterization along all three axes; the raster mode does not apply"));
                grid = gpu.voxelize(mesh, options, interrupter, stats);
                done = true;
            }
        }
    }
    if (!done)
        grid = CpuVoxelizer::voxelize(mesh, options, interrupter, stats);
    if (grid) {
        grid->metadata()[QStringLiteral("resolution")] = QString::number(options.resolution);
        grid->metadata()[QStringLiteral("source")] = mesh.sourcePath();
    }
    return grid;
}

} // namespace voxsmith
