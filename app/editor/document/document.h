// The document: one mesh, the voxel grid made from it in layers, the cursor, hover, selection
// and the undo stack. Every edit is an operation of the document that pushes its own undo
// command.
#pragma once

#include "document/editops.h"
#include "document/editorstate.h"
#include "mesh/trianglemesh.h"
#include "error.h"
#include "grid/voxelgrid.h"
#include "grid/voxelmask.h"
#include "formats/vdbformat.h"
#include "interrupter.h"
#include "voxelize/voxelizeoptions.h"

#include <QObject>
#include <QStringList>
#include <QUndoStack>

#include <functional>

#include <memory>
#include <optional>

namespace voxsmith {

/// @brief One voxel before and after an edit (nullopt: off).
struct VoxelChange
{
    glm::ivec3 voxel;
    std::optional<VoxelAttributes> before, after;
};

/// @brief One layer of a document: a sparse grid on the document's one voxel grid (the same
/// spec as every other layer), with a name, shown or hidden, locked or not. The grid is
/// shared with the undo steps that keep this state of the layers; edits change it in place.
struct Layer
{
    int id = 0; ///< stays with the layer through reorders: how undo steps find it
    QString name;
    bool visible = true;
    bool locked = false;
    std::shared_ptr<VoxelGrid> grid;
    /// The mesh file the layer was voxelized from (Add Mesh as Layer), absolute; empty for the
    /// document's first layer, whose mesh is the document's (Document::layerMeshPath()).
    QString meshPath{};
};

/// @brief What File > Save and the recovery copies write: a copy of every layer's grid,
/// bottom first, the first's metadata carrying the document's state (and, with several
/// layers, `voxsmith_layers`: each layer's name, grid set, shown and locked).
struct DocumentSnapshot
{
    std::vector<std::shared_ptr<VoxelGrid>> grids;
    std::vector<std::string> prefixes; ///< each grid set's name prefix: "" for the first
    QMap<QString, QString> &metadata() { return grids.front()->metadata(); }
    /// @brief Writes the document's .vdb (all or nothing).
    Result<void> write(const QString &path, Interrupter &interrupter) const;
};

/// @brief A layer as a document's file keeps it (VdbFormat::layerList() reads `voxsmith_layers`).
using LayerFile = VdbFormat::LayerEntry;
/// @brief The index of the layer that was current in a document's file of @p metadata.
int currentLayerOf(const QMap<QString, QString> &metadata);

/// @brief A colour as "#aabbggrr" (packRgba8()): how documents keep their colours, and how
/// settings before the options' text form kept the interior colour. parsePackedColourName()
/// reads it back (nothing for any other text).
QString packedColourName(Rgba8 c);
std::optional<Rgba8> parsePackedColourName(const QString &s);

/// @brief What the user works on. Views read it and listen to changed(). Edits go through
/// the operations below (addVoxels(), eraseBox(), floodFill(), ...), each of which pushes one
/// QUndoCommand on undoStack(); views and tools never build commands. Between beginStroke()
/// and endStroke() the operations merge into one undo step.
class Document : public QObject
{
    Q_OBJECT
public:
    enum class Change {
        Mesh,      ///< a new mesh (the grid is cleared)
        Grid,      ///< a whole new grid (voxelized or loaded)
        Voxels,    ///< some voxels changed, within the region given
        Selection, ///< the inspected voxel or the selection changed
        Cursor,    ///< the cursor (where the three slices cross) moved; lo is the new cursor
        Hover,     ///< the voxel under the mouse changed
    };
    Q_ENUM(Change)
    using Mode = EditorState::Mode;

    explicit Document(QObject *parent = nullptr);

