#include "mesh/sceneconverter.h"

#include <assimp/material.h>
#include <assimp/scene.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QHash>
#include <QBuffer>
#include <QImage>
#include <QImageReader>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>

#include <cstring>

namespace voxsmith {

Texture textureOf(QImage image, QString source)
{
    if (image.isNull())
        return {};
    // Converted in place (a 32-bit image keeps its buffer; another one is freed once converted),
    // so that at most two copies of an image are held at once, not three: an image near Qt's
    // decoding limit stays within twice it.
    image.convertTo(QImage::Format_RGBA8888);
    const int w = image.width(), h = image.height();
    std::vector<std::uint32_t> texels(std::size_t(w) * std::size_t(h));
    for (int y = 0; y < h; ++y)
        std::memcpy(texels.data() + std::size_t(y) * std::size_t(w), image.constScanLine(y), std::size_t(w) * 4);
    image = QImage();
    return Texture(w, h, std::move(texels), std::move(source));
}

Texture decodeWithin(QImageReader &reader, const QString &source, std::uint64_t &budgetLeft, QString &why)
{
    // Scans come with 8192 x 8192 textures (256 MB decoded), past Qt's default of 128 MB an
    // image; the budget across a mesh's textures is what bounds them.
    reader.setAllocationLimit(1024);
    const QSize size = reader.size(); // from the header: nothing decoded yet
    if (size.isValid()) {
        const std::uint64_t bytes = 4 * std::uint64_t(size.width()) * std::uint64_t(size.height());
        if (bytes > budgetLeft) {
            auto mb = [](std::uint64_t b) { return QString::number(double(b) / 1e6, 'f', b < 10000000 ? 1 : 0); };
            why = QStringLiteral("its %1 x %2 texels would take %3 MB, more than the %4 MB left for this file's images")
                      .arg(size.width()).arg(size.height()).arg(mb(bytes), mb(budgetLeft));
            return {};
        }
    }
    Texture t = textureOf(reader.read(), source);
    if (t.isNull()) {
        why = QStringLiteral("it could not be decoded");
        return t;
    }
    const std::uint64_t bytes = 4 * std::uint64_t(t.width()) * std::uint64_t(t.height());
    if (bytes > budgetLeft) { // a header that said less
        why = QStringLiteral("its %1 x %2 texels would take more than is left for this file's images").arg(t.width()).arg(t.height());
        return {};
    }
    budgetLeft -= bytes;
    return t;
}

namespace {

glm::mat4 toGlm(const aiMatrix4x4 &m)
{
    // aiMatrix4x4 is row-major, glm column-major.
    return glm::mat4(m.a1, m.b1, m.c1, m.d1, m.a2, m.b2, m.c2, m.d2,
                     m.a3, m.b3, m.c3, m.d3, m.a4, m.b4, m.c4, m.d4);
}

class SceneConverter
{
public:
    SceneConverter(const aiScene &scene, const QString &path, const MeshImporter::Options &options,
                   Interrupter &interrupter)
        : m_scene(scene), m_dir(QFileInfo(path).absoluteDir()), m_options(options), m_interrupter(interrupter),
          m_textureBudget(MeshImporter::textureBudget(options))
    {}

    bool convert(TriangleMesh &mesh)
    {
        convertMaterials(mesh);
        std::size_t triangles = 0;
        m_hasColours = m_hasUvs = m_hasNormals = false;
        scan(m_scene.mRootNode, triangles, 0);
        if (triangles > 0xffffffffull / 3 || triangles * 3 > 0xffffffffull) {
            m_error = QStringLiteral("the mesh has too many triangles (%1)").arg(triangles);
            return false;
        }
        mesh.indices().reserve(triangles * 3);
        mesh.triangleMaterials().reserve(triangles);
        return walk(mesh, m_scene.mRootNode, glm::mat4(1.0f), 0);
    }
    const QString &error() const { return m_error; }

private:
    // Scene graphs can be cyclic in broken files; a depth bound keeps the walk finite.
    static constexpr int MaxDepth = 256;

    /// One pass over the meshes the scene graph draws: how many triangles, which attributes.
    void scan(const aiNode *node, std::size_t &triangles, int depth)
    {
        if (!node || depth > MaxDepth)
            return;
        for (unsigned i = 0; i < node->mNumMeshes; ++i) {
            if (node->mMeshes[i] >= m_scene.mNumMeshes)
                continue;
            const aiMesh *m = m_scene.mMeshes[node->mMeshes[i]];
            if (m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)
                triangles += m->mNumFaces;
            m_hasColours |= m->mColors[0] != nullptr;
            m_hasUvs |= m->mTextureCoords[0] != nullptr;
            m_hasNormals |= m->mNormals != nullptr;
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c)
            scan(node->mChildren[c], triangles, depth + 1);
    }

