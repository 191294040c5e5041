// The editing tools' model, in the way of Tiled's AbstractTool: a tool is an object that is
// activated and deactivated, takes the mouse as ToolEvents from any view, keeps its own
// half-made work (a stroke, a box's first corner) and says what the views should draw for it.
#pragma once

#include "document/document.h"
#include "document/editorstate.h"

#include <QIcon>
#include <QKeySequence>
#include <QObject>
#include <QPointF>

#include <glm/vec3.hpp>

#include <functional>
#include <memory>
#include <optional>
#include <unordered_set>
#include <vector>

class QAction;

namespace voxsmith {

class ToolOptionsBar;

/// @brief What a view tells a tool about the mouse: which view, the voxel under it, and in
/// the 3D view the face it hits and the ray under any point (a stroke samples its path).
struct ToolEvent
{
    enum class View { Slice, Volume };
    View view = View::Slice;
    /// @brief In a slice view, its axis (0 X, 1 Y, 2 Z) and slice; -1 in the 3D view.
    int axis = -1;
    int slice = 0;
    /// @brief In a slice view: the cell of the slice under the mouse, inside the grid or not.
    glm::ivec3 cell{0};
    /// @brief In the 3D view: the occupied voxel under the mouse and the face the ray enters
    /// by; where there is none, the grid's floor or a slice plane (edit::castRayOrFloor(): a
    /// hit marked `surface`, whose `voxel + normal` is the cell on it).
    std::optional<edit::FaceHit> hit;
    /// @brief Widget positions: where the mouse is and where the last event had it.
    QPointF pos, lastPos;
    /// @brief In the 3D view: the ray under a widget position, in grid index space.
    std::function<std::optional<edit::Ray>(QPointF)> rayAt;
    Qt::MouseButton button = Qt::NoButton;
    Qt::KeyboardModifiers modifiers;

    bool inSlice() const { return view == View::Slice; }
    /// @brief In the 3D view: the cursor, where the view shows the slice planes through it
    /// (they are surfaces to draw on, as the floor is); nothing where it does not.
    std::optional<glm::ivec3> planes;
    /// @brief Whether hit is a voxel (not the floor or a slice plane).
    bool hitsVoxel() const { return hit && !hit->surface; }
};

/// @brief What a tool asks the views to draw besides the voxels.
struct ToolPreview
{
    /// @brief A box being dragged in the slice view of axis @p boxAxis, between two cells of
    /// that slice (both included).
    std::optional<std::pair<glm::ivec3, glm::ivec3>> box;
    int boxAxis = -1;
    /// @brief A corner picked in 3D, waiting for the second.
    std::optional<glm::ivec3> corner;
    /// @brief The selection being dragged in the slice view of axis @p moveAxis, this far
    /// from where it lies: the view shows it where it would land.
    std::optional<glm::ivec3> moveOffset;
    int moveAxis = -1;
    bool operator==(const ToolPreview &) const = default;
};

/// @brief One editing tool. The views turn input into ToolEvents and call press(), move()
/// (with cellChanged() when the cell under the mouse changed) and release(); edits go through
/// the Document's operations, so each is one undo step.
class EditTool : public QObject
{
    Q_OBJECT
public:
    EditTool(Document *document, EditorState *state, QObject *parent = nullptr);

    /// @brief The tool becomes the current one, or stops being it (half-made work is dropped).
    virtual void activate() {}
    virtual void deactivate() { cancel(); }
    virtual void press(const ToolEvent &) {}
    virtual void move(const ToolEvent &) {}
    /// @brief In a slice view, the cell under the mouse changed (after move()).
    virtual void cellChanged(const ToolEvent &) {}
    virtual void release(const ToolEvent &) {}
    /// @brief A click of the left button with no drag (after release()).
    virtual void click(const ToolEvent &) {}
    /// @brief Drops half-made work: a box's first corner (Esc, a new grid).
    virtual void cancel() {}

