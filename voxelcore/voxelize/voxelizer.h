// The one voxelize pipeline: checks, grid fitting, a backend's surface pass, the solid fill
// and the grid's assembly, shared by both backends, the CLI, the GUI and the benchmark.
#pragma once

#include "error.h"
#include "gl/glcapabilities.h"
#include "interrupter.h"
#include "mesh/trianglemesh.h"
#include "grid/voxelgrid.h"
#include "voxelize/voxelizeoptions.h"

#include <QStringList>

#include <functional>
#include <memory>
#include <vector>

namespace voxsmith {

/// @brief The metadata keys a voxelization sets on its grid (formats write them all).
struct GridMetadata
{
    static const QString Backend;    ///< "cpu" or "gpu"
    static const QString Raster;     ///< GPU only: the raster mode that ran
    static const QString Renderer;   ///< GPU only: the OpenGL renderer
    static const QString Voxels;     ///< conservative or thin
    static const QString Fill;       ///< surface or solid
    static const QString Inside;     ///< solid only: the inside test and why it was chosen
    static const QString Colour;     ///< with colours: mean or dominant
    static const QString Resolution; ///< voxels along the longest side
    static const QString Source;     ///< the mesh file's name ("bunny.obj", "built-in sample")
};

/// @brief The options a grid was voxelized with, as far as its metadata (GridMetadata, as
/// Voxelizer::run() writes it) says, over @p base: resolution, backend, raster, voxels, fill
/// and colour mode (the inside test is a report there, not the option). Colour and normals
/// come from the grid itself.
VoxelizeOptions optionsFromMetadata(const QMap<QString, QString> &metadata, VoxelizeOptions base);

/// @brief What the frame asks of a backend: the surface voxels of @p mesh in @p spec.
struct SurfaceJob
{
    const TriangleMesh &mesh;
    const VoxelizeOptions &options;
    const GridSpec &spec;
    Interrupter &interrupter;
    VoxelizeStats *stats; ///< may be null; the backend fills its stages' times
};

/// @brief What a backend's surface pass gives back: blocks and its own metadata.
struct SurfaceVoxels
{
    std::vector<std::unique_ptr<VoxelBlock>> blocks;
    QMap<QString, QString> metadata;
};

/// @brief Runs a voxelization on the backend the options ask for.
///
/// Backend::Auto uses the GPU when a hardware-accelerated OpenGL 4.5 context can be had,
/// and the CPU otherwise (on a software rasterizer such as llvmpipe the CPU voxelizer is
/// the faster of the two, as measured by voxsmith-bench). Each choice it makes on the
/// user's behalf is explained in @p notes.
class Voxelizer
{
public:
    static Result<VoxelGrid> run(const TriangleMesh &mesh, const VoxelizeOptions &options,
                                 Interrupter &interrupter, VoxelizeStats *stats = nullptr,
                                 QStringList *notes = nullptr);

    using SurfacePass = std::function<Result<SurfaceVoxels>(const SurfaceJob &)>;
    /// @brief The frame both backends run in: checks the options, fits the grid, runs
    /// @p surface, fills the inside for FillMode::Solid, assembles grid, metadata and stats.
    static Result<VoxelGrid> frame(const TriangleMesh &mesh, const VoxelizeOptions &options, Interrupter &interrupter,
                                   VoxelizeStats *stats, const SurfacePass &surface);

    /// @brief The grid @p options give @p mesh (gridFor()), or why they cannot voxelize it,
    /// in words the CLI and the GUI can both show.
    static Result<GridSpec> check(const TriangleMesh &mesh, const VoxelizeOptions &options);
    /// @brief The grid a mesh gets: the explicit one, one of options.voxelSize, or one fitted
    /// at options.resolution.
    static GridSpec gridFor(const TriangleMesh &mesh, const VoxelizeOptions &options);

    /// @brief What the GPU backend would run on: makes a headless context, queries it and
    /// drops it. The GUI uses it to enable (or explain) the raster modes.
    static Result<GLCapabilities> probeGpu();
    /// @brief Whether a renderer string names a software rasterizer (llvmpipe...).
    static bool isSoftwareRenderer(const QString &renderer);
    /// @brief Whether Backend::Auto runs on the GPU that @p caps describes (null: none):
    /// a hardware device with OpenGL 4.5. run() decides the same way.
    static bool autoUsesGpu(const GLCapabilities *caps);
};

} // namespace voxsmith
