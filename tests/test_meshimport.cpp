// Mesh import over Debian's assimp-testmodels and bad inputs; each model voxelizes.
#include "testutil.h"

#include "voxelize/cpuvoxelizer.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "processmemory.h"
#include <tbb/global_control.h>
#include <QFileInfo>

#include <QDir>
#include <QFile>
#include <QTest>

#include <cstdio>

#include <glm/geometric.hpp>

#include <cmath>
#include <cstring>
#include <limits>

using namespace voxsmith;

class TestMeshImport : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void models_data();
    void models();
    void bruteForceOnRealModels_data();
    void bruteForceOnRealModels();
    void objReaderMatchesAssimp_data();
    void objReaderMatchesAssimp();
    void nodeTransformsApplied();
    void badInputs_data();
    void badInputs();
    void nonFiniteVerticesDropped();
    void missingTextureWarns();
    void objReaderHostileCases();
    void mapKdOptionsBeforeTheName();
    void objFilesOutsideItsFolderAreNotRead();
    void texturesShareABudget();
    void namesThatAreNotUtf8();
    void gltfUrisStayInTheirFolder();
    void hugeTextureCoordinates();
    void hugePolygonsAreBounded();
    void objFeaturesThatStartMidFile();
    void bigObjIsReadChunkByChunk();
    void nameFiltersListFormats();
};

void TestMeshImport::models_data()
{
    QTest::addColumn<QString>("file");
    QTest::addColumn<bool>("textured"); // a diffuse texture must load
    const struct { const char *path; bool textured; } models[] = {
        {"OBJ/spider.obj", true},
        {"OBJ/box.obj", false},
        {"OBJ/cube_with_vertexcolors.obj", false},
        {"OBJ/concave_polygon.obj", false},
        {"OBJ/WusonOBJ.obj", false},
        {"PLY/Wuson.ply", false},
        {"PLY/cube_binary.ply", false},
        {"PLY/float-color.ply", false},
        {"STL/Spider_binary.stl", false},
        {"STL/Spider_ascii.stl", false},
        {"STL/sphereWithHole.stl", false},
        {"OFF/Wuson.off", false},
        {"glTF2/BoxTextured-glTF/BoxTextured.gltf", true},
        {"glTF2/BoxTextured-glTF-Binary/BoxTextured.glb", true},
        {"glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf", true},
        {"glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb", false},
        {"FBX/spider.fbx", false},
        {"FBX/box.fbx", false},
        {"FBX/cubes_with_mirroring_and_pivot.fbx", false},
        {"Collada/duck.dae", true},
        {"Collada/teapot_instancenodes.DAE", false},
        {"Collada/kwxport_test_vcolors.dae", false},
        {"3DS/fels.3ds", false},
        {"3DS/cube_with_diffuse_texture.3DS", false},
        {"AC/Wuson.ac", false},
        {"AC/SphereWithLight.ac", false},
        {"X/Testwuson.X", false},
        {"MS3D/jeep1.ms3d", false},
    };
    for (const auto &m : models)
        QTest::newRow(m.path) << test::assimpModel(QString::fromUtf8(m.path)) << m.textured;
}

void TestMeshImport::models()
{
    QFETCH(QString, file);
    QFETCH(bool, textured);
    QVERIFY2(QFile::exists(file), qPrintable(file));
    const Result<TriangleMesh> mesh = MeshImporter::load(file);
    QVERIFY2(mesh, mesh ? "" : qPrintable(mesh.error().message));
    QVERIFY(mesh->triangleCount() > 0);
    QVERIFY(!mesh->bounds().isEmpty());
    if (textured) {
        QVERIFY2(!mesh->textures().empty(), qPrintable(mesh->report().warnings.join(QStringLiteral("; "))));
        QVERIFY(!mesh->uvs().empty());
    }
    for (int n : {64, 200}) {
        VoxelizeOptions o;
        o.resolution = n;
        const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh.value(), o);
        QVERIFY2(g, g ? "" : qPrintable(g.error().message));
        QVERIFY(g->voxelCount() > 0);
        QCOMPARE(std::max({g->spec().dims.x, g->spec().dims.y, g->spec().dims.z}), n);
    }
}

void TestMeshImport::bruteForceOnRealModels_data()
{
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("n");
    QTest::newRow("spider obj 40") << test::assimpModel(QStringLiteral("OBJ/spider.obj")) << 40;
    QTest::newRow("wuson ply 32") << test::assimpModel(QStringLiteral("PLY/Wuson.ply")) << 32;
    QTest::newRow("sphere with hole stl 48") << test::assimpModel(QStringLiteral("STL/sphereWithHole.stl")) << 48;
    QTest::newRow("duck dae 30") << test::assimpModel(QStringLiteral("Collada/duck.dae")) << 30;
    QTest::newRow("box gltf 24") << test::assimpModel(QStringLiteral("glTF2/BoxTextured-glTF/BoxTextured.gltf")) << 24;
}

