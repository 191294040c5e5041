// The Layers dock: the document's layers, the top one first, to pick, show, hide, lock,
// rename (double click), reorder (drag) and add, delete, duplicate and merge.
#pragma once

#include "document/document.h"

#include <QDockWidget>

class QListWidget;
class QListWidgetItem;
class QToolButton;

namespace voxsmith {

class LayersDock : public QDockWidget
{
    Q_OBJECT
public:
    explicit LayersDock(Document *document, QWidget *parent = nullptr);
    /// @brief The list: row 0 is the top layer; an item is checked while its layer is shown.
    QListWidget *list() const { return m_list; }
    /// @brief The buttons, by what they do ("add", "delete", "duplicate", "up", "down",
    /// "mergeDown", "mergeVisible", "lock").
    QToolButton *button(const QString &what) const;

Q_SIGNALS:
    /// @brief Why a layer operation was refused, for the status bar.
    void message(const QString &text, int timeout);

private:
    void refresh();
    void itemChanged(QListWidgetItem *item);
    void rowsMoved(int from, int to);
    int layerOfRow(int row) const;
    int rowOfLayer(int layer) const;
    QToolButton *addButton(const QString &what, const QString &text, const QString &tip);
    void report(const Result<void> &r);
    Document *m_document;
    QListWidget *m_list;
    std::vector<QToolButton *> m_buttons;
    bool m_refreshing = false;
};

} // namespace voxsmith
