// Autosave and crash recovery: recovery files under the user's data folder, one per running
// instance, written in the background, offered again after a crash.
#pragma once

#include <QDateTime>
#include <QObject>
#include <QString>
#include <QTimer>

#include <memory>
#include <vector>

class QLockFile;

namespace voxsmith {

class BackgroundTask;
struct DocumentSnapshot;

/// @brief Writes the document to a recovery file every interval() seconds while it has
/// unsaved changes, and finds the files that crashed or killed instances left behind.
///
/// Each instance writes its own file, `<folder>/<pid>-<random>.vdb`, and holds a QLockFile
/// beside it for as long as it runs: a file whose lock no live process holds is an orphan,
/// left by an instance that did not quit cleanly, and is offered at the next start. Files
/// are written as documents (VdbFormat with exact attributes) through QSaveFile: a crash
/// during a write leaves the previous recovery file, never half of one.
class Autosaver : public QObject
{
    Q_OBJECT
public:
    explicit Autosaver(QObject *parent = nullptr);
    /// Waits for a write in flight; the recovery file stays unless discard() was called.
    ~Autosaver() override;

    /// @brief QStandardPaths::AppDataLocation + "/recovery".
    static QString defaultFolder();
    const QString &folder() const { return m_folder; }
    /// @brief Where recovery files go (before the first write; tests use a scratch folder).
    void setFolder(const QString &folder) { m_folder = folder; }
    /// @brief Seconds between writes; 0 turns autosave off.
    void setInterval(int seconds);
    int interval() const { return m_seconds; }

    /// @brief This instance's recovery file (it exists only between a write and discard()).
    QString recoveryPath() const;
    /// @brief Writes @p file (copies of the layers the window made, with the document's
    /// metadata) in the background. Returns false, writing nothing, while a previous write is
    /// in flight.
    bool save(std::shared_ptr<const DocumentSnapshot> file);
    bool isSaving() const { return m_task != nullptr; }
    /// @brief Removes this instance's recovery file (the document was saved, discarded or
    /// closed), also after a write in flight ends.
    void discard();

    /// @brief A recovery file left by an instance that is not running.
    struct Orphan
    {
        QString path;
        QString name;   ///< the document's name when it was written
        QDateTime time; ///< when it was written
    };
    /// @brief Orphans in folder(), newest first.
    std::vector<Orphan> orphans() const;
    /// @brief Deletes a recovery file and its lock.
    static void remove(const QString &path);

Q_SIGNALS:
    /// @brief The interval has passed: the window calls save() if there is anything to save.
    void due();
    /// @brief A write finished; @p error is empty on success.
    void saved(const QString &error);

private:
    QString m_folder;
    QString m_id;
    std::unique_ptr<QLockFile> m_lock;
    QTimer m_timer;
    int m_seconds = 0;
    BackgroundTask *m_task = nullptr;
    bool m_discardAfterWrite = false;
};

} // namespace voxsmith