void TestMeshImport::bruteForceOnRealModels()
{
    QFETCH(QString, file);
    QFETCH(int, n);
    const Result<TriangleMesh> mesh = MeshImporter::load(file);
    QVERIFY(mesh);
    VoxelizeOptions o;
    o.resolution = n;
    o.colour = false;
    const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh.value(), o);
    QVERIFY(g);
    const test::VoxelSet got = test::voxelSet(g.value());
    // The tie margin, give or take 1e-7 voxel (see test_cpuvoxelizer).
    QCOMPARE(test::difference(test::bruteForceConservative(mesh.value(), g->spec(), VoxelizeOptions::TieMargin - 1e-7), got).size(), std::size_t(0));
    QCOMPARE(test::difference(got, test::bruteForceConservative(mesh.value(), g->spec(), VoxelizeOptions::TieMargin + 1e-7)).size(), std::size_t(0));
}

void TestMeshImport::objReaderMatchesAssimp_data()
{
    QTest::addColumn<QString>("file");
    QTest::newRow("spider") << test::assimpModel(QStringLiteral("OBJ/spider.obj"));
    QTest::newRow("wuson") << test::assimpModel(QStringLiteral("OBJ/WusonOBJ.obj"));
    QTest::newRow("vertex colours") << test::assimpModel(QStringLiteral("OBJ/cube_with_vertexcolors.obj"));
    QTest::newRow("concave polygon") << test::assimpModel(QStringLiteral("OBJ/concave_polygon.obj"));
    QTest::newRow("materials") << test::assimpModel(QStringLiteral("OBJ/cube_usemtl.obj"));
}

void TestMeshImport::objReaderMatchesAssimp()
{
    // The fast OBJ path and assimp must give the same surface. assimp's number parser is not
    // correctly rounded (it reads 1.515251 as 1.51525092), so a few voxels on exact ties may
    // differ; more than 0.5% would mean a different surface.
    QFETCH(QString, file);
    MeshImporter::Options fast, slow;
    slow.forceAssimp = true;
    NullInterrupter none;
    const Result<TriangleMesh> a = MeshImporter::load(file, fast, none), b = MeshImporter::load(file, slow, none);
    QVERIFY(a && b);
    QCOMPARE(a->triangleCount(), b->triangleCount());
    // assimp also loads textures of materials no face uses; we load only those in use.
    QCOMPARE(a->textures().empty(), b->textures().empty());
    QCOMPARE(a->colours().empty(), b->colours().empty());
    VoxelizeOptions o;
    o.resolution = 64;
    o.colour = false;
    const Result<VoxelGrid> ga = CpuVoxelizer::voxelize(a.value(), o), gb = CpuVoxelizer::voxelize(b.value(), o);
    QVERIFY(ga && gb);
    QCOMPARE(ga->spec().dims, gb->spec().dims);
    const test::VoxelSet sa = test::voxelSet(ga.value()), sb = test::voxelSet(gb.value());
    const std::size_t diff = test::difference(sa, sb).size() + test::difference(sb, sa).size();
    QVERIFY2(diff * 200 <= sa.size(), qPrintable(QStringLiteral("%1 of %2 voxels differ").arg(diff).arg(sa.size())));
}

void TestMeshImport::nodeTransformsApplied()
{
    // teapot_instancenodes draws one teapot mesh through several transformed nodes: the
    // imported mesh must hold every instance, not one teapot at the origin.
    const QString file = test::assimpModel(QStringLiteral("Collada/teapot_instancenodes.DAE"));
    const Result<TriangleMesh> mesh = MeshImporter::load(file);
    QVERIFY(mesh);
    MeshImporter::Options o;
    o.forceAssimp = true;
    QVERIFY(mesh->triangleCount() > 0);
    const glm::dvec3 ext = mesh->bounds().extent();
    // The instances are laid out side by side: the scene is much wider than it is tall.
    QVERIFY2(std::max(ext.x, ext.y) > 2.0 * ext.z || std::max(ext.x, ext.z) > 2.0 * ext.y,
             qPrintable(QStringLiteral("%1 %2 %3").arg(ext.x).arg(ext.y).arg(ext.z)));
}

