// Reading .vdb files with OpenVDB: the voxsmith::openvdb library, the one place OpenVDB
// headers are included outside the tests and the benchmark.
#pragma once

namespace voxsmith {

/// @brief Lets VdbFormat read files, through OpenVDB (idempotent, thread-safe, cheap:
/// OpenVDB itself is initialized on the first read).
///
/// Programs that open .vdb files (the GUI, the tests) call this once at start-up; the CLI,
/// which only writes, does not, and so never loads libopenvdb.
void installOpenVdbReader();

} // namespace voxsmith
