// The main window: menus, the 3D and slice views, docks, status bar, background work.
#pragma once

#include "document/document.h"
#include "gl/glcapabilities.h"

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

class Autosaver;
class BackgroundTask;
class EditorState;
class InspectorDock;
class PaletteDock;
class SlicePanel;
class ToolBox;
class ToolOptionsBar;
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
    /// @brief Voxelizes the document's mesh with the settings dock's options (or @p options).
    /// Where the grid has unsaved changes, asks first.
    void voxelize(std::optional<VoxelizeOptions> options = std::nullopt);
    /// @brief Writes the grid to @p path in the format its extension names.
    /// @brief Exports the document's voxels to @p path in the format its extension names, with
    /// @p options (the format's write options; absent ones take their defaults).
    void exportTo(const QString &path, const QMap<QString, QString> &options = {});
    /// @brief File > Save: writes the document to its file, or asks for one (Save As) when it
    /// has none. Then @p then runs, if the save succeeded.
    void save(std::function<void()> then = {});
    /// @brief File > Save As: asks for a .vdb name (next to the source mesh at first).
    void saveAs(std::function<void()> then = {});
    /// @brief Writes the document to @p path (a Voxsmith .vdb document) in the background;
    /// it becomes the document's file and the document is saved. A failure says why and
    /// leaves both the file on disk and the unsaved state as they were.
    void saveTo(const QString &path, std::function<void()> then = {});
    /// @brief File > New: an empty grid of @p size voxels along each side (asks first where
    /// there are unsaved changes).
    void newDocument(int size);
    /// @brief Offers to restore what an instance that crashed or was killed left in its
    /// recovery file (the newest one). Returns true when a document was restored.
    bool offerRecovery();
    Autosaver *autosaver() const { return m_autosaver; }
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
    /// @brief The Tools menu's action of tool @p id (ToolInfo::id).
    QAction *toolAction(const QString &id) const;
    ToolBox *toolBox() const { return m_toolBox; }
    /// @brief Four views (3D and X, Y, Z slices), or one of them alone: -1 four, 0-2 a slice, 3 the 3D view.
    void setLayout(int single);
    int viewLayout() const { return m_single; }
    /// @brief The answers to "Save the changes before ...?".
    enum class Answer { Save, Discard, Cancel };
    /// @brief Replaces that question's dialog (tests): gets the question, returns the answer.
    using ConfirmHook = std::function<Answer(const QString &)>;
    void setConfirmHook(ConfirmHook hook) { m_confirmHook = std::move(hook); }
    /// @brief The answers to the offer of a recovery file.
    enum class Recovery { Restore, Discard, Later };
    /// @brief Replaces the recovery offer's dialog (tests).
    using RecoveryHook = std::function<Recovery(const QString &)>;
    void setRecoveryHook(RecoveryHook hook) { m_recoveryHook = std::move(hook); }
    /// @brief Replaces the question which grid of a .vdb to open (tests): gets the
    /// choices as shown and returns the index chosen, or -1 for Cancel.
    using GridChoiceHook = std::function<int(const QStringList &)>;
    void setGridChoiceHook(GridChoiceHook hook) { m_gridChoiceHook = std::move(hook); }
    InspectorDock *inspector() const { return m_inspector; }
    VoxelizeDock *voxelizeDock() const { return m_voxelizeDock; }
    QAction *exportVdbAction() const { return m_exportVdb; }
    QAction *exportAsAction() const { return m_exportAs; }
    QAction *openVoxelsAction() const { return m_openVoxels; }
    QAction *saveAction() const { return m_save; }
    QAction *saveAsAction() const { return m_saveAs; }
    /// @brief Every action with a key, and the views' own keys: (what, keys) pairs, as the
    /// Keyboard Shortcuts window lists them.
    QList<QPair<QString, QString>> shortcutList() const;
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
    /// @brief The menus and their actions, a function a menu.
    void createActions();
    void createFileMenu();
    void createEditMenu();
    void createToolsMenu();
    void createViewMenu();
    void createHelpMenu();
    void createDocks();
    void createToolBars();
    /// @brief Asks "Save the changes before @p doing?" where there are unsaved changes.
    /// Returns true to go on now (no changes, or Discard). Save saves first and then runs
    /// @p retry, which does the action again; Cancel does nothing. Both return false.
    bool maybeSave(const QString &doing, std::function<void()> retry);
    /// @brief Opens a .vdb: asks which grid where several could give the voxels, restores a
    /// document's state; @p recovered: a recovery file, opened as unsaved.
    void openVdb(const QString &path, bool recovered);
    void autosave();
    /// @brief newDocument() once the unsaved changes were dealt with.
    void makeEmptyDocument(int size);
    void editPreferences();
    void probeGpu();
    /// @brief The file actions (New, Open, Save, Export...), off while background work runs.
    void setFileActionsEnabled(bool on);
    void runTask(const QString &label, std::function<void(class Interrupter &)> work, std::function<void()> done);
    void showError(const QString &title, const QString &text);
    QString askFile(const QString &caption, const QString &filter, bool save, const QString &suggested = QString(),
                    QString *selectedFilter = nullptr);
    void addRecent(const QString &path);
    void rebuildRecentMenu();
    void updateStatus();
    void updateTitle();
    void about();
    void showUserGuide();
    void showShortcuts();
    void deleteSelectedVoxel();
    void exportAs();
    /// @brief Export As's second step: the chosen format's options, then the export.
    void askExportOptions(const QString &path);
    void readSettings();
    void writeSettings();

    Document *m_document;
    EditorState *m_state;
    ToolBox *m_toolBox;
    VolumeView *m_volume;
    SlicePanel *m_slices[3];
    QSplitter *m_rows[2] = {nullptr, nullptr};
    int m_single = -1;
    QActionGroup *m_toolActions = nullptr;
    QActionGroup *m_layouts = nullptr;
    QActionGroup *m_upAxes = nullptr;
    QAction *m_ortho = nullptr;
    std::vector<std::pair<QString, QAction *>> m_viewToggles; // settings key, View menu action
    ToolOptionsBar *m_optionsBar = nullptr;
    ConfirmHook m_confirmHook;
    RecoveryHook m_recoveryHook;
    GridChoiceHook m_gridChoiceHook;
    Autosaver *m_autosaver = nullptr;
    bool m_autosaveNeeded = false;
    PaletteDock *m_palette = nullptr;
    InspectorDock *m_inspector = nullptr;
    VoxelizeDock *m_voxelizeDock = nullptr;
    QAction *m_openMesh = nullptr, *m_openVoxels = nullptr, *m_exportVdb = nullptr, *m_exportAs = nullptr;
    QAction *m_new = nullptr, *m_save = nullptr, *m_saveAs = nullptr;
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
