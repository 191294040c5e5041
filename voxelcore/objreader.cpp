// Wavefront OBJ through tinyobjloader: several times faster than assimp on big scans, and OBJ
// is the most common input. Produces the same TriangleMesh as the assimp path.
#include "meshimporter.h"

#include <tiny_obj_loader.h>

#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QHash>

#include <glm/common.hpp>

#include <cstring>
#include <unordered_map>

namespace voxsmith {

Result<TriangleMesh> loadObjFast(const QString &path, const MeshImporter::Options &options,
                                 Interrupter &interrupter)
{
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = true;
    config.mtl_search_path = QFile::encodeName(QFileInfo(path).absolutePath()).toStdString();
    tinyobj::ObjReader reader;
    const bool ok = reader.ParseFromFile(QFile::encodeName(path).toStdString(), config);
    if (!ok) {
        QString why = QString::fromStdString(reader.Error()).trimmed();
        return makeError(Error::Kind::Input, QStringLiteral("cannot read %1: %2")
                                                 .arg(path, why.isEmpty() ? QStringLiteral("not a valid OBJ file") : why));
    }
    if (interrupter.wasInterrupted(60))
        return makeError(Error::Kind::Cancelled, QStringLiteral("loading %1 was cancelled").arg(path));

    const tinyobj::attrib_t &attrib = reader.GetAttrib();
    TriangleMesh mesh;
    mesh.sourcePath() = path;
    ImportReport &report = mesh.report();

    // Materials; faces without one use a white default appended at the end.
    QHash<QString, int> textureIndex;
    const QDir dir = QFileInfo(path).absoluteDir();
    for (const tinyobj::material_t &m : reader.GetMaterials()) {
        Material mat;
        mat.name = QString::fromStdString(m.name);
        mat.baseColour = glm::clamp(glm::vec4(m.diffuse[0], m.diffuse[1], m.diffuse[2], m.dissolve), 0.0f, 1.0f);
        if (options.loadTextures && !m.diffuse_texname.empty()) {
            QString rel = QString::fromStdString(m.diffuse_texname);
            rel.replace(QLatin1Char('\\'), QLatin1Char('/'));
            auto it = textureIndex.find(rel);
            if (it == textureIndex.end()) {
                int index = -1;
                const QStringList candidates{dir.filePath(rel), dir.filePath(QFileInfo(rel).fileName())};
                bool found = false;
                for (const QString &c : candidates) {
                    if (!QFileInfo(c).isFile())
                        continue;
                    found = true;
                    QImage image(c);
                    if (image.isNull()) {
                        report.warnings << QStringLiteral("texture '%1' could not be decoded; using the material colour").arg(c);
                    } else {
                        index = int(mesh.textures().size());
                        mesh.textures().emplace_back(image, QFileInfo(c).absoluteFilePath());
                    }
                    break;
                }
                if (!found)
                    report.warnings << QStringLiteral("texture '%1' not found; using the material colour").arg(rel);
                it = textureIndex.insert(rel, index);
            }
            mat.texture = it.value();
        }
        mesh.materials().push_back(std::move(mat));
    }
    const std::uint32_t defaultMaterial = std::uint32_t(mesh.materials().size());
    mesh.materials().push_back(Material{QStringLiteral("default")});
    const QString warning = QString::fromStdString(reader.Warning()).trimmed();
    if (warning.contains(QLatin1String("not found"), Qt::CaseInsensitive) || warning.contains(QLatin1String("mtl"), Qt::CaseInsensitive))
        report.warnings << QStringLiteral("OBJ reader: %1").arg(warning.section(QLatin1Char('\n'), 0, 0));

    const std::size_t nv = attrib.vertices.size() / 3;
    const std::size_t nt = attrib.texcoords.size() / 2;
    bool hasColours = false;
    for (std::size_t i = 0; i < attrib.colors.size() && !hasColours; ++i)
        hasColours = attrib.colors[i] != 1.0f;
    bool anyTexture = false;
    for (const Material &m : mesh.materials())
        anyTexture |= m.texture >= 0;
    const bool useUvs = anyTexture && nt > 0;

    std::size_t faceCount = 0;
    for (const tinyobj::shape_t &s : reader.GetShapes()) {
        faceCount += s.mesh.num_face_vertices.size();
        report.droppedLines += s.lines.num_line_vertices.size();
        report.droppedPoints += s.points.indices.size();
    }
    mesh.indices().reserve(faceCount * 3);
    mesh.triangleMaterials().reserve(faceCount);

    // Without UVs, positions are shared as in the file. With UVs, one vertex per distinct
    // (position, texcoord) pair.
    std::unordered_map<std::uint64_t, std::uint32_t> remap;
    if (!useUvs) {
        mesh.positions().resize(nv);
        std::memcpy(mesh.positions().data(), attrib.vertices.data(), nv * sizeof(glm::vec3));
        if (hasColours) {
            mesh.colours().resize(nv);
            for (std::size_t i = 0; i < nv; ++i)
                mesh.colours()[i] = glm::vec4(attrib.colors[3 * i], attrib.colors[3 * i + 1], attrib.colors[3 * i + 2], 1.0f);
        }
    } else {
        remap.reserve(faceCount * 2);
    }
    auto vertexFor = [&](const tinyobj::index_t &idx) -> std::uint32_t {
        const std::uint64_t v = std::uint64_t(idx.vertex_index);
        if (!useUvs)
            return std::uint32_t(v);
        const std::uint64_t t = idx.texcoord_index >= 0 && std::size_t(idx.texcoord_index) < nt ? std::uint64_t(idx.texcoord_index) + 1 : 0;
        const std::uint64_t key = (v << 32) | t;
        auto [it, inserted] = remap.try_emplace(key, std::uint32_t(mesh.positions().size()));
        if (inserted) {
            mesh.positions().emplace_back(attrib.vertices[3 * v], attrib.vertices[3 * v + 1], attrib.vertices[3 * v + 2]);
            mesh.uvs().push_back(t ? glm::vec2(attrib.texcoords[2 * (t - 1)], attrib.texcoords[2 * (t - 1) + 1]) : glm::vec2(0.0f));
            if (hasColours)
                mesh.colours().emplace_back(attrib.colors[3 * v], attrib.colors[3 * v + 1], attrib.colors[3 * v + 2], 1.0f);
        }
        return it->second;
    };

    std::size_t shapeNo = 0;
    for (const tinyobj::shape_t &s : reader.GetShapes()) {
        if (interrupter.wasInterrupted(60 + int(30 * shapeNo++ / std::max<std::size_t>(1, reader.GetShapes().size()))))
            return makeError(Error::Kind::Cancelled, QStringLiteral("loading %1 was cancelled").arg(path));
        std::size_t offset = 0;
        for (std::size_t f = 0; f < s.mesh.num_face_vertices.size(); ++f) {
            const unsigned n = s.mesh.num_face_vertices[f];
            if (n == 3) {
                bool valid = true;
                for (unsigned k = 0; k < 3; ++k) {
                    const int vi = s.mesh.indices[offset + k].vertex_index;
                    valid &= vi >= 0 && std::size_t(vi) < nv;
                }
                if (valid) {
                    for (unsigned k = 0; k < 3; ++k)
                        mesh.indices().push_back(vertexFor(s.mesh.indices[offset + k]));
                    const int m = f < s.mesh.material_ids.size() ? s.mesh.material_ids[f] : -1;
                    mesh.triangleMaterials().push_back(m >= 0 && std::uint32_t(m) < defaultMaterial ? std::uint32_t(m)
                                                                                                   : defaultMaterial);
                }
            } else if (n == 2) {
                ++report.droppedLines;
            } else if (n == 1) {
                ++report.droppedPoints;
            }
            offset += n;
        }
    }
    return mesh;
}

} // namespace voxsmith
