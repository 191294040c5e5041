// Reads any mesh file into a TriangleMesh: our own reader for OBJ, assimp (in the import module,
// importmodule.h, loaded on first use) for every other format.
#pragma once

#include <cstdint>

#include "error.h"
#include "interrupter.h"
#include "mesh/trianglemesh.h"

#include <QByteArray>
#include <QDir>
#include <QString>
#include <QStringList>

namespace voxsmith {

/// @brief Imports meshes. Node transforms are applied, polygons triangulated, points and
/// lines dropped (and counted), textures loaded once into memory.
class MeshImporter
{
public:
    struct Options
    {
        bool loadTextures = true;  ///< false skips texture files and embedded images
        bool forceAssimp = false;  ///< true uses assimp even where a faster reader exists
        /// The most a mesh's textures may take decoded, all together (4 bytes a texel); 0:
        /// textureBudget()'s default. A texture past it is not used (a warning says so).
        std::uint64_t textureBytes = 0;
        /// true: the files a mesh names (material libraries, textures, a glTF's buffers and
        /// images) are read from any folder; by default only from the mesh's folder and below.
        bool anyFolder = false;
    };
    /// @brief @p options' texture budget: its textureBytes, else a quarter of the machine's
    /// memory (1 GiB where it is unknown).
    static std::uint64_t textureBudget(const Options &options);

    /// @brief Loads @p path. Errors (missing, empty, unreadable, no triangles) come back as
    /// values; warnings (dropped primitives, missing textures) land in the mesh's report().
    static Result<TriangleMesh> load(const QString &path, const Options &options,
                                     Interrupter &interrupter);
    static Result<TriangleMesh> load(const QString &path)
    {
        NullInterrupter none;
        return load(path, Options{}, none);
    }

    /// @brief File name patterns assimp can read, e.g. "*.obj", for file dialogs.
    static QStringList nameFilters();
    /// @brief Whether a file name has an extension assimp knows.
    static bool isMeshFile(const QString &path);
    /// @brief Whether @p canonicalPath (a file's canonical path, as bytes: names that are not
    /// UTF-8 too) lies in @p dir or below: the rule for the files a mesh names, unless
    /// Options::anyFolder lifts it.
    static bool liesWithin(const QDir &dir, const QByteArray &canonicalPath);
    /// @brief The axis that is up in files like @p path: 2 (Z) for the 3D-printing formats
    /// (STL, 3MF, AMF), 1 (Y) for the rest (glTF and OBJ by definition, Collada as assimp
    /// converts it, FBX, PLY and OFF scans by custom).
    static int upAxisOf(const QString &path);
};

} // namespace voxsmith
