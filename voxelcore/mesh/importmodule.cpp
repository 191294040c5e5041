#include "mesh/importmodule.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>

#include <dlfcn.h>

#include <cstring>
#include <mutex>

namespace voxsmith::importmodule {

namespace {

constexpr const char *FileName = "libvoxsmith-import.so";

struct Module
{
    const char *(*version)() = nullptr;
    void (*importMesh)(const QString *, const MeshImporter::Options *, Interrupter *, Result<TriangleMesh> *) = nullptr;
    void (*extensions)(QStringList *) = nullptr;
    bool (*imageFile)(const QString *, Texture *) = nullptr;
    QString error;
};

/// Where to look: $VOXSMITH_MODULE_DIR, then beside the executable as built (build/lib/voxsmith
/// for build/app, build/tests, build/bench) and as installed (bin/ -> lib/.../voxsmith).
QStringList searchDirs()
{
    QStringList dirs;
    const QString env = qEnvironmentVariable("VOXSMITH_MODULE_DIR");
    if (!env.isEmpty())
        dirs << env;
    QString exeDir = QCoreApplication::instance() ? QCoreApplication::applicationDirPath() : QString();
    if (exeDir.isEmpty())
        exeDir = QFileInfo(QFile::symLinkTarget(QStringLiteral("/proc/self/exe"))).absolutePath();
    if (!exeDir.isEmpty()) {
        dirs << QDir::cleanPath(exeDir + QStringLiteral("/../lib/voxsmith"));
        dirs << QDir::cleanPath(exeDir + QStringLiteral("/" VOXSMITH_MODULE_RELDIR));
    }
    dirs << QStringLiteral(VOXSMITH_MODULE_INSTALLDIR);
    dirs.removeDuplicates();
    return dirs;
}

template<typename F>
bool resolve(void *handle, const char *name, F &out)
{
    out = reinterpret_cast<F>(dlsym(handle, name));
    return out != nullptr;
}

const Module &module()
{
    static Module m;
    static std::once_flag once;
    std::call_once(once, [] {
        QStringList tried;
        for (const QString &dir : searchDirs()) {
            const QString path = QDir(dir).filePath(QString::fromLatin1(FileName));
            if (!QFileInfo(path).isFile()) {
                tried << path;
                continue;
            }
            void *handle = dlopen(QFile::encodeName(path).constData(), RTLD_NOW | RTLD_LOCAL);
            if (!handle) {
                m.error = QStringLiteral("the import module %1 could not be loaded: %2").arg(path, QString::fromLocal8Bit(dlerror()));
                return;
            }
            Module found;
            if (!resolve(handle, "voxsmith_import_version", found.version) || !resolve(handle, "voxsmith_import_mesh", found.importMesh)
                || !resolve(handle, "voxsmith_import_extensions", found.extensions) || !resolve(handle, "voxsmith_import_image_file", found.imageFile)) {
                m.error = QStringLiteral("the import module %1 lacks an entry point").arg(path);
                return;
            }
            if (std::strcmp(found.version(), VOXSMITH_VERSION) != 0) {
                m.error = QStringLiteral("the import module %1 is version %2, not %3").arg(path, QString::fromLatin1(found.version()), QStringLiteral(VOXSMITH_VERSION));
                return;
            }
            m = found;
            return;
        }
        m.error = QStringLiteral("the import module (assimp, image decoding) is not installed; looked for %1").arg(tried.join(QStringLiteral(", ")));
    });
    return m;
}

} // namespace

Result<TriangleMesh> loadMesh(const QString &path, const MeshImporter::Options &options, Interrupter &interrupter)
{
    const Module &m = module();
    if (!m.importMesh)
        return makeError(Error::Kind::Unsupported, QStringLiteral("cannot read %1: %2").arg(path, m.error));
    Result<TriangleMesh> out = makeError(Error::Kind::Internal, QStringLiteral("the import module returned nothing"));
    m.importMesh(&path, &options, &interrupter, &out);
    return out;
}

QStringList meshExtensions()
{
    const Module &m = module();
    QStringList out;
    if (m.extensions)
        m.extensions(&out);
    return out;
}

Texture loadImage(const QString &path, QString &error)
{
    const Module &m = module();
    if (!m.imageFile) {
        error = m.error;
        return {};
    }
    Texture t;
    if (!m.imageFile(&path, &t))
        error = QStringLiteral("it could not be decoded");
    return t;
}

} // namespace voxsmith::importmodule
