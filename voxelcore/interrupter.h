// Progress reporting and cancellation for long operations (import, voxelize, export).
#pragma once

#include <atomic>
#include <cstdint>

namespace voxsmith {

/// @brief Progress and cancel hook for long work, shaped like OpenVDB's util::NullInterrupter.
///
/// Long operations call start() once, wasInterrupted() often (with a percentage when they
/// know one) and end() once. The GUI implements it with a progress dialog and a Cancel
/// button, the CLI with a progress line, tests with NullInterrupter. Implementations must be
/// safe to call from worker threads: wasInterrupted() is called concurrently.
class Interrupter
{
public:
    virtual ~Interrupter() = default;
    /// @brief Called when an operation begins. @param name what is being done, for display.
    virtual void start(const char *name) { (void)name; }
    /// @brief Called when an operation finishes, successfully or not.
    virtual void end() {}
    /// @brief Returns true when the user asked to cancel.
    /// @param percent progress in [0, 100], or a negative number when unknown.
    virtual bool wasInterrupted(int percent = -1) { (void)percent; return false; }
    /// @brief Called as the work takes on @p bytes more input: a file it opens (the first
    /// call: the file it was given), or work worth that many bytes. A watchdog gives the work
    /// time in proportion (helperprocess.h); others ignore it.
    virtual void reading(std::uint64_t bytes) { (void)bytes; }
};

/// @brief Calls start() now and end() when it goes out of scope, however the work ends.
class InterrupterScope
{
public:
    InterrupterScope(Interrupter &interrupter, const char *name) : m_i(interrupter) { m_i.start(name); }
    ~InterrupterScope() { m_i.end(); }
    InterrupterScope(const InterrupterScope &) = delete;
    InterrupterScope &operator=(const InterrupterScope &) = delete;

private:
    Interrupter &m_i;
};

/// @brief One phase of longer work: passes cancel through, and maps the phase's own progress
/// (0-100) into [@p from, @p to] of the whole.
class PhaseInterrupter final : public Interrupter
{
public:
    PhaseInterrupter(Interrupter &whole, int from, int to) : m_whole(whole), m_from(from), m_to(to) {}
    bool wasInterrupted(int percent = -1) override
    {
        return m_whole.wasInterrupted(percent < 0 ? -1 : m_from + (m_to - m_from) * percent / 100);
    }
    void reading(std::uint64_t bytes) override { m_whole.reading(bytes); }

private:
    Interrupter &m_whole;
    int m_from, m_to;
};

/// @brief An interrupter that never interrupts and reports nothing.
class NullInterrupter final : public Interrupter {};

/// @brief An interrupter that a test or another thread cancels with cancel().
class FlagInterrupter : public Interrupter
{
public:
    void cancel() { m_cancelled.store(true, std::memory_order_relaxed); }
    bool wasInterrupted(int) override { return m_cancelled.load(std::memory_order_relaxed); }

private:
    std::atomic<bool> m_cancelled{false};
};

} // namespace voxsmith
