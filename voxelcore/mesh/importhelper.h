// Importing through assimp in a helper process (voxsmith-import-helper, helperprocess.h): a
// file that crashes, hangs or exhausts assimp costs that process, not the program and the
// user's work. The helper reads the mesh with the import module and writes it to the answer
// file, which the caller maps and decodes. See INTERNALS.md, "Helper processes".
#pragma once

#include "error.h"
#include "helperprocess.h"
#include "interrupter.h"
#include "mesh/meshimporter.h"
#include "mesh/trianglemesh.h"

#include <QString>

#include <cstdint>

namespace voxsmith::importhelper {

/// @brief The helper's file name, looked for in the module folders (moduleloader.h).
inline constexpr const char *FileName = "voxsmith-import-helper";

/// @brief Encodes a mesh, or the error that stands for it, for the trip back from the helper.
void encode(const Result<TriangleMesh> &result, helperprocess::Writer &out);

/// @brief Decodes what encode() wrote; an Error::Kind::Internal error for anything malformed.
Result<TriangleMesh> decode(const char *data, std::size_t size);

/// @brief The limits the helper runs under for a file of @p fileBytes: 2.5 GiB and 32 bytes
/// per byte of file; 2 s, and 2 s per MiB past the first of all it reads, the files the
/// file names included (helperprocess::timeLimit()).
helperprocess::Limits limitsFor(std::uint64_t fileBytes);

/// @brief Reads @p path with assimp in the helper at @p helper, under limitsFor(): its mesh, its
/// error, or an error that says how the helper failed (a signal, a time-out, its memory).
Result<TriangleMesh> load(const QString &helper, const QString &path, const MeshImporter::Options &options,
                          Interrupter &interrupter);

} // namespace voxsmith::importhelper
