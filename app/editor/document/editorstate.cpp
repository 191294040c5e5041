#include "document/editorstate.h"

#include <algorithm>

namespace voxsmith {

namespace {
template<typename T>
bool assign(T &member, const T &value)
{
    if (member == value)
        return false;
    member = value;
    return true;
}
} // namespace

void EditorState::setTool(const QString &id) { if (assign(m_tool, id)) Q_EMIT changed(); }
void EditorState::setBrushSize(int n) { if (assign(m_brushSize, std::clamp(n, 1, MaxBrush))) Q_EMIT changed(); }
void EditorState::setBrushShape(Shape s) { if (assign(m_shape, s)) Q_EMIT changed(); }
void EditorState::setMirror(int axes) { if (assign(m_mirror, axes & 7)) Q_EMIT changed(); }
void EditorState::setBoxMode(Mode m) { if (assign(m_boxMode, m)) Q_EMIT changed(); }
void EditorState::setBoxDepth(int n) { if (assign(m_boxDepth, std::clamp(n, 1, 4096))) Q_EMIT changed(); }
void EditorState::setFillMode(Mode m) { if (assign(m_fillMode, m == Mode::Add ? Mode::Paint : m)) Q_EMIT changed(); }
void EditorState::setFillConnectivity(int n) { if (assign(m_connectivity, n == 26 ? 26 : 6)) Q_EMIT changed(); }
void EditorState::setFillTolerance(int t) { if (assign(m_tolerance, std::clamp(t, -1, 255))) Q_EMIT changed(); }
void EditorState::setFillInPlane(bool on) { if (assign(m_inPlane, on)) Q_EMIT changed(); }
void EditorState::setShapeKind(ShapeKind k) { if (assign(m_shapeKind, k)) Q_EMIT changed(); }
void EditorState::setShapeHollow(bool on) { if (assign(m_shapeHollow, on)) Q_EMIT changed(); }
void EditorState::setSelectMode(SelectMode m) { if (assign(m_selectMode, m)) Q_EMIT changed(); }
void EditorState::setSelectConnectivity(int n) { if (assign(m_selectConnectivity, n == 26 ? 26 : 6)) Q_EMIT changed(); }
void EditorState::setSelectTolerance(int t) { if (assign(m_selectTolerance, std::clamp(t, -1, 255))) Q_EMIT changed(); }

void EditorState::setColour(Rgba8 c)
{
    m_recent.removeAll(c);
    m_recent.prepend(c);
    while (m_recent.size() > MaxRecent)
        m_recent.removeLast();
    m_colour = c;
    Q_EMIT changed();
}

} // namespace voxsmith
