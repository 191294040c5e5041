#include "document/autosave.h"

#include "backgroundtask.h"
#include "document/document.h"
#include "formats/openvdbreader.h"
#include "formats/vdbformat.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QLockFile>
#include <QRandomGenerator>
#include <QStandardPaths>

#include <algorithm>

namespace voxsmith {

namespace {
QString lockPathOf(const QString &recoveryPath)
{
    return recoveryPath.left(recoveryPath.size() - 4) + QStringLiteral(".lock"); // ".vdb"
}
} // namespace

Autosaver::Autosaver(QObject *parent)
    : QObject(parent), m_folder(defaultFolder()),
      // The pid tells running instances apart; the random part, pids reused after a reboot.
      m_id(QStringLiteral("%1-%2").arg(QCoreApplication::applicationPid()).arg(QRandomGenerator::global()->generate(), 8, 16, QLatin1Char('0')))
{
    m_timer.setSingleShot(false);
    connect(&m_timer, &QTimer::timeout, this, &Autosaver::due);
}

Autosaver::~Autosaver()
{
    delete m_task; // waits for the write (cancelling it leaves the previous file)
    if (m_discardAfterWrite)
        QFile::remove(recoveryPath());
}

QString Autosaver::defaultFolder()
{
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + QStringLiteral("/recovery");
}

void Autosaver::setInterval(int seconds)
{
    m_seconds = std::max(0, seconds);
    if (m_seconds > 0)
        m_timer.start(m_seconds * 1000);
    else
        m_timer.stop();
}

QString Autosaver::recoveryPath() const
{
    return QDir(m_folder).filePath(m_id + QStringLiteral(".vdb"));
}

bool Autosaver::save(std::shared_ptr<const DocumentSnapshot> file)
{
    if (m_task)
        return false;
    const QString path = recoveryPath();
    if (!m_lock) {
        QDir().mkpath(m_folder);
        m_lock = std::make_unique<QLockFile>(lockPathOf(path));
        m_lock->setStaleLockTime(0); // only a dead owner makes a lock stale
        if (!m_lock->tryLock(0)) {
            m_lock.reset();
            Q_EMIT saved(tr("cannot lock %1").arg(lockPathOf(path)));
            return false;
        }
    }
    m_discardAfterWrite = false;
    auto error = std::make_shared<QString>();
    m_task = new BackgroundTask(tr("Autosave"), [file, path, error](Interrupter &i) {
        if (Result<void> r = file->write(path, i); !r)
            *error = r.error().message;
    }, this);
    connect(m_task, &BackgroundTask::finished, this, [this, error] {
        m_task->deleteLater();
        m_task = nullptr;
        if (m_discardAfterWrite) {
            m_discardAfterWrite = false;
            QFile::remove(recoveryPath());
        }
        Q_EMIT saved(*error);
    });
    m_task->start();
    return true;
}

void Autosaver::discard()
{
    if (!m_lock)
        return; // never written
    QFile::remove(recoveryPath());
    m_discardAfterWrite = m_task != nullptr;
}

std::vector<Autosaver::Orphan> Autosaver::orphans() const
{
    std::vector<Orphan> out;
    const QString mine = recoveryPath();
    for (const QFileInfo &fi : QDir(m_folder).entryInfoList({QStringLiteral("*.vdb")}, QDir::Files)) {
        if (fi.absoluteFilePath() == QFileInfo(mine).absoluteFilePath())
            continue;
        QLockFile lock(lockPathOf(fi.absoluteFilePath()));
        lock.setStaleLockTime(0);
        if (!lock.tryLock(0))
            continue; // its instance is running
        lock.unlock();
        Orphan o;
        o.path = fi.absoluteFilePath();
        o.time = fi.lastModified();
        if (Result<VdbFileInfo> info = inspectVdb(o.path)) {
            o.name = info->metadata.value(QStringLiteral("voxsmith_name"));
            const QDateTime t = QDateTime::fromString(info->metadata.value(QStringLiteral("voxsmith_autosaved")), Qt::ISODate);
            if (t.isValid())
                o.time = t;
        } else {
            continue; // not a file anyone can restore; it stays for a person to look at
        }
        out.push_back(o);
    }
    std::sort(out.begin(), out.end(), [](const Orphan &a, const Orphan &b) { return a.time > b.time; });
    return out;
}

void Autosaver::remove(const QString &path)
{
    QFile::remove(path);
    QFile::remove(lockPathOf(path));
}

} // namespace voxsmith