void TestMeshImport::badInputs_data()
{
    QTest::addColumn<QString>("name");
    QTest::addColumn<QByteArray>("content");
    QTest::addColumn<QString>("message");
    QTest::newRow("missing file") << QString() << QByteArray() << QStringLiteral("no such file");
    QTest::newRow("empty file") << QStringLiteral("empty.obj") << QByteArray("") << QStringLiteral("empty");
    QByteArray garbage;
    for (int i = 0; i < 4096; ++i)
        garbage.append(char((i * 7919 + 13) % 256));
    QTest::newRow("garbage obj") << QStringLiteral("garbage.obj") << garbage << QStringLiteral("cannot");
    QTest::newRow("garbage stl") << QStringLiteral("garbage.stl") << garbage << QStringLiteral("cannot");
    QTest::newRow("garbage gltf") << QStringLiteral("garbage.gltf") << garbage << QStringLiteral("cannot");
    QTest::newRow("no triangles") << QStringLiteral("points.obj") << QByteArray("v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\nl 1 2\n")
                                  << QStringLiteral("no triangles");
    QTest::newRow("only NaN triangles") << QStringLiteral("nan.obj") << QByteArray("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
                                        << QStringLiteral("no triangles");
    QTest::newRow("indices out of range") << QStringLiteral("range.obj") << QByteArray("v 0 0 0\nv 1 0 0\nf 1 2 9\n")
                                          << QStringLiteral("no triangles");
    // Through assimp: its validation names the bad index instead of the steps after it
    // working on a broken face.
    QTest::newRow("ply index out of range")
        << QStringLiteral("range.ply")
        << QByteArray("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                      "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 70000\n")
        << QStringLiteral("out of range");
}

void TestMeshImport::badInputs()
{
    QFETCH(QString, name);
    QFETCH(QByteArray, content);
    QFETCH(QString, message);
    const QString dir = test::scratchDir(QStringLiteral("badinputs"));
    QString path = dir + QStringLiteral("/does-not-exist.obj");
    if (!name.isEmpty()) {
        path = dir + QLatin1Char('/') + name;
        QVERIFY(test::writeFile(path, content));
    }
    const Result<TriangleMesh> mesh = MeshImporter::load(path);
    QVERIFY(!mesh);
    QVERIFY2(mesh.error().message.contains(message, Qt::CaseInsensitive), qPrintable(mesh.error().message));
    QVERIFY(mesh.error().message.contains(path));
}

void TestMeshImport::nonFiniteVerticesDropped()
{
    const QString path = test::scratchDir(QStringLiteral("nan")) + QStringLiteral("/mixed.obj");
    // nan, inf, and a value beyond float range (1e39) are all non-finite; 1e-50 is 0.
    QVERIFY(test::writeFile(path, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 1 1\nv 1 inf 0\nv 1e39 0 0\nv 1e-50 0 1\n"
                                  "f 1 2 3\nf 1 2 4\nf 2 3 5\nf 3 2 1\nf 1 2 6\nf 1 2 7\n"));
    const Result<TriangleMesh> mesh = MeshImporter::load(path);
    QVERIFY(mesh);
    QCOMPARE(int(mesh->triangleCount()), 3);
    QCOMPARE(int(mesh->report().droppedNonFinite), 3);
    QCOMPARE(mesh->positions()[6].x, 0.0f);
    QVERIFY(mesh->report().warnings.join(QLatin1Char(' ')).contains(QLatin1String("NaN")));
    VoxelizeOptions o;
    o.resolution = 16;
    QVERIFY(CpuVoxelizer::voxelize(mesh.value(), o));
}

void TestMeshImport::missingTextureWarns()
{
    const QString dir = test::scratchDir(QStringLiteral("missingtex"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.mtl"), "newmtl skin\nKd 0.2 0.4 0.6\nmap_Kd nowhere.png\n"));
    const QString obj = dir + QStringLiteral("/m.obj");
    QVERIFY(test::writeFile(obj, "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl skin\nf 1/1 2/2 3/3\n"));
    for (bool assimp : {false, true}) {
        MeshImporter::Options o;
        o.forceAssimp = assimp;
        NullInterrupter none;
        const Result<TriangleMesh> mesh = MeshImporter::load(obj, o, none);
        QVERIFY(mesh);
        QVERIFY2(mesh->report().warnings.join(QLatin1Char(' ')).contains(QLatin1String("nowhere.png")),
                 qPrintable(mesh->report().warnings.join(QLatin1Char(' '))));
        QVERIFY(mesh->textures().empty());
        // Falls back to the material colour.
        VoxelizeOptions vo;
        vo.resolution = 16;
        const Result<VoxelGrid> g = CpuVoxelizer::voxelize(mesh.value(), vo);
        QVERIFY(g);
        g->forEachVoxel([](const glm::ivec3 &, const VoxelAttributes &a) { QCOMPARE(a.colour, encodeRgba8(glm::vec4(0.2f, 0.4f, 0.6f, 1.0f))); });
    }
}

namespace {
// A @p size x @p size 24-bit BMP of one colour (Qt reads it through the import module).
QByteArray bmp(std::uint8_t r, std::uint8_t g, std::uint8_t b, int size = 1)
{
    const int row = (3 * size + 3) / 4 * 4;
    QByteArray d(54 + row * size, '\0');
    auto put32 = [&](int at, std::uint32_t v) { std::memcpy(d.data() + at, &v, 4); };
    d[0] = 'B';
    d[1] = 'M';
    put32(2, std::uint32_t(d.size()));
    put32(10, 54);
    put32(14, 40);
    put32(18, std::uint32_t(size));
    put32(22, std::uint32_t(size));
    d[26] = 1;  // planes
    d[28] = 24; // bits per pixel
    put32(34, std::uint32_t(row * size));
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            d[54 + y * row + 3 * x] = char(b);
            d[54 + y * row + 3 * x + 1] = char(g);
            d[54 + y * row + 3 * x + 2] = char(r);
        }
    return d;
}
} // namespace

// A mesh's textures share one budget (Options::textureBytes; by default a quarter of the
// memory): a texture past it is not decoded (its header says its size), and the mesh loads in
// the material colour there, saying why. Our OBJ reader and assimp alike.
void TestMeshImport::texturesShareABudget()
{
    const QString dir = test::scratchDir(QStringLiteral("texturebudget"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/a.bmp"), bmp(255, 0, 0, 256))); // 256 KiB decoded
    QVERIFY(test::writeFile(dir + QStringLiteral("/b.bmp"), bmp(0, 255, 0, 256)));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.mtl"), "newmtl a\nKd 1 1 1\nmap_Kd a.bmp\nnewmtl b\nKd 1 1 1\nmap_Kd b.bmp\n"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.obj"), "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0.5 0.5\n"
                                                            "usemtl a\nf 1/1 2/1 3/1\nusemtl b\nf 1/1 2/1 4/1\n"));
    for (const bool assimp : {false, true}) {
        MeshImporter::Options o;
        o.forceAssimp = assimp;
        NullInterrupter none;
        for (const std::uint64_t budget : {std::uint64_t(600) << 10, std::uint64_t(300) << 10}) {
            o.textureBytes = budget;
            const Result<TriangleMesh> mesh = MeshImporter::load(dir + QStringLiteral("/m.obj"), o, none);
            QVERIFY_OK(mesh);
            const QString said = mesh->report().warnings.join(QLatin1Char('\n'));
            if (budget > (std::uint64_t(512) << 10)) {
                QCOMPARE(int(mesh->textures().size()), 2);
                QVERIFY2(said.isEmpty(), qPrintable(said));
            } else {
                QCOMPARE(int(mesh->textures().size()), 1);
                QVERIFY2(said.contains(QLatin1String("b.bmp' is not used")) && said.contains(QLatin1String("its 256 x 256 texels would take 0.3 MB, more than the 0.0 MB left")),
                         qPrintable(said));
            }
        }
    }
}

// Cases the hostile-input run found in our OBJ reader, each read wrong before.
void TestMeshImport::objReaderHostileCases()
{
    const QString dir = test::scratchDir(QStringLiteral("objhostile"));
    // A UTF-8 byte order mark used to hide the first vertex and shift every index.
    QVERIFY(test::writeFile(dir + QStringLiteral("/bom.obj"), "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    Result<TriangleMesh> mesh = MeshImporter::load(dir + QStringLiteral("/bom.obj"));
    QVERIFY2(mesh, mesh ? "" : qPrintable(mesh.error().message));
    QCOMPARE(int(mesh->triangleCount()), 1);
    QCOMPARE(mesh->positions()[0], glm::vec3(0.0f));
    QCOMPARE(mesh->positions()[1], glm::vec3(1.0f, 0.0f, 0.0f));

    // 1e-341 written out with 340 zeros is below double's range: it is 0, not infinity (which
    // dropped the triangle as non-finite). So is 1000e-5000; 0.5e400 is infinity.
    const QByteArray tiny = "0." + QByteArray(340, '0') + "1";
    QVERIFY(test::writeFile(dir + QStringLiteral("/tiny.obj"),
                            "v " + tiny + " 0 0\nv 1 0 0\nv 0 1 1000e-5000\nv 0.5e400 0 0\nf 1 2 3\nf 1 2 4\n"));
    mesh = MeshImporter::load(dir + QStringLiteral("/tiny.obj"));
    QVERIFY(mesh);
    QCOMPARE(int(mesh->triangleCount()), 1);
    QCOMPARE(int(mesh->report().droppedNonFinite), 1);
    QCOMPARE(mesh->positions()[0].x, 0.0f);
    QCOMPARE(mesh->positions()[2].z, 0.0f);

    // A usemtl that is the last line of a 4 MiB parse chunk held only for that chunk's faces
    // (none): the faces after it kept the previous material.
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.mtl"), "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 0 0 1\n"));
    QByteArray big = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl blue\nf 1 2 3\n";
    const qsizetype chunk = qsizetype(4) << 20;
    const QByteArray usemtl = "usemtl red\n";
    big += "# " + QByteArray(chunk - 4 - big.size(), 'x') + "\n"; // the usemtl line starts just before the cut
    QVERIFY(big.size() < chunk && big.size() + usemtl.size() > chunk);
    big += usemtl + "f 1 2 3\n";
    QVERIFY(test::writeFile(dir + QStringLiteral("/chunks.obj"), big));
    mesh = MeshImporter::load(dir + QStringLiteral("/chunks.obj"));
    QVERIFY(mesh);
    QCOMPARE(int(mesh->triangleCount()), 2);
    QCOMPARE(mesh->materialOf(0).name, QStringLiteral("blue"));
    QCOMPARE(mesh->materialOf(1).name, QStringLiteral("red"));

    // A material library that never ends (/proc/self/pagemap reads as 8 bytes per page of the
    // address space) is read only up to a limit: this used to run out of memory.
    QVERIFY(test::writeFile(dir + QStringLiteral("/pagemap.obj"), "mtllib /proc/self/pagemap\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"));
    mesh = MeshImporter::load(dir + QStringLiteral("/pagemap.obj"));
    QVERIFY(mesh);
    QCOMPARE(int(mesh->triangleCount()), 1);
}

// map_Kd options that take words (-clamp on, -imfchan r) made the reader look for a texture
// named "on t.bmp".
void TestMeshImport::mapKdOptionsBeforeTheName()
{
    const QString dir = test::scratchDir(QStringLiteral("mapkd"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/t.bmp"), bmp(255, 0, 0)));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.mtl"),
                            "newmtl a\nKd 1 1 1\nmap_Kd -clamp on -blendu off -imfchan r -s 1 1 1 -bm 0.5 t.bmp\n"
                            "newmtl b\nKd 1 1 1\nmap_Kd -type sphere -mm 0 1 -o 0.5 t.bmp\n"
                            "newmtl c\nKd 1 1 1\nmap_Kd ./sub/../t.bmp\n"));
    QVERIFY(QDir().mkpath(dir + QStringLiteral("/sub")));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.obj"), "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0.5 0.5\n"
                                                            "usemtl a\nf 1/1 2/1 3/1\nusemtl b\nf 1/1 2/1 4/1\nusemtl c\nf 1/1 3/1 4/1\n"));
    const Result<TriangleMesh> mesh = MeshImporter::load(dir + QStringLiteral("/m.obj"));
    QVERIFY(mesh);
    QVERIFY2(mesh->report().warnings.isEmpty(), qPrintable(mesh->report().warnings.join(QLatin1Char(' '))));
    // One file, spelled three ways, is decoded once.
    QCOMPARE(int(mesh->textures().size()), 1);
    QCOMPARE(mesh->materialOf(0).texture, 0);
    QCOMPARE(mesh->materialOf(1).texture, 0);
    QCOMPARE(mesh->materialOf(2).texture, 0);
    const glm::vec4 red = mesh->textures()[0].sampleLinear(glm::vec2(0.5f));
    QCOMPARE(red, glm::vec4(1.0f, 0.0f, 0.0f, 1.0f));
}

// An OBJ's material libraries and textures are read from its folder and below only, as a
// glTF's are: `map_Kd /etc/shadow` was opened. Outside (by a path, by "..", by a link), the
// file is not read and the warning says why; below (a textures folder) it is.
void TestMeshImport::objFilesOutsideItsFolderAreNotRead()
{
    const QString root = test::scratchDir(QStringLiteral("objoutside"));
    const QString dir = root + QStringLiteral("/model");
    QVERIFY(QDir().mkpath(dir + QStringLiteral("/textures")));
    QVERIFY(test::writeFile(root + QStringLiteral("/secret.bmp"), bmp(0, 255, 0)));
    QVERIFY(test::writeFile(root + QStringLiteral("/up.mtl"), "newmtl u\nKd 0 0 1\n"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/textures/t.bmp"), bmp(255, 0, 0)));
    QVERIFY(QFile::link(root + QStringLiteral("/secret.bmp"), dir + QStringLiteral("/link.bmp")));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.mtl"),
                            QStringLiteral("newmtl a\nKd 1 1 1\nmap_Kd textures/t.bmp\n"
                                           "newmtl b\nKd 1 1 1\nmap_Kd ../secret.bmp\n"
                                           "newmtl c\nKd 1 1 1\nmap_Kd %1/secret.bmp\n"
                                           "newmtl d\nKd 1 1 1\nmap_Kd link.bmp\n").arg(root).toUtf8()));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.obj"), "mtllib m.mtl\nmtllib ../up.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0.5 0.5\n"
                                                            "usemtl a\nf 1/1 2/1 3/1\nusemtl b\nf 1/1 2/1 4/1\n"
                                                            "usemtl c\nf 1/1 3/1 4/1\nusemtl d\nf 2/1 3/1 4/1\n"));
    const Result<TriangleMesh> mesh = MeshImporter::load(dir + QStringLiteral("/m.obj"));
    QVERIFY(mesh);
    const QString warnings = mesh->report().warnings.join(QLatin1Char('\n'));
    QCOMPARE(int(mesh->textures().size()), 1); // textures/t.bmp only
    QCOMPARE(mesh->materialOf(0).texture, 0);
    for (std::size_t t : {std::size_t(1), std::size_t(2), std::size_t(3)})
        QCOMPARE(mesh->materialOf(t).texture, -1);
    QVERIFY2(warnings.count(QStringLiteral("is outside the mesh's folder")) == 4, qPrintable(warnings)); // ../up.mtl and three textures
    QVERIFY2(warnings.contains(QStringLiteral("material library '../up.mtl' is outside the mesh's folder")), qPrintable(warnings));
    QVERIFY2(warnings.contains(QStringLiteral("texture 'link.bmp' is outside the mesh's folder")), qPrintable(warnings));
    // Through assimp (which reads any format's textures by the same code) the textures keep
    // to the folder too.
    MeshImporter::Options viaAssimp;
    viaAssimp.forceAssimp = true;
    NullInterrupter none;
    const Result<TriangleMesh> other = MeshImporter::load(dir + QStringLiteral("/m.obj"), viaAssimp, none);
    QVERIFY_OK(other);
    const QString said = other->report().warnings.join(QLatin1Char('\n'));
    QCOMPARE(int(other->textures().size()), 1);
    QVERIFY2(said.count(QStringLiteral("is outside the mesh's folder")) == 3, qPrintable(said));
    QVERIFY2(said.contains(QStringLiteral("texture '../secret.bmp' is outside the mesh's folder")), qPrintable(said));
    // Allowed by the user (a preference, a command-line option): every file is read.
    for (const bool assimp : {false, true}) {
        MeshImporter::Options anywhere;
        anywhere.anyFolder = true;
        anywhere.forceAssimp = assimp;
        const Result<TriangleMesh> all = MeshImporter::load(dir + QStringLiteral("/m.obj"), anywhere, none);
        QVERIFY_OK(all);
        QVERIFY2(!all->report().warnings.join(QLatin1Char(' ')).contains(QLatin1String("outside")), qPrintable(all->report().warnings.join(QLatin1Char(' '))));
        QCOMPARE(int(all->textures().size()), assimp ? 4 : 2); // ours: by canonical path, three names of secret.bmp are one texture
    }
}

