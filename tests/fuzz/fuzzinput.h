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

/// @brief Writes one input to a file named @p name in a folder of this process (in /dev/shm
/// where it exists, so that each run costs no disk write) and returns its path.
inline QString writeInput(const std::uint8_t *data, std::size_t size, const char *name)
{
    static const QString dir = [] {
        const QString base = QDir(QStringLiteral("/dev/shm")).exists() ? QStringLiteral("/dev/shm") : QDir::tempPath();
        const QString d = QStringLiteral("%1/voxsmith-fuzz-%2").arg(base).arg(::getpid());
        QDir().mkpath(d);
        return d;
    }();
    const QString path = dir + QLatin1Char('/') + QLatin1String(name);
    QFile f(path);
    if (f.open(QIODevice::WriteOnly | QIODevice::Truncate))
        f.write(reinterpret_cast<const char *>(data), qint64(size));
    return path;
}

} // namespace voxsmith::fuzz
