// libFuzzer target: the import path behind assimp. The fuzzed bytes describe a scene of the
// shapes assimp hands over (meshes with any vertex values, faces of 1 to 4 corners and indices
// past the end, any primitive-type bits and material index, normals, UVs and colours or none,
// materials with colours, opacity and textures by path or embedded, embedded textures raw or as
// compressed bytes for Qt's decoders, a node graph with any transforms and mesh references,
// deeper than the converter's bound), and it goes all the way: convertScene() (the import
// module's converter), the helper's encoding and the caller's decoding, which must agree, the
// checks MeshImporter runs, and a CPU voxelization with colours. assimp's own parsers are not
// fuzzed here: they run in the import helper, whose failures are contained.
#include "fuzzinput.h"

#include "mesh/importhelper.h"
#include "mesh/sceneconverter.h"
#include "voxelize/cpuvoxelizer.h"

#include <assimp/material.h>
#include <assimp/scene.h>

#include <QGuiApplication>

#include <cstdlib>
#include <cstring>

namespace {

/// The fuzzed bytes, taken from the front; zeros once they run out.
class Bytes
{
public:
    Bytes(const std::uint8_t *data, std::size_t size) : m_p(data), m_left(size) {}
    template<typename T>
    T take()
    {
        T v{};
        const std::size_t n = std::min(sizeof v, m_left);
        std::memcpy(&v, m_p, n);
        m_p += n;
        m_left -= n;
        return v;
    }
    std::uint8_t byte() { return take<std::uint8_t>(); }
    /// A float: raw bits (NaN, infinities, 1e38, denormals) or a small value.
    float real() { return (byte() & 1) ? take<float>() : float(std::int8_t(byte())) / 16.0f; }
    std::size_t left() const { return m_left; }

private:
    const std::uint8_t *m_p;
    std::size_t m_left;
};

aiMesh *makeMesh(Bytes &b)
{
    auto *m = new aiMesh;
    const unsigned nv = b.byte() % 65;
    m->mNumVertices = nv;
    m->mVertices = new aiVector3D[nv];
    const std::uint8_t has = b.byte();
    if (has & 1)
        m->mNormals = new aiVector3D[nv];
    if (has & 2) {
        m->mTextureCoords[0] = new aiVector3D[nv];
        m->mNumUVComponents[0] = 2;
    }
    if (has & 4)
        m->mColors[0] = new aiColor4D[nv];
    for (unsigned v = 0; v < nv; ++v) {
        m->mVertices[v] = aiVector3D(b.real(), b.real(), b.real());
        if (m->mNormals)
            m->mNormals[v] = aiVector3D(b.real(), b.real(), b.real());
        if (m->mTextureCoords[0])
            m->mTextureCoords[0][v] = aiVector3D(b.real(), b.real(), 0.0f);
        if (m->mColors[0])
            m->mColors[0][v] = aiColor4D(b.real(), b.real(), b.real(), b.real());
    }
    m->mPrimitiveTypes = (b.byte() & 1) ? unsigned(aiPrimitiveType_TRIANGLE) : b.byte() & 0xfu;
    const unsigned nf = b.byte() % 65;
    m->mNumFaces = nf;
    m->mFaces = new aiFace[nf];
    for (unsigned f = 0; f < nf; ++f) {
        aiFace &face = m->mFaces[f];
        const std::uint8_t corners = b.byte();
        face.mNumIndices = corners % 8 < 5 ? 3 : 1 + corners % 4;
        face.mIndices = new unsigned[face.mNumIndices];
        for (unsigned k = 0; k < face.mNumIndices; ++k)
            face.mIndices[k] = b.byte() % (nv + 2); // past the end, now and then
    }
    m->mMaterialIndex = b.byte() % 5;
    return m;
}

aiMaterial *makeMaterial(Bytes &b)
{
    auto *mat = new aiMaterial;
    const aiString name(std::string(1 + b.byte() % 8, char('a' + b.byte() % 26)));
    mat->AddProperty(&name, AI_MATKEY_NAME);
    const aiColor4D colour(b.real(), b.real(), b.real(), b.real());
    if (b.byte() & 1)
        mat->AddProperty(&colour, 1, AI_MATKEY_BASE_COLOR);
    else
        mat->AddProperty(&colour, 1, AI_MATKEY_COLOR_DIFFUSE);
    const float opacity = b.real();
    mat->AddProperty(&opacity, 1, AI_MATKEY_OPACITY);
    static const char *const textures[] = {"", "*0", "*1", "*9", "missing.png", "sub\\missing.png"};
    const std::uint8_t t = b.byte();
    if (t % 7 < 6) {
        const aiString path(textures[t % 7]);
        mat->AddProperty(&path, AI_MATKEY_TEXTURE((t & 8) ? aiTextureType_BASE_COLOR : aiTextureType_DIFFUSE, 0));
        const int uv = b.byte() % 3;
        mat->AddProperty(&uv, 1, AI_MATKEY_UVWSRC((t & 8) ? aiTextureType_BASE_COLOR : aiTextureType_DIFFUSE, 0));
    }
    return mat;
}

aiTexture *makeTexture(Bytes &b)
{
    auto *t = new aiTexture;
    if (b.byte() & 1) {
        // Compressed: file bytes for Qt's decoders, often behind a real signature.
        static const char *const signatures[] = {"\x89PNG\r\n\x1a\n", "\xff\xd8\xff", "BM", "GIF89a", ""};
        const char *sig = signatures[b.byte() % 5];
        const std::size_t sigLen = std::strlen(sig), len = sigLen + b.byte();
        t->mWidth = unsigned(len);
        t->mHeight = 0;
        t->pcData = new aiTexel[(len + 3) / 4 + 1];
        auto *bytes = reinterpret_cast<char *>(t->pcData);
        std::memcpy(bytes, sig, sigLen);
        for (std::size_t i = sigLen; i < len; ++i)
            bytes[i] = char(b.byte());
        std::strncpy(t->achFormatHint, "png", sizeof t->achFormatHint);
    } else {
        t->mWidth = 1 + b.byte() % 8;
        t->mHeight = 1 + b.byte() % 8;
        t->pcData = new aiTexel[t->mWidth * t->mHeight];
        for (unsigned i = 0; i < t->mWidth * t->mHeight; ++i)
            t->pcData[i] = aiTexel{b.byte(), b.byte(), b.byte(), b.byte()};
    }
    return t;
}

void fillNode(aiNode *node, Bytes &b)
{
    const std::uint8_t form = b.byte();
    if (form % 3 == 1) {
        const float s = b.real();
        node->mTransformation = aiMatrix4x4(aiVector3D(s, s, s), aiQuaternion(), aiVector3D(b.real(), b.real(), b.real()));
    } else if (form % 3 == 2) {
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c)
                node->mTransformation[r][c] = b.real();
    }
    node->mNumMeshes = b.byte() % 4;
    node->mMeshes = new unsigned[node->mNumMeshes];
    for (unsigned i = 0; i < node->mNumMeshes; ++i)
        node->mMeshes[i] = b.byte() % 6; // past the scene's meshes, now and then
}