// Names that are not UTF-8 (Windows tools write Latin-1 or Windows-1252) were "not found": Qt 6
// takes file names as UTF-8 and cannot open, nor list, a file named by other bytes. Such a
// name is found as Latin-1 (the file renamed to UTF-8, as unzip leaves it) or under its own
// bytes (through POSIX calls).
void TestMeshImport::namesThatAreNotUtf8()
{
    const QString dir = test::scratchDir(QStringLiteral("latin1"));
    const QByteArray rawDir = QFile::encodeName(dir);
    auto writeRaw = [&](const QByteArray &name, const QByteArray &bytes) {
        QVERIFY(test::writeFile(dir + QStringLiteral("/staging"), bytes));
        QVERIFY(::rename((rawDir + "/staging").constData(), (rawDir + '/' + name).constData()) == 0);
    };
    // Stored under their Latin-1 bytes: "m\xfcll.mtl" names "t\xe9.bmp".
    writeRaw("m\xfcll.mtl", "newmtl a\nKd 1 1 1\nmap_Kd t\xe9.bmp\n");
    writeRaw("t\xe9.bmp", bmp(0, 255, 0));
    QVERIFY(test::writeFile(dir + QStringLiteral("/raw.obj"), "mtllib m\xfcll.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.5\nusemtl a\nf 1/1 2/1 3/1\n"));
    // Renamed to UTF-8 on disk, still Latin-1 in the files: "caf\xe9.mtl" is café.mtl.
    QVERIFY(test::writeFile(dir + QStringLiteral("/caf\u00e9.mtl"), "newmtl b\nKd 1 1 1\nmap_Kd \xe9t\xe9.bmp\n"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/\u00e9t\u00e9.bmp"), bmp(0, 0, 255)));
    QVERIFY(test::writeFile(dir + QStringLiteral("/renamed.obj"), "mtllib caf\xe9.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.5\nusemtl b\nf 1/1 2/1 3/1\n"));
    const struct
    {
        const char *obj;
        glm::vec4 colour;
    } cases[] = {{"raw.obj", {0.0f, 1.0f, 0.0f, 1.0f}}, {"renamed.obj", {0.0f, 0.0f, 1.0f, 1.0f}}};
    for (const auto &c : cases) {
        const Result<TriangleMesh> mesh = MeshImporter::load(dir + QLatin1Char('/') + QLatin1String(c.obj));
        QVERIFY_OK(mesh);
        QVERIFY2(mesh->report().warnings.isEmpty(), qPrintable(mesh->report().warnings.join(QLatin1Char(' '))));
        QCOMPARE(int(mesh->textures().size()), 1);
        QCOMPARE(mesh->materialOf(0).texture, 0);
        QCOMPARE(mesh->textures()[0].sampleLinear(glm::vec2(0.5f)), c.colour);
    }
}

// A glTF's buffer or image URI may not leave the file's folder: "../../etc/passwd" was read
// as geometry.
void TestMeshImport::gltfUrisStayInTheirFolder()
{
    const QString dir = test::scratchDir(QStringLiteral("gltfuri"));
    QVERIFY(QDir().mkpath(dir + QStringLiteral("/inner")));
    // One triangle: three float positions, 36 bytes.
    QByteArray bin(36, '\0');
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::memcpy(bin.data(), p, sizeof p);
    QVERIFY(test::writeFile(dir + QStringLiteral("/outside.bin"), bin));
    QVERIFY(test::writeFile(dir + QStringLiteral("/inner/beside.bin"), bin));
    auto gltf = [](const char *uri) {
        return QByteArray(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
                          R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],)"
                          R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],)"
                          R"("bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36,"uri":")") +
               uri + "\"}]}";
    };
    QVERIFY(test::writeFile(dir + QStringLiteral("/inner/good.gltf"), gltf("beside.bin")));
    Result<TriangleMesh> mesh = MeshImporter::load(dir + QStringLiteral("/inner/good.gltf"));
    QVERIFY2(mesh, mesh ? "" : qPrintable(mesh.error().message));
    QCOMPARE(int(mesh->triangleCount()), 1);
    for (const char *uri : {"../outside.bin", "..%2Foutside.bin", "/etc/passwd", "file:///etc/passwd", "sub/../../outside.bin"}) {
        QVERIFY(test::writeFile(dir + QStringLiteral("/inner/bad.gltf"), gltf(uri)));
        mesh = MeshImporter::load(dir + QStringLiteral("/inner/bad.gltf"));
        QVERIFY2(!mesh, uri);
        QVERIFY2(mesh.error().message.contains(QLatin1String("outside the file's folder")), qPrintable(mesh.error().message));
    }
    // A link beside the file that points outside counts as outside.
    QFile::remove(dir + QStringLiteral("/inner/link.bin"));
    QVERIFY(QFile::link(dir + QStringLiteral("/outside.bin"), dir + QStringLiteral("/inner/link.bin")));
    QVERIFY(test::writeFile(dir + QStringLiteral("/inner/bad.gltf"), gltf("link.bin")));
    QVERIFY(!MeshImporter::load(dir + QStringLiteral("/inner/bad.gltf")));
}

