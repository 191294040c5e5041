// How much memory this process has used, for --stats, the benchmark and the status bar.
#pragma once

#include <cstdint>

namespace voxsmith {

/// @brief The process's peak resident memory in bytes (Linux VmHWM), or 0 where unknown.
std::uint64_t peakResidentBytes();
/// @brief Starts a new peak measurement (Linux 4.0+; elsewhere it does nothing).
void resetPeakResident();

} // namespace voxsmith
