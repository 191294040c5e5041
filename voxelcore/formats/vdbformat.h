// OpenVDB files. Writing needs no OpenVDB (vdbformat.cpp writes the format itself); reading is
// OpenVDB's, from the voxsmith::openvdb library: see installOpenVdbReader() in openvdbreader.h.
#pragma once

#include "formats/vdbfileinfo.h"
#include "formats/voxelformat.h"

#include <functional>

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
/// uniform linear transform. Reading and level sets need OpenVDB: programs that link it call
/// installOpenVdbReader() (openvdbreader.h); voxsmith-cli instead loads the OpenVDB module
/// (libvoxsmith-openvdb.so) the first time it reads a .vdb or writes a level set. That keeps
/// libopenvdb, about 45 ms of dynamic linking, out of every other conversion.
class VdbFormat final : public VoxelFormat
{
public:
    QString name() const override { return QStringLiteral("OpenVDB"); }
    QString shortName() const override { return QStringLiteral("vdb"); }
    QStringList extensions() const override { return {QStringLiteral("vdb")}; }
    int capabilities() const override { return Read | Write; }
    QString description() const override;
    /// @brief "vdb": fog (density, colour and normal grids) or levelset (a narrow-band signed
    /// distance grid "surface" in mesh units, from the mesh when there is one, else from the voxels).
    /// "vdb-layers": merged (the grid given: the visible layers) or separate (a fog grid set per
    /// layer of WriteOptions::layers, as writeSets() and layerSets() lay out a document's).
    QList<FormatOption> formatOptions() const override;

    using VoxelFormat::read;
    using VoxelFormat::write;
    Result<VoxelGrid> read(const QString &path, Interrupter &interrupter) override;
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                              Interrupter &interrupter) override;

    /// @brief One set of grids in a file: @p grid's density, Cd, normal and (exactAttributes())
    /// attribute grids, named after @p prefix ("" for a file's first set, what other programs
    /// read; a document's other layers have "name/").
    struct GridSet
    {
        std::string prefix;
        const VoxelGrid *grid = nullptr;
    };
    /// @brief Writes several grid sets (of one spec) to one fog file, all or nothing: a
    /// document's layers. The file's metadata is the first grid's; the model's up axis is kept.
    Result<void> writeSets(const std::vector<GridSet> &sets, const QString &path, Interrupter &interrupter) const;
    /// @brief The grid set names of @p layers (bottom first): "" for the first, what other
    /// programs read, then each layer's name and "/" ("/" in a name kept, a name that comes
    /// twice numbered); and in @p list the value of the file's `voxsmith_layers` metadata
    /// (JSON: each layer's name, set, shown, locked and source mesh), which Voxsmith opens as layers.
    static std::vector<std::string> layerSets(const std::vector<WriteLayer> &layers, QString &list);
    /// @brief The file metadata key that lists a document's layers.
    static constexpr const char *LayersKey = "voxsmith_layers";
    /// @brief A layer as `voxsmith_layers` lists it: its name, its grid set's prefix, the mesh
    /// it was voxelized from, shown, locked.
    struct LayerEntry
    {
        QString name, prefix, source;
        bool visible = true, locked = false;
    };
    /// @brief The layers the file @p metadata lists (empty: one layer, the file's grid; also
    /// for a list whose first layer is not the file's own set).
    static std::vector<LayerEntry> layerList(const QMap<QString, QString> &metadata);
    /// @brief The file's layers, bottom first: a layered file's (layerList()) each read from
    /// its set, on the first's voxels (the first keeps the file's metadata), else the grid
    /// read() gives as one layer. Reading the sets needs voxsmith-vdb-helper.
    Result<std::vector<ReadLayer>> readLayers(const QString &path, Interrupter &interrupter) override;
    /// @brief The grids of @p list's layers past the first, each read by @p read from its
    /// shape grid's name, checked to lie on @p first (the first layer's spec); their metadata
    /// cleared (the first keeps the file's).
    static Result<std::vector<VoxelGrid>> readLayerSets(const QString &path, const GridSpec &first, const std::vector<LayerEntry> &list,
                                                        const std::function<Result<VoxelGrid>(const QString &)> &read);

    /// @brief Whether write() adds the "voxsmith_attributes" grid (documents do).
    void setExactAttributes(bool on) { m_exact = on; }
    bool exactAttributes() const { return m_exact; }
    /// @brief The name of the grid that setExactAttributes() adds.
    static constexpr const char *AttributesGrid = "voxsmith_attributes";
    /// @brief The level set's half width in voxels on each side of the surface.
    static constexpr float LevelSetHalfWidth = 3.0f;

    /// @brief What OpenVDB itself does for this format (openvdbreader.h installs them; without
    /// that, the OpenVDB module is loaded on first use).
    struct OpenVdb
    {
        /// Reads @p path into a grid (a cancelled read: an Error of kind Cancelled).
        Result<VoxelGrid> (*read)(const QString &path, Interrupter &interrupter) = nullptr;
        /// Writes a level set of @p grid's spec to @p device: from the triangles when
        /// @p positions is not null (already in the file's axes), else from the voxels
        /// (a cancelled run: an Error of kind Cancelled). Returns how the inside was told
        /// where the user may want to know (a mesh with holes), else nothing.
        Result<QString> (*writeLevelSet)(const VoxelGrid &grid, const std::vector<glm::vec3> *positions,
                                         const std::vector<std::uint32_t> *indices, float halfWidth, QIODevice &device,
                                         Interrupter &interrupter) = nullptr;
        /// What the file's header and grid descriptors say, no voxels read.
        Result<VdbFileInfo> (*inspect)(const QString &path) = nullptr;
    };
    /// @brief What @p path's header and grid descriptors say (its grids, their types, its
    /// metadata), through OpenVDB's side (openVdb()).
    static Result<VdbFileInfo> inspect(const QString &path);
    /// @brief Installs OpenVDB's side (thread-safe; installOpenVdbReader() calls it).
    static void setOpenVdb(const OpenVdb &functions);
    /// @brief OpenVDB's side, loading the OpenVDB module if nothing was installed; an Error
    /// (Unsupported, or Internal for a broken module) when neither is there.
    static Result<OpenVdb> openVdb();

private:
    /// @brief write() with `vdb-layers separate`: a grid set per layer of @p options, listed
    /// in `voxsmith_layers`.
    Result<WriteReport> writeLayerSets(const WriteOptions &options, const QString &path, Interrupter &interrupter) const;
    bool m_exact = false;
};

} // namespace voxsmith
