// A small SVG line-plot writer (log-log axes) for the benchmark's figures.
#pragma once

#include <QString>

#include <utility>
#include <vector>

namespace voxsmith::bench {

struct Series
{
    QString name;
    std::vector<std::pair<double, double>> points; ///< (x, y), both > 0
};

/// @brief Writes a log-log plot of @p series to @p path. Returns false when it cannot write.
bool writeSvg(const QString &path, const QString &title, const QString &xLabel, const QString &yLabel,
              const std::vector<Series> &series);

} // namespace voxsmith::bench
