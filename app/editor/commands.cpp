#include "commands.h"

namespace voxsmith {

SetVoxelsCommand::SetVoxelsCommand(Document *document, std::vector<Change> after, const QString &text)
    : QUndoCommand(text), m_document(document), m_after(std::move(after))
{
    m_before.reserve(m_after.size());
    for (const Change &c : m_after)
        m_before.emplace_back(c.first, m_document->grid().voxel(c.first));
}

void SetVoxelsCommand::undo() { m_document->applyVoxels(m_before); }
void SetVoxelsCommand::redo() { m_document->applyVoxels(m_after); }

} // namespace voxsmith
