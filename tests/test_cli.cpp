// voxsmith-cli as scripts use it: exit codes, messages, files left (or not) behind.
#include "testutil.h"

#include "mesh/meshgen.h"
#include "formats/openvdbreader.h"
#include "formats/vdbformat.h"

#include <QDir>
#include <QFile>
#include <QProcess>
#include <QTest>

using namespace voxsmith;

namespace {
struct Run
{
    int code = -1;
    QString out, err;
};

Run cli(const QStringList &args, const QString &program = QStringLiteral(VOXSMITH_CLI))
{
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove(QStringLiteral("VOXSMITH_MODULE_DIR"));
    p.setProcessEnvironment(env);
    p.start(program, args);
    p.waitForFinished(300000);
    return Run{p.exitStatus() == QProcess::NormalExit ? p.exitCode() : -2, QString::fromUtf8(p.readAllStandardOutput()),
               QString::fromUtf8(p.readAllStandardError())};
}
} // namespace

class TestCli : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void initTestCase() { installOpenVdbReader(); }
    void voxelizesAMesh();
    void voxelizesTheSample();
    void solidFill();
    void failures_data();
    void failures();
    void usageErrors_data();
    void usageErrors();
    void gpuBackend();
    void helpAndVersion();
    void withoutTheImportModule();
    void info();
};

void TestCli::voxelizesAMesh()
{
    const QString out = test::scratchDir(QStringLiteral("cli")) + QStringLiteral("/spider.vdb");
    const Run r = cli({QStringLiteral("voxelize"), test::assimpModel(QStringLiteral("OBJ/spider.obj")), QStringLiteral("-o"), out,
                       QStringLiteral("-r"), QStringLiteral("64"), QStringLiteral("--backend"), QStringLiteral("cpu"), QStringLiteral("--stats")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains(QLatin1String("triangles ->")) && r.out.contains(QLatin1String("voxels")), qPrintable(r.out));
    QVERIFY(r.out.contains(QLatin1String("load")));
    const Result<VoxelGrid> g = VdbFormat().read(out);
    QVERIFY(g);
    QVERIFY(g->voxelCount() > 0);
    QCOMPARE(std::max({g->spec().dims.x, g->spec().dims.y, g->spec().dims.z}), 64);
    QCOMPARE(g->metadata().value(QStringLiteral("source")), QStringLiteral("spider.obj"));
    QCOMPARE(g->metadata().value(QStringLiteral("resolution")), QStringLiteral("64"));
}

void TestCli::voxelizesTheSample()
{
    const QString out = test::scratchDir(QStringLiteral("clisample")) + QStringLiteral("/sample.vdb");
    const Run r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), out, QStringLiteral("-r"),
                       QStringLiteral("32"), QStringLiteral("--no-color"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const Result<VoxelGrid> g = VdbFormat().read(out);
    QVERIFY(g);
    QVERIFY(!g->hasColour());
}

void TestCli::solidFill()
{
    // An open mesh (assimp's box.obj is closed; the spider is full of holes and overlaps).
    const QString out = test::scratchDir(QStringLiteral("clisolid")) + QStringLiteral("/solid.vdb");
    const Run r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), out, QStringLiteral("-r"), QStringLiteral("96"),
                       QStringLiteral("--fill"), QStringLiteral("solid"), QStringLiteral("--fill-color"), QStringLiteral("#ff8000"),
                       QStringLiteral("--backend"), QStringLiteral("cpu"), QStringLiteral("--stats")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains(QLatin1String("note: inside: winding number per region (closed, consistently oriented mesh)")), qPrintable(r.err));
    QVERIFY2(r.out.contains(QLatin1String("  fill ")) && r.out.contains(QLatin1String("tiles of 8^3")), qPrintable(r.out));
    const Result<VoxelGrid> g = VdbFormat().read(out);
    QVERIFY(g);
    QCOMPARE(g->metadata().value(QStringLiteral("fill")), QStringLiteral("solid"));
    QVERIFY(g->metadata().value(QStringLiteral("inside")).startsWith(QLatin1String("winding number")));
    // More than the surface, and the interior in the chosen colour.
    const Run surface = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), out + QStringLiteral(".surface.vdb"),
                             QStringLiteral("-r"), QStringLiteral("96"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(surface.code == 0, qPrintable(surface.err));
    const Result<VoxelGrid> s = VdbFormat().read(out + QStringLiteral(".surface.vdb"));
    QVERIFY(s && s->voxelCount() < g->voxelCount());
    std::uint64_t orange = 0;
    g->forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) { orange += !s->isOn(p) && a.colour == Rgba8{255, 128, 0, 255}; });
    QCOMPARE(orange, g->voxelCount() - s->voxelCount());
    // Dominant colours: said in the file, and Automatic takes the CPU for them.
    const Run d = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), out, QStringLiteral("-r"), QStringLiteral("48"),
                       QStringLiteral("--color"), QStringLiteral("dominant")});
    QVERIFY2(d.code == 0, qPrintable(d.err));
    const Result<VoxelGrid> dg = VdbFormat().read(out);
    QVERIFY(dg);
    QCOMPARE(dg->metadata().value(QStringLiteral("colour")), QStringLiteral("dominant"));
    QCOMPARE(dg->metadata().value(QStringLiteral("backend")), QStringLiteral("cpu"));
}

