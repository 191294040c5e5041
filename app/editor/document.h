// The document: one mesh, the voxel grid made from it, the selection and the undo stack.
#pragma once

#include "trianglemesh.h"
#include "voxelgrid.h"
#include "voxelizeoptions.h"

#include <QObject>
#include <QUndoStack>

#include <memory>
#include <optional>

namespace voxsmith {

/// @brief What the user works on. Views read it and listen to changed(); every change a user
/// makes goes through one QUndoCommand on undoStack() (see commands.h).
class Document : public QObject
{
    Q_OBJECT
public:
    enum class Change {
        Mesh,      ///< a new mesh (the grid is cleared)
        Grid,      ///< a whole new grid (voxelized or loaded)
        Voxels,    ///< some voxels changed, within the region given
        Selection, ///< the selected voxel changed
    };
    Q_ENUM(Change)

    explicit Document(QObject *parent = nullptr);

    const TriangleMesh *mesh() const { return m_mesh.get(); }
    const VoxelGrid &grid() const { return m_grid; }
    bool hasGrid() const { return m_grid.spec().isValid(); }
    /// @brief Where the document came from (a mesh or a .vdb), for titles and metadata.
    const QString &sourcePath() const { return m_source; }
    QUndoStack *undoStack() { return &m_undo; }

    /// @brief Replaces the mesh (and drops the grid). Not undoable: it is a new document.
    void setMesh(std::shared_ptr<const TriangleMesh> mesh, const QString &source);
    /// @brief Replaces the grid, keeping the mesh. Not undoable: a new voxelization.
    void setGrid(VoxelGrid grid, const QString &source = QString());
    std::shared_ptr<const TriangleMesh> sharedMesh() const { return m_mesh; }

    const std::optional<glm::ivec3> &selection() const { return m_selection; }
    void select(const std::optional<glm::ivec3> &voxel);

    /// @brief For undo commands only: sets or clears voxels without an undo entry.
    void applyVoxels(const std::vector<std::pair<glm::ivec3, std::optional<VoxelAttributes>>> &voxels);

Q_SIGNALS:
    /// @brief The one change signal. @p lo and @p hi bound the voxels touched (Voxels only).
    void changed(voxsmith::Document::Change what, glm::ivec3 lo, glm::ivec3 hi);

private:
    std::shared_ptr<const TriangleMesh> m_mesh;
    VoxelGrid m_grid;
    QString m_source;
    std::optional<glm::ivec3> m_selection;
    QUndoStack m_undo;
};

} // namespace voxsmith
