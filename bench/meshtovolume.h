// OpenVDB's meshToVolume on our mesh, timed in the same process (the reference peer).
#pragma once

#include "mesh/trianglemesh.h"

#include <QString>

#include <cstdint>

namespace voxsmith::bench {

struct PeerResult
{
    double convertSeconds = 0; ///< mesh in memory to level set
    double writeSeconds = 0;   ///< level set to a .vdb file
    std::uint64_t activeVoxels = 0;
};

/// @brief openvdb::tools::meshToLevelSet with the voxel size of our grid at @p resolution
/// and vdb_tool's default half width of 3 voxels; writes the result to @p path.
PeerResult meshToVolume(const TriangleMesh &mesh, int resolution, const QString &path);

/// @brief The solid as vdb_tool -mesh2ls -ls2fog makes it: meshToLevelSet (half width 3)
/// then sdfToFogVolume (the interior becomes active, mostly as tiles); writes it to @p path.
PeerResult meshToFog(const TriangleMesh &mesh, int resolution, const QString &path);

} // namespace voxsmith::bench
