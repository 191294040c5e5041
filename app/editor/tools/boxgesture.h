// The box a tool's user marks: a rectangle dragged in a slice, or two corners clicked in 3D.
#pragma once

#include "edittool.h"

#include <glm/common.hpp>

#include <optional>
#include <utility>

namespace voxsmith {

/// @brief The gesture the Box and Select tools share. In a slice, press starts a rectangle,
/// cellChanged() follows the mouse and release() gives the box: the rectangle over @p depth
/// layers from the slice upwards. In 3D, the first press() picks a corner and the second gives
/// the box between the two. The tool draws preview() while one is being made.
class BoxGesture
{
public:
    using Box = std::pair<glm::ivec3, glm::ivec3>;

    /// @brief A press at @p e; @p corner is the 3D view's voxel under the mouse (the tool's
    /// aim). Gives the box when it is the second corner in 3D.
    std::optional<Box> press(const ToolEvent &e, const std::optional<glm::ivec3> &corner)
    {
        if (e.inSlice()) {
            m_dragging = true;
            m_axis = e.axis;
            m_start = m_end = e.cell;
            return std::nullopt;
        }
        if (!corner)
            return std::nullopt;
        if (!m_corner) {
            m_corner = corner;
            return std::nullopt;
        }
        const Box box{*m_corner, *corner};
        m_corner.reset();
        return box;
    }
    /// @brief The mouse moved to another cell of the slice; true when the preview changed.
    bool cellChanged(const ToolEvent &e)
    {
        if (!m_dragging || m_end == e.cell)
            return false;
        m_end = e.cell;
        return true;
    }
    /// @brief The end of a drag in a slice: its box, @p depth layers deep.
    std::optional<Box> release(const ToolEvent &e, int depth)
    {
        if (!m_dragging)
            return std::nullopt;
        m_dragging = false;
        glm::ivec3 lo = glm::min(m_start, e.cell), hi = glm::max(m_start, e.cell);
        lo[m_axis] = m_start[m_axis];
        hi[m_axis] = m_start[m_axis] + depth - 1;
        return Box{lo, hi};
    }
    /// @brief Drops a box half made; true when there was one.
    bool cancel()
    {
        const bool had = m_dragging || m_corner;
        m_dragging = false;
        m_corner.reset();
        return had;
    }
    bool dragging() const { return m_dragging; }
    /// @brief The slice a drag started in (its axis) and the cell it started on.
    int axis() const { return m_axis; }
    const glm::ivec3 &start() const { return m_start; }
    ToolPreview preview() const
    {
        ToolPreview p;
        if (m_dragging) {
            p.box = {glm::min(m_start, m_end), glm::max(m_start, m_end)};
            p.boxAxis = m_axis;
        }
        p.corner = m_corner;
        return p;
    }

private:
    bool m_dragging = false;
    int m_axis = 2;
    glm::ivec3 m_start{0}, m_end{0};
    std::optional<glm::ivec3> m_corner;
};

/// @brief A tool that marks boxes with a BoxGesture (Box, Shape, Select's Box mode): it hands
/// the mouse to the gesture, draws its preview, and calls boxMade() with each box finished.
class BoxGestureTool : public EditTool
{
public:
    using EditTool::EditTool;

    void cellChanged(const ToolEvent &e) override
    {
        if (m_gesture.cellChanged(e))
            Q_EMIT previewChanged();
    }
    void release(const ToolEvent &e) override
    {
        setBusy(false);
        if (const auto box = m_gesture.release(e, state()->boxDepth())) {
            boxMade(*box, e);
            Q_EMIT previewChanged();
        }
    }
    void cancel() override
    {
        setBusy(false);
        if (m_gesture.cancel())
            Q_EMIT previewChanged();
    }
    ToolPreview preview() const override { return m_gesture.preview(); }

protected:
    /// @brief A press: starts a rectangle in a slice, or picks a corner in 3D (the tool's
    /// aim()); the second corner finishes the box.
    void pressBox(const ToolEvent &e)
    {
        if (!document()->hasGrid())
            return;
        if (const auto box = m_gesture.press(e, aim(e)))
            boxMade(*box, e);
        setBusy(m_gesture.dragging());
        Q_EMIT previewChanged();
    }
    /// @brief A box is finished, by the event @p e: two corners in 3D, or a rectangle dragged
    /// in a slice (gesture().axis() and start() say where it began).
    virtual void boxMade(const BoxGesture::Box &box, const ToolEvent &e) = 0;
    const BoxGesture &gesture() const { return m_gesture; }

private:
    BoxGesture m_gesture;
};

} // namespace voxsmith