    const TriangleMesh *mesh() const { return m_mesh.get(); }
    /// @brief What the views show: the visible layers composited, the upper one winning where
    /// two hold the same voxel. With one layer shown (the others hidden or empty) it is that
    /// layer's own grid, so a document of one layer costs one grid.
    const VoxelGrid &grid() const { return *m_shown; }
    /// @brief What the views draw: grid(), or, while dimOtherLayers() is on and voxels of
    /// other layers are shown, a copy of it in which those voxels are dimmed, their colour
    /// faded 70% toward grey 150 (the current layer's stand out). Everything else (exports, the inspector, the eyedropper) reads grid().
    const VoxelGrid &viewGrid() const { return m_dimmed ? *m_dimmed : *m_shown; }
    bool dimOtherLayers() const { return m_dimOthers; }
    /// @brief The View menu's Dim Other Layers: the views redraw.
    void setDimOtherLayers(bool on);
    bool hasGrid() const { return m_shown->spec().isValid(); }
    /// @brief Where the document came from (a mesh or a .vdb), for titles and metadata.
    const QString &sourcePath() const { return m_source; }
    /// @brief The .vdb the document is saved in (File > Save writes there), or empty: a new
    /// document, one made from a mesh, or a .vdb another program wrote (saving asks for a name).
    const QString &filePath() const { return m_filePath; }
    void setFilePath(const QString &path);
    /// @brief The name the title and questions use: the file's, else the source's, else "Untitled".
    QString displayName() const;
    /// @brief Marks the current state as saved (undoing back to it clears the mark).
    void markSaved() { m_undo.setClean(); }
    /// @brief Marks the document as unsaved with no undo step to blame (restored from a
    /// recovery file): no state of the undo stack is the saved one.
    void markUnsaved() { m_undo.resetClean(); }
    QUndoStack *undoStack() { return &m_undo; }
    /// @brief Whether there are changes that are in no file: edits since the grid was made,
    /// opened or saved, or a document restored after a crash.
    bool hasEdits() const { return !m_undo.isClean(); }
    /// @brief How many undo steps lie between now and that state.
    int editCount() const;

    /// @brief Replaces the mesh (and drops the grid). Not undoable: it is a new document.
    /// @p meshPath: the mesh's file, absolute (empty for the sample); @p loadNotes: what the
    /// importer warned of, shown with the voxelizer's notes.
    void setMesh(std::shared_ptr<const TriangleMesh> mesh, const QString &source, const QString &meshPath = QString(),
                 const QStringList &loadNotes = QStringList());
    /// @brief Replaces the grid with voxels from elsewhere (a file, a new empty grid). With a
    /// @p source the mesh goes too. Not undoable.
    void setGrid(VoxelGrid grid, const QString &source = QString());
    /// @brief Replaces the layers with those of a document's file: @p grids (one spec) in the
    /// order of @p layers, the one named @p current current; not undoable.
    void setLayers(std::vector<VoxelGrid> grids, const std::vector<LayerFile> &layers, int current, const QString &source);
    /// @brief Replaces the grid with a fresh voxelization of the mesh with @p options. Not undoable.
    void setVoxelization(VoxelGrid grid, const VoxelizeOptions &options);

    /// @name Where the document came from.
    /// @{
    /// @brief The mesh file the document was made from, absolute: the one opened, or a saved
    /// document's `source_path`; empty for the sample, a new document or another program's voxels.
    const QString &meshPath() const { return m_meshPath; }
    /// @brief What the mesh importer warned of when the mesh was loaded.
    const QStringList &loadNotes() const { return m_loadNotes; }
    /// @brief Sets both, where the grid comes without a mesh (a .vdb, a document's file).
    void setOrigin(const QString &meshPath, const QStringList &loadNotes = QStringList());
    /// @brief The options the grid was voxelized with (a saved document's, from its file).
    const VoxelizeOptions &voxelizeOptions() const { return m_options; }
    /// @brief Whether the grid is still exactly the voxelization of the mesh: made by
    /// setVoxelization() and not edited since (a level set can then be measured from the mesh).
    bool isUntouchedVoxelization() const { return m_fromMesh && m_undo.index() == 0; }
    /// @}

    /// @name Saving and restoring the document's state with its voxels.
    /// @{
    /// @brief A copy of the layers whose first grid's metadata carries the document's state
    /// (`voxsmith_document`, its name, `source_path`, the up axis, the layers) and @p state's
    /// current and recent colours: what File > Save and the recovery copies write.
    DocumentSnapshot snapshot(const EditorState &state) const;
    /// @brief Takes a saved document's state out of @p grid's metadata (every `voxsmith_` key),
    /// before setGrid(): the colours go to @p state, the mesh path and the voxelize options
    /// (over @p base, with the grid's colour and normals) stay with the document.
    void restoreState(VoxelGrid &grid, EditorState &state, const VoxelizeOptions &base);
    /// @}
    std::shared_ptr<const TriangleMesh> sharedMesh() const { return m_mesh; }
    /// @brief The axis that is up (1 Y, 2 Z): the 3D view stands the model on it. Kept per
    /// document (saved with it); a new mesh gets its file format's convention.
    int upAxis() const { return m_upAxis; }
    void setUpAxis(int axis);
    /// @brief Gives an opened document its source mesh again (Voxelize Again, the wireframe)
    /// without touching the grid or the undo stack.
    void attachMesh(std::shared_ptr<const TriangleMesh> mesh);

