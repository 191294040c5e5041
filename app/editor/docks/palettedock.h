// The colour dock: the current colour, the colours the model uses and the recent ones.
#pragma once

#include "document/document.h"
#include "document/editorstate.h"

#include <QDockWidget>
#include <QTimer>

#include <optional>

class QAction;

class QListWidget;
class QToolButton;

namespace voxsmith {

/// @brief Picks the colour the pencil, paint, box and fill use: from the model's palette
/// (most used first, similar colours merged), from the recent colours, or from a colour dialog.
class PaletteDock : public QDockWidget
{
    Q_OBJECT
public:
    static constexpr int MaxModelColours = 64;
    PaletteDock(Document *document, EditorState *state, QWidget *parent = nullptr);
    QListWidget *modelColours() const { return m_model; }
    QListWidget *recentColours() const { return m_recent; }
    QToolButton *currentButton() const { return m_current; }
    /// @brief Reads the model's colours again now (it also happens shortly after edits).
    void refreshModelColours();
    /// @brief The model colour swatch's commands (its context menu; a double click edits):
    /// replace the voxels of the chosen swatch's colour with the current colour, or with a
    /// colour picked in a dialog. One undo step each.
    QAction *replaceWithCurrentAction() const { return m_replaceWithCurrent; }
    QAction *editColourAction() const { return m_editColour; }
    /// @brief How far a voxel's colour may be from a swatch's to be replaced with it: the
    /// swatches merge shades about this close (edit::palette()).
    static constexpr int SwatchTolerance = 8;

private:
    void refreshState();
    void chooseColour();
    /// @brief The colour of the model swatch the commands act on (the current item).
    std::optional<Rgba8> chosenSwatch() const;
    Document *m_document;
    EditorState *m_state;
    QToolButton *m_current;
    QListWidget *m_model, *m_recent;
    QTimer m_refresh;
    QAction *m_replaceWithCurrent = nullptr, *m_editColour = nullptr;
};

} // namespace voxsmith
