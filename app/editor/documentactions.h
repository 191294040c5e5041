// What the File menu and the Voxelize button do to the document: open, voxelize, new, save,
// export and crash recovery, with their questions, dialogs and background work.
#pragma once

#include "document/document.h"
#include "mesh/meshimporter.h"

#include <QMap>
#include <QObject>

#include <functional>
#include <optional>

class QWidget;

namespace voxsmith {

class Autosaver;
class BackgroundTask;
class EditorState;
class Interrupter;
class VolumeView;
class VoxelizeDock;
struct VdbFileInfo;

/// @brief The document's file flows, for one window. Each flow asks what it must (unsaved
/// changes, a file name, a grid of a .vdb, an export's options), runs its work in the
/// background (one piece at a time, with a progress dialog that can cancel it) and updates the
/// document when it is done. A cancelled flow says nothing and changes nothing; a failed one
/// shows why (showError()) and changes nothing either.
///
/// The window wires it: busyChanged() turns its file actions off and on, fileUsed() feeds
/// Recent Files, message() goes to the status bar.
class DocumentActions : public QObject
{
    Q_OBJECT
public:
    /// @brief Works on @p document for @p window (the dialogs' parent); the voxelize options
    /// come from @p dock, and the 3D view's data is prepared off the GUI thread for @p volume.
    DocumentActions(QWidget *window, Document *document, EditorState *state, VoxelizeDock *dock, VolumeView *volume);
    ~DocumentActions() override;

    /// @brief Opens a mesh (then voxelizes it with the current settings) or a voxel file.
    /// The same path serves File > Open, Recent Files, drag and drop and the command line.
    void openFile(const QString &path);
    /// @brief The built-in sample, voxelized at 128 (or the command line's resolution).
    void openSample();
    /// @brief Voxelizes the document's mesh with the settings dock's options (or @p options).
    /// Where the grid has unsaved changes, asks first.
    void voxelize(std::optional<VoxelizeOptions> options = std::nullopt);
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
    /// @brief File > New...: asks first about unsaved changes, then for the grid's size.
    void askNewDocument();
    /// @brief File > Open Mesh... and Open Voxels...: a file dialog, then openFile().
    void askOpenMesh();
    /// @brief File > Add Mesh as Layer: a mesh voxelized into a new layer at the document's
    /// voxel size, placed by its own coordinates (the grid grows to hold it), one undo step.
    void askAddMeshAsLayer();
    void addMeshAsLayer(const QString &path);
    /// @brief Voxelizes the current layer's mesh again, at the document's voxel size with the
    /// Voxelize panel's settings, into that layer (one undo step); says why not in a box
    /// (no mesh, the mesh gone, the layer locked).
    void voxelizeLayerAgain();
    void askOpenVoxels();
    /// @brief File > Export VDB...: a .vdb name, then exportTo() with the default options.
    void askExportVdb();
    /// @brief File > Export As Other Format...: a name and type, then that format's options.
    void exportAs();
    /// @brief Offers to restore what an instance that crashed or was killed left in its
    /// recovery file (the newest one). Returns true when a document was restored.
    bool offerRecovery();
    /// @brief Asks "Save the changes before @p doing?" where there are unsaved changes.
    /// Returns true to go on now (no changes, or Discard). Save saves first and then runs
    /// @p retry, which does the action again; Cancel does nothing. Both return false.
    bool maybeSave(const QString &doing, std::function<void()> retry);

    /// @brief Sets the settings dock's resolution (command line --resolution); the sample
    /// then uses it too.
    void overrideResolution(int n);
    Autosaver *autosaver() const { return m_autosaver; }
    /// @brief Whether meshes may read the files they name (materials, textures) from any
    /// folder, not only their own and below (a preference).
    bool meshFilesFromAnyFolder() const { return m_anyFolder; }
    void setMeshFilesFromAnyFolder(bool on) { m_anyFolder = on; }
    /// @brief Whether background work (loading, voxelizing, saving, exporting) is running.
    bool isBusy() const { return m_task != nullptr; }
    /// @brief The name of the work in flight (as the status bar shows it) and how far it is
    /// (0-100); empty and -1 when none runs.
    QString taskLabel() const;
    int taskPercent() const;
    /// @brief The work in flight has ended and its result waits for the event loop.
    bool taskEnded() const;
    /// @brief Cancels the work in flight, if any (the window is closing).
    void cancelWork();
    /// @brief "voxelized in 1.25 s (CPU)" after a voxelization; empty when the grid came
    /// from a file or File > New.
    QString lastVoxelizeSummary() const;