    const std::optional<glm::ivec3> &selection() const { return m_selection; }
    void select(const std::optional<glm::ivec3> &voxel);
    /// @brief The point the three slice views go through (clamped to the grid).
    const glm::ivec3 &cursor() const { return m_cursor; }
    void setCursor(const glm::ivec3 &voxel);
    /// @brief The voxel under the mouse in any view, inside the grid or nothing.
    const std::optional<glm::ivec3> &hovered() const { return m_hovered; }
    void setHovered(const std::optional<glm::ivec3> &voxel);

    /// @name Edits. Voxels outside the grid are ignored; an edit that changes nothing pushes
    /// nothing. Each returns the number of voxels it changed.
    /// @{
    /// @brief Turns empty voxels on in @p colour ("Pencil"); occupied ones are left as they are.
    std::size_t addVoxels(const std::vector<glm::ivec3> &voxels, Rgba8 colour);
    /// @brief Turns voxels off ("Erase").
    std::size_t eraseVoxels(const std::vector<glm::ivec3> &voxels);
    /// @brief Recolours occupied voxels, keeping their normals ("Paint").
    std::size_t paintVoxels(const std::vector<glm::ivec3> &voxels, Rgba8 colour);
    /// @brief Adds, erases or paints the box between two corners (both included).
    std::size_t editBox(Mode mode, const glm::ivec3 &a, const glm::ivec3 &b, Rgba8 colour);
    std::size_t eraseBox(const glm::ivec3 &a, const glm::ivec3 &b) { return editBox(Mode::Erase, a, b, {}); }
    /// @brief Paints or erases the region edit::floodFill() finds from @p seed.
    std::size_t floodFill(const glm::ivec3 &seed, const edit::FloodOptions &options, Mode mode, Rgba8 colour);
    /// @brief Turns empty voxels on in @p colour, as one step named @p name (the Shape tool's
    /// "Line", "Ellipsoid", "Cylinder").
    std::size_t addShape(const std::vector<glm::ivec3> &voxels, Rgba8 colour, const QString &name);
    /// @brief Turns one voxel off ("Delete Voxel").
    std::size_t deleteVoxel(const glm::ivec3 &voxel);
    /// @brief Gives each listed voxel the state listed (its attributes, or off), as a step
    /// named @p name: how a tool that keeps what it covered puts it back (Extrude).
    std::size_t putVoxels(const std::vector<std::pair<glm::ivec3, std::optional<VoxelAttributes>>> &voxels, const QString &name);
    /// @brief Recolours every voxel whose colour is within @p tolerance per channel of
    /// @p from with @p to ("Replace Colour"): what editing a swatch of the model's colours does.
    std::size_t replaceColour(Rgba8 from, int tolerance, Rgba8 to);
    /// @}

    /// @name The selection: a set of cells (selectedCells()) that the operations below act
    /// on, shown in every view. Changing it is an undo step ("Select"), as in Tiled.
    /// @{
    const VoxelMask &selectedCells() const { return m_cells; }
    /// @brief How a new set of cells changes the selection: replaces it (a plain click),
    /// adds to it (Shift) or takes from it (Ctrl).
    enum class SelectOp { Replace, Add, Subtract };
    /// @brief Changes the selection by @p cells (clipped to the grid) as @p op says, as one
    /// undo step named @p name; false when nothing changed.
    bool changeSelection(VoxelMask cells, SelectOp op, const QString &name);
    /// @brief Edit > Select All (every occupied voxel), Select None, Invert Selection (every
    /// cell of the grid that is not selected).
    bool selectAll();
    bool selectNone();
    bool invertSelection();
    /// @brief The occupied voxels in the box from @p a to @p b; those connected to @p seed
    /// (edit::floodFill()); those whose colour is within @p tolerance per channel of @p colour
    /// (-1: any colour).
    VoxelMask occupiedInBox(const glm::ivec3 &a, const glm::ivec3 &b) const;
    VoxelMask connectedTo(const glm::ivec3 &seed, const edit::FloodOptions &options) const;
    VoxelMask withColour(Rgba8 colour, int tolerance) const;

