#include "gl/glcontext.h"

#include <epoxy/egl.h>

#include <QStringList>

#include <cstring>
#include <vector>

namespace voxsmith {

namespace {

bool hasExtension(const char *list, const char *name)
{
    if (!list)
        return false;
    const std::size_t n = std::strlen(name);
    for (const char *p = list; (p = std::strstr(p, name)); p += n)
        if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0'))
            return true;
    return false;
}

QString eglErrorName(EGLint e)
{
    switch (e) {
    case EGL_SUCCESS: return QStringLiteral("EGL_SUCCESS");
    case EGL_NOT_INITIALIZED: return QStringLiteral("EGL_NOT_INITIALIZED");
    case EGL_BAD_ALLOC: return QStringLiteral("EGL_BAD_ALLOC");
    case EGL_BAD_CONFIG: return QStringLiteral("EGL_BAD_CONFIG");
    case EGL_BAD_MATCH: return QStringLiteral("EGL_BAD_MATCH");
    case EGL_BAD_ATTRIBUTE: return QStringLiteral("EGL_BAD_ATTRIBUTE");
    case EGL_BAD_DISPLAY: return QStringLiteral("EGL_BAD_DISPLAY");
    default: return QStringLiteral("EGL error 0x%1").arg(e, 0, 16);
    }
}

/// Tries to make a 4.5 core context on @p dpy; returns it, or EGL_NO_CONTEXT with @p why set.
EGLContext tryDisplay(EGLDisplay dpy, QString &why)
{
    EGLint major = 0, minor = 0;
    if (dpy == EGL_NO_DISPLAY || !eglInitialize(dpy, &major, &minor)) {
        why = QStringLiteral("eglInitialize failed (%1)").arg(eglErrorName(eglGetError()));
        return EGL_NO_CONTEXT;
    }
    const char *ext = eglQueryString(dpy, EGL_EXTENSIONS);
    if (!hasExtension(ext, "EGL_KHR_surfaceless_context")) {
        why = QStringLiteral("the EGL display lacks EGL_KHR_surfaceless_context");
        eglTerminate(dpy);
        return EGL_NO_CONTEXT;
    }
    if (!eglBindAPI(EGL_OPENGL_API)) {
        why = QStringLiteral("desktop OpenGL is not available through EGL");
        eglTerminate(dpy);
        return EGL_NO_CONTEXT;
    }
    EGLConfig config = nullptr;
    const EGLint configAttribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint count = 0;
    if (!eglChooseConfig(dpy, configAttribs, &config, 1, &count) || count < 1) {
        if (!hasExtension(ext, "EGL_KHR_no_config_context")) {
            why = QStringLiteral("no EGL config supports desktop OpenGL");
            eglTerminate(dpy);
            return EGL_NO_CONTEXT;
        }
        config = EGL_NO_CONFIG_KHR;
    }
    const EGLint ctxAttribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, ctxAttribs);
    if (ctx == EGL_NO_CONTEXT) {
        why = QStringLiteral("the driver offers no OpenGL 4.5 core context (%1)").arg(eglErrorName(eglGetError()));
        eglTerminate(dpy);
        return EGL_NO_CONTEXT;
    }
    if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
        why = QStringLiteral("eglMakeCurrent failed (%1)").arg(eglErrorName(eglGetError()));
        eglDestroyContext(dpy, ctx);
        eglTerminate(dpy);
        return EGL_NO_CONTEXT;
    }
    return ctx;
}

} // namespace

HeadlessGLContext::~HeadlessGLContext()
{
    if (m_display) {
        auto dpy = static_cast<EGLDisplay>(m_display);
        eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        if (m_context)
            eglDestroyContext(dpy, static_cast<EGLContext>(m_context));
        eglTerminate(dpy);
    }
}

Result<std::unique_ptr<HeadlessGLContext>> HeadlessGLContext::create()
{
    if (!epoxy_has_egl())
        return makeError(Error::Kind::Unsupported, QStringLiteral("no EGL library (libEGL.so.1) could be loaded"));
    const char *client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    QStringList tried;
    auto attempt = [&](EGLDisplay dpy, const QString &platform) -> std::unique_ptr<HeadlessGLContext> {
        QString why;
        EGLContext ctx = tryDisplay(dpy, why);
        if (ctx == EGL_NO_CONTEXT) {
            tried << QStringLiteral("%1: %2").arg(platform, why);
            return nullptr;
        }
        std::unique_ptr<HeadlessGLContext> c(new HeadlessGLContext);
        c->m_display = dpy;
        c->m_context = ctx;
        c->m_platform = platform;
        return c;
    };
    if (hasExtension(client, "EGL_EXT_platform_device") && hasExtension(client, "EGL_EXT_device_enumeration")) {
        EGLint n = 0;
        eglQueryDevicesEXT(0, nullptr, &n);
        std::vector<EGLDeviceEXT> devices(std::size_t(std::max(n, 0)));
        if (n > 0 && eglQueryDevicesEXT(n, devices.data(), &n)) {
            // Prefer hardware devices; Mesa's software device (llvmpipe) comes last.
            std::vector<EGLDeviceEXT> ordered, software;
            for (EGLDeviceEXT d : devices) {
                const char *dext = eglQueryDeviceStringEXT(d, EGL_EXTENSIONS);
                (hasExtension(dext, "EGL_MESA_device_software") ? software : ordered).push_back(d);
            }
            ordered.insert(ordered.end(), software.begin(), software.end());
            for (EGLDeviceEXT d : ordered)
                if (auto c = attempt(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, d, nullptr), QStringLiteral("device")))
                    return c;
        }
    }
    if (hasExtension(client, "EGL_MESA_platform_surfaceless"))
        if (auto c = attempt(eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                             QStringLiteral("surfaceless")))
            return c;
    if (auto c = attempt(eglGetDisplay(EGL_DEFAULT_DISPLAY), QStringLiteral("default")))
        return c;
    return makeError(Error::Kind::Unsupported, QStringLiteral("no OpenGL 4.5 context without a display: %1")
                                                   .arg(tried.isEmpty() ? QStringLiteral("no EGL platform found") : tried.join(QStringLiteral("; "))));
}

bool HeadlessGLContext::makeCurrent()
{
    return eglMakeCurrent(static_cast<EGLDisplay>(m_display), EGL_NO_SURFACE, EGL_NO_SURFACE, static_cast<EGLContext>(m_context));
}

void HeadlessGLContext::doneCurrent()
{
    eglMakeCurrent(static_cast<EGLDisplay>(m_display), EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

} // namespace voxsmith
