// The inspector: everything about one voxel, the hovered one or the selected one.
#pragma once

#include "document/document.h"

#include <QDockWidget>

class QLabel;

namespace voxsmith {

/// @brief Shows index, world position, occupancy, colour (swatch and RGBA), normal and the
/// number of samples merged, for the selected voxel, or the hovered one when none is selected.
class InspectorDock : public QDockWidget
{
    Q_OBJECT
public:
    explicit InspectorDock(Document *document, QWidget *parent = nullptr);
    void setHovered(glm::ivec3 voxel, bool valid);
    /// @brief The voxel shown, if any.
    std::optional<glm::ivec3> shown() const { return m_shown; }
    QLabel *field(const QString &name) const;

private:
    void refresh();
    Document *m_document;
    std::optional<glm::ivec3> m_hovered, m_shown;
    QLabel *m_title, *m_index, *m_world, *m_state, *m_swatch, *m_rgba, *m_normal, *m_samples;
};

} // namespace voxsmith
