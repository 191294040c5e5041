// Shared by the fuzz targets: libFuzzer hands over bytes, our readers take a path.
#pragma once

#include <QByteArray>
#include <QDir>
#include <QFile>
#include <QString>

#include <unistd.h>

#include <cstddef>
#include <cstdint>

namespace voxsmith::fuzz {

/// @brief The folder of this process's inputs (in /dev/shm where it exists, so that each run
/// costs no disk write), removed with what is in it when the process exits.
struct InputFolder
{
    QString path;
    InputFolder()
    {
        const QString base = QDir(QStringLiteral("/dev/shm")).exists() ? QStringLiteral("/dev/shm") : QDir::tempPath();
        path = QStringLiteral("%1/voxsmith-fuzz-%2").arg(base).arg(::getpid());
        QDir().mkpath(path);
    }
    ~InputFolder() { QDir(path).removeRecursively(); }
    InputFolder(const InputFolder &) = delete;
    InputFolder &operator=(const InputFolder &) = delete;
};

/// @brief Writes one input to a file named @p name in this process's folder and returns its path.
inline QString writeInput(const std::uint8_t *data, std::size_t size, const char *name)
{
    static const InputFolder folder;
    const QString &dir = folder.path;
    const QString path = dir + QLatin1Char('/') + QLatin1String(name);
    QFile f(path);
    if (f.open(QIODevice::WriteOnly | QIODevice::Truncate))
        f.write(reinterpret_cast<const char *>(data), qint64(size));
    return path;
}

} // namespace voxsmith::fuzz
