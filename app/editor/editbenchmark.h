// The edit benchmark behind `voxsmith --measure-edits`: how fast views follow edits.
#pragma once

#include <QElapsedTimer>

#include <algorithm>
#include <vector>

namespace voxsmith {

class MainWindow;

/// @brief The median of @p v (the upper one of an even count; 0 when empty): what the
/// app's measurements (--measure-edits, --measure-cancel, --measure-fps) print.
inline double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return v[v.size() / 2];
}

/// @brief Milliseconds since @p t started.
inline double msSince(const QElapsedTimer &t) { return double(t.nsecsElapsed()) * 1e-6; }

/// @brief Measures, on the window's current grid, and prints: a one-voxel edit until the view
/// data is current, against a full rebuild of it; a 200-event pencil stroke (brush 4) in the Z
/// slice view, per event until the event loop is free again; a box of a million voxels and a
/// flood fill over it. Everything is undone afterwards.
void measureEdits(MainWindow *window);

} // namespace voxsmith
