// Reading .vdb files with OpenVDB: the voxsmith::openvdb library, the one place OpenVDB
// headers are included outside the tests and the benchmark.
#pragma once

#include "error.h"
#include "interrupter.h"
#include "formats/vdbformat.h"
#include "grid/voxelgrid.h"

#include <QMap>
#include <QString>

#include <cstdint>
#include <memory>
#include <vector>

namespace voxsmith {

/// @brief Lets VdbFormat read files, through OpenVDB (idempotent, thread-safe, cheap:
/// OpenVDB itself is initialized on the first read).
///
/// Programs that link OpenVDB (the GUI, the tests) call this once at start-up; voxsmith-cli
/// does not link it and loads the OpenVDB module instead, when a .vdb is read or a level set written.
void installOpenVdbReader();
/// @brief What installOpenVdbReader() installs (the OpenVDB module hands the same out).
VdbFormat::OpenVdb openVdbFunctions();
/// @brief VdbFormat::OpenVdb::writeLevelSet, with OpenVDB's mesh-to-volume tools.
bool writeOpenVdbLevelSet(const VoxelGrid &grid, const std::vector<glm::vec3> *positions, const std::vector<std::uint32_t> *indices,
                          float halfWidth, QIODevice &device, Interrupter &interrupter, QString &error);

/// @brief One grid of a .vdb file, as the file describes it (no voxels are read).
struct VdbGridInfo
{
    /// @brief What the grid can be to Voxsmith.
    enum class Role {
        Shape,      ///< a float, double, integer, bool or mask grid: its voxels can be the document's
        Colour,     ///< a vector grid named Cd, color or colour: voxel colours (linear RGB)
        Normal,     ///< a vector grid named normal or N
        Attributes, ///< Voxsmith's exact attributes (VdbFormat::AttributesGrid)
        None,       ///< anything else (velocities, points, ...): ignored
    };
    QString name;
    QString valueType; ///< OpenVDB's name of the value type: float, double, bool, mask, int32, vec3s...
    QString gridClass; ///< "fog volume", "level set" or empty
    std::uint64_t activeVoxels = 0; ///< from the file's statistics; 0 when it has none
    Role role = Role::None;
};

/// @brief What a .vdb file holds, from its header and grid descriptors.
struct VdbFileInfo
{
    QMap<QString, QString> metadata; ///< the file's metadata, as text
    std::vector<VdbGridInfo> grids;

    /// @brief Whether Voxsmith saved it as a document (File > Save), not exported it.
    bool isDocument() const { return metadata.contains(QStringLiteral("voxsmith_document")); }
    /// @brief The grids that can give the voxels, in file order.
    std::vector<VdbGridInfo> shapeGrids() const;
    /// @brief The grid read when none is named: "density" if it can be, else the first shape grid.
    QString defaultShapeGrid() const;
    /// @brief Why no grid can give the voxels, naming each grid and its type, for the user.
    QString whyNoShape() const;
};

/// @brief Reads the header, metadata and grid descriptors of @p path.
Result<VdbFileInfo> inspectVdb(const QString &path);

/// @brief Reads @p path into a grid, or returns null with @p error set.
///
/// The voxels are those of @p shapeGrid (empty: VdbFileInfo::defaultShapeGrid()): its
/// active voxels, active tiles expanded, or for a level set the voxels inside or on the
/// surface that touch the outside (a shell, as a voxelized mesh is). Colours come from a
/// Cd, color or colour vector grid, normals from a normal or N grid, and in Voxsmith's own
/// documents every attribute bit for bit from the attributes grid.
std::unique_ptr<VoxelGrid> readVdb(const QString &path, const QString &shapeGrid, Interrupter &interrupter, QString &error);

} // namespace voxsmith
