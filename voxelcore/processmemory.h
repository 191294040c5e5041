// How much memory this process has used, for --stats, the benchmark and the status bar.
#pragma once

#include <cstddef>
#include <cstdint>

namespace voxsmith {

/// @brief The process's peak resident memory in bytes (Linux VmHWM), or 0 where unknown.
std::uint64_t peakResidentBytes();
/// @brief Starts a new peak measurement (Linux 4.0+; elsewhere it does nothing).
void resetPeakResident();

/// @brief Tunes malloc for a short, memory-hungry run; call first thing in main().
///
/// Every fresh 4 KiB page costs a page fault, and in virtual machines a fault costs several
/// microseconds: a 1M-triangle OBJ at N = 256 spent a third of its time faulting. This
/// serves blocks up to 32 MiB from the main heap, never trims it, grows it once by
/// @p reserveBytes of address space, and asks for transparent huge pages there (2 MiB pages:
/// 512 times fewer faults). Much like GLIBC_TUNABLES=glibc.malloc.hugetlb=1, without an
/// environment variable. Freed memory is never returned to the system, so this is for
/// short-lived processes (the CLI), not the GUI. glibc on Linux only; returns whether the
/// advice was taken.
bool useLargePagesForHeap(std::size_t reserveBytes = std::size_t(1) << 30);

/// @brief Keeps @p bytes of address space (untouched: no memory) in reserve for the moment an
/// allocation fails: the new handler gives it back and throws std::bad_alloc, so that the code
/// the exception unwinds through can still allocate (OpenVDB's tree destructors do; without
/// room they throw again and the process aborts). Call in main(), and again after a
/// std::bad_alloc was handled, to put the reserve back.
void keepMemoryReserve(std::size_t bytes = std::size_t(128) << 20);

} // namespace voxsmith
