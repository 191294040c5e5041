#include "cliinterrupter.h"

#include <csignal>
#include <cstdio>
#include <unistd.h>

namespace voxsmith {

namespace {
volatile std::sig_atomic_t g_cancel = 0;
void onSigint(int) { g_cancel = 1; }
long long nowMs()
{
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
} // namespace

CliInterrupter::CliInterrupter() : m_tty(isatty(STDERR_FILENO))
{
    std::signal(SIGINT, onSigint);
}

CliInterrupter::~CliInterrupter() { std::signal(SIGINT, SIG_DFL); }

void CliInterrupter::start(const char *name)
{
    m_name = name;
    m_lastPercent = -1;
}

void CliInterrupter::end()
{
    if (m_tty && m_lastPercent >= 0)
        std::fprintf(stderr, "\r\033[K");
    m_lastPercent = -1;
}

bool CliInterrupter::wasInterrupted(int percent)
{
    if (m_tty && percent >= 0 && percent != m_lastPercent.load(std::memory_order_relaxed)) {
        const long long t = nowMs();
        if (t - m_lastPrint.load(std::memory_order_relaxed) > 100) {
            m_lastPrint = t;
            m_lastPercent = percent;
            std::fprintf(stderr, "\r%s: %3d%%", m_name, percent);
        }
    }
    return g_cancel != 0;
}

bool CliInterrupter::cancelRequested() { return g_cancel != 0; }

} // namespace voxsmith
