// Reading .vdb files through OpenVDB in a helper process (voxsmith-vdb-helper, helperprocess.h):
// a crafted file that overflows a buffer in OpenVDB's decompression, loops or asks for tens of
// gigabytes ends that process, and the caller (the GUI's Open, voxsmith-cli) reports it and keeps
// its own work. The helper reads with openvdbreader.h's in-process functions and writes the file
// description or the grid to the answer file; this side decodes it with every count checked.
#pragma once

#include "error.h"
#include "formats/vdbfileinfo.h"
#include "grid/voxelgrid.h"
#include "helperprocess.h"
#include "interrupter.h"

#include <QString>

#include <cstdint>

namespace voxsmith::vdbhelper {

/// @brief The helper's file name, looked for in the module folders (moduleloader.h).
inline constexpr const char *FileName = "voxsmith-vdb-helper";

/// @brief The helper found by helperprocess::find(), or empty: then OpenVDB runs in-process.
QString helper();

/// @brief The memory a .vdb's grid may take once read, in this process or the helper: half the
/// machine's memory (the grid is held twice on its way, by the helper and by the caller).
std::uint64_t memoryBudget();

/// @brief The helper's limits: memoryBudget() and 2.5 GiB for OpenVDB's own trees; 2 s, and
/// 2 s per MiB past the first of the file and of the voxels it makes (helperprocess::timeLimit()).
helperprocess::Limits limits();

void encode(const Result<VdbFileInfo> &info, helperprocess::Writer &out);
void encode(const Result<VoxelGrid> &grid, helperprocess::Writer &out);
/// @brief Decode what encode() wrote; an Error::Kind::Internal error for anything malformed
/// (a block off the grid, counts that do not add up, a spec that is not valid).
Result<VdbFileInfo> decodeInfo(const char *data, std::size_t size);
Result<VoxelGrid> decodeGrid(const char *data, std::size_t size);

/// @brief What decodeGrid() checks of every grid the helper sends, and readVdb() of one read
/// in this process: a finite, valid spec within GridSpec::MaxResolution (isSoundSpec()), each
/// block at a multiple of 8 on the grid (isPlaced()).
bool isSoundSpec(const GridSpec &spec);
bool isPlaced(const glm::ivec3 &origin, const GridSpec &spec);
bool isSound(const VoxelGrid &grid);

/// @brief What inspectVdb() says of @p path, from the helper at @p helper.
Result<VdbFileInfo> inspect(const QString &helper, const QString &path, Interrupter &interrupter);
/// @brief What readVdb() reads from @p path (grid @p shapeGrid; empty: the default one).
Result<VoxelGrid> read(const QString &helper, const QString &path, const QString &shapeGrid, Interrupter &interrupter);

} // namespace voxsmith::vdbhelper
