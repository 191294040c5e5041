// Mesh import over Debian's assimp-testmodels and bad inputs; each model voxelizes.
#include "testutil.h"

#include "voxelize/cpuvoxelizer.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"

#include <QFile>
#include <QTest>

#include <cmath>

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
    // Ties within 1e-7 voxel may go either way (see test_cpuvoxelizer).
    QCOMPARE(test::difference(test::bruteForceConservative(mesh.value(), g->spec(), -1e-7), got).size(), std::size_t(0));
    QCOMPARE(test::difference(got, test::bruteForceConservative(mesh.value(), g->spec(), 1e-7)).size(), std::size_t(0));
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
