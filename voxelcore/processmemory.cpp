#include "processmemory.h"

#include <QFile>

#if defined(__linux__) && defined(__GLIBC__)
#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>
#define VOXSMITH_GLIBC_HEAP 1
#endif

#include <atomic>
#include <cstdlib>
#include <new>
#include <limits>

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

bool useLargePagesForHeap(std::size_t reserveBytes)
{
#ifdef VOXSMITH_GLIBC_HEAP
    const int reserve = int(std::min<std::size_t>(reserveBytes, std::size_t(1) << 30));
    // Blocks up to 32 MiB (glibc's most) from the heap too, and nothing handed back: freed
    // memory is reused without new page faults. (Worker threads keep their own arenas:
    // sharing the main one costs more in lock contention than its huge pages save.)
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
    // Grow the heap by the whole reserve at once (address space only: pages come as they
    // are touched), then ask for transparent huge pages over it.
    mallopt(M_TOP_PAD, reserve);
    void *probe = std::malloc(16u << 20); // more than the heap has free, less than the threshold
    char *end = static_cast<char *>(sbrk(0));
    mallopt(M_TOP_PAD, 128 << 10); // glibc's default for any later growth
    if (!probe || end == reinterpret_cast<char *>(-1) || end <= static_cast<char *>(probe)) {
        std::free(probe);
        return false;
    }
    const std::uintptr_t page = std::uintptr_t(sysconf(_SC_PAGESIZE));
    const std::uintptr_t lo = std::uintptr_t(probe) & ~(page - 1);
    const bool ok = madvise(reinterpret_cast<void *>(lo), std::size_t(std::uintptr_t(end) - lo), MADV_HUGEPAGE) == 0;
    std::free(probe);
    return ok;
#else
    (void)reserveBytes;
    return false;
#endif
}

namespace {
std::atomic<void *> g_reserve{nullptr};

void releaseReserve()
{
    if (void *r = g_reserve.exchange(nullptr))
        std::free(r);
    throw std::bad_alloc();
}
} // namespace

void keepMemoryReserve(std::size_t bytes)
{
    if (!g_reserve.load()) {
        void *r = std::malloc(bytes);
        void *none = nullptr;
        if (r && !g_reserve.compare_exchange_strong(none, r))
            std::free(r);
    }
    std::set_new_handler(releaseReserve);
}

} // namespace voxsmith