    /// @brief Whether the left button applies the tool; false: it navigates the view (Select).
    virtual bool takesLeftButton() const { return true; }
    /// @brief Whether the tool reads Shift with the left button in 3D (which otherwise pans).
    virtual bool takesShift() const { return false; }
    /// @brief Whether the tool changes voxels (the 3D view then shows what it aims at).
    virtual bool editsVoxels() const { return true; }
    virtual Qt::CursorShape cursor() const { return Qt::CrossCursor; }
    /// @brief In the 3D view, the voxel the tool would act on under the mouse: the hit voxel,
    /// or the empty one on its face for tools that add.
    virtual std::optional<glm::ivec3> aim(const ToolEvent &e) const;
    /// @brief What the views draw for the tool now; previewChanged() says when it changes.
    virtual ToolPreview preview() const { return {}; }
    /// @brief The tool's options for the tool options bar (built there once; several tools
    /// may share a group, as the brush tools do).
    virtual QList<QAction *> options(ToolOptionsBar &) { return {}; }
    /// @brief Voxels the 3D view's picking passes through while the tool is busy (a pencil
    /// stroke's own voxels), or null.
    virtual const std::unordered_set<std::uint64_t> *passThrough() const { return nullptr; }
    /// @brief Whether a stroke or a drag is under way.
    bool isBusy() const { return m_busy; }

    Document *document() const { return m_document; }
    EditorState *state() const { return m_state; }

Q_SIGNALS:
    void previewChanged();

protected:
    void setBusy(bool on) { m_busy = on; }
    /// @brief The voxel hit in @p e, or with @p emptySide the empty one on the face hit.
    static std::optional<glm::ivec3> aimAt(const ToolEvent &e, bool emptySide);

private:
    Document *m_document;
    EditorState *m_state;
    bool m_busy = false;
};

/// @brief A tool as the menus and toolbars show it, and how to make one (Goxel's
/// TOOL_REGISTER): each tool's file defines one function that returns its ToolInfo, and
/// tools/registry.cpp lists those functions.
struct ToolInfo
{
    QString id;          ///< "pencil": the settings, object names
    const char *name;    ///< the menu text, with its mnemonic (translated in the "Tools" context)
    const char *tip;     ///< what it does, for the tooltip and the status line
    QKeySequence shortcut;
    std::function<std::unique_ptr<EditTool>(Document *, EditorState *)> make;

    /// @brief The translated name without its mnemonic, and the tooltip "Name (Key): tip".
    QString title() const;
    QString menuText() const;
    QString statusTip() const;
    QString toolTip() const;
    /// @brief The tool's icon, ours (resources/icons/tools/ID.svg): icon themes have no voxel tools.
    QIcon icon() const;
};

/// @brief Every tool, in the order of the Tools menu and the toolbar.
const std::vector<ToolInfo> &toolRegistry();

/// @brief One instance of each registered tool for a document, and which is current (it
/// follows EditorState::tool()). The views and the main window talk to tools through it.
class ToolBox : public QObject
{
    Q_OBJECT
public:
    ToolBox(Document *document, EditorState *state, QObject *parent = nullptr);
    ~ToolBox() override;

    EditTool *current() const { return m_current; }
    EditTool *tool(const QString &id) const;
    const std::vector<EditTool *> &tools() const { return m_order; }
    Document *document() const { return m_document; }
    EditorState *state() const { return m_state; }

    /// @name What the views call. move() also calls cellChanged() when a slice's cell changed.
    /// @{
    void press(const ToolEvent &e);
    void move(const ToolEvent &e);
    void release(const ToolEvent &e);
    void click(const ToolEvent &e);
    /// @brief Drops every tool's half-made work (Esc).
    void cancel();
    /// @}

Q_SIGNALS:
    /// @brief Another tool became current.
    void currentChanged(voxsmith::EditTool *tool);
    /// @brief The current tool's preview changed: the views draw it again.
    void previewChanged();
    /// @brief A press was refused (the document is locked): @p why, for the status bar.
    void refused(const QString &why);

private:
    void follow();

    Document *m_document;
    EditorState *m_state;
    std::vector<std::unique_ptr<EditTool>> m_tools;
    std::vector<EditTool *> m_order;
    EditTool *m_current = nullptr;
    std::optional<glm::ivec3> m_lastCell;
    bool m_refusing = false; // the press was refused: its moves and release too
};

} // namespace voxsmith
