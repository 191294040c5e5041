// From what assimp read to a TriangleMesh: the scene graph walked with its transforms, point
// and line meshes counted and dropped, materials, their base colour and diffuse texture
// (embedded ones decoded from memory). Part of the import module and of the fuzz_scene target
// (tests/fuzz/), which feeds it scenes of any shape assimp's validation lets through.
#pragma once

#include "error.h"
#include "interrupter.h"
#include "mesh/meshimporter.h"
#include "mesh/trianglemesh.h"

#include <QImage>
#include <QImageReader>
#include <QString>
struct aiScene;

namespace voxsmith {

/// @brief Converts @p scene, read by assimp from @p path (which places textures named by a
/// relative path) with aiProcess_ValidateDataStructure, aiProcess_Triangulate and
/// aiProcess_SortByPType.
Result<TriangleMesh> convertScene(const aiScene &scene, const QString &path, const MeshImporter::Options &options,
                                  Interrupter &interrupter);

/// @brief A decoded image as a Texture (RGBA8), named @p source; a null one for a null image.
/// Taken by value and converted in place: at most two copies of it are held at once.
Texture textureOf(QImage image, QString source);
/// @brief Decodes @p reader's image into a texture if its texels (4 bytes each, as its header
/// gives them, before any is decoded) fit in @p budgetLeft, which they are then taken from;
/// otherwise a null texture and @p why. Qt's own limit is raised to 1 GB an image.
Texture decodeWithin(QImageReader &reader, const QString &source, std::uint64_t &budgetLeft, QString &why);

} // namespace voxsmith