    /// @brief What the selection can do, each one undo step; each returns the voxels it
    /// changed. Delete erases the selected voxels; Fill makes every selected cell a voxel of
    /// @p colour (refused, with the reason, past 2^26 cells); Paint recolours the selected voxels; Hollow erases the selected voxels whose
    /// six neighbours are all occupied, leaving a shell one voxel thick.
    std::size_t deleteSelection(const QString &name = QString());
    Result<std::size_t> fillSelection(Rgba8 colour);
    std::size_t paintSelection(Rgba8 colour);
    std::size_t hollowSelection();
    /// @brief Moves the selected voxels (and the selection) by @p offset, over what is there;
    /// refused, changing nothing, where a selected cell would leave the grid.
    Result<void> moveSelection(const glm::ivec3 &offset);
    /// @brief Turns by @p quarterTurns of 90 degrees about @p axis (right-handed), or mirrors
    /// along @p axis: the selected voxels within their box (refused where they would leave
    /// the grid), or, with nothing selected, the whole model with its grid (whose sides swap).
    Result<void> turn(int axis, int quarterTurns);
    Result<void> flip(int axis);
    /// @brief Grows (or, with negative numbers, shrinks) the grid by @p low cells before
    /// index 0 and @p high after the last, along each axis ("Resize Canvas"): the voxels keep
    /// their places in the model (their indices shift by @p low), those outside the new grid
    /// go; one undo step. Refused when a side would be under 1 or over GridSpec::MaxResolution.
    Result<void> resizeCanvas(const glm::ivec3 &low, const glm::ivec3 &high, const QString &name = QString());
    /// @brief Shrinks the grid to the selection's box ("Crop"); refused with nothing selected.
    Result<void> cropToSelection();
    /// @brief The selected voxels as bytes for the clipboard (MIME type ClipboardMime):
    /// their indices and attributes. Empty when nothing is selected.
    QByteArray copySelection() const;
    static constexpr const char *ClipboardMime = "application/x-voxsmith-voxels";
    /// @brief Puts copied voxels back at their indices moved by @p offset (and inside the
    /// grid where they would leave it), over what is there, and selects them: one undo step
    /// ("Paste"), which floats (isFloating()). Refused for bytes that are not copied voxels,
    /// or a copy bigger than the grid.
    Result<std::size_t> paste(const QByteArray &bytes, const glm::ivec3 &offset = glm::ivec3(0));
    /// @brief Whether the last step is a paste that still floats: moveSelection() then moves
    /// the pasted voxels as part of that one step, and what they covered comes back where
    /// they leave; dropFloating() takes the paste away. Any other step, an undo or a redo
    /// places them.
    bool isFloating() const { return m_floating.has_value(); }
    /// @brief Takes a floating paste away (its step is undone); false when none floats.
    bool dropFloating();
    /// @}

