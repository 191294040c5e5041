// The colour dock: the current colour, the colours the model uses and the recent ones.
#pragma once

#include "document/document.h"
#include "document/editorstate.h"

#include <QDockWidget>
#include <QTimer>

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

private:
    void refreshState();
    void chooseColour();
    Document *m_document;
    EditorState *m_state;
    QToolButton *m_current;
    QListWidget *m_model, *m_recent;
    QTimer m_refresh;
};

} // namespace voxsmith