[[noreturn]] void disagree(const char *what)
{
    std::fprintf(stderr, "the helper's decoding disagrees with its encoding: %s\n", what);
    std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    using namespace voxsmith;
    static int argc = 1;
    static char name[] = "fuzz_scene";
    static char *argv[] = {name, nullptr};
    static QGuiApplication app(argc, argv); // QImage's decoders want one
    Bytes b(data, size);
    aiScene scene;
    scene.mNumMeshes = b.byte() % 5;
    scene.mMeshes = new aiMesh *[scene.mNumMeshes];
    for (unsigned i = 0; i < scene.mNumMeshes; ++i)
        scene.mMeshes[i] = makeMesh(b);
    scene.mNumMaterials = b.byte() % 4;
    scene.mMaterials = new aiMaterial *[scene.mNumMaterials];
    for (unsigned i = 0; i < scene.mNumMaterials; ++i)
        scene.mMaterials[i] = makeMaterial(b);
    scene.mNumTextures = b.byte() % 3;
    scene.mTextures = new aiTexture *[scene.mNumTextures];
    for (unsigned i = 0; i < scene.mNumTextures; ++i)
        scene.mTextures[i] = makeTexture(b);
    // A root and a chain of children, now and then deeper than the converter goes (256).
    scene.mRootNode = new aiNode("root");
    fillNode(scene.mRootNode, b);
    const int depth = b.byte() % 4 == 0 ? 250 + b.byte() % 16 : b.byte() % 4;
    aiNode *parent = scene.mRootNode;
    for (int d = 0; d < depth; ++d) {
        auto *child = new aiNode("child");
        child->mParent = parent;
        parent->mNumChildren = 1;
        parent->mChildren = new aiNode *[1]{child};
        if (d < 8 || d > 240)
            fillNode(child, b);
        parent = child;
    }

    const QString path = fuzz::writeInput(data, 0, "scene.glb"); // where relative textures are looked for
    MeshImporter::Options options;
    NullInterrupter none;
    Result<TriangleMesh> mesh = convertScene(scene, path, options, none);
    if (!mesh)
        return 0;
    // The trip back from the helper: what it encodes, the caller decodes, whole.
    helperprocess::Writer w;
    importhelper::encode(mesh, w);
    const QByteArray answer = w.take();
    Result<TriangleMesh> back = importhelper::decode(answer.constData(), std::size_t(answer.size()));
    if (!back)
        disagree(qPrintable(back.error().message));
    // Positions by their bytes: NaN compares unequal to itself.
    if (back->positions().size() != mesh->positions().size() || back->indices() != mesh->indices()
        || back->triangleMaterials() != mesh->triangleMaterials() || back->textures().size() != mesh->textures().size()
        || (!back->positions().empty() && std::memcmp(back->positions().data(), mesh->positions().data(), back->positions().size() * sizeof(glm::vec3)) != 0))
        disagree("the mesh differs");
    // What MeshImporter::load does next, then a small voxelization with colours and normals.
    TriangleMesh &m = back.value();
    m.dropNonFiniteTriangles();
    if (m.triangleCount() == 0)
        return 0;
    VoxelizeOptions o;
    o.resolution = 16; // the smallest the voxelizer takes
    o.backend = Backend::Cpu;
    o.normals = (size & 1) != 0;
    (void)CpuVoxelizer::voxelize(m, o);
    return 0;
}
