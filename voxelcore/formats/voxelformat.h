// One interface for every voxel file format, like Tiled's map format plugins.
#pragma once

#include "error.h"
#include "interrupter.h"
#include "grid/voxelgrid.h"

#include <QIODevice>
#include <QMap>
#include <QString>
#include <QStringList>

#include <functional>
#include <memory>
#include <optional>
#include <vector>

namespace voxsmith {

class TriangleMesh;

/// @brief A choice a format offers when writing: the CLI's `--KEY VALUE`, a row of the GUI's
/// Export As dialog. Every format takes the common ones (commonWriteOptions()).
struct FormatOption
{
    QString key;          ///< CLI option name without the dashes, e.g. "up"
    QString label;        ///< GUI label, e.g. "Up axis in the file"
    QString help;         ///< one line for `voxsmith-cli --help` and `voxsmith-cli formats`
    QString tip;          ///< the GUI's tooltip: the same in the GUI's words (no option values)
    QStringList values;   ///< the values it takes; empty: a file name
    QStringList valueLabels; ///< GUI wording of each value (same order as values)
    QString defaultValue; ///< empty: the format decides (help says how)
    bool layersOnly = false; ///< a choice about WriteOptions::layers: the GUI offers it for documents of several layers
    /// @brief Whether @p value is one this option takes.
    bool accepts(const QString &value) const { return values.isEmpty() ? !value.isEmpty() : values.contains(value); }
};

/// @brief What a write gets besides the grid.
/// @brief One layer of a document, for a format that keeps layers (.vox).
struct WriteLayer
{
    QString name;
    bool visible = true;
    const VoxelGrid *grid = nullptr; ///< on the spec of the grid written
    bool locked = false;             ///< (kept in a Voxsmith document)
    QString source{};                ///< the mesh file it was voxelized from, absolute, or empty (kept in a Voxsmith document)
};

/// @brief A layer as a reader found it (VoxelFormat::readLayers()).
struct ReadLayer
{
    QString name;
    bool visible = true;
    VoxelGrid grid;
    bool locked = false; ///< (a Voxsmith document's)
    QString source{};    ///< the mesh it was voxelized from, where the file says (a Voxsmith document's)
};

/// @brief What @p layers show: the visible ones merged, bottom first, the upper one's voxels
/// over (VoxelGrid::overlay()); the first layer's spec and metadata.
VoxelGrid visibleLayersMerged(const std::vector<ReadLayer> &layers);

struct WriteOptions
{
    QMap<QString, QString> values; ///< option key -> value; absent keys take their defaults
    /// A document's layers, bottom first, when it has several: a format that keeps layers
    /// writes them (hidden ones marked so); the others write the grid given, the visible
    /// layers merged.
    std::vector<WriteLayer> layers;
    /// The mesh the grid was voxelized from, when there is one: a level set is then measured
    /// from the mesh, not from the voxels.
    const TriangleMesh *mesh = nullptr;
    QString value(const QString &key) const { return values.value(key); }
};

/// @brief What a successful write says: other files it wrote, things the user should know.
struct WriteReport
{
    QStringList files;    ///< every file written, the main one first
    QStringList warnings; ///< e.g. a .vox scene larger than MagicaVoxel shows
    QStringList notes;    ///< what was done that the user may want to know (the palette's error)
};

/// @brief What a read found to say about a file beyond its voxels (VoxelFormat::lastRead()):
/// facts for `voxsmith-cli info` (the .vox models, the palette), and what was wrong with a
/// file that still opened, with what was assumed.
struct ReadReport
{
    QList<std::pair<QString, QString>> details; ///< label (lower case), value, in order
    QStringList warnings;
};

/// @brief A voxel file format: reads and/or writes VoxelGrids.
///
/// Every operation returns a Result (the core's one error convention). Readers face hostile
/// files: anything they cannot make sense of is an Error::Kind::Input, never a crash or an
/// allocation without bound (VoxelFormat::MaxReadVoxels). Writers never leave a half-written
/// file: they write to a temporary file in the target folder and rename it over the target
/// only when everything was written (writeFile()).
///
/// Formats register themselves (VOXSMITH_REGISTER_FORMAT in their .cpp); FormatRegistry
/// finds them there.
class VoxelFormat
{
public:
    enum Capability { Read = 1, Write = 2 };
    virtual ~VoxelFormat() = default;

