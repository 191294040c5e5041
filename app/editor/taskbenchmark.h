// The background-work benchmark behind `voxsmith --measure-cancel`: how fast Cancel answers.
#pragma once

class QString;

namespace voxsmith {

class MainWindow;

/// @brief Opens @p meshPath (the window's mesh; empty: the sample, which has no loading phase)
/// once to the end, timing its phases and the longest the window does not answer meanwhile;
/// then starts the same work again and presses the status bar's Cancel at five points of each
/// phase (loading the mesh, voxelizing, building the views' data), timing each press until
/// the work is over, and checks that the voxels are those from before. Prints a line per phase.
void measureCancel(MainWindow *window, const QString &meshPath);

} // namespace voxsmith
