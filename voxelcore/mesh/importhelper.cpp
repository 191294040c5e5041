#include "mesh/importhelper.h"

#include <QFileInfo>

namespace voxsmith::importhelper {

namespace {

constexpr char Magic[8] = {'V', 'X', 'S', 'M', 'E', 'S', 'H', '1'};
const QString BadAnswer = QStringLiteral("the import helper's answer is malformed"); // decode()'s, said in words by load()

using helperprocess::Reader;
using helperprocess::Writer;

} // namespace

void encode(const Result<TriangleMesh> &result, Writer &w)
{
    helperprocess::writeHeader(w, Magic, result ? nullptr : &result.error());
    if (!result)
        return;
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
}

Result<TriangleMesh> decode(const char *data, std::size_t size)
{
    const Error bad = makeError(Error::Kind::Internal, BadAnswer);
    Reader r(data, size);
    if (Result<void> header = helperprocess::readHeader(r, Magic, bad); !header)
        return header.error();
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

helperprocess::Limits limitsFor(std::uint64_t fileBytes)
{
    // Address space: the helper's code, libraries and heap reservation take about 1.1 GiB;
    // assimp holds a scene several times the file's size, and compressed textures decode to
    // ten times theirs. 2.5 GiB and 32 bytes per byte of file leave room for real meshes and
    // stop a 185-byte PLY header that claims 3e8 vertices (3.5 GB). Time: 2 s for the first
    // MiB of what it reads (the file, the files it names), 2 s for each MiB more. assimp
    // reads 4 to 35 MiB/s (an IFC, an OBJ; 3 to 7 under AddressSanitizer).
    helperprocess::Limits l;
    l.memoryBytes = (std::uint64_t(5) << 29) + 32 * fileBytes;
    l.seconds = 2.0;
    l.secondsPerMiB = 2.0;
    return l;
}

Result<TriangleMesh> load(const QString &helper, const QString &path, const MeshImporter::Options &options,
                          Interrupter &interrupter)
{
    helperprocess::Job job;
    job.program = helper;
    job.input = path;
    if (!options.loadTextures)
        job.options << QStringLiteral("--no-textures");
    job.options << QStringLiteral("--texture-bytes") << QString::number(MeshImporter::textureBudget(options));
    if (options.anyFolder)
        job.options << QStringLiteral("--any-folder");
    if (options.forceAssimp)
        job.options << QStringLiteral("--assimp");
    job.limits = limitsFor(std::uint64_t(QFileInfo(path).size()));
    job.library = QStringLiteral("the importer (assimp)");
    Result<TriangleMesh> mesh = helperprocess::badAnswer(job);
    bool decoded = false;
    if (const Result<void> ran = helperprocess::run(job, interrupter, [&](const char *data, std::size_t size) {
            mesh = decode(data, size);
            decoded = true;
        });
        !ran)
        return ran.error();
    if (decoded && !mesh && mesh.error().message == BadAnswer)
        return helperprocess::badAnswer(job); // in words, naming the file
    // Out of memory reaches us as our module's Limit error or as assimp's own message, which
    // is what std::bad_alloc says.
    if (!mesh && (mesh.error().kind == Error::Kind::Limit || mesh.error().message.contains(QLatin1String("bad_alloc"))))
        return helperprocess::outOfMemory(job);
    return mesh;
}

} // namespace voxsmith::importhelper
