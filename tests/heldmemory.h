// What operator new holds: the memory a piece of code holds, whatever the allocator keeps
// or reuses. (A resident-set figure, in a process that has run other tests, shows only what
// the allocator had to ask the system for: memory freed earlier is used again unseen.)
// It replaces the program's operator new and delete: include it in one file of a test
// program only. Not in the sanitizer builds, which bring their own.
#pragma once

#include "testutil.h"

#if !VOXSMITH_SANITIZER_BUILD
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace voxsmith::test {
namespace held {
inline std::atomic<std::size_t> now{0}, peak{0};
inline void *counted(void *p)
{
    if (p) {
        const std::size_t n = malloc_usable_size(p);
        const std::size_t after = now.fetch_add(n) + n;
        std::size_t was = peak.load();
        while (after > was && !peak.compare_exchange_weak(was, after)) {
        }
    }
    return p;
}
inline void *allocate(std::size_t n, std::size_t align = 0)
{
    n = std::max<std::size_t>(n, 1);
    void *p = align > alignof(std::max_align_t) ? std::aligned_alloc(align, (n + align - 1) / align * align) : std::malloc(n);
    if (!p)
        throw std::bad_alloc();
    return counted(p);
}
inline void release(void *p) noexcept
{
    if (p) {
        now.fetch_sub(malloc_usable_size(p));
        std::free(p);
    }
}
} // namespace held

/// Bytes operator new holds now.
inline std::size_t heldBytes() { return held::now; }
/// The most it has held since resetPeakHeld().
inline std::size_t peakHeldBytes() { return held::peak; }
inline void resetPeakHeld() { held::peak = held::now.load(); }
} // namespace voxsmith::test

void *operator new(std::size_t n) { return voxsmith::test::held::allocate(n); }
void *operator new[](std::size_t n) { return voxsmith::test::held::allocate(n); }
void *operator new(std::size_t n, std::align_val_t a) { return voxsmith::test::held::allocate(n, std::size_t(a)); }
void *operator new[](std::size_t n, std::align_val_t a) { return voxsmith::test::held::allocate(n, std::size_t(a)); }
void *operator new(std::size_t n, const std::nothrow_t &) noexcept
{
    try {
        return voxsmith::test::held::allocate(n);
    } catch (...) {
        return nullptr;
    }
}
void *operator new[](std::size_t n, const std::nothrow_t &) noexcept
{
    try {
        return voxsmith::test::held::allocate(n);
    } catch (...) {
        return nullptr;
    }
}
void operator delete(void *p) noexcept { voxsmith::test::held::release(p); }
void operator delete[](void *p) noexcept { voxsmith::test::held::release(p); }
void operator delete(void *p, std::size_t) noexcept { voxsmith::test::held::release(p); }
void operator delete[](void *p, std::size_t) noexcept { voxsmith::test::held::release(p); }
void operator delete(void *p, std::align_val_t) noexcept { voxsmith::test::held::release(p); }
void operator delete[](void *p, std::align_val_t) noexcept { voxsmith::test::held::release(p); }
void operator delete(void *p, std::size_t, std::align_val_t) noexcept { voxsmith::test::held::release(p); }
void operator delete[](void *p, std::size_t, std::align_val_t) noexcept { voxsmith::test::held::release(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { voxsmith::test::held::release(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { voxsmith::test::held::release(p); }
#endif
