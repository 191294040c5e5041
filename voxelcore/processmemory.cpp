#include "processmemory.h"

#include <QFile>

namespace voxsmith {

std::uint64_t peakResidentBytes()
{
    QFile f(QStringLiteral("/proc/self/status"));
    if (!f.open(QIODevice::ReadOnly))
        return 0;
    for (const QByteArray &line : f.readAll().split('\n'))
        if (line.startsWith("VmHWM:"))
            return std::uint64_t(line.mid(6).trimmed().split(' ').value(0).toULongLong()) * 1024u;
    return 0;
}

void resetPeakResident()
{
    // "5" resets the peak resident set size to the current one.
    QFile f(QStringLiteral("/proc/self/clear_refs"));
    if (f.open(QIODevice::WriteOnly))
        f.write("5");
}

} // namespace voxsmith
