// The main window: menus, the 3D and slice views, docks, status bar, background work.
#pragma once

#include "document/document.h"
#include "gl/glcapabilities.h"

#include <QMainWindow>
#include <QPointer>

#include <functional>
#include <optional>
#include <vector>

class QAction;
class QLabel;
class QMenu;
class QActionGroup;
class QMessageBox;
class QSplitter;
class QToolBar;

namespace voxsmith {

class DocumentActions;
class SelectionActions;
class EditorState;
class InspectorDock;
class LayersDock;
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

    /// @brief Open, voxelize, new, save, export and recovery, with their dialogs and work.
    DocumentActions *files() const { return m_files; }
    /// @brief Whether background work (loading, voxelizing, exporting) is running.
    bool isBusy() const;
    /// @brief The last error shown to the user (also shown in a message box).
    const QString &lastError() const;

    Document *document() const { return m_document; }
    VolumeView *volumeView() const { return m_volume; }
    /// @brief The slice view across @p axis (0 X, 1 Y, 2 Z).
    SlicePanel *slicePanel(int axis = 2) const { return m_slices[axis]; }
    EditorState *editorState() const { return m_state; }
    PaletteDock *paletteDock() const { return m_palette; }
    LayersDock *layersDock() const { return m_layers; }
    /// @brief The Tools menu's action of tool @p id (ToolInfo::id).
    QAction *toolAction(const QString &id) const;
    ToolBox *toolBox() const { return m_toolBox; }
    /// @brief Four views (3D and X, Y, Z slices), or one of them alone: -1 four, 0-2 a slice, 3 the 3D view.
    void setLayout(int single);
    int viewLayout() const { return m_single; }
    InspectorDock *inspector() const { return m_inspector; }
    VoxelizeDock *voxelizeDock() const { return m_voxelizeDock; }
    QAction *exportVdbAction() const { return m_exportVdb; }
    QAction *exportAsAction() const { return m_exportAs; }
    QAction *openVoxelsAction() const { return m_openVoxels; }
    QAction *voxelizeLayerAgainAction() const { return m_voxelizeLayer; }
    QAction *saveAction() const { return m_save; }
    QAction *saveAsAction() const { return m_saveAs; }
    /// @brief Every action with a key, and the views' own keys: (what, keys) pairs, as the
    /// Keyboard Shortcuts window lists them.
    QList<QPair<QString, QString>> shortcutList() const;
    QAction *openMeshAction() const { return m_openMesh; }
    /// @brief The status bar's summary line.
    QString statusSummary() const;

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
    /// @brief The View menu's submenus.
    void createCameraMenu(QMenu *camera);
    void createUpAxisMenu(QMenu *up);
    void createLayoutMenu(QMenu *layout);
    void createHelpMenu();
    void createDocks();
    void createToolBars();
    void editPreferences();
    void probeGpu();
    /// @brief The file actions (New, Open, Save, Export...), off while background work runs.
    void setFileActionsEnabled(bool on);
    /// @brief The Edit and Model menus' actions off while background work runs, then back.
    void setEditActionsEnabled(bool on);
    void createTaskProgress();
    void addRecent(const QString &path);
    void rebuildRecentMenu();
    void updateStatus();
    void updateTitle();
    void about();
    void showUserGuide();
    void showShortcuts();
    void readSettings();
    void writeSettings();

    Document *m_document;
    EditorState *m_state;
    DocumentActions *m_files = nullptr;
    SelectionActions *m_selectionActions = nullptr;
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
    PaletteDock *m_palette = nullptr;
    LayersDock *m_layers = nullptr;
    InspectorDock *m_inspector = nullptr;
    VoxelizeDock *m_voxelizeDock = nullptr;
    QAction *m_openMesh = nullptr, *m_openVoxels = nullptr, *m_exportVdb = nullptr, *m_exportAs = nullptr;
    QAction *m_new = nullptr, *m_save = nullptr, *m_saveAs = nullptr, *m_addMeshLayer = nullptr, *m_voxelizeLayer = nullptr;
    QMenu *m_recentMenu = nullptr;
    QLabel *m_statusLabel = nullptr, *m_rendererLabel = nullptr;
    QWidget *m_taskProgress = nullptr; // background work's name, progress and Cancel
    QMenu *m_editMenu = nullptr, *m_modelMenu = nullptr;
    std::vector<QPointer<QAction>> m_heldActions; // turned off while background work runs
    QPointer<QWidget> m_lastView; // the view that last had the keys
    std::optional<GLCapabilities> m_gpu;
    QString m_gpuProblem;
};

} // namespace voxsmith
