// Loading Voxsmith's own plugin modules (libvoxsmith-import.so, libvoxsmith-openvdb.so) on
// first use, so that a program starts without the big libraries they link.
#pragma once

#include "error.h"

#include <QString>

#define VOXSMITH_MODULE_EXPORT __attribute__((visibility("default")))

namespace voxsmith {

/// @brief dlopen()s @p fileName from the module folders: $VOXSMITH_MODULE_DIR, then beside the
/// executable as built (build/lib/voxsmith for build/app, build/tests, build/bench) and as
/// installed (bin/ -> lib/.../voxsmith). Checks that its @p versionSymbol returns this build's
/// version. Returns the handle (never null), or an Error in words for the user (@p what names
/// the module, e.g. "the import module (assimp, image decoding)"): Unsupported when no folder
/// has it, Internal when it is there but cannot be loaded or is another build's.
Result<void *> loadModule(const char *fileName, const char *versionSymbol, const QString &what);

/// @brief The path of @p fileName in the first module folder that has it (the import helper
/// lives beside the modules), or an empty string.
QString findModuleFile(const char *fileName);

/// @brief Looks up @p name in @p handle into @p out; false if it is missing.
bool resolveSymbol(void *handle, const char *name, void *&out);
template<typename F>
bool resolve(void *handle, const char *name, F &out)
{
    void *p = nullptr;
    const bool ok = resolveSymbol(handle, name, p);
    out = reinterpret_cast<F>(p);
    return ok;
}

} // namespace voxsmith
