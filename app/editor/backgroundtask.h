// Runs long work (loading, voxelizing, exporting) off the GUI thread, with progress and cancel.
#pragma once

#include "interrupter.h"

#include <QObject>
#include <QString>
#include <QThreadPool>

#include <atomic>
#include <functional>
#include <memory>
#include <type_traits>

class QThread;

namespace voxsmith {

/// @brief Frees @p object on a pool thread, so that work that was cancelled ends without
/// waiting for a big grid's memory to be given back (a second at 4096).
template<class T>
void freeElsewhere(T &&object)
{
    auto held = std::make_shared<std::decay_t<T>>(std::forward<T>(object));
    QThreadPool::globalInstance()->start([held]() mutable { held.reset(); });
}

/// @brief One piece of work on a thread of its own. The work gets an Interrupter that
/// reports progress to percent() and answers cancel(); finished() comes on the GUI thread.
class BackgroundTask : public QObject
{
    Q_OBJECT
public:
    using Work = std::function<void(Interrupter &)>;
    BackgroundTask(const QString &label, Work work, QObject *parent = nullptr);
    ~BackgroundTask() override;

    void start();
    void cancel() { m_interrupter.cancelled = true; }
    bool isCancelled() const { return m_interrupter.cancelled; }
    int percent() const { return m_interrupter.percent; }
    /// @brief The work has returned (its finished() may still wait in the event queue).
    bool hasEnded() const { return m_ended; }
    const QString &label() const { return m_label; }
    /// @brief The work ran out of memory (std::bad_alloc): it stopped, and its result is not
    /// to be used. The window says so and keeps the document as it was.
    bool ranOutOfMemory() const { return m_outOfMemory; }

Q_SIGNALS:
    void finished();

private:
    std::atomic<bool> m_outOfMemory{false};
    std::atomic<bool> m_ended{false};
    struct TaskInterrupter final : Interrupter
    {
        std::atomic<int> percent{0};
        std::atomic<bool> cancelled{false};
        bool wasInterrupted(int p) override
        {
            if (p >= 0)
                percent = p;
            return cancelled;
        }
    };
    QString m_label;
    Work m_work;
    TaskInterrupter m_interrupter;
    QThread *m_thread = nullptr;
};

} // namespace voxsmith
