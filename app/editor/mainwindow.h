// The main window: menus, the 3D and slice views, docks, status bar, background work.
#pragma once

#include "document.h"
#include "glcapabilities.h"

#include <QMainWindow>

#include <functional>
#include <optional>

class QAction;
class QLabel;
class QMenu;
class QMessageBox;
class QProgressDialog;

namespace voxsmith {

class BackgroundTask;
class InspectorDock;
class SlicePanel;
class VolumeView;
class VoxelizeDock;

class MainWindow : public QMainWindow
{
    Q_OBJECT
public:
    explicit MainWindow(QWidget *parent = nullptr);
    ~MainWindow() override;

    /// @brief Opens a mesh (then voxelizes it with the current settings) or a voxel file.
    /// The same path serves File > Open, Recent Files, drag and drop and the command line.
    void openFile(const QString &path);
    /// @brief The built-in sample, voxelized at 128.
    void openSample();
    /// @brief Voxelizes the document's mesh with the settings dock's options.
    void voxelize();
    /// @brief Writes the grid to @p path in the format its extension names.
    void exportTo(const QString &path);
    /// @brief Sets the settings dock's resolution (command line --resolution).
    void voxelizeDockResolution(int n);
    /// @brief Whether background work (loading, voxelizing, exporting) is running.
    bool isBusy() const { return m_task != nullptr; }

    Document *document() const { return m_document; }
    VolumeView *volumeView() const { return m_volume; }
    SlicePanel *slicePanel() const { return m_slices; }
    InspectorDock *inspector() const { return m_inspector; }
    VoxelizeDock *voxelizeDock() const { return m_voxelizeDock; }
    QAction *exportVdbAction() const { return m_exportVdb; }
    QAction *openMeshAction() const { return m_openMesh; }
    /// @brief The last error shown to the user (also shown in a message box).
    const QString &lastError() const { return m_lastError; }
    /// @brief The status bar's summary line.
    QString statusSummary() const;

    /// @brief Replaces file dialogs (tests): gets (caption, folder, filter, save) and returns
    /// the chosen path, or an empty string for Cancel. Everything else runs as usual.
    using FileDialogHook = std::function<QString(const QString &, const QString &, const QString &, bool)>;
    void setFileDialogHook(FileDialogHook hook) { m_fileDialogHook = std::move(hook); }

Q_SIGNALS:
    /// @brief Background work finished (successfully or not).
    void taskFinished();

protected:
    void closeEvent(QCloseEvent *e) override;
    void dragEnterEvent(QDragEnterEvent *e) override;
    void dropEvent(QDropEvent *e) override;

private:
    void createActions();
    void createDocks();
    void probeGpu();
    void runTask(const QString &label, std::function<void(class Interrupter &)> work, std::function<void()> done);
    void showError(const QString &title, const QString &text);
    QString askFile(const QString &caption, const QString &filter, bool save, const QString &suggested = QString());
    void addRecent(const QString &path);
    void rebuildRecentMenu();
    void updateStatus();
    void updateTitle();
    void about();
    void deleteSelectedVoxel();
    void exportAs();
    void readSettings();
    void writeSettings();

    Document *m_document;
    VolumeView *m_volume;
    SlicePanel *m_slices;
    InspectorDock *m_inspector = nullptr;
    VoxelizeDock *m_voxelizeDock = nullptr;
    QAction *m_openMesh = nullptr, *m_openVoxels = nullptr, *m_exportVdb = nullptr, *m_exportAs = nullptr;
    QMenu *m_recentMenu = nullptr;
    QLabel *m_statusLabel = nullptr, *m_rendererLabel = nullptr;
    BackgroundTask *m_task = nullptr;
    QProgressDialog *m_progress = nullptr;
    FileDialogHook m_fileDialogHook;
    QString m_lastError;
    QString m_lastFolder;
    double m_lastVoxelizeSeconds = -1.0;
    bool m_resolutionOverride = false;
    QString m_lastBackend;
    std::optional<GLCapabilities> m_gpu;
    QString m_gpuProblem;
};

} // namespace voxsmith
