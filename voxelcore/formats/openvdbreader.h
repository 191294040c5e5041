// Reading .vdb files with OpenVDB: the voxsmith::openvdb library, the one place OpenVDB
// headers are included outside the tests and the benchmark.
#pragma once

#include "error.h"
#include "interrupter.h"
#include "formats/vdbfileinfo.h"
#include "formats/vdbformat.h"
#include "grid/voxelgrid.h"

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
/// @brief VdbFormat::OpenVdb::writeLevelSet, with OpenVDB's mesh-to-volume tools, signed by
/// the solid fill's inside test where the mesh has holes (SolidFill::insideCells()). OpenVDB's
/// exceptions stop here: a cancelled run is an Error of kind Cancelled, no memory is Limit, a
/// mesh with holes that encloses nothing is Input, anything else (OpenVDB's refusals,
/// @p device failing) is Output.
Result<QString> writeOpenVdbLevelSet(const VoxelGrid &grid, const std::vector<glm::vec3> *positions, const std::vector<std::uint32_t> *indices,
                                     float halfWidth, QIODevice &device, Interrupter &interrupter);

/// @brief Reads the header, metadata and grid descriptors of @p path: in the .vdb helper
/// (vdbhelper.h) where there is one, else in this process (inspectVdbInProcess()).
Result<VdbFileInfo> inspectVdb(const QString &path);
/// @brief The same, cancelled by @p interrupter (in the helper; in this process it takes milliseconds).
Result<VdbFileInfo> inspectVdb(const QString &path, Interrupter &interrupter);

/// @brief Reads @p path into a grid: in the .vdb helper where there is one, else in this
/// process (readVdbInProcess()). A cancelled read is an Error of kind Cancelled.
Result<VoxelGrid> readVdb(const QString &path, const QString &shapeGrid, Interrupter &interrupter);

/// @brief inspectVdb() with OpenVDB in this process (what the helper runs).
Result<VdbFileInfo> inspectVdbInProcess(const QString &path);

/// @brief readVdb() with OpenVDB in this process (what the helper runs).
///
/// The voxels are those of @p shapeGrid (empty: VdbFileInfo::defaultShapeGrid()): its
/// active voxels, active tiles expanded, or for a level set the voxels inside or on the
/// surface that touch the outside (a shell, as a voxelized mesh is). Colours come from a
/// Cd, color or colour vector grid, normals from a normal or N grid, and in Voxsmith's own
/// documents every attribute bit for bit from the attributes grid. A grid that would take
/// more than vdbhelper::memoryBudget() once read is refused before its voxels are.
Result<VoxelGrid> readVdbInProcess(const QString &path, const QString &shapeGrid, Interrupter &interrupter);

} // namespace voxsmith