// vt 1e30 made the texel lookup convert 3.5e20 to an integer (undefined behaviour; UBSan's
// float-cast-overflow): the texture repeats, so only the fraction counts.
void TestMeshImport::hugeTextureCoordinates()
{
    const Texture t(2, 1, {0xff0000ffu, 0xffff0000u}, QStringLiteral("two texels"));
    for (float u : {1e30f, -1e30f, 3e9f})
        QCOMPARE(t.sampleLinear(glm::vec2(u, 0.5f)), t.sampleLinear(glm::vec2(0.0f, 0.5f)));
    QCOMPARE(t.sampleLinear(glm::vec2(2.25f, 0.5f)), t.sampleLinear(glm::vec2(0.25f, 0.5f)));
    QCOMPARE(t.sampleLinear(glm::vec2(std::numeric_limits<float>::infinity(), 0.5f)), glm::vec4(1.0f));
}

namespace {
// A comb: a concave polygon of 2 * teeth + 2 corners in the z = 0 plane, of area 1.5 teeth - 0.25
// (the last tooth falls straight to the corner).
QByteArray comb(int teeth, int firstVertex)
{
    QByteArray v, f = "f";
    for (int i = 0; i < teeth; ++i) {
        v += QByteArray("v ") + QByteArray::number(i) + " 1 0\n";
        v += QByteArray("v ") + QByteArray::number(i + 0.5) + " 2 0\n";
    }
    v += QByteArray("v ") + QByteArray::number(teeth) + " 0 0\nv 0 0 0\n";
    for (int i = 0; i < 2 * teeth + 2; ++i)
        f += " " + QByteArray::number(firstVertex + i);
    return v + f + "\n";
}

double area(const TriangleMesh &m)
{
    double sum = 0.0;
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const glm::dvec3 a(m.positions()[m.indices()[3 * t]]), b(m.positions()[m.indices()[3 * t + 1]]), c(m.positions()[m.indices()[3 * t + 2]]);
        sum += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    return sum;
}
} // namespace

