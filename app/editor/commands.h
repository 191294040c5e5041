// Undo commands: one per user action, each storing the voxels it changed (before and after).
#pragma once

#include "document.h"

#include <QUndoCommand>

namespace voxsmith {

/// @brief Ids for QUndoCommand::id(), so that strokes of one tool can merge later.
enum class CommandId { SetVoxels = 1 };

/// @brief Sets or clears a set of voxels. Stores the region's before and after states only.
class SetVoxelsCommand : public QUndoCommand
{
public:
    using Change = std::pair<glm::ivec3, std::optional<VoxelAttributes>>;
    /// @brief @p after lists the new state of each voxel (nullopt: cleared).
    SetVoxelsCommand(Document *document, std::vector<Change> after, const QString &text);
    void undo() override;
    void redo() override;
    int id() const override { return int(CommandId::SetVoxels); }

private:
    Document *m_document;
    std::vector<Change> m_before, m_after;
};

} // namespace voxsmith