    /// @name Layers: index 0 is the bottom one. Edits, tools and the selection act on the
    /// current layer. Each operation below is one undo step; choosing the current layer is not.
    /// @{
    int layerCount() const { return int(m_layers.size()); }
    const Layer &layer(int index) const { return m_layers[std::size_t(index)]; }
    int currentLayer() const { return m_current; }
    void setCurrentLayer(int index);
    /// @brief Adds an empty layer above the current one and makes it current (@p name: or
    /// "Layer N"); nothing without a grid.
    void addLayer(const QString &name = QString());
    /// @brief Refused (false) for the only layer.
    bool deleteLayer(int index);
    void duplicateLayer(int index);
    void renameLayer(int index, const QString &name);
    /// @brief Moves the layer at @p from to @p to (the others close up).
    void moveLayer(int from, int to);
    void setLayerVisible(int index, bool visible);
    void setLayerLocked(int index, bool locked);
    /// @brief Puts the layer's voxels over the one below it (they win where both hold one) and
    /// removes it; refused for the bottom layer.
    Result<void> mergeDown(int index);
    /// @brief Merges every visible layer into the lowest of them.
    Result<void> mergeVisible();
    /// @brief Adds @p grid as a new layer named @p name above the current one, after growing
    /// the grid by @p low and @p high cells (resizeCanvas()) so that it fits: one undo step
    /// ("Add Mesh as Layer"). @p grid must lie on the grown spec.
    Result<void> addGridAsLayer(VoxelGrid grid, const QString &name, const glm::ivec3 &low, const glm::ivec3 &high,
                                const QString &meshPath = QString());
    /// @brief The mesh file layer @p index was voxelized from: its own (Add Mesh as Layer, a
    /// saved document's), or for the layer the document began with, the document's mesh;
    /// empty when it has none (drawn, opened from voxels).
    QString layerMeshPath(int index) const;
    /// @brief Replaces layer @p index's voxels with @p grid, a fresh voxelization of its mesh,
    /// after growing the grid by @p low and @p high (as addGridAsLayer()): one undo step
    /// ("Voxelize Layer Again"). Refused for a locked layer.
    Result<void> revoxelizeLayer(int index, VoxelGrid grid, const glm::ivec3 &low, const glm::ivec3 &high);
    /// @brief Why revoxelizeLayer() would refuse layer @p index whatever the grid: no mesh,
    /// locked, or work under way.
    Result<void> canRevoxelizeLayer(int index) const;
    /// @brief How many cells @p spec must grow by before index 0 (@p low) and after its end
    /// (@p high) to hold the box from @p min to @p max (mesh units), and the grid it then is.
    static GridSpec grownToHold(const GridSpec &spec, const glm::dvec3 &min, const glm::dvec3 &max, glm::ivec3 &low, glm::ivec3 &high);
    /// @brief The topmost visible layer that holds @p voxel (what the views show there).
    std::optional<int> layerAt(const glm::ivec3 &voxel) const;
    /// @brief The current layer's voxels (what the selection's operations read).
    const VoxelGrid &currentGrid() const { return *m_layers[std::size_t(m_current)].grid; }
    /// @}

    /// @brief From here to endStroke() edits merge into one undo step (mouse press to release).
    void beginStroke();
    void endStroke();
    bool inStroke() const { return m_stroke != 0; }

