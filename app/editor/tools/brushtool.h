// What Pencil, Erase and Paint share: a stroke of brush stamps from press to release, in a
// slice (a flat brush along the line between two cells) or in 3D (stamps along the mouse's
// path on the surface), mirrored, one undo step.
#pragma once

#include "edittool.h"

#include <unordered_set>

namespace voxsmith {

class BrushTool : public EditTool
{
    Q_OBJECT
public:
    using EditTool::EditTool;

    void press(const ToolEvent &e) override;
    void move(const ToolEvent &e) override;
    void cellChanged(const ToolEvent &e) override;
    void release(const ToolEvent &e) override;
    void deactivate() override;
    std::optional<glm::ivec3> aim(const ToolEvent &e) const override;
    QList<QAction *> options(ToolOptionsBar &bar) override;
    const std::unordered_set<std::uint64_t> *passThrough() const override { return isBusy() ? &m_added : nullptr; }

    /// @brief Voxels this stroke added, which the 3D view's picking passes through (so that a
    /// pencil stroke builds on the surface as it was when the stroke began).
    const std::unordered_set<std::uint64_t> &strokeAdded() const { return m_added; }
    /// @brief Brush centres closer than this (in voxels, along the longest axis) repeat
    /// each other's voxels: a quarter of the brush, at least one voxel.
    int spacing() const;

protected:
    /// @brief Whether the tool works on the empty side of the face under the mouse (Pencil).
    virtual bool addsOnTop() const { return false; }
    /// @brief Applies the tool to @p voxels (the brush stamps with their mirror images).
    virtual void apply(const std::vector<glm::ivec3> &voxels) = 0;

private:
    void stampLine(const glm::ivec3 &from, const glm::ivec3 &to, int flatAxis);
    void stampPath(const ToolEvent &e, QPointF from, QPointF to);
    void finish(const std::vector<glm::ivec3> &stamps);

    glm::ivec3 m_lastCell{0};
    glm::ivec3 m_lastStamp{0};
    bool m_haveStamp = false;
    std::unordered_set<std::uint64_t> m_added;
};

} // namespace voxsmith
