// Counts in words for messages: "1 voxel", "2 voxels", "12,345 voxels".
#pragma once

#include <QLocale>
#include <QString>

namespace voxsmith {

/// @brief @p n in the locale's digits (grouped) with the noun that fits it: @p one for
/// exactly 1, @p many otherwise ("0 voxels", "1 voxel", "1,024 voxels").
inline QString countText(qulonglong n, const QString &one, const QString &many)
{
    return QStringLiteral("%1 %2").arg(QLocale().toString(n), n == 1 ? one : many);
}

} // namespace voxsmith
