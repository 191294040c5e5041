// Picks a backend and runs it: the one entry point the CLI, the GUI and the benchmark share.
#pragma once

#include "error.h"
#include "glcapabilities.h"
#include "interrupter.h"
#include "trianglemesh.h"
#include "voxelgrid.h"
#include "voxelizeoptions.h"

#include <QStringList>

namespace voxsmith {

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
