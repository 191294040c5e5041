#include "document/commands.h"

namespace voxsmith {

SetVoxelsCommand::SetVoxelsCommand(Document *document, std::vector<VoxelChange> changes, const QString &text,
                                   std::uint64_t stroke, bool turnsColourOn, QUndoCommand *parent)
    : QUndoCommand(text, parent), m_document(document), m_changes(std::move(changes)), m_stroke(stroke), m_turnsColourOn(turnsColourOn)
{
    if (m_stroke != 0) {
        m_index.reserve(m_changes.size());
        for (std::uint32_t i = 0; i < m_changes.size(); ++i)
            m_index.emplace(edit::key(m_changes[i].voxel), i);
    }
}

void SetVoxelsCommand::undo()
{
    if (m_turnsColourOn)
        m_document->setHasColour(false);
    m_document->applyVoxels(m_changes, false);
}

void SetVoxelsCommand::redo()
{
    if (m_turnsColourOn)
        m_document->setHasColour(true);
    m_document->applyVoxels(m_changes, true);
}

bool SetVoxelsCommand::mergeWith(const QUndoCommand *other)
{
    const auto *o = static_cast<const SetVoxelsCommand *>(other);
    if (m_stroke == 0 || o->m_stroke != m_stroke || o->text() != text())
        return false;
    // A voxel changed twice in one stroke keeps its first before and its last after.
    for (const VoxelChange &c : o->m_changes) {
        auto [it, fresh] = m_index.emplace(edit::key(c.voxel), std::uint32_t(m_changes.size()));
        if (fresh)
            m_changes.push_back(c);
        else
            m_changes[it->second].after = c.after;
    }
    m_turnsColourOn = m_turnsColourOn || o->m_turnsColourOn;
    return true;
}

std::size_t SetVoxelsCommand::memoryUsage() const
{
    // unordered_map: a node (key, value, next pointer, hash) per entry plus a bucket pointer.
    return sizeof(*this) + m_changes.capacity() * sizeof(VoxelChange)
        + m_index.size() * (sizeof(std::pair<const std::uint64_t, std::uint32_t>) + 2 * sizeof(void *))
        + m_index.bucket_count() * sizeof(void *);
}

SetSelectionCommand::SetSelectionCommand(Document *document, VoxelMask before, VoxelMask after, const QString &text, QUndoCommand *parent,
                                         std::uint64_t stroke)
    : QUndoCommand(text, parent), m_document(document), m_before(std::move(before)), m_after(std::move(after)), m_stroke(stroke)
{
}

bool SetSelectionCommand::mergeWith(const QUndoCommand *other)
{
    const auto *o = static_cast<const SetSelectionCommand *>(other);
    if (m_stroke == 0 || o->m_stroke != m_stroke || o->text() != text())
        return false;
    m_after = o->m_after; // the stroke's first before, its last after
    return true;
}

void SetSelectionCommand::undo() { m_document->applySelection(m_before); }

void SetSelectionCommand::redo() { m_document->applySelection(m_after); }

SwapBlocksCommand::SwapBlocksCommand(Document *document, Blocks blocks, const QString &text, bool turnsColourOn, QUndoCommand *parent)
    : QUndoCommand(text, parent), m_document(document), m_blocks(std::move(blocks)), m_turnsColourOn(turnsColourOn)
{
}

void SwapBlocksCommand::undo()
{
    if (m_turnsColourOn)
        m_document->setHasColour(false);
    m_document->swapBlocks(m_blocks);
}

void SwapBlocksCommand::redo()
{
    if (m_turnsColourOn)
        m_document->setHasColour(true);
    m_document->swapBlocks(m_blocks);
}

SwapGridCommand::SwapGridCommand(Document *document, VoxelGrid other, const QString &text)
    : QUndoCommand(text), m_document(document), m_other(std::move(other))
{
}

void SwapGridCommand::swap() { m_document->swapGrid(m_other); }

} // namespace voxsmith