    /// @brief Human-readable name, e.g. "OpenVDB".
    virtual QString name() const = 0;
    /// @brief Short identifier for the CLI and settings, e.g. "vdb".
    virtual QString shortName() const = 0;
    /// @brief File extensions without the dot, lower case; the first is the default.
    virtual QStringList extensions() const = 0;
    virtual int capabilities() const = 0;
    /// @brief One line: what the format is for, for `voxsmith-cli formats` and the GUI.
    virtual QString description() const = 0;
    /// @brief The options write() takes beyond the common ones, in display order.
    virtual QList<FormatOption> formatOptions() const { return {}; }
    /// @brief formatOptions() after commonWriteOptions().
    QList<FormatOption> writeOptions() const;
    /// @brief The up axis (1 = Y, 2 = Z) a file gets when the user does not choose one.
    /// Most formats keep the model's own; MagicaVoxel files are Z up.
    virtual int defaultUpAxis(int modelUpAxis) const { return modelUpAxis; }

    /// @brief Reads a grid from @p path.
    virtual Result<VoxelGrid> read(const QString &path, Interrupter &interrupter);
    /// @brief Reads @p path as layers, for formats that keep them (.vox); the others give
    /// read()'s grid as one layer named after the file.
    virtual Result<std::vector<ReadLayer>> readLayers(const QString &path, Interrupter &interrupter);
    /// @brief Writes @p grid to @p path, leaving any existing file at @p path untouched on failure.
    virtual Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options,
                                      Interrupter &interrupter);

    /// @brief What the last read() or readLayers() of this instance found (empty before one).
    const ReadReport &lastRead() const { return m_lastRead; }

    Result<VoxelGrid> read(const QString &path) { NullInterrupter n; return read(path, n); }
    Result<WriteReport> write(const VoxelGrid &grid, const QString &path, const WriteOptions &options = {})
    {
        NullInterrupter n;
        return write(grid, path, options, n);
    }

    /// @brief A file dialog filter, e.g. "OpenVDB (*.vdb)".
    QString nameFilter() const;

    /// @brief Options every format takes: "up" (the file's up axis).
    static QList<FormatOption> commonWriteOptions();
    /// @brief The most voxels a reader accepts from one file, so a hostile file cannot make
    /// it allocate without bound.
    static constexpr std::uint64_t MaxReadVoxels = 1ull << 31;

    /// @name The memory budget every reader keeps (.vdb, .vox, .binvox): what the grid will
    /// take is estimated from the file before any voxel is read (gridBytes()), and a file over
    /// readBudget() is refused with both figures (overBudget()).
    /// @{
    /// @brief Half the machine's memory (4 GiB where it is unknown), or what setReadBudget() set.
    static std::uint64_t readBudget();
    /// @brief Sets readBudget() for this process (0: half the memory again), for tests.
    static void setReadBudget(std::uint64_t bytes);
    /// @brief What a grid of @p voxels, each with attributes of its own, in @p blocks 8^3
    /// blocks takes, about: 12 bytes a voxel and 200 a block (reading then holds 1.0 to 1.2
    /// times it, readersKeepTheMemoryBudget: the blocks' vectors grow by doubling).
    static double gridBytes(std::uint64_t voxels, std::uint64_t blocks) { return 12.0 * double(voxels) + 200.0 * double(blocks); }
    /// @brief Empty when a grid of @p voxels in @p blocks fits readBudget(); else why not, for
    /// the user: how much it would take and how much a grid may.
    static QString overBudget(std::uint64_t voxels, std::uint64_t blocks);
    /// @}

protected:
    ReadReport m_lastRead; ///< what readers fill in as they read
};

/// @brief The formats that registered themselves.
class FormatRegistry
{
public:
    using Factory = std::function<std::unique_ptr<VoxelFormat>()>;
    /// @brief Adds a format; @p order sorts menus and lists (VOXSMITH_REGISTER_FORMAT calls it).
    static bool add(int order, Factory factory);

    /// @brief A fresh instance of every registered format, in menu order.
    static std::vector<std::unique_ptr<VoxelFormat>> all();
    /// @brief A fresh instance of the format whose extension matches @p path, or nullptr.
    static std::unique_ptr<VoxelFormat> forPath(const QString &path, VoxelFormat::Capability need);
    /// @brief A fresh instance of the format called @p shortName, or nullptr.
    static std::unique_ptr<VoxelFormat> forName(const QString &shortName);
    /// @brief Extensions of formats with @p need, for messages ("vdb").
    static QStringList extensions(VoxelFormat::Capability need);
};

#define VOXSMITH_REGISTER_FORMAT(Class, order)                                                                         \
    namespace {                                                                                                        \
    [[maybe_unused]] const bool registered##Class =                                                                    \
        ::voxsmith::FormatRegistry::add(order, [] { return std::unique_ptr<::voxsmith::VoxelFormat>(new Class); });    \
    }

