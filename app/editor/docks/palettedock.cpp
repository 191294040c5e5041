#include "docks/palettedock.h"

#include "counttext.h"

#include "document/editops.h"

#include <QAction>
#include <QColorDialog>
#include <QLabel>
#include <QListWidget>
#include <QPainter>
#include <QToolButton>
#include <QVBoxLayout>

namespace voxsmith {

namespace {
QColor toQColor(Rgba8 c) { return QColor(c.r, c.g, c.b, c.a); }
Rgba8 toRgba8(const QColor &c) { return Rgba8{std::uint8_t(c.red()), std::uint8_t(c.green()), std::uint8_t(c.blue()), std::uint8_t(c.alpha())}; }

QIcon swatch(Rgba8 c, int size)
{
    QPixmap pix(size, size);
    pix.fill(toQColor(c));
    QPainter p(&pix);
    p.setPen(QColor(0, 0, 0, 90));
    p.drawRect(0, 0, size - 1, size - 1);
    return QIcon(pix);
}

QListWidget *swatchList(QWidget *parent)
{
    auto *list = new QListWidget(parent);
    list->setViewMode(QListView::IconMode);
    list->setIconSize(QSize(18, 18));
    list->setGridSize(QSize(24, 24));
    list->setMovement(QListView::Static);
    list->setResizeMode(QListView::Adjust);
    list->setUniformItemSizes(true);
    list->setSelectionMode(QAbstractItemView::NoSelection);
    return list;
}

void addSwatch(QListWidget *list, Rgba8 c, const QString &tip)
{
    auto *item = new QListWidgetItem(swatch(c, 18), QString(), list);
    item->setData(Qt::UserRole, QVariant::fromValue(toQColor(c)));
    item->setToolTip(tip);
}
} // namespace

PaletteDock::PaletteDock(Document *document, EditorState *state, QWidget *parent)
    : QDockWidget(tr("Colours"), parent), m_document(document), m_state(state)
{
    setObjectName(QStringLiteral("PaletteDock"));
    auto *w = new QWidget(this);
    auto *layout = new QVBoxLayout(w);
    m_current = new QToolButton(w);
    m_current->setObjectName(QStringLiteral("CurrentColour"));
    m_current->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    m_current->setIconSize(QSize(28, 28));
    m_current->setToolTip(tr("The colour new and painted voxels get; click to choose another"));
    connect(m_current, &QToolButton::clicked, this, &PaletteDock::chooseColour);
    layout->addWidget(m_current);
    layout->addWidget(new QLabel(tr("Model colours (most used first)"), w));
    m_model = swatchList(w);
    m_model->setObjectName(QStringLiteral("ModelColours"));
    layout->addWidget(m_model, 2);
    layout->addWidget(new QLabel(tr("Recent"), w));
    m_recent = swatchList(w);
    m_recent->setObjectName(QStringLiteral("RecentColours"));
    m_recent->setFixedHeight(std::max(56, m_recent->minimumSizeHint().height())); // one row of swatches
    layout->addWidget(m_recent, 1);
    setWidget(w);
    for (QListWidget *list : {m_model, m_recent})
        connect(list, &QListWidget::itemClicked, this, [this](QListWidgetItem *item) {
            m_state->setColour(toRgba8(item->data(Qt::UserRole).value<QColor>()));
        });
    // A model colour's commands: the voxels of that colour take another.
    m_replaceWithCurrent = new QAction(tr("Replace with the Current Colour"), this);
    m_replaceWithCurrent->setObjectName(QStringLiteral("ReplaceWithCurrentColour"));
    connect(m_replaceWithCurrent, &QAction::triggered, this, [this] {
        if (const auto from = chosenSwatch())
            m_document->replaceColour(*from, SwatchTolerance, m_state->colour());
    });
    m_editColour = new QAction(tr("Edit Colour..."), this);
    m_editColour->setObjectName(QStringLiteral("EditModelColour"));
    connect(m_editColour, &QAction::triggered, this, [this] {
        const auto from = chosenSwatch();
        if (!from)
            return;
        const QColor c = QColorDialog::getColor(toQColor(*from), this, tr("Replace a Model Colour"));
        if (c.isValid())
            m_document->replaceColour(*from, SwatchTolerance, toRgba8(c));
    });
    m_model->setContextMenuPolicy(Qt::ActionsContextMenu);
    m_model->addActions({m_replaceWithCurrent, m_editColour});
    m_model->setToolTip(tr("Click a colour to draw with it; right-click to replace it in the model with another"));
    connect(m_model, &QListWidget::itemDoubleClicked, m_editColour, &QAction::trigger);
    connect(state, &EditorState::changed, this, &PaletteDock::refreshState);
    // Edits change the model's colours; reading them waits until the user pauses.
    m_refresh.setSingleShot(true);
    m_refresh.setInterval(1000);
    connect(&m_refresh, &QTimer::timeout, this, &PaletteDock::refreshModelColours);
    connect(document, &Document::changed, this, [this](Document::Change what) {
        if (what == Document::Change::Grid || what == Document::Change::Mesh)
            refreshModelColours();
        else if (what == Document::Change::Voxels)
            m_refresh.start();
    });
    refreshState();
    refreshModelColours();
}

void PaletteDock::refreshState()
{
    const Rgba8 c = m_state->colour();
    m_current->setIcon(swatch(c, 28));
    m_current->setText(QStringLiteral("#%1%2%3").arg(c.r, 2, 16, QLatin1Char('0')).arg(c.g, 2, 16, QLatin1Char('0')).arg(c.b, 2, 16, QLatin1Char('0')));
    m_recent->clear();
    for (Rgba8 r : m_state->recentColours())
        addSwatch(m_recent, r, tr("RGB %1, %2, %3").arg(r.r).arg(r.g).arg(r.b));
}

void PaletteDock::refreshModelColours()
{
    m_refresh.stop();
    m_model->clear();
    if (!m_document->hasGrid() || !m_document->grid().hasColour())
        return;
    for (const edit::PaletteEntry &e : edit::palette(m_document->grid(), MaxModelColours))
        addSwatch(m_model, e.colour, tr("RGB %1, %2, %3: %4").arg(e.colour.r).arg(e.colour.g).arg(e.colour.b)
                                         .arg(countText(e.count, tr("voxel"), tr("voxels"))));
}

std::optional<Rgba8> PaletteDock::chosenSwatch() const
{
    const QListWidgetItem *item = m_model->currentItem();
    if (!item)
        return std::nullopt;
    return toRgba8(item->data(Qt::UserRole).value<QColor>());
}

void PaletteDock::chooseColour()
{
    const QColor c = QColorDialog::getColor(toQColor(m_state->colour()), this, tr("Voxel Colour"));
    if (c.isValid())
        m_state->setColour(toRgba8(c));
}

} // namespace voxsmith
