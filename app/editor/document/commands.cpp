#include "document/commands.h"

namespace voxsmith {

SetVoxelsCommand::SetVoxelsCommand(Document *document, std::vector<VoxelChange> changes, const QString &text,
                                   std::uint64_t stroke, bool turnsColourOn, QUndoCommand *parent)
    : QUndoCommand(text, parent), m_document(document), m_layer(document->currentLayerId()), m_changes(std::move(changes)), m_stroke(stroke),
      m_turnsColourOn(turnsColourOn)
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
        m_document->setHasColour(m_layer, false);
    m_document->applyVoxels(m_layer, m_changes, false);
}

void SetVoxelsCommand::redo()
{
    if (m_turnsColourOn)
        m_document->setHasColour(m_layer, true);
    m_document->applyVoxels(m_layer, m_changes, true);
}

bool SetVoxelsCommand::mergeWith(const QUndoCommand *other)
{
    const auto *o = static_cast<const SetVoxelsCommand *>(other);
    if (m_stroke == 0 || o->m_stroke != m_stroke || o->text() != text() || o->m_layer != m_layer)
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
    : QUndoCommand(text, parent), m_document(document), m_layer(document->currentLayerId()), m_blocks(std::move(blocks)),
      m_turnsColourOn(turnsColourOn)
{
}

void SwapBlocksCommand::undo()
{
    if (m_turnsColourOn)
        m_document->setHasColour(m_layer, false);
    m_document->swapBlocks(m_layer, m_blocks);
}

void SwapBlocksCommand::redo()
{
    if (m_turnsColourOn)
        m_document->setHasColour(m_layer, true);
    m_document->swapBlocks(m_layer, m_blocks);
}

SwapGridCommand::SwapGridCommand(Document *document, std::vector<std::pair<int, VoxelGrid>> others, const QString &text)
    : QUndoCommand(text), m_document(document), m_others(std::move(others))
{
}

void SwapGridCommand::swap() { m_document->swapGrids(m_others); }

namespace {
/// The box of what the views show differently between two lists of layers: the voxels of
/// every visible layer that is not in the same place, with the same grid and shown, in both.
std::optional<std::pair<glm::ivec3, glm::ivec3>> changedRegion(const std::vector<Layer> &a, const std::vector<Layer> &b)
{
    std::optional<std::pair<glm::ivec3, glm::ivec3>> region;
    auto add = [&](const Layer &l) {
        if (const auto box = l.grid->activeBounds())
            region = region ? std::pair(glm::min(region->first, box->first), glm::max(region->second, box->second)) : *box;
    };
    auto same = [](const std::vector<Layer> &in, std::size_t i, const Layer &l) {
        return i < in.size() && in[i].grid == l.grid && in[i].visible == l.visible;
    };
    for (std::size_t i = 0; i < a.size(); ++i)
        if (a[i].visible && !same(b, i, a[i]))
            add(a[i]);
    for (std::size_t i = 0; i < b.size(); ++i)
        if (b[i].visible && !same(a, i, b[i]))
            add(b[i]);
    return region;
}
} // namespace

LayersCommand::LayersCommand(Document *document, std::vector<Layer> before, int currentBefore, std::vector<Layer> after, int currentAfter,
                             const QString &text)
    : QUndoCommand(text), m_document(document), m_before(std::move(before)), m_after(std::move(after)), m_currentBefore(currentBefore),
      m_currentAfter(currentAfter), m_region(changedRegion(m_before, m_after))
{
}

void LayersCommand::undo() { m_document->applyLayers(m_before, m_currentBefore, m_region); }

void LayersCommand::redo() { m_document->applyLayers(m_after, m_currentAfter, m_region); }

} // namespace voxsmith
