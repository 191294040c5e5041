#include "tooloptionsbar.h"

#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QSignalBlocker>
#include <QSpinBox>

namespace voxsmith {

ToolOptionsBar::ToolOptionsBar(EditorState *state, QWidget *parent) : QToolBar(tr("Tool Options"), parent), m_state(state)
{
    setObjectName(QStringLiteral("ToolOptionsBar"));
}

QList<QAction *> ToolOptionsBar::shared(const QString &key, const std::function<QList<QAction *>()> &build)
{
    auto it = m_shared.find(key);
    if (it == m_shared.end())
        it = m_shared.insert(key, build());
    return *it;
}

void ToolOptionsBar::showOnly(const QList<QAction *> &visible)
{
    for (QAction *a : actions())
        a->setVisible(visible.contains(a));
}

void ToolOptionsBar::follow(const std::function<void()> &sync)
{
    connect(m_state, &EditorState::changed, this, sync);
    sync();
}

QAction *ToolOptionsBar::label(const QString &text) { return addWidget(new QLabel(text, this)); }

QAction *ToolOptionsBar::spinBox(const QString &objectName, int lo, int hi, const QString &suffix, const QString &tip,
                                 const std::function<int()> &get, const std::function<void(int)> &set, const QString &special,
                                 const QString &suffixOne)
{
    auto *box = new QSpinBox(this);
    box->setObjectName(objectName);
    box->setRange(lo, hi);
    box->setSuffix(suffix);
    // "1 voxel", "2 voxels"
    auto fit = [box, suffix, suffixOne](int n) { box->setSuffix(n == 1 && !suffixOne.isEmpty() ? suffixOne : suffix); };
    connect(box, &QSpinBox::valueChanged, box, fit);
    box->setToolTip(tip);
    if (!special.isEmpty())
        box->setSpecialValueText(special);
    connect(box, &QSpinBox::valueChanged, this, set);
    follow([box, get, fit] {
        const QSignalBlocker block(box);
        box->setValue(get());
        fit(box->value());
    });
    return addWidget(box);
}

QAction *ToolOptionsBar::comboBox(const QString &objectName, const QList<std::pair<QString, int>> &items, const QString &tip,
                                  const std::function<int()> &get, const std::function<void(int)> &set)
{
    auto *box = new QComboBox(this);
    box->setObjectName(objectName);
    for (const auto &[text, value] : items)
        box->addItem(text, value);
    box->setToolTip(tip);
    connect(box, &QComboBox::currentIndexChanged, this, [box, set] { set(box->currentData().toInt()); });
    follow([box, get] {
        const QSignalBlocker block(box);
        box->setCurrentIndex(box->findData(get()));
    });
    return addWidget(box);
}

QAction *ToolOptionsBar::checkBox(const QString &objectName, const QString &text, const QString &tip,
                                  const std::function<bool()> &get, const std::function<void(bool)> &set)
{
    auto *box = new QCheckBox(text, this);
    box->setObjectName(objectName);
    box->setToolTip(tip);
    connect(box, &QCheckBox::toggled, this, set);
    follow([box, get] {
        const QSignalBlocker block(box);
        box->setChecked(get());
    });
    return addWidget(box);
}

QAction *ToolOptionsBar::toggle(const QString &objectName, const QString &text, const QString &tip,
                                const std::function<bool()> &get, const std::function<void(bool)> &set)
{
    QAction *a = addAction(text);
    a->setCheckable(true);
    a->setObjectName(objectName);
    a->setToolTip(tip);
    connect(a, &QAction::toggled, this, set);
    follow([a, get] {
        const QSignalBlocker block(a);
        a->setChecked(get());
    });
    return a;
}

QAction *ToolOptionsBar::modeBox(const QString &objectName, bool withAdd, const std::function<EditorState::Mode()> &get,
                                 const std::function<void(EditorState::Mode)> &set)
{
    using Mode = EditorState::Mode;
    QList<std::pair<QString, int>> items;
    if (withAdd)
        items.append({tr("Add"), int(Mode::Add)});
    items.append({tr("Paint"), int(Mode::Paint)});
    items.append({tr("Erase"), int(Mode::Erase)});
    return comboBox(objectName, items, QString(), [get] { return int(get()); }, [set](int m) { set(Mode(m)); });
}

} // namespace voxsmith
