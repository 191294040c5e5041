// A desktop OpenGL 4.5 core context without a display, for the CLI, tests and benchmarks.
#pragma once

#include "error.h"

#include <QString>

#include <memory>

namespace voxsmith {

/// @brief An OpenGL 4.5 core context made through EGL with no window: an EGL device
/// (NVIDIA, or Mesa's software device), else Mesa's surfaceless platform, else the default
/// display. The GUI does not use it: it runs the same GL code in its QOpenGLWidget's context.
class HeadlessGLContext
{
public:
    ~HeadlessGLContext();
    HeadlessGLContext(const HeadlessGLContext &) = delete;
    HeadlessGLContext &operator=(const HeadlessGLContext &) = delete;

    /// @brief Creates a context and makes it current on the calling thread, or says why not.
    static Result<std::unique_ptr<HeadlessGLContext>> create();

    bool makeCurrent();
    void doneCurrent();
    /// @brief Which EGL platform gave the context ("device", "surfaceless", "default").
    const QString &platform() const { return m_platform; }

private:
    HeadlessGLContext() = default;
    void *m_display = nullptr;
    void *m_context = nullptr;
    QString m_platform;
};

} // namespace voxsmith
