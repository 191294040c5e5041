#include "edittool.h"

#include <QCoreApplication>
#include <QIcon>

#include <utility>

namespace voxsmith {

EditTool::EditTool(Document *document, EditorState *state, QObject *parent)
    : QObject(parent), m_document(document), m_state(state)
{
}

std::optional<glm::ivec3> EditTool::aim(const ToolEvent &e) const { return aimAt(e, false); }

std::optional<glm::ivec3> EditTool::aimAt(const ToolEvent &e, bool emptySide)
{
    if (!e.hit)
        return std::nullopt;
    if (emptySide)
        return e.hit->voxel + e.hit->normal;
    return e.inSlice() || e.hitsVoxel() ? std::optional<glm::ivec3>(e.hit->voxel) : std::nullopt; // the floor and the slice planes hold no voxel to act on
}

QString ToolInfo::menuText() const { return QCoreApplication::translate("Tools", name); }

QString ToolInfo::title() const { return menuText().remove(QLatin1Char('&')); }

QString ToolInfo::statusTip() const { return QCoreApplication::translate("Tools", tip); }

QString ToolInfo::toolTip() const
{
    return QStringLiteral("%1 (%2): %3").arg(title(), shortcut.toString(QKeySequence::NativeText), statusTip());
}

QIcon ToolInfo::icon() const
{
    return QIcon(QStringLiteral(":/icons/tools/%1.svg").arg(id));
}

ToolBox::ToolBox(Document *document, EditorState *state, QObject *parent)
    : QObject(parent), m_document(document), m_state(state)
{
    for (const ToolInfo &info : toolRegistry()) {
        std::unique_ptr<EditTool> t = info.make(document, state);
        t->setObjectName(info.id);
        connect(t.get(), &EditTool::previewChanged, this, [this, p = t.get()] {
            if (p == m_current)
                Q_EMIT previewChanged();
        });
        m_order.push_back(t.get());
        m_tools.push_back(std::move(t));
    }
    connect(state, &EditorState::changed, this, &ToolBox::follow);
    // A new grid or mesh leaves nothing half made.
    connect(document, &Document::changed, this, [this](Document::Change c) {
        if (c == Document::Change::Grid || c == Document::Change::Mesh)
            cancel();
    });
    follow();
}

ToolBox::~ToolBox() = default;

EditTool *ToolBox::tool(const QString &id) const
{
    for (EditTool *t : m_order)
        if (t->objectName() == id)
            return t;
    return nullptr;
}

void ToolBox::follow()
{
    EditTool *next = tool(m_state->tool());
    if (!next)
        next = m_order.front(); // an id no tool has (old settings): the first tool
    if (next == m_current)
        return;
    if (m_current)
        m_current->deactivate();
    m_current = next;
    m_lastCell.reset();
    m_current->activate();
    Q_EMIT currentChanged(m_current);
    Q_EMIT previewChanged();
}

void ToolBox::press(const ToolEvent &e)
{
    m_refusing = m_document->isLocked();
    if (m_refusing) {
        Q_EMIT refused(m_document->lockReason());
        return;
    }
    m_lastCell = e.cell;
    m_current->press(e);
}

void ToolBox::move(const ToolEvent &e)
{
    if (m_refusing)
        return;
    m_current->move(e);
    if (e.inSlice() && m_lastCell != e.cell) {
        m_lastCell = e.cell;
        m_current->cellChanged(e);
    }
}

void ToolBox::release(const ToolEvent &e)
{
    if (std::exchange(m_refusing, false))
        return;
    m_current->release(e);
    m_lastCell.reset();
}

void ToolBox::click(const ToolEvent &e)
{
    if (m_document->isLocked()) {
        Q_EMIT refused(m_document->lockReason());
        return;
    }
    m_current->click(e);
}

void ToolBox::cancel()
{
    for (EditTool *t : m_order)
        t->cancel();
}

} // namespace voxsmith