    /// @brief While work in the background will replace the voxels (voxelizing, opening), the
    /// tools and the keys that edit refuse with @p why (said to the user); empty: editable.
    /// The voxels can still be looked at and inspected.
    void setLocked(const QString &why) { m_locked = why; }
    /// @brief Why edits are refused now: that work, or a current layer that is locked or
    /// hidden; empty: editable.
    QString lockReason() const;
    bool isLocked() const { return !lockReason().isEmpty(); }

Q_SIGNALS:
    /// @brief The file the document is saved in changed (setFilePath()).
    void filePathChanged();
    /// @brief The up axis changed (setUpAxis()).
    void upAxisChanged(int axis);
    /// @brief The one change signal. @p lo and @p hi bound the voxels touched (Voxels), or
    /// give the voxel concerned (Selection, Cursor, Hover).
    void changed(voxsmith::Document::Change what, glm::ivec3 lo, glm::ivec3 hi);
    /// @brief A stroke began (true) or ended (false): views that are slow to draw may wait for its end.
    void strokeChanged(bool active);
    /// @brief The layers, their names or flags, or the current one changed.
    void layersChanged();

private:
    friend class SetVoxelsCommand;
    friend class SetSelectionCommand;
    friend class SwapGridCommand;
    friend class SwapBlocksCommand;
    friend class LayersCommand;
    /// @brief For SetSelectionCommand only: makes @p cells the selection.
    void applySelection(const VoxelMask &cells);
    /// @brief For SwapGridCommand only: swaps each layer's grid (by id) with the one given
    /// (the selection goes).
    void swapGrids(std::vector<std::pair<int, VoxelGrid>> &others);
    /// @brief For SwapBlocksCommand only: swaps each of @p blocks with the layer's block at
    /// its origin, and says which region changed.
    void swapBlocks(int layer, std::vector<std::pair<glm::ivec3, std::unique_ptr<VoxelBlock>>> &blocks);
    /// @brief For LayersCommand only: makes @p layers the layers, @p current the current one,
    /// and says that the views change within @p region (nothing: no voxel shown changes).
    void applyLayers(const std::vector<Layer> &layers, int current, const std::optional<std::pair<glm::ivec3, glm::ivec3>> &region);
    /// @brief Pushes a step from the layers now to @p after (@p current after it).
    void pushLayers(std::vector<Layer> after, int current, const QString &name);
    /// @brief Pushes one step that gives every layer @p f of its grid (the whole model turned,
    /// flipped or resized).
    void pushWholeModel(const std::function<VoxelGrid(const VoxelGrid &)> &f, const QString &name);
    /// @brief After the voxels of layer @p layer changed within @p lo .. @p hi: the composite
    /// follows, and the views hear of it.
    void layerChanged(const Layer &layer, const glm::ivec3 &lo, const glm::ivec3 &hi);
    /// @brief Makes what the views show follow the layers: a layer's own grid where one is
    /// shown alone, else the composite, made again within @p lo .. @p hi (or whole).
    void refreshShown(const std::optional<std::pair<glm::ivec3, glm::ivec3>> &region);
    void composeBlocks(const glm::ivec3 &lo, const glm::ivec3 &hi);
    /// @brief Makes viewGrid() follow grid() within @p lo .. @p hi (or whole, or drops the
    /// dimmed copy where nothing is to be dimmed).
    void refreshDimmed(const std::optional<std::pair<glm::ivec3, glm::ivec3>> &region);
    Layer &layerById(int id);
    /// @brief Why an edit of the current layer (or, @p wholeModel, of every layer) is refused.
    Result<void> editable(bool wholeModel) const;
    int currentLayerId() const { return m_layers[std::size_t(m_current)].id; }
    VoxelGrid &work() { return *m_layers[std::size_t(m_current)].grid; }
    const VoxelGrid &work() const { return *m_layers[std::size_t(m_current)].grid; }
    QString freeLayerName() const;
    /// @brief Why @p grid, grown by @p low and @p high, cannot join the layers: no grid, too
    /// big, not on the grown spec, or (growing) editable() refuses for the whole model.
    Result<void> fitsGrown(const VoxelGrid &grid, const glm::ivec3 &low, const glm::ivec3 &high) const;
    /// @brief Pushes a step that puts @p blocks in the grid and sets the selection to @p after.
    void pushBlocksAndSelection(std::vector<std::pair<glm::ivec3, std::unique_ptr<VoxelBlock>>> blocks, VoxelMask after,
                                const QString &name, bool turnsColourOn = false);
    /// @brief The selected voxels' new places under @p map, one step named @p name; refused
    /// where one would leave the grid.
    template<typename Map>
    Result<void> remapSelection(const Map &map, const QString &name);
    /// setGrid() and setVoxelization(): @p fromMesh says which.
    void replaceGrid(VoxelGrid grid, const QString &source, bool fromMesh);
    /// @brief One layer again, of @p grid; the undo steps go.
    void resetLayers(VoxelGrid grid);
    /// @brief What a new grid or new layers leave: the source, no selection, the cursor in the
    /// middle; then the views hear of it.
    void tookNewGrid(const QString &source, bool fromMesh);
    /// @p unique: the list has no duplicates (a box, a fill), so none are looked for.
    std::size_t edit(Mode mode, const std::vector<glm::ivec3> &voxels, Rgba8 colour, const QString &name, bool unique = false);
    /// @brief For SetVoxelsCommand only: applies the after (or before) states without an
    /// undo entry, and says which region changed.
    void applyVoxels(int layer, const std::vector<VoxelChange> &changes, bool after);
    void setHasColour(int layer, bool on);

    std::shared_ptr<const TriangleMesh> m_mesh;
    std::vector<Layer> m_layers;
    int m_current = 0, m_nextLayerId = 1;
    std::shared_ptr<VoxelGrid> m_shown; // a layer's grid, or the composite (m_composed)
    bool m_composed = false;
    bool m_dimOthers = false;
    std::unique_ptr<VoxelGrid> m_dimmed; // viewGrid() while other layers' voxels are dimmed
    QString m_source;
    QString m_filePath;
    QString m_meshPath;
    QStringList m_loadNotes;
    VoxelizeOptions m_options;
    bool m_fromMesh = false;
    int m_upAxis = 1;
    std::optional<glm::ivec3> m_selection, m_hovered;
    VoxelMask m_cells;
    glm::ivec3 m_cursor{0};
    QUndoStack m_undo;
    /// The copy a floating paste came from, and where it lies now (see isFloating()).
    struct Floating
    {
        QByteArray bytes;
        glm::ivec3 offset{0};
    };
    std::optional<Floating> m_floating;
    bool m_floatingStep = false; // the stack is changed for the floating paste: it still floats
    std::uint64_t m_stroke = 0, m_strokeSerial = 0;
    QString m_locked;
};

} // namespace voxsmith
