// Progress line on a terminal and Ctrl+C as Cancel, for voxsmith-cli.
#pragma once

#include "interrupter.h"

#include <atomic>
#include <chrono>

namespace voxsmith {

/// @brief Prints "name: 42%" on stderr when it is a terminal, and turns SIGINT into a
/// cancel request so that long work stops cleanly and leaves no partial output.
class CliInterrupter final : public Interrupter
{
public:
    CliInterrupter();
    ~CliInterrupter() override;
    void start(const char *name) override;
    void end() override;
    bool wasInterrupted(int percent) override;
    static bool cancelRequested();

private:
    const char *m_name = "";
    bool m_tty = false;
    std::atomic<int> m_lastPercent{-1};
    std::atomic<long long> m_lastPrint{0};
};

} // namespace voxsmith