    /// @brief A file dialog that starts in lastFolder() (or at @p suggested in it) and
    /// remembers the folder of the file chosen; empty for Cancel.
    QString askFile(const QString &caption, const QString &filter, bool save, const QString &suggested = QString(),
                    QString *selectedFilter = nullptr);
    QString lastFolder() const { return m_lastFolder; }
    void setLastFolder(const QString &folder) { m_lastFolder = folder; }
    /// @brief Says @p text in a message box under @p title (window-modal, not blocking).
    void showError(const QString &title, const QString &text);
    /// @brief Says that @p file was @p done ("written", "opened") with @p warnings, each a
    /// sentence of the core's (capitalized here), in a box named @p objectName.
    void showWarnings(const QString &title, const QString &file, const QString &done, QStringList warnings, const QString &objectName);
    /// @brief The last error shown to the user.
    const QString &lastError() const { return m_lastError; }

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
    /// @brief Replaces file dialogs (tests): gets (caption, folder, filter, save) and returns
    /// the chosen path, or an empty string for Cancel. Everything else runs as usual.
    using FileDialogHook = std::function<QString(const QString &, const QString &, const QString &, bool)>;
    void setFileDialogHook(FileDialogHook hook) { m_fileDialogHook = std::move(hook); }

    /// @brief In the background: the grids of a document's layers past @p first (which lists
    /// them), into @p layers and @p more; @p error set where one cannot be read.
    static void readLayers(const QString &path, const VoxelGrid &first, std::vector<LayerFile> &layers, std::vector<VoxelGrid> &more, Error &error,
                           Interrupter &interrupter);

Q_SIGNALS:
    /// @brief Background work started (true) or ended (false).
    void busyChanged(bool busy);
    /// @brief Background work finished (successfully or not) and nothing follows it.
    void taskFinished();
    /// @brief How far the background work @p label is (every tenth of a second while it
    /// runs), and whether Cancel was asked for.
    void taskProgress(const QString &label, int percent, bool cancelling);
    /// @brief @p path was opened or saved (for Recent Files).
    void fileUsed(const QString &path);
    /// @brief A passing message for the status bar, for @p milliseconds.
    void message(const QString &text, int milliseconds);
    /// @brief A recovery copy was restored: its undo steps were not kept.
    void restoredFromRecovery();

private:
    /// @brief Loads the mesh @p abs and voxelizes it in the background on the document's grid,
    /// grown to hold it, then hands the voxels and the growth to @p place (an error: a box
    /// titled @p errorTitle).
    void voxelizeOnGrid(const QString &abs, const QString &doing, const QString &errorTitle,
                        std::function<Result<void>(VoxelGrid, const glm::ivec3 &, const glm::ivec3 &)> place);
    /// @brief Opens a .vdb: asks which grid where several could give the voxels, restores a
    /// document's state; @p recovered: a recovery file, opened as unsaved.
    void openVdb(const QString &path, bool recovered);
    /// @brief How meshes are read: with meshFilesFromAnyFolder().
    MeshImporter::Options meshOptions() const;
    /// @brief openVdb()'s second piece of work: grid @p shape of the file @p info describes.
    void readVdbGrid(const QString &path, bool recovered, const VdbFileInfo &info, const QString &shape, const QString &label);
    /// @brief Which grid of the .vdb @p path holds the voxels: the default one, or the one
    /// the user picks where another program's file has several; empty for Cancel.
    QString chooseShapeGrid(const QString &path, const VdbFileInfo &info);
    /// @brief Asks which way is up in @p path, a file that does not say (another program's .vdb).
    void askUpAxis(const QString &path);
    /// @brief A .vdb's state as a document (its origin, options and colours) into the
    /// document and the dock; for another program's file, only that it has no mesh.
    void takeDocumentState(VoxelGrid &grid, bool document);
    /// @brief A voxel file of another format than .vdb, through its VoxelFormat.
    void openVoxelFile(const QString &path);
    void openMesh(const QString &path);
    /// @brief newDocument() once the unsaved changes were dealt with.
    void makeEmptyDocument(int size);
    /// @brief Export As's second step: the chosen format's options, then the export.
    void askExportOptions(const QString &path);
    /// @brief Whether @p path is the file the document is saved in (or a link to it).
    bool isDocumentFile(const QString &path) const;
    /// @brief Asks @p question, @p detail under it, through the confirm hook or in a message
    /// box named @p boxName (a warning's look with @p warning): Save (the default) or Cancel,
    /// and Discard too with @p discard.
    Answer confirm(const QString &title, const QString &boxName, const QString &question, const QString &detail, bool discard, bool warning);
    void autosave();
    void runTask(const QString &label, std::function<void(Interrupter &)> work, std::function<void()> done);

    QWidget *m_window;
    Document *m_document;
    EditorState *m_state;
    VoxelizeDock *m_dock;
    VolumeView *m_volume;
    Autosaver *m_autosaver;
    bool m_autosaveNeeded = false;
    BackgroundTask *m_task = nullptr;
    bool m_anyFolder = false;     ///< meshFilesFromAnyFolder()
    bool m_cancelPressed = false; ///< for the finished work's done(): Cancel was pressed
    ConfirmHook m_confirmHook;
    RecoveryHook m_recoveryHook;
    GridChoiceHook m_gridChoiceHook;
    FileDialogHook m_fileDialogHook;
    QString m_lastError;
    QString m_lastFolder;
    double m_lastVoxelizeSeconds = -1.0;
    QString m_lastBackend;
    bool m_resolutionOverride = false;
};

} // namespace voxsmith
