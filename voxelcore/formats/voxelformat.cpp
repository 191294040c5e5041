#include "formats/voxelformat.h"

#include "helperprocess.h"

#include <QFileInfo>
#include <QRandomGenerator>
#include <QSaveFile>

#include <fcntl.h>
#include <sys/stat.h>

#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <new>
#include <stdexcept>

namespace voxsmith {

Result<VoxelGrid> VoxelFormat::read(const QString &path, Interrupter &)
{
    return makeError(Error::Kind::Unsupported, QStringLiteral("cannot read %1: Voxsmith does not read %2 files").arg(path, name()));
}

Result<std::vector<ReadLayer>> VoxelFormat::readLayers(const QString &path, Interrupter &interrupter)
{
    Result<VoxelGrid> g = read(path, interrupter);
    if (!g)
        return g.error();
    std::vector<ReadLayer> out;
    out.push_back({QFileInfo(path).completeBaseName(), true, std::move(g).value()});
    return out;
}

VoxelGrid visibleLayersMerged(const std::vector<ReadLayer> &layers)
{
    VoxelGrid shown = layers.front().grid;
    if (!layers.front().visible)
        shown.clear();
    for (std::size_t k = 1; k < layers.size(); ++k)
        if (layers[k].visible)
            shown.overlay(layers[k].grid);
    shown.sortBlocks();
    return shown;
}

Result<WriteReport> VoxelFormat::write(const VoxelGrid &, const QString &path, const WriteOptions &, Interrupter &)
{
    return makeError(Error::Kind::Unsupported, QStringLiteral("cannot write %1: Voxsmith does not write %2 files").arg(path, name()));
}

QString VoxelFormat::nameFilter() const
{
    QStringList patterns;
    for (const QString &e : extensions())
        patterns << QStringLiteral("*.") + e;
    return QStringLiteral("%1 (%2)").arg(name(), patterns.join(QLatin1Char(' ')));
}

namespace {
std::atomic<std::uint64_t> g_readBudget{0}; // 0: half the machine's memory
} // namespace

std::uint64_t VoxelFormat::readBudget()
{
    if (const std::uint64_t set = g_readBudget.load())
        return set;
    const std::uint64_t ram = helperprocess::physicalMemoryBytes();
    return ram ? ram / 2 : std::uint64_t(4) << 30;
}

void VoxelFormat::setReadBudget(std::uint64_t bytes) { g_readBudget = bytes; }

QString VoxelFormat::overBudget(std::uint64_t voxels, std::uint64_t blocks)
{
    const double needed = gridBytes(voxels, blocks);
    if (needed <= double(readBudget()))
        return QString();
    return QStringLiteral("it holds %1 voxels, which would take about %2 GB once read; a grid read from a file may take at most %3 GB here%4")
        .arg(voxels)
        .arg(needed / 1e9, 0, 'f', 1)
        .arg(double(readBudget()) / 1e9, 0, 'f', 1)
        .arg(g_readBudget.load() ? QString() : QStringLiteral(" (half of this machine's memory)"));
}

QList<FormatOption> VoxelFormat::commonWriteOptions()
{
    FormatOption up;
    up.key = QStringLiteral("up");
    up.label = QStringLiteral("Up axis in the file");
    up.help = QStringLiteral("the file's up axis, y or z; a Y-up model written Z up turns as Blender turns it "
                             "(default: the model's own, Z for .vox, Y for .glb)");
    up.tip = QStringLiteral("Which axis of the file points up, for the program that opens it: Z up stands upright in Blender "
                            "(its volumes and PLY files are not turned on import), MagicaVoxel and slicers for 3D printing; "
                            "Y up in Houdini, Maya, Unity and glTF viewers. A model turned from Y up to Z up turns the way "
                            "Blender turns it. Your choice is remembered for the format.");
    up.values = {QStringLiteral("y"), QStringLiteral("z")};
    up.valueLabels = {QStringLiteral("Y up: Houdini, Maya, Unity, glTF"), QStringLiteral("Z up: Blender, MagicaVoxel, 3D printing")};
    return {up};
}

QList<FormatOption> VoxelFormat::writeOptions() const
{
    return commonWriteOptions() + formatOptions();
}

namespace {

struct Registration
{
    int order;
    FormatRegistry::Factory factory;
};

std::vector<Registration> &registrations()
{
    static std::vector<Registration> list;
    return list;
}
std::mutex &registryMutex()
{
    static std::mutex m;
    return m;
}

} // namespace

bool FormatRegistry::add(int order, Factory factory)
{
    std::lock_guard lock(registryMutex());
    auto &list = registrations();
    list.push_back({order, std::move(factory)});
    std::stable_sort(list.begin(), list.end(), [](const Registration &a, const Registration &b) { return a.order < b.order; });
    return true;
}

std::vector<std::unique_ptr<VoxelFormat>> FormatRegistry::all()
{
    std::lock_guard lock(registryMutex());
    std::vector<std::unique_ptr<VoxelFormat>> list;
    for (const Registration &r : registrations())
        list.push_back(r.factory());
    return list;
}

std::unique_ptr<VoxelFormat> FormatRegistry::forPath(const QString &path, VoxelFormat::Capability need)
{
    const QString suffix = QFileInfo(path).suffix().toLower();
    for (auto &f : all())
        if ((f->capabilities() & need) && f->extensions().contains(suffix))
            return std::move(f);
    return nullptr;
}

std::unique_ptr<VoxelFormat> FormatRegistry::forName(const QString &shortName)
{
    for (auto &f : all())
        if (f->shortName() == shortName)
            return std::move(f);
    return nullptr;
}

QStringList FormatRegistry::extensions(VoxelFormat::Capability need)
{
    QStringList out;
    for (const auto &f : all())
        if (f->capabilities() & need)
            for (const QString &e : f->extensions())
                if (!out.contains(e))
                    out << e;
    return out;
}

void writeAll(QIODevice &device, const char *bytes, std::size_t size)
{
    while (size > 0) {
        const qint64 chunk = qint64(std::min<std::size_t>(size, std::size_t(1) << 30));
        errno = 0;
        const qint64 n = device.write(bytes, chunk);
        if (n <= 0) {
            // Qt's text for a full disk is often "Unknown error"; the system's is not.
            const int err = errno;
            const QString qt = device.errorString();
            if (err != 0 && (qt.isEmpty() || qt == QLatin1String("Unknown error")))
                throw std::runtime_error(std::strerror(err));
            throw std::runtime_error(qt.isEmpty() ? "write error" : qt.toStdString());
        }
        bytes += n;
        size -= std::size_t(n);
    }
}

bool flushWhenFull(QIODevice &device, std::string &buffer)
{
    if (buffer.size() <= (std::size_t(1) << 20))
        return false;
    writeAll(device, buffer);
    buffer.clear();
    return true;
}

Result<void> checkOutputPath(const QString &path, const QStringList &inputs)
{
    const QFileInfo target(path); // follows symbolic links
    if (target.exists() && target.isDir())
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: it is a folder").arg(path));
    // A device, pipe or socket would be replaced by a regular file (as root, /dev/null too).
    if (target.exists() && !target.isFile())
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: it is not a regular file (a device, pipe or socket); choose a file name").arg(path));
    const QFileInfo dir(target.absolutePath());
    if (!dir.exists())
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: the folder %2 does not exist").arg(path, dir.filePath()));
    if (!dir.isWritable())
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: the folder %2 is not writable").arg(path, dir.filePath()));
    if (target.exists())
        for (const QString &in : inputs)
            if (!in.isEmpty() && QFileInfo(in).canonicalFilePath() == target.canonicalFilePath())
                return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: it is the input file; choose another name").arg(path));
    return {};
}

namespace {
/// Runs @p body into @p file; the error for @p path when it throws or the data cannot all be
/// written (the caller discards the file).
Result<void> writeBody(QFileDevice &file, const QString &path, const std::function<void(QIODevice &)> &body)
{
    try {
        body(file);
        if (!file.flush())
            throw std::runtime_error(file.errorString().toStdString());
    } catch (const WriteCancelled &) {
        return makeError(Error::Kind::Cancelled, QStringLiteral("writing %1 was cancelled").arg(path));
    } catch (const std::bad_alloc &) {
        return makeError(Error::Kind::Limit, QStringLiteral("cannot write %1: out of memory").arg(path));
    } catch (const std::exception &e) {
        const QString why = file.errorString();
        return makeError(Error::Kind::Output,
                         QStringLiteral("cannot write %1: %2").arg(path, why.isEmpty() || why == QLatin1String("Unknown error") ? QString::fromUtf8(e.what()) : why));
    }
    return {};
}

Error systemError(const QString &path, int err)
{
    return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: %2").arg(path, QString::fromLocal8Bit(std::strerror(err))));
}

/// One file of a set, written beside its target: unnamed (O_TMPFILE) where the file system
/// allows, so that a kill while writing leaves nothing behind; else under a hidden name of its
/// own. Given the old file's mode, or 0666 less the umask for a new one. Dropped (unlinked)
/// unless put in place.
class SetMember
{
public:
    explicit SetMember(QString target) : m_target(std::move(target)) {}
    SetMember(const SetMember &) = delete;
    SetMember &operator=(const SetMember &) = delete;
    ~SetMember()
    {
        if (m_fd >= 0)
            ::close(m_fd);
        if (!m_temp.isEmpty())
            ::unlink(QFile::encodeName(m_temp).constData());
        if (!m_old.isEmpty())
            ::unlink(QFile::encodeName(m_old).constData());
    }