void TestCli::failures_data()
{
    QTest::addColumn<QString>("name");
    QTest::addColumn<QByteArray>("content");
    QTest::addColumn<QStringList>("extra");
    QTest::addColumn<QString>("message");
    QTest::newRow("missing file") << QString() << QByteArray() << QStringList() << QStringLiteral("no such file");
    QTest::newRow("empty file") << QStringLiteral("empty.obj") << QByteArray() << QStringList() << QStringLiteral("empty");
    QTest::newRow("garbage obj") << QStringLiteral("garbage.obj") << QByteArray(2000, '\x9c') << QStringList() << QStringLiteral("cannot");
    QTest::newRow("NaN vertices only") << QStringLiteral("nan.obj") << QByteArray("v nan nan nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
                                       << QStringList() << QStringLiteral("no triangles");
    QTest::newRow("zero triangles") << QStringLiteral("lines.obj") << QByteArray("v 0 0 0\nv 1 0 0\nl 1 2\n") << QStringList()
                                    << QStringLiteral("no triangles");
    QTest::newRow("unwritable output") << QStringLiteral("ok.obj") << QByteArray("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
                                       << QStringList{QStringLiteral("-o"), QStringLiteral("/proc/nope.vdb")} << QStringLiteral("cannot write");
    QTest::newRow("voxel size too fine") << QStringLiteral("ok2.obj") << QByteArray("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
                                         << QStringList{QStringLiteral("--voxel-size"), QStringLiteral("0.0001")} << QStringLiteral("at most 4096");
}

void TestCli::failures()
{
    QFETCH(QString, name);
    QFETCH(QByteArray, content);
    QFETCH(QStringList, extra);
    QFETCH(QString, message);
    const QString dir = test::scratchDir(QStringLiteral("clifail"));
    QString input = dir + QStringLiteral("/missing.obj");
    if (!name.isEmpty()) {
        input = dir + QLatin1Char('/') + name;
        QVERIFY(test::writeFile(input, content));
    }
    QString out = dir + QStringLiteral("/out.vdb");
    QStringList args{QStringLiteral("voxelize"), input, QStringLiteral("-r"), QStringLiteral("16")};
    if (!extra.contains(QLatin1String("-o")))
        args << QStringLiteral("-o") << out;
    else
        out = extra[extra.indexOf(QLatin1String("-o")) + 1];
    args << extra;
    const Run r = cli(args);
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.startsWith(QLatin1String("error: ")) || r.err.contains(QLatin1String("\nerror: ")), qPrintable(r.err));
    QVERIFY2(r.err.contains(message, Qt::CaseInsensitive), qPrintable(r.err));
    QVERIFY(!QFile::exists(out));
    // No temporary file left next to where the output would have gone.
    for (const QString &f : QDir(dir).entryList(QDir::Files | QDir::Hidden))
        QVERIFY2(!f.startsWith(QLatin1String("out.vdb")), qPrintable(f));
}

void TestCli::usageErrors_data()
{
    QTest::addColumn<QStringList>("args");
    const QString in = test::assimpModel(QStringLiteral("OBJ/box.obj"));
    QTest::newRow("no arguments") << QStringList();
    QTest::newRow("unknown command") << QStringList{QStringLiteral("frobnicate")};
    QTest::newRow("no output") << QStringList{QStringLiteral("voxelize"), in};
    QTest::newRow("no input") << QStringList{QStringLiteral("voxelize"), QStringLiteral("-o"), QStringLiteral("x.vdb")};
    QTest::newRow("unknown format") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.xyz")};
    QTest::newRow("resolution too small") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("-r"), QStringLiteral("8")};
    QTest::newRow("resolution too large") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("-r"), QStringLiteral("5000")};
    QTest::newRow("resolution not a number") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("-r"), QStringLiteral("big")};
    QTest::newRow("bad backend") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--backend"), QStringLiteral("tpu")};
    QTest::newRow("bad raster") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--raster"), QStringLiteral("magic")};
    QTest::newRow("bad voxels") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--voxels"), QStringLiteral("fat")};
    QTest::newRow("unknown option") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--fast")};
    QTest::newRow("bad colour mode") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--color"), QStringLiteral("median")};
    QTest::newRow("bad inside") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--inside"), QStringLiteral("guess")};
    QTest::newRow("bad fill colour") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--fill-color"), QStringLiteral("#12345")};
    QTest::newRow("bad voxel size") << QStringList{QStringLiteral("voxelize"), in, QStringLiteral("-o"), QStringLiteral("x.vdb"), QStringLiteral("--voxel-size"), QStringLiteral("-1")};
    QTest::newRow("two inputs") << QStringList{QStringLiteral("voxelize"), in, in, QStringLiteral("-o"), QStringLiteral("x.vdb")};
}

