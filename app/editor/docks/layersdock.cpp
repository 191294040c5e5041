#include "docks/layersdock.h"

#include <QAbstractItemModel>
#include <QHBoxLayout>
#include <QListWidget>
#include <QToolButton>
#include <QVBoxLayout>

namespace voxsmith {

LayersDock::LayersDock(Document *document, QWidget *parent) : QDockWidget(tr("Layers"), parent), m_document(document)
{
    setObjectName(QStringLiteral("LayersDock"));
    auto *body = new QWidget(this);
    auto *layout = new QVBoxLayout(body);
    layout->setContentsMargins(4, 4, 4, 4);
    m_list = new QListWidget(body);
    m_list->setObjectName(QStringLiteral("LayerList"));
    m_list->setDragDropMode(QAbstractItemView::InternalMove);
    m_list->setDefaultDropAction(Qt::MoveAction);
    m_list->setEditTriggers(QAbstractItemView::DoubleClicked | QAbstractItemView::EditKeyPressed);
    m_list->setToolTip(tr("The layers, the top one first: the checkbox shows or hides a layer, a double click renames it, a drag moves it"));
    layout->addWidget(m_list);
    auto *row = new QHBoxLayout;
    row->setSpacing(2);
    layout->addLayout(row);
    auto *row2 = new QHBoxLayout;
    row2->setSpacing(2);
    layout->addLayout(row2);
    auto current = [this] { return m_document->currentLayer(); };
    connect(addButton(QStringLiteral("add"), tr("Add"), tr("Add an empty layer above the current one")), &QToolButton::clicked, this,
            [this] { m_document->addLayer(); });
    connect(addButton(QStringLiteral("duplicate"), tr("Duplicate"), tr("Copy the current layer, voxels and all")), &QToolButton::clicked, this,
            [this, current] { m_document->duplicateLayer(current()); });
    connect(addButton(QStringLiteral("delete"), tr("Delete"), tr("Delete the current layer and its voxels")), &QToolButton::clicked, this,
            [this, current] { m_document->deleteLayer(current()); });
    connect(addButton(QStringLiteral("lock"), tr("Lock"), tr("Lock the current layer against edits, or unlock it")), &QToolButton::clicked, this,
            [this, current] { m_document->setLayerLocked(current(), !m_document->layer(current()).locked); });
    for (int i = 0; i < 4; ++i)
        row->addWidget(m_buttons[std::size_t(i)]);
    connect(addButton(QStringLiteral("up"), tr("Up"), tr("Move the current layer up")), &QToolButton::clicked, this,
            [this, current] { m_document->moveLayer(current(), current() + 1); });
    connect(addButton(QStringLiteral("down"), tr("Down"), tr("Move the current layer down")), &QToolButton::clicked, this,
            [this, current] { m_document->moveLayer(current(), current() - 1); });
    connect(addButton(QStringLiteral("mergeDown"), tr("Merge Down"), tr("Put the current layer's voxels over the layer below it, as one layer")),
            &QToolButton::clicked, this, [this, current] { report(m_document->mergeDown(current())); });
    connect(addButton(QStringLiteral("mergeVisible"), tr("Merge Visible"), tr("Merge every shown layer into one")), &QToolButton::clicked, this,
            [this] { report(m_document->mergeVisible()); });
    for (std::size_t i = 4; i < m_buttons.size(); ++i)
        row2->addWidget(m_buttons[i]);
    button(QStringLiteral("lock"))->setCheckable(true);
    setWidget(body);

    connect(m_document, &Document::layersChanged, this, &LayersDock::refresh);
    connect(m_list, &QListWidget::currentRowChanged, this, [this](int row) {
        if (!m_refreshing && row >= 0)
            m_document->setCurrentLayer(layerOfRow(row));
    });
    connect(m_list, &QListWidget::itemChanged, this, &LayersDock::itemChanged);
    connect(m_list->model(), &QAbstractItemModel::rowsMoved, this, [this](const QModelIndex &, int start, int, const QModelIndex &, int dest) {
        if (!m_refreshing)
            rowsMoved(start, dest > start ? dest - 1 : dest);
    });
    refresh();
}

QToolButton *LayersDock::addButton(const QString &what, const QString &text, const QString &tip)
{
    auto *b = new QToolButton(this);
    b->setObjectName(what);
    b->setText(text);
    b->setToolTip(tip);
    b->setToolButtonStyle(Qt::ToolButtonTextOnly);
    m_buttons.push_back(b);
    return b;
}

QToolButton *LayersDock::button(const QString &what) const
{
    for (QToolButton *b : m_buttons)
        if (b->objectName() == what)
            return b;
    return nullptr;
}

int LayersDock::layerOfRow(int row) const { return m_document->layerCount() - 1 - row; }

int LayersDock::rowOfLayer(int layer) const { return m_document->layerCount() - 1 - layer; }

void LayersDock::refresh()
{
    m_refreshing = true;
    m_list->clear();
    for (int row = 0; row < m_document->layerCount(); ++row) {
        const Layer &l = m_document->layer(layerOfRow(row));
        auto *item = new QListWidgetItem(l.name, m_list);
        item->setFlags(Qt::ItemIsSelectable | Qt::ItemIsEnabled | Qt::ItemIsEditable | Qt::ItemIsUserCheckable | Qt::ItemIsDragEnabled);
        item->setCheckState(l.visible ? Qt::Checked : Qt::Unchecked);
        QFont font = item->font();
        font.setItalic(l.locked);
        item->setFont(font);
        const QString voxels = l.grid->voxelCount() == 1 ? tr("1 voxel") : tr("%L1 voxels").arg(l.grid->voxelCount());
        item->setToolTip(l.locked ? tr("%1 (locked)").arg(voxels) : voxels);
        if (l.locked)
            item->setText(tr("%1 (locked)").arg(l.name));
    }
    m_list->setCurrentRow(rowOfLayer(m_document->currentLayer()));
    const int current = m_document->currentLayer(), count = m_document->layerCount();
    button(QStringLiteral("add"))->setEnabled(m_document->hasGrid());
    button(QStringLiteral("duplicate"))->setEnabled(m_document->hasGrid());
    button(QStringLiteral("delete"))->setEnabled(count > 1);
    button(QStringLiteral("up"))->setEnabled(current + 1 < count);
    button(QStringLiteral("down"))->setEnabled(current > 0);
    button(QStringLiteral("mergeDown"))->setEnabled(current > 0);
    button(QStringLiteral("mergeVisible"))->setEnabled(count > 1);
    button(QStringLiteral("lock"))->setChecked(m_document->layer(current).locked);
    m_refreshing = false;
}

void LayersDock::itemChanged(QListWidgetItem *item)
{
    if (m_refreshing)
        return;
    const int layer = layerOfRow(m_list->row(item));
    if (layer < 0 || layer >= m_document->layerCount())
        return;
    const Layer &l = m_document->layer(layer);
    const bool visible = item->checkState() == Qt::Checked;
    if (visible != l.visible) {
        m_document->setLayerVisible(layer, visible);
        return;
    }
    const QString shown = l.locked ? tr("%1 (locked)").arg(l.name) : l.name;
    if (item->text() != shown) {
        if (item->text().trimmed().isEmpty())
            refresh(); // a layer keeps a name
        else
            m_document->renameLayer(layer, item->text());
    }
}

void LayersDock::rowsMoved(int from, int to)
{
    // The list moved its row; the document's order says what is shown (refresh() follows).
    const int count = m_document->layerCount();
    QMetaObject::invokeMethod(this, [this, from, to, count] {
        if (count != m_document->layerCount())
            return;
        m_document->moveLayer(count - 1 - from, count - 1 - to);
        refresh();
    }, Qt::QueuedConnection);
}

void LayersDock::report(const Result<void> &r)
{
    if (!r)
        Q_EMIT message(r.error().message, 6000);
}

} // namespace voxsmith
