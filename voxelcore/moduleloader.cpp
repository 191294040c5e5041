#include "moduleloader.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QStringList>

#include <dlfcn.h>

#include <cstring>

namespace voxsmith {

namespace {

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
        dirs << exeDir; // the import helper runs from the module folder itself
        dirs << QDir::cleanPath(exeDir + QStringLiteral("/../lib/voxsmith"));
        dirs << QDir::cleanPath(exeDir + QStringLiteral("/" VOXSMITH_MODULE_RELDIR));
    }
    dirs << QStringLiteral(VOXSMITH_MODULE_INSTALLDIR);
    dirs.removeDuplicates();
    return dirs;
}

} // namespace

QString findModuleFile(const char *fileName)
{
    for (const QString &dir : searchDirs()) {
        const QString path = QDir(dir).filePath(QString::fromLatin1(fileName));
        if (QFileInfo(path).isFile())
            return path;
    }
    return QString();
}

bool resolveSymbol(void *handle, const char *name, void *&out)
{
    out = dlsym(handle, name);
    return out != nullptr;
}

Result<void *> loadModule(const char *fileName, const char *versionSymbol, const QString &what)
{
    QStringList tried;
    for (const QString &dir : searchDirs()) {
        const QString path = QDir(dir).filePath(QString::fromLatin1(fileName));
        if (!QFileInfo(path).isFile()) {
            tried << path;
            continue;
        }
        void *handle = dlopen(QFile::encodeName(path).constData(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            return makeError(Error::Kind::Internal,
                             QStringLiteral("%1 %2 could not be loaded: %3").arg(what, path, QString::fromLocal8Bit(dlerror())));
        }
        const char *(*version)() = nullptr;
        if (!resolve(handle, versionSymbol, version)) {
            return makeError(Error::Kind::Internal, QStringLiteral("%1 %2 lacks an entry point").arg(what, path));
        }
        if (std::strcmp(version(), VOXSMITH_VERSION) != 0) {
            return makeError(Error::Kind::Internal, QStringLiteral("%1 %2 is version %3, not %4")
                                                        .arg(what, path, QString::fromLatin1(version()), QStringLiteral(VOXSMITH_VERSION)));
        }
        return handle;
    }
    return makeError(Error::Kind::Unsupported, QStringLiteral("%1 is not installed; looked for %2").arg(what, tried.join(QStringLiteral(", "))));
}

} // namespace voxsmith
