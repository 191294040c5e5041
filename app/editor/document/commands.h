// Undo commands: one per user action, each storing only the voxels it changed.
#pragma once

#include "document/document.h"

#include <QUndoCommand>

#include <unordered_map>

namespace voxsmith {

/// @brief Ids for QUndoCommand::id(), so that the steps of one stroke merge.
enum class CommandId { SetVoxels = 1, SetSelection = 2 };

/// @brief Sets or clears a set of voxels, keeping each one's state before and after: its
/// memory grows with the voxels it changed, not with the grid. Commands pushed during one
/// stroke (the same non-zero @p stroke) merge into one undo step.
class SetVoxelsCommand : public QUndoCommand
{
public:
    /// @brief @p changes: each voxel once, with its state now (before) and after the edit.
    /// @p turnsColourOn: the grid had no colour and gets it with this edit.
    SetVoxelsCommand(Document *document, std::vector<VoxelChange> changes, const QString &text, std::uint64_t stroke,
                     bool turnsColourOn, QUndoCommand *parent = nullptr);
    void undo() override;
    void redo() override;
    int id() const override { return int(CommandId::SetVoxels); }
    bool mergeWith(const QUndoCommand *other) override;

    /// @brief Voxels this command changes.
    std::size_t voxelCount() const { return m_changes.size(); }
    /// @brief Bytes the command holds.
    std::size_t memoryUsage() const;

private:
    Document *m_document;
    int m_layer; // the layer it edits (the current one when made)
    std::vector<VoxelChange> m_changes;
    std::unordered_map<std::uint64_t, std::uint32_t> m_index; // voxel -> m_changes slot, while merging
    std::uint64_t m_stroke;
    bool m_turnsColourOn;
};

/// @brief Replaces the selection (the cells the selection's operations act on), keeping the
/// one before. As a child of another command, part of that step (Move, Paste, Turn). Those
/// pushed during one stroke (the same non-zero @p stroke, a brush dragged) merge into one step.
class SetSelectionCommand : public QUndoCommand
{
public:
    SetSelectionCommand(Document *document, VoxelMask before, VoxelMask after, const QString &text, QUndoCommand *parent = nullptr,
                        std::uint64_t stroke = 0);
    void undo() override;
    void redo() override;
    int id() const override { return m_stroke ? int(CommandId::SetSelection) : -1; }
    bool mergeWith(const QUndoCommand *other) override;

private:
    Document *m_document;
    VoxelMask m_before, m_after;
    std::uint64_t m_stroke;
};

/// @brief Swaps whole 8^3 blocks in and out of the grid (a move, turn or paste of many
/// voxels): holds the blocks of the other state, so its memory follows the blocks it changed
/// (about 12 bytes a voxel in them) and undo and redo cost a pointer swap per block.
class SwapBlocksCommand : public QUndoCommand
{
public:
    /// Each block origin with its block in the other state (null: no voxels there).
    using Blocks = std::vector<std::pair<glm::ivec3, std::unique_ptr<VoxelBlock>>>;
    /// @p blocks: the blocks after the step. @p turnsColourOn: the grid had no colour and
    /// gets it with this step.
    SwapBlocksCommand(Document *document, Blocks blocks, const QString &text, bool turnsColourOn, QUndoCommand *parent = nullptr);
    void undo() override;
    void redo() override;
    std::size_t blockCount() const { return m_blocks.size(); }

private:
    Document *m_document;
    int m_layer;
    Blocks m_blocks;
    bool m_turnsColourOn;
};

/// @brief Swaps every layer's grid for another (turning, flipping or resizing the whole
/// model, whose box changes shape): holds the other grids, so it costs the model's memory.
class SwapGridCommand : public QUndoCommand
{
public:
    /// @p others: each layer's id with its grid in the other state.
    SwapGridCommand(Document *document, std::vector<std::pair<int, VoxelGrid>> others, const QString &text);
    void undo() override { swap(); }
    void redo() override { swap(); }

private:
    void swap();
    Document *m_document;
    std::vector<std::pair<int, VoxelGrid>> m_others;
};

/// @brief A change of the layers (added, deleted, duplicated, renamed, moved, merged, shown,
/// hidden, locked): keeps the list before and after, whose grids are shared with the document
/// (a deleted layer's grid lives on in this step; a merge holds the merged grid).
class LayersCommand : public QUndoCommand
{
public:
    LayersCommand(Document *document, std::vector<Layer> before, int currentBefore, std::vector<Layer> after, int currentAfter,
                  const QString &text);
    void undo() override;
    void redo() override;

private:
    Document *m_document;
    std::vector<Layer> m_before, m_after;
    int m_currentBefore, m_currentAfter;
    std::optional<std::pair<glm::ivec3, glm::ivec3>> m_region; // what the views show differently
};

} // namespace voxsmith