// Ear clipping is quadratic at best: 4 faces of 32,000 corners took over a minute. Polygons
// within the budget are clipped exactly (the triangles' areas add up to the polygon's); beyond
// it the rest is fanned, with a warning.
void TestMeshImport::hugePolygonsAreBounded()
{
    const QString dir = test::scratchDir(QStringLiteral("hugepolygons"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/comb.obj"), comb(500, 1)));
    Result<TriangleMesh> mesh = MeshImporter::load(dir + QStringLiteral("/comb.obj"));
    QVERIFY(mesh);
    QCOMPARE(int(mesh->triangleCount()), 1000);
    QVERIFY2(std::abs(area(mesh.value()) - 749.75) < 1e-6, qPrintable(QString::number(area(mesh.value()))));
    QVERIFY(mesh->report().warnings.isEmpty());

    QByteArray huge;
    for (int k = 0; k < 4; ++k)
        huge += comb(16000, 1 + k * 32002);
    QVERIFY(test::writeFile(dir + QStringLiteral("/huge.obj"), huge));
    mesh = MeshImporter::load(dir + QStringLiteral("/huge.obj"));
    QVERIFY(mesh);
    QCOMPARE(int(mesh->triangleCount()), 4 * 32000);
    QVERIFY2(mesh->report().warnings.join(QLatin1Char(' ')).contains(QLatin1String("4 concave polygons with too many corners to clip were split as fans")),
             qPrintable(mesh->report().warnings.join(QLatin1Char(' '))));
}

// The OBJ reader stores texture indices, relative flags, face sizes and per-triangle materials
// only from the first face that needs them (a scan has none of them). Each starts here after
// faces without it, and must still hold for every face after.
void TestMeshImport::objFeaturesThatStartMidFile()
{
    const QString dir = test::scratchDir(QStringLiteral("objmidfile"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/t.bmp"), bmp(0, 0, 255)));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.mtl"), "newmtl red\nKd 1 0 0\nnewmtl blue\nKd 1 1 1\nmap_Kd t.bmp\n"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/m.obj"),
                            "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nv 0 0 1\nvt 0.25 0.25\nvt 0.75 0.75\n"
                            "f 1 2 3\n"                 // a triangle: no texture index, absolute, material 0
                            "usemtl red\nf 1 2 4 3\n"   // a quad: two triangles, red
                            "f -5 -4 -1\n"              // relative: vertices 1, 2 and 5
                            "usemtl blue\nf 1/1 2/2 5/1\n" // texture indices
                            "f -5/-2 -4/-1 -1/-2\n"     // relative texture indices: 1, 2, 1
                            "f 1 2 3\n"));
    const Result<TriangleMesh> mesh = MeshImporter::load(dir + QStringLiteral("/m.obj"));
    QVERIFY_OK(mesh);
    QVERIFY2(mesh->report().warnings.isEmpty(), qPrintable(mesh->report().warnings.join(QLatin1Char(' '))));
    QCOMPARE(int(mesh->triangleCount()), 7);
    const glm::vec3 v[] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 0, 1}};
    const int corners[7][3] = {{1, 2, 3}, {1, 2, 4}, {1, 4, 3}, {1, 2, 5}, {1, 2, 5}, {1, 2, 5}, {1, 2, 3}};
    const char *materials[7] = {"", "red", "red", "red", "blue", "blue", "blue"};
    const glm::vec2 a(0.25f), b(0.75f), none(0.0f);
    const glm::vec2 uvs[7][3] = {{none, none, none}, {none, none, none}, {none, none, none}, {none, none, none},
                                 {a, b, a}, {a, b, a}, {none, none, none}};
    QCOMPARE(mesh->uvs().size(), mesh->positions().size());
    for (int t = 0; t < 7; ++t) {
        QCOMPARE(mesh->materialOf(std::size_t(t)).name, QString::fromLatin1(materials[t]));
        // A quad may be split along either diagonal: compare its two triangles' corners as sets.
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t i = mesh->indices()[std::size_t(3 * t + k)];
            if (t == 1 || t == 2)
                QVERIFY(mesh->positions()[i] != v[4]);
            else
                QCOMPARE(mesh->positions()[i], v[corners[t][k] - 1]);
            QCOMPARE(mesh->uvs()[i], uvs[t][k]);
        }
    }
}

