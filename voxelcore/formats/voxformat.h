// MagicaVoxel .vox files: version 150 written, 150 and 200 read, with the scene graph.
#pragma once

#include "formats/voxelformat.h"
#include "grid/colour.h"

#include <array>

namespace voxsmith {

/// @brief Reads and writes MagicaVoxel .vox files.
///
/// Written: version 150, Z up (the model's up axis turned to Z unless "up" says otherwise),
/// a palette of at most 255 colours (the exact colours when the grid has that few, else
/// k-means in OKLab; or mapped to a given palette file), and the grid split into models of
/// at most 256 a side placed with the scene graph (nTRN/nGRP/nSHP), so that a larger grid
/// opens whole. The scene stands on MagicaVoxel's ground, centred on it; the root transform
/// node's attributes carry the voxel size and the mesh-space position
/// (voxsmith_voxel_size, voxsmith_origin), which other programs ignore and our reader uses to
/// put the voxels back where the mesh is.
///
/// Read: versions 150 and 200, every model of the scene graph with its rotation and
/// translation (or, without a scene graph, every model at the origin), the palette (or
/// MagicaVoxel's default one), unknown chunks skipped. Hostile files give an Input error.
class VoxFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("MagicaVoxel"); }
    QString shortName() const override { return QStringLiteral("vox"); }
    QStringList extensions() const override { return {QStringLiteral("vox")}; }
    int capabilities() const override { return Read | Write; }
    QString description() const override;
    QList<FormatOption> formatOptions() const override;
    int defaultUpAxis(int) const override { return 2; }

    using VoxelFormat::read;
    using VoxelFormat::write;
    Result<VoxelGrid> read(const QString &path, Interrupter &interrupter) override;
    /// @brief The scene's layers (LAYR), each with the models placed in it, on one grid
    /// spec; a file without layers is one.
    Result<std::vector<ReadLayer>> readLayers(const QString &path, Interrupter &interrupter) override;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;

    /// @brief The most voxels a model holds along each side, in MagicaVoxel.
    static constexpr int ModelSize = 256;
    /// @brief MagicaVoxel's world: models are placed within 2048 x 2048 horizontally and 1024 up.
    static constexpr int WorldSize = 2048, WorldHeight = 1024;
    /// @brief MagicaVoxel's default palette, by colour index (entry 0 unused), used when a file has no RGBA chunk.
    static const std::array<Rgba8, 256> &defaultPalette();
    /// @brief The palette of a .vox file (for palette files), entries 1 to 255.
    static Result<std::vector<Rgba8>> readPalette(const QString &path);

private:
    Result<std::vector<ReadLayer>> readScene(const QString &path, Interrupter &interrupter, bool byLayer);
};

} // namespace voxsmith
