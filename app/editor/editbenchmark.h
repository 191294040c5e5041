// The edit benchmark behind `voxsmith --measure-edits`: how fast views follow edits.
#pragma once

namespace voxsmith {

class MainWindow;

/// @brief Measures, on the window's current grid, and prints: a one-voxel edit until the view
/// data is current, against a full rebuild of it; a 200-event pencil stroke (brush 4) in the Z
/// slice view, per event until the event loop is free again; a box of a million voxels and a
/// flood fill over it. Everything is undone afterwards.
void measureEdits(MainWindow *window);

} // namespace voxsmith
