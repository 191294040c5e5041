// One interface for every voxel file format, like Tiled's map format plugins.
#pragma once

#include "interrupter.h"
#include "grid/voxelgrid.h"

#include <QString>
#include <QStringList>

#include <memory>

namespace voxsmith {

/// @brief A voxel file format: reads and/or writes VoxelGrids.
///
/// Readers face hostile files: they must return nullptr with an errorString() for anything
/// they cannot make sense of, never crash or allocate without bound. Writers never leave a
/// half-written file: they write to a temporary file in the target folder and rename it
/// over the target only when everything was written.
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

    /// @brief Reads a grid from @p path, or returns nullptr and sets errorString().
    virtual std::unique_ptr<VoxelGrid> read(const QString &path, Interrupter &interrupter);
    /// @brief Writes @p grid to @p path; returns false and sets errorString() on failure,
    /// leaving any existing file at @p path untouched.
    virtual bool write(const VoxelGrid &grid, const QString &path, Interrupter &interrupter);

    std::unique_ptr<VoxelGrid> read(const QString &path) { NullInterrupter n; return read(path, n); }
    bool write(const VoxelGrid &grid, const QString &path) { NullInterrupter n; return write(grid, path, n); }

    /// @brief Why the last read() or write() failed.
    const QString &errorString() const { return m_error; }
    /// @brief A file dialog filter, e.g. "OpenVDB (*.vdb)".
    QString nameFilter() const;

protected:
    void setError(QString message) { m_error = std::move(message); }

private:
    QString m_error;
};

/// @brief The list of formats. File > Export and the CLI's output choice both come from it.
class FormatRegistry
{
public:
    /// @brief A fresh instance of every known format, in menu order.
    static std::vector<std::unique_ptr<VoxelFormat>> all();
    /// @brief A fresh instance of the format whose extension matches @p path, or nullptr.
    static std::unique_ptr<VoxelFormat> forPath(const QString &path, VoxelFormat::Capability need);
    /// @brief A fresh instance of the format called @p shortName, or nullptr.
    static std::unique_ptr<VoxelFormat> forName(const QString &shortName);
    /// @brief Extensions of formats with @p need, for messages ("vdb").
    static QStringList extensions(VoxelFormat::Capability need);
};

} // namespace voxsmith