    Result<void> write(const std::function<void(QIODevice &)> &body)
    {
        const QByteArray dir = QFile::encodeName(QFileInfo(m_target).absolutePath());
        m_fd = ::open(dir.constData(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
        for (int i = 0; m_fd < 0 && i < 100; ++i) {
            m_temp = hiddenName();
            m_fd = ::open(QFile::encodeName(m_temp).constData(), O_CREAT | O_EXCL | O_WRONLY | O_CLOEXEC, 0666);
            if (m_fd < 0 && errno != EEXIST)
                break;
        }
        if (m_fd < 0) {
            const int err = errno;
            m_temp.clear();
            return systemError(m_target, err);
        }
        struct stat old;
        if (::stat(QFile::encodeName(m_target).constData(), &old) == 0)
            (void)::fchmod(m_fd, old.st_mode & 07777);
        QFile file;
        if (!file.open(m_fd, QIODevice::WriteOnly, QFileDevice::DontCloseHandle))
            return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: %2").arg(m_target, file.errorString()));
        if (Result<void> r = writeBody(file, m_target, body); !r)
            return r;
        file.close();
        if (::fsync(m_fd) != 0)
            return systemError(m_target, errno);
        return {};
    }

    /// Gives the unnamed file its hidden name (the step before the rename), and the old file a
    /// second name of its own, so that the rename does not free its blocks (20 to 30 ms for a
    /// 2 MB file on ext4, in the middle of the renames); the destructor drops that name.
    Result<void> name()
    {
        const QString old = hiddenName();
        if (::link(QFile::encodeName(m_target).constData(), QFile::encodeName(old).constData()) == 0)
            m_old = old;
        if (!m_temp.isEmpty())
            return {};
        const QString temp = hiddenName();
        const QByteArray fdPath = QByteArrayLiteral("/proc/self/fd/") + QByteArray::number(m_fd);
        if (::linkat(AT_FDCWD, fdPath.constData(), AT_FDCWD, QFile::encodeName(temp).constData(), AT_SYMLINK_FOLLOW) != 0)
            return systemError(m_target, errno);
        m_temp = temp;
        return {};
    }

    bool putInPlace()
    {
        if (::rename(QFile::encodeName(m_temp).constData(), QFile::encodeName(m_target).constData()) != 0)
            return false;
        m_temp.clear();
        return true;
    }

private:
    /// "dir/.name.1a2b3c4d.tmp" beside the target.
    QString hiddenName() const
    {
        const QFileInfo t(m_target);
        return t.absolutePath() + QStringLiteral("/.") + t.fileName() +
               QStringLiteral(".%1.tmp").arg(QRandomGenerator::global()->generate(), 8, 16, QLatin1Char('0'));
    }

    QString m_target, m_temp, m_old;
    int m_fd = -1;
};
} // namespace

Result<void> writeFile(const QString &path, const std::function<void(QIODevice &)> &body)
{
    if (Result<void> ok = checkOutputPath(path); !ok)
        return ok;
    QSaveFile file(path);
    if (!file.open(QIODevice::WriteOnly))
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: %2").arg(path, file.errorString()));
    if (Result<void> r = writeBody(file, path, body); !r) {
        file.cancelWriting();
        return r;
    }
    if (!file.commit())
        return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: %2").arg(path, file.errorString()));
    return {};
}

Result<void> writeFiles(const std::vector<FileBody> &files)
{
    if (files.size() == 1)
        return writeFile(files[0].path, files[0].body);
    for (const FileBody &f : files)
        if (Result<void> ok = checkOutputPath(f.path); !ok)
            return ok;
    // Every file written and on the disk first; then named and renamed one after another with
    // nothing between (QSaveFile::commit() would sync again before each rename, and a kill
    // could land in that wait, between two renames).
    std::vector<std::unique_ptr<SetMember>> written;
    for (const FileBody &f : files) {
        written.push_back(std::make_unique<SetMember>(f.path));
        if (Result<void> r = written.back()->write(f.body); !r)
            return r;
    }
    for (const std::unique_ptr<SetMember> &m : written)
        if (Result<void> r = m->name(); !r)
            return r;
    for (std::size_t i = 0; i < written.size(); ++i)
        if (!written[i]->putInPlace()) {
            const int err = errno;
            QString replaced;
            for (std::size_t j = 0; j < i; ++j)
                replaced += (j ? QStringLiteral(", ") : QString()) + files[j].path;
            return makeError(Error::Kind::Output, QStringLiteral("cannot write %1: %2%3")
                                                      .arg(files[i].path, QString::fromLocal8Bit(std::strerror(err)),
                                                           replaced.isEmpty() ? QString() : QStringLiteral(" (%1 already replaced)").arg(replaced)));
        }
    return {};
}

int modelUpAxis(const VoxelGrid &grid)
{
    return grid.metadata().value(QLatin1String(UpAxisKey)).compare(QLatin1String("Z"), Qt::CaseInsensitive) == 0 ? 2 : 1;
}

void setModelUpAxis(VoxelGrid &grid, int axis)
{
    grid.metadata()[QLatin1String(UpAxisKey)] = upAxisName(axis);
}

bool hasDeclaredUpAxis(const VoxelGrid &grid)
{
    return grid.metadata().contains(QLatin1String(UpAxisKey));
}

std::optional<int> upAxisOfCreator(const QString &creator)
{
    // What each writes in "creator": "Blender/Smoke", "Unreal Engine", "Houdini 19.5.303/GEO_VDBTranslator",
    // "Houdini/SOP_OpenVDB_Write", "Maya/DWriteOpenVDB"...
    for (const char *z : {"Blender", "Unreal"})
        if (creator.startsWith(QLatin1String(z), Qt::CaseInsensitive))
            return 2;
    for (const char *y : {"Houdini", "Maya"})
        if (creator.startsWith(QLatin1String(y), Qt::CaseInsensitive))
            return 1;
    return std::nullopt;
}

Result<int> fileUpAxis(const VoxelFormat &format, const VoxelGrid &grid, const WriteOptions &options)
{
    const QString up = options.value(QStringLiteral("up")).toLower();
    if (up.isEmpty())
        return format.defaultUpAxis(modelUpAxis(grid));
    if (up == QLatin1String("y"))
        return 1;
    if (up == QLatin1String("z"))
        return 2;
    return makeError(Error::Kind::Input, QStringLiteral("the up axis is y or z, not '%1'").arg(up));
}

Result<OrientedGrid> OrientedGrid::of(const VoxelFormat &format, const VoxelGrid &grid, const WriteOptions &options)
{
    const Result<int> up = fileUpAxis(format, grid, options);
    if (!up)
        return up.error();
    OrientedGrid o;
    o.m_source = &grid;
    o.m_up = up.value();
    o.m_modelUp = voxsmith::modelUpAxis(grid);
    if (o.m_up != o.m_modelUp)
        o.m_turned = reorientGrid(grid, o.m_modelUp, o.m_up);
    return o;
}

VoxelGrid reorientGrid(const VoxelGrid &grid, int fromUp, int toUp)
{
    if (fromUp == toUp)
        return grid;
    // Y up -> Z up: (x, y, z) -> (x, -z, y). Z up -> Y up: (x, y, z) -> (x, z, -y).
    const bool yToZ = fromUp == 1;
    const GridSpec &s = grid.spec();
    GridSpec t = s;
    t.dims = {s.dims.x, s.dims.z, s.dims.y};
    if (yToZ)
        t.origin = {s.origin.x, -(s.origin.z + s.dims.z * s.voxelSize), s.origin.y};
    else
        t.origin = {s.origin.x, s.origin.z, -(s.origin.y + s.dims.y * s.voxelSize)};
    VoxelGrid out = grid.emptyLike(t);
    setModelUpAxis(out, toUp);
    VoxelGrid::Accessor acc = out.accessor();
    grid.forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &a) {
        VoxelAttributes b = a;
        const glm::ivec3 w = yToZ ? glm::ivec3(v.x, s.dims.z - 1 - v.z, v.y) : glm::ivec3(v.x, v.z, s.dims.y - 1 - v.y);
        if (grid.hasNormals() && a.normal != VoxelAttributes::NoNormal) {
            const glm::vec3 n = decodeNormal(a.normal);
            b.normal = encodeNormal(yToZ ? glm::vec3(n.x, -n.z, n.y) : glm::vec3(n.x, n.z, -n.y));
        }
        acc.setVoxel(w, b);
    });
    out.sortBlocks();
    for (const auto &b : out.blocks())
        b->compact(); // a solid's interior shares one value again
    return out;
}

} // namespace voxsmith
