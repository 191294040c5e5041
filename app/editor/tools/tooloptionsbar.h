// The tool options bar: each tool puts its options there (EditTool::options()), and only the
// current tool's show. Groups that several tools share (the brush) are built once.
#pragma once

#include "document/editorstate.h"

#include <QHash>
#include <QList>
#include <QToolBar>

#include <functional>

class QComboBox;
class QSpinBox;

namespace voxsmith {

class ToolOptionsBar : public QToolBar
{
    Q_OBJECT
public:
    ToolOptionsBar(EditorState *state, QWidget *parent = nullptr);

    EditorState *state() const { return m_state; }
    /// @brief The actions of group @p key, built by @p build the first time it is asked for.
    QList<QAction *> shared(const QString &key, const std::function<QList<QAction *>()> &build);
    /// @brief Shows the actions of @p visible and hides the others it holds.
    void showOnly(const QList<QAction *> &visible);

    /// @name Builders: each adds its widget, keeps it in step with the state (@p sync reads it
    /// back on every change) and returns its action.
    /// @{
    QAction *label(const QString &text);
    /// @brief A spin box whose @p suffix reads @p suffixOne at 1 when given (" voxel", " voxels").
    QAction *spinBox(const QString &objectName, int lo, int hi, const QString &suffix, const QString &tip,
                     const std::function<int()> &get, const std::function<void(int)> &set, const QString &special = QString(),
                     const QString &suffixOne = QString());
    /// @brief A combo box of (text, value) items.
    QAction *comboBox(const QString &objectName, const QList<std::pair<QString, int>> &items, const QString &tip,
                      const std::function<int()> &get, const std::function<void(int)> &set);
    QAction *checkBox(const QString &objectName, const QString &text, const QString &tip,
                      const std::function<bool()> &get, const std::function<void(bool)> &set);
    QAction *toggle(const QString &objectName, const QString &text, const QString &tip,
                    const std::function<bool()> &get, const std::function<void(bool)> &set);
    /// @brief The Add / Paint / Erase choice of the box and the fill (without Add: @p withAdd false).
    QAction *modeBox(const QString &objectName, bool withAdd, const std::function<EditorState::Mode()> &get,
                     const std::function<void(EditorState::Mode)> &set);
    /// @}

private:
    /// @brief Calls @p sync now and on every change of the state.
    void follow(const std::function<void()> &sync);

    EditorState *m_state;
    QHash<QString, QList<QAction *>> m_shared;
};

} // namespace voxsmith
