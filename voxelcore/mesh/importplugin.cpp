// The import module, libvoxsmith-import.so: assimp's importers and Qt's image decoders.
// voxelcore loads it on first use (importmodule.cpp), so that a program reading OBJ files
// without textures never links assimp or QtGui (about 14 ms of start-up). The entry points
// are extern "C" functions taking voxelcore types; module and core come from one build.
#include "mesh/importmodule.h"
#include "mesh/meshimporter.h"
#include "mesh/sceneconverter.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/IOStream.hpp>
#include <assimp/Importer.hpp>
#include <assimp/ProgressHandler.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <QFile>
#include <QFileInfo>
#include <QBuffer>
#include <QImage>
#include <QImageReader>

#include <set>
#include <string>

namespace voxsmith {

namespace {

class AssimpProgress final : public Assimp::ProgressHandler
{
public:
    explicit AssimpProgress(Interrupter &i) : m_interrupter(i) {}
    bool Update(float percentage) override
    {
        const int p = percentage < 0 ? -1 : int(percentage * 90.0f);
        m_cancelled = m_cancelled || m_interrupter.wasInterrupted(p);
        return !m_cancelled;
    }
    bool cancelled() const { return m_cancelled; }

private:
    Interrupter &m_interrupter;
    bool m_cancelled = false;
};

/// assimp's file access, telling the interrupter of each file read (once each, however often
/// assimp opens it): the helper's watchdog gives a small file that reads big ones (a glTF's
/// buffers, an archive's parts) time for them.
class CountingIOSystem final : public Assimp::DefaultIOSystem
{
public:
    explicit CountingIOSystem(Interrupter &i) : m_interrupter(i) {}
    Assimp::IOStream *Open(const char *file, const char *mode) override
    {
        Assimp::IOStream *stream = Assimp::DefaultIOSystem::Open(file, mode);
        if (stream && m_counted.insert(QFileInfo(QFile::decodeName(file)).absoluteFilePath().toStdString()).second)
            m_interrupter.reading(stream->FileSize());
        return stream;
    }
    /// Counts @p path now, so that its opening later adds nothing.
    void count(const QString &path, std::uint64_t bytes)
    {
        m_counted.insert(QFileInfo(path).absoluteFilePath().toStdString());
        m_interrupter.reading(bytes);
    }

private:
    Interrupter &m_interrupter;
    std::set<std::string> m_counted;
};

Result<TriangleMesh> loadWithAssimp(const QString &path, const MeshImporter::Options &options,
                                    Interrupter &interrupter)
{
    Assimp::Importer importer;
    // Point and line primitives end up in meshes of their own, so that they can be counted.
    importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, 0);
    auto *progress = new AssimpProgress(interrupter);
    importer.SetProgressHandler(progress); // the importer owns it from here on
    auto *files = new CountingIOSystem(interrupter);
    importer.SetIOHandler(files); // so does it this
    // The file itself first: reading begins (the watchdog's start-up time ends).
    files->count(path, std::uint64_t(std::max<qint64>(0, QFileInfo(path).size())));
    const QByteArray local = QFile::encodeName(path);
    // ValidateDataStructure runs before the other steps: a face index out of range, a bad
    // material reference and the like fail the import with assimp's reason instead of giving
    // wrong triangles or crashing the steps after it (most mutated files that crashed
    // triangulation fail here cleanly).
    const aiScene *scene = importer.ReadFile(local.constData(), aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType);
    if (progress->cancelled())
        return makeError(Error::Kind::Cancelled, QStringLiteral("loading %1 was cancelled").arg(path));
    if (!scene || !scene->mRootNode) {
        QString why = QString::fromUtf8(importer.GetErrorString());
        if (why.isEmpty())
            why = QStringLiteral("unknown error");
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, why));
    }
    return convertScene(*scene, path, options, interrupter);
}

} // namespace

} // namespace voxsmith

using namespace voxsmith;

extern "C" {

VOXSMITH_MODULE_EXPORT const char *voxsmith_import_version()
{
    return VOXSMITH_VERSION;
}

VOXSMITH_MODULE_EXPORT void voxsmith_import_mesh(const QString *path, const MeshImporter::Options *options,
                                                 Interrupter *interrupter, Result<TriangleMesh> *out)
{
    try {
        *out = loadWithAssimp(*path, *options, *interrupter);
    } catch (const std::bad_alloc &) {
        *out = makeError(Error::Kind::Limit, QStringLiteral("cannot read %1: out of memory").arg(*path));
    } catch (const std::exception &e) {
        *out = makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(*path, QString::fromUtf8(e.what())));
    }
}

VOXSMITH_MODULE_EXPORT void voxsmith_import_extensions(QStringList *out)
{
    Assimp::Importer importer;
    aiString list;
    importer.GetExtensionList(list); // "*.3ds;*.obj;..."
    *out = QString::fromUtf8(list.C_Str()).split(QLatin1Char(';'), Qt::SkipEmptyParts);
}

VOXSMITH_MODULE_EXPORT bool voxsmith_import_image_file(const QString *path, std::uint64_t *budgetLeft, Texture *out, QString *why)
{
    QImageReader reader(*path);
    *out = decodeWithin(reader, QFileInfo(*path).absoluteFilePath(), *budgetLeft, *why);
    return !out->isNull();
}

VOXSMITH_MODULE_EXPORT bool voxsmith_import_image_data(const QByteArray *data, const QString *source, std::uint64_t *budgetLeft, Texture *out,
                                                       QString *why)
{
    QBuffer buffer(const_cast<QByteArray *>(data));
    QImageReader reader(&buffer);
    *out = decodeWithin(reader, *source, *budgetLeft, *why);
    return !out->isNull();
}

} // extern "C"
