#include "document.h"

#include <glm/common.hpp>

namespace voxsmith {

Document::Document(QObject *parent) : QObject(parent) {}

void Document::setMesh(std::shared_ptr<const TriangleMesh> mesh, const QString &source)
{
    m_mesh = std::move(mesh);
    m_grid = VoxelGrid();
    m_source = source;
    m_selection.reset();
    m_undo.clear();
    Q_EMIT changed(Change::Mesh, {}, {});
}

void Document::setGrid(VoxelGrid grid, const QString &source)
{
    m_grid = std::move(grid);
    if (!source.isEmpty()) {
        m_source = source;
        m_mesh.reset(); // a loaded .vdb has no mesh
    }
    m_selection.reset();
    m_undo.clear();
    Q_EMIT changed(Change::Grid, {}, {});
}

void Document::select(const std::optional<glm::ivec3> &voxel)
{
    if (voxel == m_selection)
        return;
    m_selection = voxel;
    Q_EMIT changed(Change::Selection, voxel.value_or(glm::ivec3(0)), voxel.value_or(glm::ivec3(0)));
}

void Document::applyVoxels(const std::vector<std::pair<glm::ivec3, std::optional<VoxelAttributes>>> &voxels)
{
    if (voxels.empty())
        return;
    glm::ivec3 lo(0x7fffffff), hi(-0x7fffffff);
    VoxelGrid::Accessor acc = m_grid.accessor();
    for (const auto &[p, a] : voxels) {
        if (a)
            acc.setVoxel(p, *a);
        else
            acc.clearVoxel(p);
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    Q_EMIT changed(Change::Voxels, lo, hi);
}

} // namespace voxsmith
