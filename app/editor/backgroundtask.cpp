#include "backgroundtask.h"

#include "processmemory.h"

#include <QThread>

#include <new>

namespace voxsmith {

BackgroundTask::BackgroundTask(const QString &label, Work work, QObject *parent)
    : QObject(parent), m_label(label), m_work(std::move(work))
{}

BackgroundTask::~BackgroundTask()
{
    if (m_thread) {
        cancel();
        m_thread->wait();
        delete m_thread;
    }
}

void BackgroundTask::start()
{
    m_thread = QThread::create([this] {
        try {
            m_work(m_interrupter);
        } catch (const std::bad_alloc &) {
            m_outOfMemory = true; // an exception out of the thread would end the process
            keepMemoryReserve();  // given back to let the exception through: kept again
        }
        m_ended = true;
    });
    connect(m_thread, &QThread::finished, this, &BackgroundTask::finished, Qt::QueuedConnection);
    m_thread->start();
}

} // namespace voxsmith