    bool walk(TriangleMesh &mesh, const aiNode *node, const glm::mat4 &parent, int depth)
    {
        if (!node)
            return true;
        if (depth > MaxDepth) {
            m_error = QStringLiteral("the scene graph is deeper than %1 levels (a cycle?)").arg(MaxDepth);
            return false;
        }
        const glm::mat4 xf = parent * toGlm(node->mTransformation);
        const glm::mat3 nxf = glm::inverseTranspose(glm::mat3(xf));
        for (unsigned i = 0; i < node->mNumMeshes; ++i) {
            if (m_interrupter.wasInterrupted(90)) {
                m_error = QStringLiteral("cancelled");
                m_cancelled = true;
                return false;
            }
            if (node->mMeshes[i] >= m_scene.mNumMeshes)
                continue;
            appendMesh(mesh, *m_scene.mMeshes[node->mMeshes[i]], xf, nxf);
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c)
            if (!walk(mesh, node->mChildren[c], xf, depth + 1))
                return false;
        return true;
    }

    void appendMesh(TriangleMesh &mesh, const aiMesh &m, const glm::mat4 &xf, const glm::mat3 &nxf)
    {
        ImportReport &report = mesh.report();
        if (!(m.mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) {
            // aiProcess_SortByPType leaves one primitive type per mesh.
            if (m.mPrimitiveTypes & aiPrimitiveType_POINT)
                report.droppedPoints += m.mNumFaces;
            else if (m.mPrimitiveTypes & aiPrimitiveType_LINE)
                report.droppedLines += m.mNumFaces;
            return;
        }
        const std::uint32_t base = std::uint32_t(mesh.positions().size());
        for (unsigned v = 0; v < m.mNumVertices; ++v) {
            const aiVector3D &p = m.mVertices[v];
            mesh.positions().push_back(glm::vec3(xf * glm::vec4(p.x, p.y, p.z, 1.0f)));
            if (m_hasNormals) {
                glm::vec3 n(0.0f);
                if (m.mNormals) {
                    n = nxf * glm::vec3(m.mNormals[v].x, m.mNormals[v].y, m.mNormals[v].z);
                    const float len = glm::length(n);
                    n = len > 0.0f ? n / len : glm::vec3(0.0f);
                }
                mesh.normals().push_back(n);
            }
            if (m_hasUvs)
                mesh.uvs().push_back(m.mTextureCoords[0] ? glm::vec2(m.mTextureCoords[0][v].x, m.mTextureCoords[0][v].y)
                                                         : glm::vec2(0.0f));
            if (m_hasColours) {
                glm::vec4 c(1.0f);
                if (m.mColors[0])
                    c = glm::vec4(m.mColors[0][v].r, m.mColors[0][v].g, m.mColors[0][v].b, m.mColors[0][v].a);
                mesh.colours().push_back(glm::clamp(c, 0.0f, 1.0f));
            }
        }
        const std::uint32_t material = m.mMaterialIndex < mesh.materials().size() ? m.mMaterialIndex : 0u;
        for (unsigned f = 0; f < m.mNumFaces; ++f) {
            const aiFace &face = m.mFaces[f];
            if (face.mNumIndices != 3)
                continue; // SortByPType can leave a stray point or line in a mixed mesh
            bool valid = true;
            for (int k = 0; k < 3; ++k)
                valid &= face.mIndices[k] < m.mNumVertices;
            if (!valid)
                continue;
            for (int k = 0; k < 3; ++k)
                mesh.indices().push_back(base + face.mIndices[k]);
            mesh.triangleMaterials().push_back(material);
        }
    }

    void convertMaterials(TriangleMesh &mesh)
    {
        QHash<QString, int> textureIndex;
        for (unsigned i = 0; i < m_scene.mNumMaterials; ++i) {
            const aiMaterial *am = m_scene.mMaterials[i];
            Material mat;
            aiString name;
            if (am->Get(AI_MATKEY_NAME, name) == AI_SUCCESS)
                mat.name = QString::fromUtf8(name.C_Str());
            aiColor4D c(1, 1, 1, 1);
            if (am->Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS || am->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)
                mat.baseColour = glm::clamp(glm::vec4(c.r, c.g, c.b, c.a), 0.0f, 1.0f);
            float opacity = 1.0f;
            if (am->Get(AI_MATKEY_OPACITY, opacity) == AI_SUCCESS && opacity >= 0.0f && opacity <= 1.0f)
                mat.baseColour.a *= opacity;
            if (m_options.loadTextures) {
                aiString texPath;
                unsigned uvIndex = 0;
                bool found = am->GetTexture(aiTextureType_BASE_COLOR, 0, &texPath, nullptr, &uvIndex) == AI_SUCCESS
                    || am->GetTexture(aiTextureType_DIFFUSE, 0, &texPath, nullptr, &uvIndex) == AI_SUCCESS;
                if (found && texPath.length > 0) {
                    const QString key = QString::fromUtf8(texPath.C_Str());
                    auto it = textureIndex.find(key);
                    if (it == textureIndex.end()) {
                        Texture tex = loadTexture(key, mesh.report());
                        int index = -1;
                        if (!tex.isNull()) {
                            index = int(mesh.textures().size());
                            mesh.textures().push_back(std::move(tex));
                        }
                        it = textureIndex.insert(key, index);
                    }
                    mat.texture = it.value();
                    mat.uvChannel = int(uvIndex);
                    if (uvIndex != 0 && mat.texture >= 0)
                        mesh.report().warnings << QStringLiteral("material '%1' uses UV set %2; only set 0 is imported")
                                                      .arg(mat.name).arg(uvIndex);
                }
            }
            mesh.materials().push_back(std::move(mat));
        }
        if (mesh.materials().empty())
            mesh.materials().push_back(Material{});
    }

    Texture loadTexture(const QString &ref, ImportReport &report)
    {
        const QByteArray utf8 = ref.toUtf8();
        if (const aiTexture *embedded = m_scene.GetEmbeddedTexture(utf8.constData())) {
            QImage image;
            if (embedded->mHeight == 0) {
                // Compressed file bytes (PNG, JPEG...) kept as they were in the file.
                QByteArray bytes = QByteArray::fromRawData(reinterpret_cast<const char *>(embedded->pcData), int(embedded->mWidth));
                QBuffer buffer(&bytes);
                QImageReader reader(&buffer);
                QString why;
                Texture t = decodeWithin(reader, QStringLiteral("embedded:%1").arg(ref), m_textureBudget, why);
                if (t.isNull())
                    report.warnings << QStringLiteral("embedded texture '%1' is not used: %2; using the material colour").arg(ref, why);
                return t;
            } else if (embedded->mWidth > 0 && embedded->mWidth < 65536 && embedded->mHeight < 65536
                       && 4 * std::uint64_t(embedded->mWidth) * embedded->mHeight <= m_textureBudget) {
                m_textureBudget -= 4 * std::uint64_t(embedded->mWidth) * embedded->mHeight;
                image = QImage(int(embedded->mWidth), int(embedded->mHeight), QImage::Format_RGBA8888);
                for (unsigned y = 0; y < embedded->mHeight; ++y) {
                    uchar *row = image.scanLine(int(y));
                    for (unsigned x = 0; x < embedded->mWidth; ++x) {
                        const aiTexel &t = embedded->pcData[y * embedded->mWidth + x];
                        row[4 * x] = t.r, row[4 * x + 1] = t.g, row[4 * x + 2] = t.b, row[4 * x + 3] = t.a;
                    }
                }
            }
            if (image.isNull()) {
                report.warnings << QStringLiteral("embedded texture '%1' could not be decoded; using the material colour").arg(ref);
                return {};
            }
            return textureOf(std::move(image), QStringLiteral("embedded:%1").arg(ref));
        }
        QString rel = ref;
        rel.replace(QLatin1Char('\\'), QLatin1Char('/'));
        const QStringList candidates{rel, m_dir.filePath(rel), m_dir.filePath(QFileInfo(rel).fileName())};
        bool outside = false;
        for (const QString &candidate : candidates) {
            const QFileInfo fi(candidate);
            if (!fi.isFile())
                continue;
            // As a glTF's and an OBJ's, a texture is read only from the mesh's folder and
            // below, links followed (a .dae or .fbx could name any image on the disk).
            if (!m_options.anyFolder && !MeshImporter::liesWithin(m_dir, QFile::encodeName(fi.canonicalFilePath()))) {
                outside = true;
                continue; // (the next candidate may lie beside the mesh)
            }
            m_interrupter.reading(std::uint64_t(fi.size())); // (a watchdog gives decoding time for it)
            QImageReader reader(fi.absoluteFilePath());
            QString why;
            Texture t = decodeWithin(reader, fi.absoluteFilePath(), m_textureBudget, why);
            if (t.isNull())
                report.warnings << QStringLiteral("texture '%1' is not used: %2; using the material colour").arg(fi.filePath(), why);
            return t;
        }
        if (outside)
            report.warnings << QStringLiteral("texture '%1' is outside the mesh's folder (textures are read only beside it or below); "
                                              "using the material colour").arg(ref);
        else
            report.warnings << QStringLiteral("texture '%1' not found; using the material colour").arg(ref);
        return {};
    }

    const aiScene &m_scene;
    QDir m_dir;
    const MeshImporter::Options &m_options;
    Interrupter &m_interrupter;
    std::uint64_t m_textureBudget; // what the textures may still take
    QString m_error;
    bool m_cancelled = false;
    bool m_hasColours = false, m_hasUvs = false, m_hasNormals = false;

public:
    bool cancelled() const { return m_cancelled; }
};

} // namespace

Result<TriangleMesh> convertScene(const aiScene &scene, const QString &path, const MeshImporter::Options &options,
                                  Interrupter &interrupter)
{
    TriangleMesh mesh;
    mesh.sourcePath() = path;
    SceneConverter converter(scene, path, options, interrupter);
    if (!converter.convert(mesh)) {
        if (converter.cancelled())
            return makeError(Error::Kind::Cancelled, QStringLiteral("loading %1 was cancelled").arg(path));
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2").arg(path, converter.error()));
    }
    return mesh;
}

} // namespace voxsmith
