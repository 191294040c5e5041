// The Edit menu's selection commands (select all, none, invert; cut, copy, paste; delete,
// fill, paint, hollow) and the Model menu (turn, flip), with the clipboard.
#pragma once

#include <QObject>

class QMenu;
class QWidget;

namespace voxsmith {

class Document;
class DocumentActions;
class EditorState;
class ToolBox;

/// @brief What the user does with the selection from the menus and their keys. Each command
/// is a Document operation (one undo step); a refusal (a move out of the grid, a paste that
/// does not fit) is said in a message box through DocumentActions::showError().
class SelectionActions : public QObject
{
    Q_OBJECT
public:
    SelectionActions(QWidget *window, Document *document, EditorState *state, ToolBox *tools, DocumentActions *files);

    /// @brief Adds the selection's commands to the Edit menu @p edit (after Undo and Redo).
    void addToEditMenu(QMenu *edit);
    /// @brief Fills the Model menu: crop and resize the grid; turns and flips of the
    /// selection, or of the whole model.
    void fillModelMenu(QMenu *model);

    void cut();
    void copy();
    void paste();
    /// @brief Delete: the selected voxels, else the inspected one.
    void deleteSelected();
    /// @brief Esc: drops a half-made box first, then the selection, then the inspected voxel.
    void escape();

private:
    /// @brief Whether the current layer refuses edits (locked, hidden), said in the status bar.
    bool refusedByLayer();
    /// @brief Model > Resize Canvas: how many voxels to add or take on each side.
    void askResizeCanvas();
    void turn(int axis, int quarterTurns);
    void flip(int axis);

    QWidget *m_window;
    Document *m_document;
    EditorState *m_state;
    ToolBox *m_tools;
    DocumentActions *m_files;
};

} // namespace voxsmith
