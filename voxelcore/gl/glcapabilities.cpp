#include "gl/glcapabilities.h"

#include <epoxy/gl.h>

namespace voxsmith {

QString GLCapabilities::hardwareRasterUnavailableReason() const
{
    if (hasHardwareConservativeRaster())
        return {};
    return QStringLiteral("hardware conservative rasterization needs GL_NV_conservative_raster or "
                          "GL_INTEL_conservative_rasterization, which %1 does not offer; use software raster")
        .arg(renderer.isEmpty() ? QStringLiteral("this GPU") : renderer);
}

GLCapabilities GLCapabilities::query()
{
    GLCapabilities c;
    auto str = [](GLenum e) {
        const auto *s = reinterpret_cast<const char *>(glGetString(e));
        return s ? QString::fromUtf8(s) : QString();
    };
    c.vendor = str(GL_VENDOR);
    c.renderer = str(GL_RENDERER);
    c.version = str(GL_VERSION);
    c.glsl = str(GL_SHADING_LANGUAGE_VERSION);
    glGetIntegerv(GL_MAJOR_VERSION, &c.major);
    glGetIntegerv(GL_MINOR_VERSION, &c.minor);
    c.nvConservativeRaster = epoxy_has_gl_extension("GL_NV_conservative_raster");
    c.intelConservativeRaster = epoxy_has_gl_extension("GL_INTEL_conservative_rasterization");
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &c.max3DTextureSize);
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, c.maxViewport);
    GLint64 ssbo = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &ssbo);
    c.maxShaderStorageBlockSize = ssbo;
    if (epoxy_has_gl_extension("GL_NVX_gpu_memory_info")) {
        GLint kib = 0;
        glGetIntegerv(0x9047 /*GL_GPU_MEMORY_INFO_DEDICATED_VIDMEM_NVX*/, &kib);
        c.dedicatedMemoryKiB = kib;
        glGetIntegerv(0x9049 /*GL_GPU_MEMORY_INFO_CURRENT_AVAILABLE_VIDMEM_NVX*/, &kib);
        c.availableMemoryKiB = kib;
    }
    // One buffer at most 1 GiB or the SSBO limit, whichever is smaller, and a quarter of the
    // memory left where the driver says how much that is.
    std::int64_t cap = std::int64_t(1) << 30;
    if (c.maxShaderStorageBlockSize > 0)
        cap = std::min(cap, c.maxShaderStorageBlockSize);
    if (c.availableMemoryKiB > 0)
        cap = std::min(cap, c.availableMemoryKiB * 1024 / 4);
    c.maxBufferBytes = cap;
    while (glGetError() != GL_NO_ERROR) {}
    return c;
}

} // namespace voxsmith
