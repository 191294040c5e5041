// OpenVDB files. Writing needs no OpenVDB (vdbformat.cpp writes the format itself); reading is
// OpenVDB's, from the voxsmith::openvdb library: see installOpenVdbReader() in openvdbreader.h.
#pragma once

#include "formats/voxelformat.h"

namespace voxsmith {

/// @brief Reads and writes .vdb files.
///
/// Written grids: "density" (FloatGrid fog volume, 1 in occupied voxels, background 0),
/// "Cd" (Vec3SGrid, linear RGB in [0, 1]) when the grid has colour, "normal" (Vec3SGrid)
/// when it has normals. The transform maps index (i, j, k) to the voxel's centre in mesh
/// units. File metadata carries the source file, resolution, backend, raster mode, voxel
/// mode and the Voxsmith version. The file is what OpenVDB 10's own writer makes of the same
/// grids (the tests compare the bytes), written leaf by leaf without building an OpenVDB tree.
///
/// With setExactAttributes(), a fourth grid, "voxsmith_attributes" (Vec3IGrid), holds each
/// voxel's attributes bit for bit (packed sRGB colour and alpha, octahedral normal code,
/// sample count): what a Voxsmith document needs to reopen exactly. Other programs see an
/// extra integer vector grid and the usual three.
///
/// Reading accepts any file with a scalar "density" grid (or the first float grid) and a
/// uniform linear transform. It needs OpenVDB: programs that read call installOpenVdbReader()
/// (openvdbreader.h) first, and until then Read is not among the capabilities. That keeps
/// libopenvdb, about 45 ms of dynamic linking, out of voxsmith-cli.
class VdbFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("OpenVDB"); }
    QString shortName() const override { return QStringLiteral("vdb"); }
    QStringList extensions() const override { return {QStringLiteral("vdb")}; }
    int capabilities() const override;

    using VoxelFormat::read;
    using VoxelFormat::write;
    std::unique_ptr<VoxelGrid> read(const QString &path, Interrupter &interrupter) override;
    bool write(const VoxelGrid &grid, const QString &path, Interrupter &interrupter) override;

    /// @brief Whether write() adds the "voxsmith_attributes" grid (documents do).
    void setExactAttributes(bool on) { m_exact = on; }
    bool exactAttributes() const { return m_exact; }
    /// @brief The name of the grid that setExactAttributes() adds.
    static constexpr const char *AttributesGrid = "voxsmith_attributes";

    /// @brief Reads @p path into a grid, or returns null with @p error set.
    using ReadFunction = std::unique_ptr<VoxelGrid> (*)(const QString &path, Interrupter &interrupter, QString &error);
    /// @brief Installs the reader (thread-safe; installOpenVdbReader() calls it).
    static void setReader(ReadFunction reader);
    static ReadFunction reader();

    /// @brief The most voxels read() accepts from one file, so a hostile file cannot make it
    /// allocate without bound.
    static constexpr std::uint64_t MaxReadVoxels = 1ull << 31;

private:
    bool m_exact = false;
};

} // namespace voxsmith
