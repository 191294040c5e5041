#include "mesh/meshimporter.h"

#include "helperprocess.h"

#include "mesh/importmodule.h"

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QHash>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QUrl>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include <cstring>

namespace voxsmith {

Result<TriangleMesh> loadObjFast(const QString &path, const MeshImporter::Options &options,
                                 Interrupter &interrupter); // objreader.cpp

namespace {

void countDegenerate(TriangleMesh &mesh)
{
    const auto &p = mesh.positions();
    const auto &idx = mesh.indices();
    std::uint64_t n = 0;
    for (std::size_t t = 0; t < mesh.triangleCount(); ++t) {
        const glm::dvec3 a(p[idx[3 * t]]), b(p[idx[3 * t + 1]]), c(p[idx[3 * t + 2]]);
        const glm::dvec3 cr = glm::cross(b - a, c - a);
        n += (cr.x == 0.0 && cr.y == 0.0 && cr.z == 0.0);
    }
    mesh.report().degenerate = n;
}

/// glTF names its buffers and images by URI, which assimp reads wherever they point: a
/// downloaded file saying "../../etc/passwd" would be read as geometry. Every URI that is not
/// embedded data must name a file in the glTF's folder or below it (links followed). Returns
/// the reason to refuse, or nothing. JSON that cannot be parsed is left to assimp's message.
QString gltfReachesOutside(const QString &path)
{
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly))
        return QString();
    QByteArray json;
    if (QFileInfo(path).suffix().compare(QLatin1String("glb"), Qt::CaseInsensitive) == 0) {
        // 12-byte header ("glTF", version, length), then the JSON chunk: length, "JSON", bytes.
        const QByteArray head = file.read(20);
        if (head.size() < 20 || !head.startsWith("glTF") || head.mid(16, 4) != "JSON")
            return QString();
        std::uint32_t length = 0;
        std::memcpy(&length, head.constData() + 12, 4);
        if (length > file.size() - 20)
            return QString();
        json = file.read(length);
    } else {
        json = file.readAll();
    }
    const QJsonDocument doc = QJsonDocument::fromJson(json);
    if (!doc.isObject())
        return QString();
    const QString folder = QFileInfo(path).absoluteDir().canonicalPath();
    for (const char *kind : {"buffers", "images"}) {
        for (const QJsonValue &entry : doc.object().value(QLatin1String(kind)).toArray()) {
            const QString uri = entry.toObject().value(QLatin1String("uri")).toString();
            if (uri.isEmpty() || uri.startsWith(QLatin1String("data:"), Qt::CaseInsensitive))
                continue;
            const QString decoded = QUrl::fromPercentEncoding(uri.toUtf8());
            const QString target = QDir::cleanPath(QDir(folder).filePath(decoded));
            const QString canonical = QFileInfo(target).canonicalFilePath();
            const QString resolved = canonical.isEmpty() ? target : canonical;
            if (decoded.contains(QLatin1String("://")) || QDir::isAbsolutePath(decoded) || !MeshImporter::liesWithin(QDir(folder), QFile::encodeName(resolved)))
                return QStringLiteral("its %1 '%2' is outside the file's folder (glTF files may only use files beside them or below)")
                    .arg(QLatin1String(kind) == QLatin1String("buffers") ? QStringLiteral("buffer") : QStringLiteral("image"), uri);
        }
    }
    return QString();
}

} // namespace

bool MeshImporter::liesWithin(const QDir &dir, const QByteArray &canonicalPath)
{
    const QByteArray folder = QFile::encodeName(dir.canonicalPath());
    return !folder.isEmpty() && canonicalPath.startsWith(folder.endsWith('/') ? folder : folder + '/');
}

std::uint64_t MeshImporter::textureBudget(const Options &options)
{
    if (options.textureBytes)
        return options.textureBytes;
    const std::uint64_t ram = helperprocess::physicalMemoryBytes();
    return ram ? ram / 4 : std::uint64_t(1) << 30;
}

Result<TriangleMesh> MeshImporter::load(const QString &path, const Options &options, Interrupter &interrupter)
{
    const InterrupterScope scope(interrupter, "Loading mesh");
    const QFileInfo fi(path);
    if (!fi.exists())
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: no such file").arg(path));
    if (!fi.isFile())
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: not a regular file").arg(path));
    if (!fi.isReadable())
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: permission denied").arg(path));
    if (fi.size() == 0)
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: the file is empty").arg(path));

    const bool obj = fi.suffix().compare(QLatin1String("obj"), Qt::CaseInsensitive) == 0;
    const bool gltf = fi.suffix().compare(QLatin1String("gltf"), Qt::CaseInsensitive) == 0 || fi.suffix().compare(QLatin1String("glb"), Qt::CaseInsensitive) == 0;
    if (gltf && !options.anyFolder)
        if (const QString why = gltfReachesOutside(path); !why.isEmpty())
            return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, why));
    Result<TriangleMesh> result = (obj && !options.forceAssimp) ? loadObjFast(path, options, interrupter)
                                                                : importmodule::loadMesh(path, options, interrupter);
    if (!result)
        return result;
    TriangleMesh &mesh = result.value();
    mesh.dropNonFiniteTriangles();
    ImportReport &report = mesh.report();
    if (report.droppedNonFinite)
        report.warnings << QStringLiteral("%1 triangles with NaN or infinite coordinates were dropped").arg(report.droppedNonFinite);
    if (report.droppedPoints)
        report.warnings << QStringLiteral("%1 points were ignored (only triangles are voxelized)").arg(report.droppedPoints);
    if (report.droppedLines)
        report.warnings << QStringLiteral("%1 lines were ignored (only triangles are voxelized)").arg(report.droppedLines);
    if (mesh.triangleCount() == 0)
        return makeError(Error::Kind::Input, QStringLiteral("cannot voxelize %1: it has no triangles%2")
                                                 .arg(path, report.droppedNonFinite ? QStringLiteral(" with finite coordinates")
                                                                                    : QString()));
    countDegenerate(mesh);
    return result;
}

QStringList MeshImporter::nameFilters()
{
    QStringList filters = importmodule::meshExtensions();
    for (QString &f : filters)
        f = f.trimmed().toLower();
    if (!filters.contains(QStringLiteral("*.obj")))
        filters << QStringLiteral("*.obj"); // read without the module
    filters.removeDuplicates();
    return filters;
}

bool MeshImporter::isMeshFile(const QString &path)
{
    static const QStringList filters = nameFilters();
    const QString suffix = QFileInfo(path).suffix().toLower();
    return !suffix.isEmpty() && filters.contains(QStringLiteral("*.") + suffix);
}

int MeshImporter::upAxisOf(const QString &path)
{
    const QString ext = QFileInfo(path).suffix().toLower();
    return ext == QLatin1String("stl") || ext == QLatin1String("3mf") || ext == QLatin1String("amf") ? 2 : 1;
}

} // namespace voxsmith
