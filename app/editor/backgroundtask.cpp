#include "backgroundtask.h"

#include <QThread>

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
    m_thread = QThread::create([this] { m_work(m_interrupter); });
    connect(m_thread, &QThread::finished, this, &BackgroundTask::finished, Qt::QueuedConnection);
    m_thread->start();
}

} // namespace voxsmith
