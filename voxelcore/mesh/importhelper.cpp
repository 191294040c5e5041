#include "mesh/importhelper.h"

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QFileInfo>
#include <QProcess>
#include <QTemporaryFile>

#include <sys/resource.h>

#include <cstring>
#include <type_traits>

namespace voxsmith::importhelper {

namespace {

constexpr char Magic[8] = {'V', 'X', 'S', 'M', 'E', 'S', 'H', '1'};

class Writer
{
public:
    template<typename T>
    void pod(const T &v)
    {
        static_assert(std::is_trivially_copyable_v<T>);
        m_out.append(reinterpret_cast<const char *>(&v), sizeof v);
    }
    template<typename T>
    void array(const std::vector<T> &v)
    {
        pod(std::uint64_t(v.size()));
        if (!v.empty())
            m_out.append(reinterpret_cast<const char *>(v.data()), qsizetype(v.size() * sizeof(T)));
    }
    void string(const QString &s) { bytes(s.toUtf8()); }
    void bytes(const QByteArray &b)
    {
        pod(std::uint64_t(b.size()));
        m_out.append(b);
    }
    QByteArray take() { return std::move(m_out); }

private:
    QByteArray m_out;
};

// Every read is checked against what is left, so a malformed buffer is an error, not a crash.
class Reader
{
public:
    Reader(const char *data, std::size_t size) : m_p(data), m_left(size) {}
    bool ok() const { return m_ok; }
    template<typename T>
    T pod()
    {
        T v{};
        if (!take(sizeof v))
            return v;
        std::memcpy(&v, m_p - sizeof v, sizeof v);
        return v;
    }
    template<typename T>
    std::vector<T> array()
    {
        const auto n = pod<std::uint64_t>();
        if (!m_ok || n > m_left / sizeof(T)) {
            m_ok = false;
            return {};
        }
        std::vector<T> v(n);
        if (n) // memcpy from or to null is undefined even for no bytes
            std::memcpy(v.data(), m_p, n * sizeof(T));
        take(n * sizeof(T));
        return v;
    }
    QString string()
    {
        const auto n = pod<std::uint64_t>();
        if (!m_ok || n > m_left) {
            m_ok = false;
            return {};
        }
        const QString s = QString::fromUtf8(m_p, qsizetype(n));
        take(n);
        return s;
    }

private:
    bool take(std::size_t n)
    {
        if (!m_ok || n > m_left) {
            m_ok = false;
            return false;
        }
        m_p += n;
        m_left -= n;
        return true;
    }
    const char *m_p;
    std::size_t m_left;
    bool m_ok = true;
};

QString signalName(int sig)
{
    const char *name = sigabbrev_np(sig);
    return name ? QStringLiteral("signal %1, SIG%2").arg(sig).arg(QLatin1String(name)) : QStringLiteral("signal %1").arg(sig);
}

QString lastLine(const QByteArray &err)
{
    const QList<QByteArray> lines = err.trimmed().split('\n');
    return lines.isEmpty() ? QString() : QString::fromUtf8(lines.last().trimmed()).left(300);
}

} // namespace

QByteArray encode(const Result<TriangleMesh> &result)
{
    Writer w;
    w.bytes(QByteArray(Magic, sizeof Magic));
    w.pod(std::uint8_t(result.ok()));
    if (!result) {
        w.pod(std::int32_t(result.error().kind));
        w.string(result.error().message);
        return w.take();
    }
    const TriangleMesh &m = result.value();
    w.array(m.positions());
    w.array(m.normals());
    w.array(m.uvs());
    w.array(m.colours());
    w.array(m.indices());
    w.array(m.triangleMaterials());
    w.pod(std::uint64_t(m.materials().size()));
    for (const Material &mat : m.materials()) {
        w.string(mat.name);
        w.pod(mat.baseColour);
        w.pod(std::int32_t(mat.texture));
        w.pod(std::int32_t(mat.uvChannel));
    }
    w.pod(std::uint64_t(m.textures().size()));
    for (const Texture &t : m.textures()) {
        w.pod(std::int32_t(t.width()));
        w.pod(std::int32_t(t.height()));
        w.array(t.texels());
        w.string(t.source());
    }
    const ImportReport &r = m.report();
    w.pod(r.droppedPoints);
    w.pod(r.droppedLines);
    w.pod(r.droppedNonFinite);
    w.pod(r.degenerate);
    w.pod(std::uint64_t(r.warnings.size()));
    for (const QString &s : r.warnings)
        w.string(s);
    w.string(m.sourcePath());
    return w.take();
}

Result<TriangleMesh> decode(const char *data, std::size_t size)
{
    const Error bad = makeError(Error::Kind::Internal, QStringLiteral("the import helper's answer is malformed"));
    Reader r(data, size);
    const QString magic = r.string();
    if (!r.ok() || magic != QString::fromLatin1(Magic, sizeof Magic))
        return bad;
    if (!r.pod<std::uint8_t>()) {
        const auto kind = r.pod<std::int32_t>();
        const QString message = r.string();
        if (!r.ok() || kind < 0 || kind > int(Error::Kind::Internal))
            return bad;
        return makeError(Error::Kind(kind), message);
    }
    TriangleMesh m;
    m.positions() = r.array<glm::vec3>();
    m.normals() = r.array<glm::vec3>();
    m.uvs() = r.array<glm::vec2>();
    m.colours() = r.array<glm::vec4>();
    m.indices() = r.array<std::uint32_t>();
    m.triangleMaterials() = r.array<std::uint32_t>();
    const auto materials = r.pod<std::uint64_t>();
    for (std::uint64_t i = 0; r.ok() && i < materials; ++i) {
        Material mat;
        mat.name = r.string();
        mat.baseColour = r.pod<glm::vec4>();
        mat.texture = r.pod<std::int32_t>();
        mat.uvChannel = r.pod<std::int32_t>();
        m.materials().push_back(std::move(mat));
    }
    const auto textures = r.pod<std::uint64_t>();
    for (std::uint64_t i = 0; r.ok() && i < textures; ++i) {
        const auto w = r.pod<std::int32_t>(), h = r.pod<std::int32_t>();
        std::vector<std::uint32_t> texels = r.array<std::uint32_t>();
        const QString source = r.string();
        if (!r.ok() || w < 0 || h < 0 || texels.size() != std::size_t(w) * std::size_t(h))
            return bad;
        m.textures().emplace_back(w, h, std::move(texels), source);
    }
    ImportReport &rep = m.report();
    rep.droppedPoints = r.pod<std::uint64_t>();
    rep.droppedLines = r.pod<std::uint64_t>();
    rep.droppedNonFinite = r.pod<std::uint64_t>();
    rep.degenerate = r.pod<std::uint64_t>();
    const auto warnings = r.pod<std::uint64_t>();
    for (std::uint64_t i = 0; r.ok() && i < warnings; ++i)
        rep.warnings << r.string();
    m.sourcePath() = r.string();
    if (!r.ok())
        return bad;
    // What the voxelizers index must be in range: a helper bug must not become a crash here.
    const std::size_t nv = m.positions().size();
    if (m.indices().size() % 3 || m.triangleMaterials().size() != m.indices().size() / 3
        || (!m.normals().empty() && m.normals().size() != nv) || (!m.uvs().empty() && m.uvs().size() != nv)
        || (!m.colours().empty() && m.colours().size() != nv))
        return bad;
    for (std::uint32_t i : m.indices())
        if (i >= nv)
            return bad;
    for (std::uint32_t t : m.triangleMaterials())
        if (!m.materials().empty() && t >= m.materials().size())
            return bad;
    for (const Material &mat : m.materials())
        if (mat.texture >= int(m.textures().size()))
            return bad;
    return m;
}

Limits limitsFor(std::uint64_t fileBytes)
{
    const double mib = double(fileBytes) / double(1 << 20);
    bool ok = false;
    const double base = qEnvironmentVariable("VOXSMITH_IMPORT_TIME_LIMIT").toDouble(&ok);
    // Address space: the helper's code, libraries and heap reservation take about 1.1 GiB;
    // assimp holds a scene several times the file's size, and compressed textures decode to
    // ten times theirs. 2.5 GiB and 32 bytes per byte of file leave room for real meshes and
    // stop a 185-byte PLY header that claims 3e8 vertices (3.5 GB). Time: a minute, and 4 s
    // per MiB (assimp reads about 20 MiB/s).
    Limits l;
    l.memoryBytes = (std::uint64_t(5) << 29) + 32 * fileBytes;
    l.seconds = (ok && base > 0.0 ? base : 60.0) + 4.0 * mib;
    return l;
}

Result<TriangleMesh> load(const QString &helper, const QString &path, const MeshImporter::Options &options,
                          Interrupter &interrupter)
{
    const Limits limits = limitsFor(std::uint64_t(QFileInfo(path).size()));
    // The answer goes through shared memory where there is some (/dev/shm is tmpfs).
    const QString folder = QFileInfo(QStringLiteral("/dev/shm")).isWritable() ? QStringLiteral("/dev/shm") : QDir::tempPath();
    QTemporaryFile answer(folder + QStringLiteral("/voxsmith-import-XXXXXX"));
    if (!answer.open())
        return makeError(Error::Kind::Internal, QStringLiteral("cannot create a file for the import helper's answer in %1").arg(folder));

    QProcess p;
    QStringList args{path, answer.fileName()};
    if (!options.loadTextures)
        args << QStringLiteral("--no-textures");
    if (options.forceAssimp)
        args << QStringLiteral("--assimp");
    p.setProgram(helper);
    p.setArguments(args);
    p.setStandardInputFile(QProcess::nullDevice());
    p.setStandardOutputFile(QProcess::nullDevice());
#ifndef VOXSMITH_ASAN
    // An address-space limit; AddressSanitizer's shadow memory needs terabytes of it.
    const rlim_t memory = rlim_t(limits.memoryBytes);
    p.setChildProcessModifier([memory] {
        const rlimit rl{memory, memory};
        setrlimit(RLIMIT_AS, &rl);
    });
#endif
    QElapsedTimer clock;
    clock.start();
    p.start();
    if (!p.waitForStarted(30000))
        return makeError(Error::Kind::Internal, QStringLiteral("the import helper %1 could not start: %2").arg(helper, p.errorString()));
    while (!p.waitForFinished(50)) {
        const bool cancelled = interrupter.wasInterrupted(-1);
        if (!cancelled && double(clock.elapsed()) / 1000.0 <= limits.seconds)
            continue;
        p.kill();
        p.waitForFinished(5000);
        if (cancelled)
            return makeError(Error::Kind::Cancelled, QStringLiteral("loading %1 was cancelled").arg(path));
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: the importer (assimp) was stopped after %2 s without finishing")
                                                 .arg(path).arg(limits.seconds, 0, 'f', 0));
    }
    const QString said = lastLine(p.readAllStandardError());
    const QString detail = said.isEmpty() ? QString() : QStringLiteral(": ") + said;
    const Error outOfMemory = makeError(Error::Kind::Limit, QStringLiteral("cannot read %1: the importer (assimp) ran out of the %2 GiB it may use for this file")
                                                                .arg(path).arg(double(limits.memoryBytes) / double(1ull << 30), 0, 'f', 1));
    if (p.exitStatus() == QProcess::CrashExit) {
        // QProcess keeps the signal that ended the helper as its exit code.
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: the importer (assimp) failed on it (%2)%3")
                                                 .arg(path, signalName(p.exitCode()), detail));
    }
    const QByteArray bytes = answer.readAll();
    if (p.exitCode() == 3) // the helper's own bad_alloc
        return outOfMemory;
    if (p.exitCode() != 0 || bytes.isEmpty())
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: the importer (assimp) failed on it (exit status %2)%3")
                                                 .arg(path).arg(p.exitCode()).arg(detail));
    Result<TriangleMesh> mesh = decode(bytes.constData(), std::size_t(bytes.size()));
    // Out of memory reaches us as our module's Limit error or as assimp's own message, which
    // is what std::bad_alloc says.
    if (!mesh && (mesh.error().kind == Error::Kind::Limit || mesh.error().message.contains(QLatin1String("bad_alloc"))))
        return outOfMemory;
    return mesh;
}

} // namespace voxsmith::importhelper
