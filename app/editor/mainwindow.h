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
class QActionGroup;
class QMessageBox;
class QSplitter;
class QToolBar;
class QProgressDialog;

namespace voxsmith {

class BackgroundTask;
class EditorState;
class InspectorDock;
class PaletteDock;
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
    /// @brief Voxelizes the document's mesh with the settings dock's options. Where the grid
    /// has edits, asks first whether to lose them.
    void voxelize();
    /// @brief Writes the grid to @p path in the format its extension names.
    void exportTo(const QString &path);
    /// @brief Sets the settings dock's resolution (command line --resolution).
    void voxelizeDockResolution(int n);
    /// @brief Whether background work (loading, voxelizing, exporting) is running.
    bool isBusy() const { return m_task != nullptr; }

    Document *document() const { return m_document; }
    VolumeView *volumeView() const { return m_volume; }
    /// @brief The slice view across @p axis (0 X, 1 Y, 2 Z).
    SlicePanel *slicePanel(int axis = 2) const { return m_slices[axis]; }
    EditorState *editorState() const { return m_state; }
    PaletteDock *paletteDock() const { return m_palette; }
    /// @brief The action that picks @p tool (Tools menu and toolbar).
    QAction *toolAction(int tool) const;
    /// @brief Four views (3D and X, Y, Z slices), or one of them alone: -1 four, 0-2 a slice, 3 the 3D view.
    void setLayout(int single);
    int viewLayout() const { return m_single; }
    /// @brief Replaces the question asked before edits are lost (tests): gets the question
    /// and returns true to go on.
    using ConfirmHook = std::function<bool(const QString &)>;
    void setConfirmHook(ConfirmHook hook) { m_confirmHook = std::move(hook); }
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
    void createToolBars();
    /// Asks before edits are lost (nothing to ask without edits): @p go names the action.
    bool confirmLosingEdits(const QString &title, const QString &question, const QString &go);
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
    EditorState *m_state;
    VolumeView *m_volume;
    SlicePanel *m_slices[3];
    QSplitter *m_rows[2] = {nullptr, nullptr};
    int m_single = -1;
    QActionGroup *m_tools = nullptr;
    QActionGroup *m_layouts = nullptr;
    QToolBar *m_optionsBar = nullptr;
    ConfirmHook m_confirmHook;
    PaletteDock *m_palette = nullptr;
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
