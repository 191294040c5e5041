// The import module (libvoxsmith-import.so: assimp and Qt's image decoders), loaded on first
// use. OBJ files without textures never need it, so voxsmith-cli starts without assimp and
// QtGui. See importplugin.cpp for the module's side.
#pragma once

#include "error.h"
#include "interrupter.h"
#include "mesh/meshimporter.h"
#include "mesh/trianglemesh.h"
#include "moduleloader.h"

#include <QString>
#include <QStringList>


namespace voxsmith::importmodule {

/// @brief Reads a mesh with assimp, in the import helper process (importhelper.h) when it is
/// installed and $VOXSMITH_IMPORT_IN_PROCESS is not set, else in this process; an
/// Error::Kind::Unsupported error if the module is missing.
Result<TriangleMesh> loadMesh(const QString &path, const MeshImporter::Options &options, Interrupter &interrupter);

/// @brief Reads a mesh with assimp in this process (what the helper itself runs).
Result<TriangleMesh> loadInProcess(const QString &path, const MeshImporter::Options &options, Interrupter &interrupter);

/// @brief assimp's file name patterns ("*.fbx", ...); empty if the module is missing.
QStringList meshExtensions();

/// @brief Decodes an image file (PNG, JPEG, BMP, TGA...) into a texture (never a null one),
/// if its texels fit in @p budgetLeft (bytes, taken from it; decodeWithin()); an Error of kind
/// Input if it cannot be decoded or does not fit, Unsupported if the module is missing. The
/// message is a reason to put after the file's name ("it could not be decoded").
Result<Texture> loadImage(const QString &path, std::uint64_t &budgetLeft);

/// @brief The same for an image file's bytes, read already (a file Qt cannot name: see
/// objreader.cpp); the texture's source is @p source.
Result<Texture> loadImageData(const QByteArray &data, const QString &source, std::uint64_t &budgetLeft);

} // namespace voxsmith::importmodule