/// @brief Writes a file all or nothing: @p body writes to a temporary file in the target's
/// folder, which replaces @p path only when @p body returned without throwing. @p body may
/// throw std::runtime_error (the message reaches the user), WriteCancelled or std::bad_alloc.
Result<void> writeFile(const QString &path, const std::function<void(QIODevice &)> &body);
/// @brief One file of a set for writeFiles().
struct FileBody
{
    QString path;
    std::function<void(QIODevice &)> body;
};
/// @brief Writes files that belong together (a mesh, its material and its texture) all or
/// nothing: each body writes to a temporary file beside its target, and only when every one
/// is written in full are they put in place, in the order given (the file that names the
/// others last). A failure, a cancel, a full disk or a file-size limit replaces none of them:
/// the old set stays whole. The temporaries are unnamed until then (O_TMPFILE), so a kill
/// while writing leaves nothing behind; all are on the disk before the first rename, and the
/// renames follow one another with nothing between: only a kill in that fraction of a
/// millisecond can split a set.
Result<void> writeFiles(const std::vector<FileBody> &files);
/// @brief Whether @p path can take a new file: a regular file or a new name (never a device,
/// pipe, socket or folder, symbolic links followed) in a folder that exists and is writable,
/// and not one of @p inputs. writeFile() checks it; the CLI checks it before any work starts.
Result<void> checkOutputPath(const QString &path, const QStringList &inputs = {});
/// @brief Thrown by writers when the interrupter asks them to stop.
struct WriteCancelled {};
/// @brief Writes @p bytes to @p device or throws std::runtime_error.
void writeAll(QIODevice &device, const char *bytes, std::size_t size);
inline void writeAll(QIODevice &device, const std::string &bytes) { writeAll(device, bytes.data(), bytes.size()); }
/// @brief Writes @p buffer to @p device and empties it once it holds over a MiB (writers
/// build their bytes in a buffer and call this as they go). Returns whether it wrote: a
/// good moment to ask the interrupter.
bool flushWhenFull(QIODevice &device, std::string &buffer);
/// @brief Appends @p value's bytes as they are in memory (little-endian on every target).
template<typename T>
void put(std::string &out, const T &value)
{
    out.append(reinterpret_cast<const char *>(&value), sizeof value);
}

/// @brief The grid turned so that its up axis @p fromUp (1 = Y, 2 = Z) becomes @p toUp, the
/// way Blender imports a Y-up file (x, y, z) -> (x, -z, y), and back. Normals turn with it.
/// World positions turn with the grid: the voxels stay where the mesh is, in the new axes.
VoxelGrid reorientGrid(const VoxelGrid &grid, int fromUp, int toUp);
/// @brief The grid metadata that holds the model's up axis, "Y" or "Z".
inline const char *const UpAxisKey = "voxsmith_up_axis";
/// @brief "Y" or "Z" for up axis 1 or 2.
inline QString upAxisName(int axis) { return axis == 2 ? QStringLiteral("Z") : QStringLiteral("Y"); }
/// @brief The up axis (1 or 2) the grid's model has, from its UpAxisKey metadata; Y when unknown.
int modelUpAxis(const VoxelGrid &grid);
/// @brief Records @p axis (1 or 2) as the up axis of @p grid's model.
void setModelUpAxis(VoxelGrid &grid, int axis);
/// @brief Whether @p grid's file said which axis is up (UpAxisKey is set).
bool hasDeclaredUpAxis(const VoxelGrid &grid);
/// @brief The up axis of the program named by a .vdb's `creator` metadata, where it is
/// known: Blender's and Unreal's Z, Houdini's and Maya's Y; nothing otherwise.
std::optional<int> upAxisOfCreator(const QString &creator);
/// @brief Checks the common options and returns the file's up axis for @p format.
Result<int> fileUpAxis(const VoxelFormat &format, const VoxelGrid &grid, const WriteOptions &options);

/// @brief A grid in the axes a file wants: the grid itself, or a turned copy when the file's
/// up axis (fileUpAxis()) is not the model's.
class OrientedGrid
{
public:
    static Result<OrientedGrid> of(const VoxelFormat &format, const VoxelGrid &grid, const WriteOptions &options);
    const VoxelGrid &grid() const { return m_turned ? *m_turned : *m_source; }
    /// @brief The file's up axis (1 Y, 2 Z) and the model's.
    int upAxis() const { return m_up; }
    int modelUpAxis() const { return m_modelUp; }
    bool isTurned() const { return m_turned.has_value(); }

private:
    const VoxelGrid *m_source = nullptr;
    std::optional<VoxelGrid> m_turned;
    int m_up = 1, m_modelUp = 1;
};

} // namespace voxsmith