void TestCli::usageErrors()
{
    QFETCH(QStringList, args);
    const Run r = cli(args);
    QCOMPARE(r.code, 2);
    QVERIFY(!r.err.isEmpty());
    QVERIFY(!QFile::exists(QStringLiteral("x.vdb")));
}

void TestCli::gpuBackend()
{
    const QString dir = test::scratchDir(QStringLiteral("cligpu"));
    const QString in = test::assimpModel(QStringLiteral("OBJ/spider.obj"));
    // Software raster on the GPU works without a display.
    Run r = cli({QStringLiteral("voxelize"), in, QStringLiteral("-o"), dir + QStringLiteral("/g.vdb"), QStringLiteral("-r"), QStringLiteral("48"),
                 QStringLiteral("--backend"), QStringLiteral("gpu"), QStringLiteral("--raster"), QStringLiteral("software"), QStringLiteral("--stats")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains(QLatin1String("gpu backend")) && r.out.contains(QLatin1String("raster software")), qPrintable(r.out));
    const Result<VoxelGrid> g = VdbFormat().read(dir + QStringLiteral("/g.vdb"));
    QVERIFY(g);
    QCOMPARE(g->metadata().value(QStringLiteral("backend")), QStringLiteral("gpu"));
    QCOMPARE(g->metadata().value(QStringLiteral("raster")), QStringLiteral("software"));
    // Where the GPU has no conservative raster, asking for it is an error that says so.
    r = cli({QStringLiteral("info")});
    if (r.out.contains(QLatin1String("Hardware conservative rasterization: no"))) {
        r = cli({QStringLiteral("voxelize"), in, QStringLiteral("-o"), dir + QStringLiteral("/h.vdb"), QStringLiteral("--backend"), QStringLiteral("gpu"),
                 QStringLiteral("--raster"), QStringLiteral("hardware")});
        QCOMPARE(r.code, 1);
        QVERIFY2(r.err.contains(QLatin1String("error: ")) && r.err.contains(QLatin1String("GL_NV_conservative_raster")), qPrintable(r.err));
        QVERIFY(!QFile::exists(dir + QStringLiteral("/h.vdb")));
    }
    // On a software rasterizer the default backend is the CPU, and the tool says why.
    if (r.out.contains(QLatin1String("llvmpipe")) || cli({QStringLiteral("info")}).out.contains(QLatin1String("llvmpipe"))) {
        r = cli({QStringLiteral("voxelize"), in, QStringLiteral("-o"), dir + QStringLiteral("/a.vdb"), QStringLiteral("-r"), QStringLiteral("32")});
        QCOMPARE(r.code, 0);
        QVERIFY2(r.err.contains(QLatin1String("note: ")) && r.err.contains(QLatin1String("using the CPU backend")), qPrintable(r.err));
        QVERIFY(r.out.contains(QLatin1String("cpu backend")));
    }
}

void TestCli::helpAndVersion()
{
    Run r = cli({QStringLiteral("--help")});
    QCOMPARE(r.code, 0);
    for (const char *word : {"voxelize", "--resolution", "--backend", "--raster", "--voxels", "--fill", "--no-color", "--stats", "info"})
        QVERIFY2(r.out.contains(QLatin1String(word)), word);
    r = cli({QStringLiteral("--version")});
    QCOMPARE(r.code, 0);
    QVERIFY(r.out.contains(QStringLiteral(VOXSMITH_VERSION)));
}

void TestCli::info()
{
    const Run r = cli({QStringLiteral("info")});
    QCOMPARE(r.code, 0);
    QVERIFY(r.out.contains(QStringLiteral("Voxsmith " VOXSMITH_VERSION)));
    // Here (llvmpipe) a context is available; either way the tool says what it found.
    QVERIFY2(r.out.contains(QLatin1String("OpenGL renderer:")) || r.out.contains(QLatin1String("OpenGL: not available")), qPrintable(r.out));
    QVERIFY(r.out.contains(QLatin1String("Hardware conservative rasterization:")) || r.out.contains(QLatin1String("not available")));
    if (r.out.contains(QLatin1String("llvmpipe"))) {
        QVERIFY(r.out.contains(QLatin1String("Hardware conservative rasterization: no (")));
        QVERIFY(r.out.contains(QLatin1String("Max 3D texture size:")));
        QVERIFY(r.out.contains(QLatin1String("Max viewport:")));
    }
}


// A copy of voxsmith-cli with no import module beside it: an untextured OBJ still converts
// (our own reader), a PLY fails with a message naming the missing module, and a textured OBJ
// converts with a warning and the material colour.
void TestCli::withoutTheImportModule()
{
    const QString dir = test::scratchDir(QStringLiteral("clinomodule"));
    QDir().mkpath(dir + QStringLiteral("/bin"));
    const QString copy = dir + QStringLiteral("/bin/voxsmith-cli");
    QVERIFY(QFile::copy(QStringLiteral(VOXSMITH_CLI), copy));
    QVERIFY(QFile::setPermissions(copy, QFile::permissions(copy) | QFile::ExeOwner));
    const QString obj = dir + QStringLiteral("/box.obj");
    QVERIFY(meshgen::writeObj(meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0, 2.0, 3.0)), obj));

    Run r = cli({QStringLiteral("voxelize"), obj, QStringLiteral("-o"), dir + QStringLiteral("/box.vdb"), QStringLiteral("-r"), QStringLiteral("32")}, copy);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY(QFile::exists(dir + QStringLiteral("/box.vdb")));

    r = cli({QStringLiteral("voxelize"), test::assimpModel(QStringLiteral("PLY/cube.ply")), QStringLiteral("-o"), dir + QStringLiteral("/cube.vdb"),
             QStringLiteral("-r"), QStringLiteral("32")}, copy);
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains(QLatin1String("import module")) && r.err.contains(QLatin1String("libvoxsmith-import.so")), qPrintable(r.err));
    QVERIFY(!QFile::exists(dir + QStringLiteral("/cube.vdb")));

    r = cli({QStringLiteral("voxelize"), test::assimpModel(QStringLiteral("OBJ/spider.obj")), QStringLiteral("-o"), dir + QStringLiteral("/spider.vdb"),
             QStringLiteral("-r"), QStringLiteral("32")}, copy);
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.err.contains(QLatin1String("warning: texture")) && r.err.contains(QLatin1String("import module")), qPrintable(r.err));

    // The real one, with its module, reads the PLY.
    r = cli({QStringLiteral("voxelize"), test::assimpModel(QStringLiteral("PLY/cube.ply")), QStringLiteral("-o"), dir + QStringLiteral("/cube.vdb"),
             QStringLiteral("-r"), QStringLiteral("32")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
}

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
