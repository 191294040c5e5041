// What the current OpenGL context can do, as far as voxelization cares.
#pragma once

#include <QString>

#include <cstdint>

namespace voxsmith {

/// @brief Facts about the current GL context (headless or a QOpenGLWidget's).
struct GLCapabilities
{
    QString vendor, renderer, version, glsl;
    int major = 0, minor = 0;
    bool nvConservativeRaster = false;    ///< GL_NV_conservative_raster
    bool intelConservativeRaster = false; ///< GL_INTEL_conservative_rasterization
    int max3DTextureSize = 0;
    int maxViewport[2] = {0, 0};
    std::int64_t maxShaderStorageBlockSize = 0;
    std::int64_t maxBufferBytes = 0;      ///< what we dare allocate in one buffer
    std::int64_t dedicatedMemoryKiB = -1; ///< GL_NVX_gpu_memory_info, -1 when unknown
    std::int64_t availableMemoryKiB = -1;

    bool hasHardwareConservativeRaster() const { return nvConservativeRaster || intelConservativeRaster; }
    bool isAtLeast45() const { return major > 4 || (major == 4 && minor >= 5); }
    /// @brief Why hardware conservative raster is unavailable, for messages and tooltips.
    QString hardwareRasterUnavailableReason() const;

    /// @brief Queries the context current on this thread (needs a loaded GL).
    static GLCapabilities query();
};

} // namespace voxsmith