// A big OBJ is read a chunk at a time: each chunk's pages of the file leave the process once
// it is parsed, and its arrays once the mesh has what they held. Reading the 1M-triangle
// torus used to peak at the whole file plus 12 bytes a corner on top of the mesh.
void TestMeshImport::bigObjIsReadChunkByChunk()
{
    if (test::SanitizerBuild)
        QSKIP("the sanitizer's allocator keeps freed memory: memory is measured in the normal build");
    const QString path = test::scratchDir(QStringLiteral("bigobj")) + QStringLiteral("/torus.obj");
    QVERIFY(meshgen::writeObj(meshgen::torus(1.0, 0.35, 800, 250), path).ok()); // 400,000 triangles
    const qint64 fileBytes = QFileInfo(path).size();
    QVERIFY2(fileBytes > (qint64(12) << 20), qPrintable(QString::number(fileBytes))); // several 4 MiB chunks
    // One thread: one chunk in flight.
    const tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
    resetPeakResident();
    const std::uint64_t before = peakResidentBytes();
    QVERIFY(before > 0);
    // The peak starts again from now (clear_refs): else the earlier tests' peak would hide ours.
    QFile status(QStringLiteral("/proc/self/status"));
    QVERIFY(status.open(QIODevice::ReadOnly));
    std::uint64_t resident = 0;
    for (const QByteArray &line : status.readAll().split('\n'))
        if (line.startsWith("VmRSS:"))
            resident = line.mid(6).trimmed().split(' ').value(0).toULongLong() * 1024u;
    QVERIFY2(before < resident + (std::uint64_t(1) << 20), "the peak resident size could not be reset");
    const Result<TriangleMesh> mesh = MeshImporter::load(path);
    const std::uint64_t growth = peakResidentBytes() - before;
    QVERIFY_OK(mesh);
    QCOMPARE(int(mesh->triangleCount()), 400000);
    // What is left: the mesh. At the peak, at most as much again (a chunk's arrays, 4 bytes a
    // corner, beside the mesh's) and one chunk of the file.
    const std::uint64_t bound = 2 * mesh->memoryUsage() + (std::uint64_t(4) << 20) + (std::uint64_t(1) << 20);
    QVERIFY2(growth < bound, qPrintable(QStringLiteral("reading a %1 MiB OBJ into a %2 MiB mesh took %3 MiB (at most %4)")
                                            .arg(fileBytes >> 20).arg(mesh->memoryUsage() >> 20).arg(growth >> 20).arg(bound >> 20)));
}

void TestMeshImport::nameFiltersListFormats()
{
    const QStringList f = MeshImporter::nameFilters();
    for (const char *ext : {"*.obj", "*.ply", "*.stl", "*.off", "*.gltf", "*.glb", "*.fbx", "*.dae", "*.3ds"})
        QVERIFY2(f.contains(QString::fromLatin1(ext)), ext);
    QVERIFY(MeshImporter::isMeshFile(QStringLiteral("/a/b/Model.OBJ")));
    QVERIFY(!MeshImporter::isMeshFile(QStringLiteral("/a/b/model.vdb")));
}

QTEST_GUILESS_MAIN(TestMeshImport)
#include "test_meshimport.moc"
