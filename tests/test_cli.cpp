// voxsmith-cli as scripts use it: exit codes, messages, files left (or not) behind.
#include "testutil.h"

#include "mesh/meshgen.h"
#include "formats/openvdbreader.h"
#include "formats/vdbformat.h"
#include "formats/voxformat.h"
#include "formats/binvoxformat.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QLocale>
#include <QRegularExpression>
#include <QSet>
#include <QProcess>
#include <QTest>
#include <QScopeGuard>
#include <QThread>

#include <csignal>
#include <random>

#include <sys/stat.h>
#include <unistd.h>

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
    void appWithoutADisplaySaysSo();
    void voxelizesAMesh();
    void voxelizesTheSample();
    void solidFill();
    void failures_data();
    void failures();
    void usageErrors_data();
    void usageErrors();
    void gpuBackend();
    void helpAndVersion();
    void referenceMatchesHelp();
    void withoutTheImportModule();
    void infoOnFiles();
    void outsideFilesNeedTheOption();
    void info();
    void formatsCommand();
    void exportsEveryFormat();
    void convertsBetweenFormats();
    void formatOptionErrors();
    void batchFolder();
    void batchScripts();
    void badOutputsAreRefusedBeforeWork();
    void importerFailuresAreContained();
    void namesThatAreNotUtf8();
    void fullDisk();
    void killedDuringExport();
    void objExportIsOneSet();
    void layersFromSeveralMeshes();
    void hostileInputTable_data();
    void hostileInputTable();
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

// docs/cli.md documents every option both programs' --help prints, and nothing else.
void TestCli::referenceMatchesHelp()
{
    QFile file(QStringLiteral(VOXSMITH_SOURCE_DIR "/docs/cli.md"));
    QVERIFY(file.open(QIODevice::ReadOnly));
    const QString doc = QString::fromUtf8(file.readAll());
    const Run cliHelp = cli({QStringLiteral("--help")});
    const Run appHelp = cli({QStringLiteral("--help")}, QStringLiteral(VOXSMITH_APP));
    QCOMPARE(cliHelp.code, 0);
    QCOMPARE(appHelp.code, 0);
    const QRegularExpression option(QStringLiteral("(?<![\\w-])--[a-z][a-z-]*[a-z]"));
    auto optionsIn = [&](const QString &text) {
        QSet<QString> found;
        for (auto it = option.globalMatch(text); it.hasNext();)
            found.insert(it.next().captured());
        return found;
    };
    auto documented = [&](const QString &opt) {
        return doc.contains(QRegularExpression(QStringLiteral("`(-[a-z], )?") + QRegularExpression::escape(opt) + QStringLiteral("(?![a-z-])")));
    };
    const QSet<QString> inHelp = optionsIn(cliHelp.out) + optionsIn(appHelp.out);
    QVERIFY(inHelp.size() > 30);
    for (const QString &opt : inHelp)
        QVERIFY2(documented(opt), qPrintable(opt + QStringLiteral(" is in --help but not in docs/cli.md")));
    // The options the tables describe (their first column) all exist.
    for (const QString &line : doc.split(QLatin1Char('\n'))) {
        if (!line.startsWith(QLatin1String("| `")))
            continue;
        for (const QString &opt : optionsIn(line.section(QLatin1Char('|'), 1, 1)))
            QVERIFY2(inHelp.contains(opt), qPrintable(QStringLiteral("docs/cli.md describes %1, which no --help prints").arg(opt)));
    }
    // Every usage line, and every exit status the help names.
    for (const QString &line : cliHelp.out.split(QLatin1Char('\n'))) {
        const QString l = line.trimmed();
        if (l.startsWith(QLatin1String("Usage: ")) || l.startsWith(QLatin1String("or: ")))
            QVERIFY2(doc.contains(l.section(QLatin1Char(' '), 1)), qPrintable(l));
    }
    for (const char *row : {"| `voxelize` |", "| `convert` |", "| `formats` |", "| `info` |", "| 0 |", "| 1 |", "| 2 |"})
        QVERIFY2(doc.contains(QLatin1String(row)), row);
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


// A mesh's files outside its folder are read only with --allow-outside-files.
void TestCli::infoOnFiles()
{
    const QString dir = test::scratchDir(QStringLiteral("cliinfo"));
    Run r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/s.vdb"), QStringLiteral("-r"),
                 QStringLiteral("40"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    for (const char *ext : {"vox", "binvox"}) {
        r = cli({QStringLiteral("convert"), dir + QStringLiteral("/s.vdb"), QStringLiteral("-o"), dir + QStringLiteral("/s.") + QLatin1String(ext)});
        QVERIFY2(r.code == 0, qPrintable(r.err));
    }
    const Result<VoxelGrid> sample = VdbFormat().read(dir + QStringLiteral("/s.vdb"));
    QVERIFY_OK(sample);
    // Every format it reads, as JSON: the grid as the file holds it.
    r = cli({QStringLiteral("info"), dir + QStringLiteral("/s.vdb"), dir + QStringLiteral("/s.vox"), dir + QStringLiteral("/s.binvox"), QStringLiteral("--json")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const QJsonArray files = QJsonDocument::fromJson(r.out.toUtf8()).array();
    QCOMPARE(files.size(), 3);
    for (const QJsonValue &v : files) {
        const QJsonObject f = v.toObject();
        const QString format = f[QStringLiteral("format")].toString();
        QCOMPARE(std::uint64_t(f[QStringLiteral("voxels")].toDouble()), sample->voxelCount());
        QCOMPARE(f[QStringLiteral("layers")].toArray().size(), 1);
        // (.binvox has no place for the axis: it reads as Y up, as any file that does not say.)
        QCOMPARE(f[QStringLiteral("upAxis")].toString(), format == QLatin1String("binvox") ? QStringLiteral("Y") : QStringLiteral("Z"));
        if (format == QLatin1String("binvox"))
            QCOMPARE(f[QStringLiteral("colours")].toInt(), 0);
        else
            QVERIFY2(f[QStringLiteral("colours")].toInt() > 1, qPrintable(format));
        if (format == QLatin1String("vdb")) {
            const QJsonArray size = f[QStringLiteral("size")].toArray();
            QCOMPARE(glm::ivec3(size[0].toInt(), size[1].toInt(), size[2].toInt()), sample->spec().dims);
            QCOMPARE(f[QStringLiteral("voxelSize")].toDouble(), sample->spec().voxelSize);
            QStringList grids;
            for (const QJsonValue &g : f[QStringLiteral("grids")].toArray())
                grids << g.toObject()[QStringLiteral("name")].toString() + QLatin1Char(':') + g.toObject()[QStringLiteral("type")].toString();
            QVERIFY2(grids.contains(QStringLiteral("density:float")) && grids.contains(QStringLiteral("Cd:vec3s")), qPrintable(grids.join(QLatin1Char(' '))));
            QVERIFY(f[QStringLiteral("metadata")].toObject().contains(QStringLiteral("voxsmith_up_axis")));
        }
        if (format == QLatin1String("vox"))
            QCOMPARE(f[QStringLiteral("details")].toObject()[QStringLiteral("models")].toString(), QStringLiteral("1"));
    }
    // As text, counts read right; a file it cannot read is an error, the others still described.
    QVERIFY(test::writeFile(dir + QStringLiteral("/bad.vox"), "VOX nonsense"));
    r = cli({QStringLiteral("info"), dir + QStringLiteral("/s.vox"), dir + QStringLiteral("/bad.vox")});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.out.contains(QLatin1String("s.vox: MagicaVoxel")) && r.out.contains(QLatin1String("  models:")), qPrintable(r.out));
    QVERIFY2(r.out.contains(QLocale(QLocale::English).toString(qulonglong(sample->voxelCount()))), qPrintable(r.out));
    QVERIFY2(r.err.contains(QLatin1String("error: cannot read")), qPrintable(r.err));
    // A mesh is not a voxel file; info alone still reports the GPU.
    r = cli({QStringLiteral("info"), test::assimpModel(QStringLiteral("OBJ/spider.obj"))});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains(QLatin1String("is not a voxel file")), qPrintable(r.err));
    r = cli({QStringLiteral("info"), QStringLiteral("--json")});
    QCOMPARE(r.code, 2);

    // Another program's .vdb that does not say which way is up: read Y up with a warning,
    // or as --from-up says. A column of 3 voxels along z: Y up, .vox (Z up) turns it along y.
    openvdb::initialize();
    auto fog = openvdb::FloatGrid::create(0.0f);
    fog->setName("density");
    for (int k = 0; k < 3; ++k)
        fog->tree().setValue(openvdb::Coord(0, 0, k), 1.0f);
    {
        openvdb::io::File f((dir + QStringLiteral("/foreign.vdb")).toStdString());
        f.write({fog});
    }
    r = cli({QStringLiteral("info"), dir + QStringLiteral("/foreign.vdb")});
    QVERIFY2(r.code == 0 && r.out.contains(QLatin1String("Y (assumed: the file does not say)")), qPrintable(r.out));
    r = cli({QStringLiteral("convert"), dir + QStringLiteral("/foreign.vdb"), QStringLiteral("-o"), dir + QStringLiteral("/foreign.vox")});
    QVERIFY2(r.code == 0 && r.err.contains(QLatin1String("does not say which axis is up: read as Y up (--from-up z")), qPrintable(r.err));
    auto extent = [](const VoxelGrid &g) { return g.activeBounds()->second - g.activeBounds()->first + 1; };
    Result<VoxelGrid> vox = VoxFormat().read(dir + QStringLiteral("/foreign.vox"));
    QVERIFY_OK(vox);
    QCOMPARE(extent(vox.value()), glm::ivec3(1, 3, 1));
    r = cli({QStringLiteral("convert"), dir + QStringLiteral("/foreign.vdb"), QStringLiteral("--from-up"), QStringLiteral("z"), QStringLiteral("-o"),
             dir + QStringLiteral("/foreign.vox")});
    QVERIFY2(r.code == 0 && !r.err.contains(QLatin1String("does not say")), qPrintable(r.err));
    vox = VoxFormat().read(dir + QStringLiteral("/foreign.vox"));
    QVERIFY_OK(vox);
    QCOMPARE(extent(vox.value()), glm::ivec3(1, 1, 3));
    r = cli({QStringLiteral("convert"), dir + QStringLiteral("/foreign.vdb"), QStringLiteral("--from-up"), QStringLiteral("x"), QStringLiteral("-o"),
             dir + QStringLiteral("/foreign.vox")});
    QCOMPARE(r.code, 2);
}

void TestCli::outsideFilesNeedTheOption()
{
    const QString root = test::scratchDir(QStringLiteral("clioutside"));
    QVERIFY(QDir().mkpath(root + QStringLiteral("/model")));
    QVERIFY(test::writeFile(root + QStringLiteral("/shared.mtl"), "newmtl red\nKd 1 0 0\n"));
    QVERIFY(test::writeFile(root + QStringLiteral("/model/m.obj"), "mtllib ../shared.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n"));
    const QString out = root + QStringLiteral("/out.vdb");
    const QStringList args{QStringLiteral("voxelize"), root + QStringLiteral("/model/m.obj"), QStringLiteral("-r"), QStringLiteral("16"), QStringLiteral("-o"), out};
    const Run kept = cli(args);
    QVERIFY2(kept.code == 0, qPrintable(kept.err));
    QVERIFY2(kept.err.contains(QLatin1String("material library '../shared.mtl' is outside the mesh's folder")), qPrintable(kept.err));
    const Run allowed = cli(args + QStringList{QStringLiteral("--allow-outside-files")});
    QVERIFY2(allowed.code == 0, qPrintable(allowed.err));
    QVERIFY2(!allowed.err.contains(QLatin1String("outside")), qPrintable(allowed.err));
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
    QVERIFY(meshgen::writeObj(meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0, 2.0, 3.0)), obj).ok());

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

void TestCli::formatsCommand()
{
    const Run r = cli({QStringLiteral("formats")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    for (const auto &f : FormatRegistry::all()) {
        QVERIFY2(r.out.contains(f->name()), qPrintable(f->name()));
        for (const FormatOption &o : f->writeOptions())
            QVERIFY(r.out.contains(QStringLiteral("--") + o.key));
    }
    QVERIFY(r.out.contains(QLatin1String("Meshes (input of 'voxelize')")));
}

void TestCli::exportsEveryFormat()
{
    // Every writable format from the command line, by extension; the level set and reading
    // .vdb files go through the OpenVDB module (voxsmith-cli does not link OpenVDB).
    const QString dir = test::scratchDir(QStringLiteral("cliformats"));
    for (const QString &ext : FormatRegistry::extensions(VoxelFormat::Write)) {
        const Run r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/s.") + ext,
                           QStringLiteral("-r"), QStringLiteral("40"), QStringLiteral("--backend"), QStringLiteral("cpu")});
        QVERIFY2(r.code == 0, qPrintable(ext + QStringLiteral(": ") + r.err));
        QVERIFY(QFileInfo(dir + QStringLiteral("/s.") + ext).size() > 0);
    }
    const Run ls = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/ls.vdb"), QStringLiteral("-r"),
                        QStringLiteral("40"), QStringLiteral("--vdb"), QStringLiteral("levelset"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(ls.code == 0, qPrintable(ls.err));
    const Result<VoxelGrid> shell = VdbFormat().read(dir + QStringLiteral("/ls.vdb")); // a level set reads as its shell
    QVERIFY_OK(shell);
    QVERIFY(shell->voxelCount() > 0);
    // .vox is Z up by default: the sample is Z up already, so nothing turns; --up y turns it.
    const Run up = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/y.vox"), QStringLiteral("-r"),
                        QStringLiteral("40"), QStringLiteral("--up"), QStringLiteral("y"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(up.code == 0, qPrintable(up.err));
    const Result<VoxelGrid> z = VoxFormat().read(dir + QStringLiteral("/s.vox")), y = VoxFormat().read(dir + QStringLiteral("/y.vox"));
    QVERIFY_OK(z);
    QVERIFY_OK(y);
    QCOMPARE(y->spec().dims, glm::ivec3(z->spec().dims.x, z->spec().dims.z, z->spec().dims.y));
    // .stl: the sample at 48 has voxels meeting only along edges; bridged, none is left.
    const Run stl = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/c.stl"), QStringLiteral("-r"),
                         QStringLiteral("48"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(stl.code == 0 && stl.err.contains(QLatin1String("warning: voxels meet only along")), qPrintable(stl.err));
    const Run bridged = cli({QStringLiteral("convert"), dir + QStringLiteral("/s.vdb"), QStringLiteral("-o"), dir + QStringLiteral("/b.stl"), QStringLiteral("--contacts"),
                             QStringLiteral("bridge")});
    QVERIFY2(bridged.code == 0 && !bridged.err.contains(QLatin1String("warning")), qPrintable(bridged.err));
    const Run wrong = cli({QStringLiteral("convert"), dir + QStringLiteral("/s.vdb"), QStringLiteral("-o"), dir + QStringLiteral("/b.obj"), QStringLiteral("--contacts"),
                           QStringLiteral("bridge")});
    QCOMPARE(wrong.code, 2);
}

void TestCli::convertsBetweenFormats()
{
    const QString dir = test::scratchDir(QStringLiteral("cliconvert"));
    Run r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/s.vdb"), QStringLiteral("-r"),
                 QStringLiteral("48"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    r = cli({QStringLiteral("convert"), dir + QStringLiteral("/s.vdb"), QStringLiteral("-o"), dir + QStringLiteral("/s.vox")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains(QLatin1String("(OpenVDB) ->")) && r.out.contains(QLatin1String("(MagicaVoxel)")), qPrintable(r.out));
    r = cli({QStringLiteral("convert"), dir + QStringLiteral("/s.vox"), QStringLiteral("-o"), dir + QStringLiteral("/s.binvox")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    r = cli({QStringLiteral("convert"), dir + QStringLiteral("/s.binvox"), QStringLiteral("-o"), dir + QStringLiteral("/back.vdb")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    const Result<VoxelGrid> a = VdbFormat().read(dir + QStringLiteral("/s.vdb")), b = VdbFormat().read(dir + QStringLiteral("/back.vdb"));
    QVERIFY_OK(a);
    QVERIFY_OK(b);
    QCOMPARE(b->voxelCount(), a->voxelCount());
    // The same voxels in the same place after three formats.
    std::uint64_t same = 0;
    b->forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) { same += a->isOn(a->spec().voxelAt(b->spec().indexToWorld(v))); });
    QCOMPARE(same, a->voxelCount());
    // A mesh is not a voxel file.
    r = cli({QStringLiteral("convert"), test::assimpModel(QStringLiteral("OBJ/spider.obj")), QStringLiteral("-o"), dir + QStringLiteral("/x.vox")});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(QLatin1String("meshes go through 'voxelize'")), qPrintable(r.err));
    // A broken input: an error, and no output.
    QVERIFY(test::writeFile(dir + QStringLiteral("/bad.vox"), "VOX nonsense"));
    r = cli({QStringLiteral("convert"), dir + QStringLiteral("/bad.vox"), QStringLiteral("-o"), dir + QStringLiteral("/bad.vdb")});
    QCOMPARE(r.code, 1);
    QVERIFY(r.err.startsWith(QLatin1String("error: cannot read")));
    QVERIFY(!QFile::exists(dir + QStringLiteral("/bad.vdb")));
}

void TestCli::formatOptionErrors()
{
    const QString dir = test::scratchDir(QStringLiteral("clioptions"));
    Run r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/s.vdb"), QStringLiteral("--palette"), QStringLiteral("p.txt")});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(QLatin1String("OpenVDB files take no --palette")), qPrintable(r.err));
    r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/s.vdb"), QStringLiteral("--vdb"), QStringLiteral("sparkly")});
    QCOMPARE(r.code, 2);
    QVERIFY2(r.err.contains(QLatin1String("--vdb takes fog, levelset")), qPrintable(r.err));
    r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/s.vox"), QStringLiteral("--palette"), dir + QStringLiteral("/none.txt")});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains(QLatin1String("no such file")), qPrintable(r.err));
    QVERIFY(!QFile::exists(dir + QStringLiteral("/s.vox")));
    QVERIFY(QDir(dir).entryList(QDir::Files).isEmpty());
}

namespace {
/// A folder of two good meshes and a broken one.
QString meshFolder(const QString &name)
{
    const QString dir = test::scratchDir(name);
    const QString in = dir + QStringLiteral("/in");
    QDir().mkpath(in);
    meshgen::writeObj(meshgen::box(glm::dvec3(0.0), glm::dvec3(1.0, 2.0, 3.0)), in + QStringLiteral("/box.obj"));
    meshgen::writeObj(meshgen::torus(1.0, 0.3, 32, 16), in + QStringLiteral("/torus.obj"));
    test::writeFile(in + QStringLiteral("/broken.obj"), "this is not a mesh\nf 1 2 3\n");
    test::writeFile(in + QStringLiteral("/notes.txt"), "not a mesh file: skipped");
    return dir;
}
} // namespace

void TestCli::batchFolder()
{
    const QString dir = meshFolder(QStringLiteral("clibatch"));
    // Named like meshes but not files to read: a folder and a pipe, each skipped with a word.
    QDir().mkpath(dir + QStringLiteral("/in/sub.obj"));
    QVERIFY(::mkfifo(QFile::encodeName(dir + QStringLiteral("/in/pipe.obj")).constData(), 0600) == 0);
    const Run r = cli({QStringLiteral("voxelize"), dir + QStringLiteral("/in"), QStringLiteral("-o"), dir + QStringLiteral("/out"), QStringLiteral("--format"),
                       QStringLiteral("vox"), QStringLiteral("-j"), QStringLiteral("2"), QStringLiteral("-r"), QStringLiteral("32"), QStringLiteral("--backend"),
                       QStringLiteral("cpu")});
    QCOMPARE(r.code, 1); // one failed
    QVERIFY2(r.out.contains(QLatin1String("3 meshes: 2 converted, 1 failed")), qPrintable(r.out));
    QVERIFY2(r.out.contains(QLatin1String("failed: ")) && r.out.contains(QLatin1String("broken.obj")), qPrintable(r.out));
    QVERIFY2(r.err.contains(QLatin1String("/3] ")), qPrintable(r.err)); // the progress lines
    QVERIFY2(r.err.contains(QRegularExpression(QStringLiteral("(^|\\n)error: \\[\\d/3\\] broken\\.obj: "))), qPrintable(r.err));
    QVERIFY2(r.err.contains(QLatin1String("warning: skipped ")) && r.err.contains(QLatin1String("sub.obj: not a regular file"))
                 && r.err.contains(QLatin1String("pipe.obj: not a regular file")),
             qPrintable(r.err));
    QVERIFY_OK(VoxFormat().read(dir + QStringLiteral("/out/box.vox")));
    QVERIFY_OK(VoxFormat().read(dir + QStringLiteral("/out/torus.vox")));
    QCOMPARE(QDir(dir + QStringLiteral("/out")).entryList(QDir::Files).size(), 2);
    // Several files name the inputs one by one; all good: exit 0. -o ending in / is a folder.
    const Run ok = cli({QStringLiteral("voxelize"), dir + QStringLiteral("/in/box.obj"), QStringLiteral("-o"), dir + QStringLiteral("/one/"),
                        QStringLiteral("--format"), QStringLiteral("binvox"), QStringLiteral("-r"), QStringLiteral("32"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY2(ok.code == 0, qPrintable(ok.err + ok.out));
    QVERIFY_OK(BinvoxFormat().read(dir + QStringLiteral("/one/box.binvox")));
    // A file as the output of a batch is a usage error.
    const Run bad = cli({QStringLiteral("voxelize"), dir + QStringLiteral("/in"), QStringLiteral("-o"), dir + QStringLiteral("/x.vox")});
    QCOMPARE(bad.code, 2);
}

void TestCli::batchScripts()
{
    // The recipes of docs/batch.md, run for real: GNU parallel, and the Slurm array script as
    // two array tasks (Slurm's variables set by hand: no cluster here).
    const QString examples = QStringLiteral(QT_TESTCASE_SOURCEDIR "/../docs/examples");
    const QString dir = meshFolder(QStringLiteral("clirecipes"));
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("VOXSMITH_CLI"), QStringLiteral(VOXSMITH_CLI));
    env.insert(QStringLiteral("JOBS"), QStringLiteral("2"));
    p.setProcessEnvironment(env);
    p.start(examples + QStringLiteral("/voxelize-parallel.sh"), {dir + QStringLiteral("/in"), dir + QStringLiteral("/par"), QStringLiteral("--format"),
                                                                  QStringLiteral("vox"), QStringLiteral("-r"), QStringLiteral("32"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    QVERIFY(p.waitForFinished(300000));
    QCOMPARE(p.exitCode(), 1); // GNU parallel: the number of failed jobs
    QVERIFY_OK(VoxFormat().read(dir + QStringLiteral("/par/box.vox")));
    QVERIFY_OK(VoxFormat().read(dir + QStringLiteral("/par/torus.vox")));
    const QString log = QString::fromUtf8(test::readFile(dir + QStringLiteral("/par/jobs.log")));
    QCOMPARE(log.count(QLatin1Char('\n')), 4); // a header and three jobs
    QVERIFY(log.contains(QLatin1String("broken.obj")));

    const QString list = dir + QStringLiteral("/list.txt");
    QVERIFY(test::writeFile(list, (dir + QStringLiteral("/in/box.obj\n") + dir + QStringLiteral("/in/broken.obj\n") + dir + QStringLiteral("/in/torus.obj\n")).toUtf8()));
    int failedTasks = 0;
    for (int task = 0; task < 2; ++task) {
        env.insert(QStringLiteral("SLURM_ARRAY_TASK_ID"), QString::number(task));
        env.insert(QStringLiteral("SLURM_ARRAY_TASK_COUNT"), QStringLiteral("2"));
        p.setProcessEnvironment(env);
        p.start(examples + QStringLiteral("/voxelize-slurm.sh"), {list, dir + QStringLiteral("/slurm"), QStringLiteral("--format"), QStringLiteral("binvox"),
                                                                   QStringLiteral("-r"), QStringLiteral("32"), QStringLiteral("--backend"), QStringLiteral("cpu")});
        QVERIFY(p.waitForFinished(300000));
        failedTasks += p.exitCode() != 0;
    }
    // Task 0 has box and torus (lines 0 and 2), task 1 the broken mesh.
    QCOMPARE(failedTasks, 1);
    QVERIFY_OK(BinvoxFormat().read(dir + QStringLiteral("/slurm/box.binvox")));
    QVERIFY_OK(BinvoxFormat().read(dir + QStringLiteral("/slurm/torus.binvox")));
    QVERIFY(QString::fromUtf8(test::readFile(dir + QStringLiteral("/slurm/task-1.log"))).contains(QLatin1String("1 failed")));
}

// Outputs that are not a regular file or a new name are refused before any work, and leave
// what is there alone: a symbolic link to a device, a pipe, the input itself, a missing
// folder; over a file-size limit the write fails with a message (no SIGXFSZ), leaving nothing.
void TestCli::badOutputsAreRefusedBeforeWork()
{
    const QString dir = test::scratchDir(QStringLiteral("badoutputs"));
    const QString mesh = dir + QStringLiteral("/ok.obj");
    const QByteArray meshBytes("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    QVERIFY(test::writeFile(mesh, meshBytes));
    auto refused = [&](const QStringList &args, const char *why) {
        const Run r = cli(args);
        QVERIFY2(r.code == 1, qPrintable(QString::number(r.code) + r.err));
        QVERIFY2(r.err.startsWith(QLatin1String("error: cannot write")) && r.err.contains(QLatin1String(why)), qPrintable(r.err));
        QVERIFY2(!r.out.contains(QLatin1String("voxels")), qPrintable(r.out)); // nothing was voxelized
    };
    // A link to /dev/null named like a .vdb: refused, and both stay what they were.
    const QString link = dir + QStringLiteral("/null.vdb");
    QVERIFY(QFile::link(QStringLiteral("/dev/null"), link));
    refused({QStringLiteral("voxelize"), mesh, QStringLiteral("-o"), link}, "not a regular file");
    QVERIFY(QFileInfo(link).isSymLink());
    struct stat st {};
    QCOMPARE(::stat("/dev/null", &st), 0);
    QVERIFY(S_ISCHR(st.st_mode));
    // A named pipe.
    const QString fifo = dir + QStringLiteral("/pipe.vdb");
    QCOMPARE(::mkfifo(QFile::encodeName(fifo).constData(), 0600), 0);
    refused({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), fifo}, "not a regular file");
    QCOMPARE(::stat(QFile::encodeName(fifo).constData(), &st), 0);
    QVERIFY(S_ISFIFO(st.st_mode));
    // The input as its own output: a mesh, a voxel file, a batch into the meshes' folder.
    refused({QStringLiteral("voxelize"), mesh, QStringLiteral("-o"), mesh}, "it is the input file");
    QCOMPARE(test::readFile(mesh), meshBytes);
    const QString vox = dir + QStringLiteral("/a.vox");
    QCOMPARE(cli({QStringLiteral("voxelize"), mesh, QStringLiteral("-o"), vox}).code, 0);
    const QByteArray voxBytes = test::readFile(vox);
    refused({QStringLiteral("convert"), vox, QStringLiteral("-o"), dir + QStringLiteral("/./a.vox")}, "it is the input file");
    QCOMPARE(test::readFile(vox), voxBytes);
    const QString meshes = dir + QStringLiteral("/meshes");
    QVERIFY(QDir().mkpath(meshes));
    QVERIFY(test::writeFile(meshes + QStringLiteral("/m.obj"), meshBytes));
    refused({QStringLiteral("voxelize"), meshes, QStringLiteral("-o"), meshes + QLatin1Char('/'), QStringLiteral("--format"), QStringLiteral("obj")},
            "it is the input file");
    QCOMPARE(test::readFile(meshes + QStringLiteral("/m.obj")), meshBytes);
    // A folder that is not there, found before the sample is voxelized.
    refused({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-o"), dir + QStringLiteral("/nowhere/x.vdb")}, "does not exist");
    // Over a file-size limit of one block: a message, exit 1, and no file (nor a temporary one).
    const QString big = dir + QStringLiteral("/big.vdb");
    QProcess p;
    p.start(QStringLiteral("bash"), {QStringLiteral("-c"), QStringLiteral("ulimit -f 1; exec \"$0\" voxelize --sample -o \"$1\""),
                                     QStringLiteral(VOXSMITH_CLI), big});
    QVERIFY(p.waitForFinished(120000));
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QVERIFY2(p.exitStatus() == QProcess::NormalExit && p.exitCode() == 1, qPrintable(QString::number(p.exitCode()) + err));
    // The system's words (EFBIG), not "write error".
    QVERIFY2(err.contains(QStringLiteral("error: cannot write ") + big + QStringLiteral(": File too large")), qPrintable(err));
    QVERIFY(!QFile::exists(big));
    QVERIFY2(QDir(dir).entryList({QStringLiteral("big.vdb*")}, QDir::Files | QDir::Hidden).isEmpty(), qPrintable(QDir(dir).entryList().join(u' ')));
}

// Files that crash or hang assimp (found by mutating PLY files; here written by hand) end the
// import helper, not voxsmith-cli: exit status 1, an error that says what happened, no output.
void TestCli::importerFailuresAreContained()
{
    const QString dir = test::scratchDir(QStringLiteral("importer"));
    // Triangulation asserts (ai_assert: abort) on faces a truncated body never gave.
    QVERIFY(test::writeFile(dir + QStringLiteral("/abort.ply"),
                            "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z junk\n"
                            "element face 6\nproperty list uchar int vertex_index\nend_header\n0 0 0\n0 0 1\n"));
    // A header cut short: assimp's PLY reader reads on at the end of the file for ever.
    QVERIFY(test::writeFile(dir + QStringLiteral("/hang.ply"), "ply\nformat ascii 1.0\nelement vertex 8\n\nproperty float x"));
    // 185 bytes that claim 3e8 vertices: assimp allocates 3.5 GB for them, beyond the limit.
    QVERIFY(test::writeFile(dir + QStringLiteral("/bomb.ply"),
                            "ply\nformat binary_little_endian 1.0\nelement vertex 300000000\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 300000000\nproperty list uchar int vertex_indices\nend_header\n"));
    qunsetenv("VOXSMITH_IMPORT_TIME_LIMIT"); // a file under 1 MiB has 2 s, from its start of reading
    const struct
    {
        const char *file, *says;
    } cases[] = {{"abort.ply", "the importer (assimp) crashed on it (it aborted: signal 6, SIGABRT): ai_assert failure"},
                 {"hang.ply", "the importer (assimp) was stopped after 2 s without finishing"},
#ifndef VOXSMITH_ASAN // no address-space limit under AddressSanitizer
                 {"bomb.ply", "the importer (assimp) ran out of the 2.5 GiB it may use for this file"},
#endif
    };
    for (const auto &c : cases) {
        const QString input = dir + QLatin1Char('/') + QLatin1String(c.file);
        const QString output = dir + QStringLiteral("/out.vdb");
        QFile::remove(output);
        QElapsedTimer clock;
        clock.start();
        const Run r = cli({QStringLiteral("voxelize"), input, QStringLiteral("-r"), QStringLiteral("16"), QStringLiteral("-o"), output});
        QVERIFY2(r.code == 1, qPrintable(QStringLiteral("%1: exit %2, %3").arg(QLatin1String(c.file)).arg(r.code).arg(r.err)));
        QVERIFY2(r.err.contains(QStringLiteral("error: cannot read ") + input + QStringLiteral(": ") + QLatin1String(c.says)), qPrintable(r.err));
        QVERIFY(!QFile::exists(output));
        QVERIFY(clock.elapsed() < 30000);
    }
    // A good PLY goes through the helper too, and its mesh comes back whole.
    QVERIFY(test::writeFile(dir + QStringLiteral("/good.ply"),
                            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                            "element face 1\nproperty list uchar int vertex_index\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"));
    const Run good = cli({QStringLiteral("voxelize"), dir + QStringLiteral("/good.ply"), QStringLiteral("-r"), QStringLiteral("16"), QStringLiteral("-o"),
                          dir + QStringLiteral("/good.vdb")});
    QVERIFY2(good.code == 0, qPrintable(good.err));
    QVERIFY2(good.out.startsWith(QLatin1String("1 triangles -> ")), qPrintable(good.out));
    // The helpers tell their watchdog of every file they read, each once, and of the voxels
    // a .vdb makes (8 bytes' worth each): a small glTF's buffers and textures, and a small
    // .vdb's many voxels, get time for them.
    auto reportedBy = [](const QString &helper, const QStringList &args) {
        QProcess p;
        p.start(QFileInfo(QStringLiteral(VOXSMITH_CLI)).absolutePath() + QStringLiteral("/../lib/voxsmith/") + helper, args);
        QList<qulonglong> reported;
        if (!p.waitForFinished(30000) || p.exitCode() != 0)
            return reported;
        for (const QByteArray &line : p.readAllStandardOutput().split('\n'))
            if (line.startsWith("input "))
                reported << line.mid(6).toULongLong();
        return reported;
    };
    {
        const QString vdb = dir + QStringLiteral("/good.vdb");
        const qulonglong voxels = good.out.section(QLatin1String(" -> "), 1).section(QLatin1Char(' '), 0, 0).toULongLong();
        QVERIFY(voxels > 0);
        QCOMPARE(reportedBy(QStringLiteral("voxsmith-vdb-helper"), {vdb, dir + QStringLiteral("/answer")}),
                 (QList<qulonglong>{qulonglong(QFileInfo(vdb).size()), 8 * voxels}));
    }
    {
        const QString gltf = test::assimpModel(QStringLiteral("glTF2/BoxTextured-glTF/BoxTextured.gltf"));
        const QString folder = QFileInfo(gltf).absolutePath();
        const QList<qulonglong> files{qulonglong(QFileInfo(gltf).size()), qulonglong(QFileInfo(folder + QStringLiteral("/BoxTextured0.bin")).size()),
                                      qulonglong(QFileInfo(folder + QStringLiteral("/CesiumLogoFlat.png")).size())};
        QCOMPARE(reportedBy(QStringLiteral("voxsmith-import-helper"), {gltf, dir + QStringLiteral("/answer")}), files);
    }
    // (Cancel and kill below, not the watchdog: time enough.)
    qputenv("VOXSMITH_IMPORT_TIME_LIMIT", "30");
    // Ctrl+C reaches the whole process group, the helper too: the conversion is cancelled, in a
    // moment, and said to be (the helper does not die of it before the caller decides).
    {
        QProcess p;
        p.start(QStringLiteral("setsid"), {QStringLiteral("--wait"), QStringLiteral(VOXSMITH_CLI), QStringLiteral("voxelize"), dir + QStringLiteral("/hang.ply"),
                                          QStringLiteral("-r"), QStringLiteral("16"), QStringLiteral("-o"), dir + QStringLiteral("/hang.vdb")});
        QVERIFY(p.waitForStarted());
        QThread::msleep(1500);
        QCOMPARE(::kill(-pid_t(p.processId()), SIGINT), 0); // setsid made it the group's leader
        QElapsedTimer clock;
        clock.start();
        QVERIFY(p.waitForFinished(20000));
        QVERIFY(clock.elapsed() < 5000);
        const QString err = QString::fromUtf8(p.readAllStandardError());
        QVERIFY2(p.exitCode() != 0 && err.contains(QLatin1String("cancelled")) && !err.contains(QLatin1String("SIGINT")), qPrintable(err));
        QVERIFY(!QFile::exists(dir + QStringLiteral("/hang.vdb")));
    }
    // A caller killed outright takes its helper with it: its watchdog was the caller. The
    // helper's answer file has no name, so nothing is left in shared memory either.
    {
        auto answerFiles = [] {
            QStringList names;
            for (const QString &folder : {QStringLiteral("/dev/shm"), QDir::tempPath()})
                for (const QString &f : QDir(folder).entryList({QStringLiteral("voxsmith-answer-*")}, QDir::Files))
                    names << folder + QLatin1Char('/') + f;
            return names;
        };
        const QStringList answersBefore = answerFiles();
        auto helpersOn = [](const QString &input) {
            int n = 0;
            for (const QString &pid : QDir(QStringLiteral("/proc")).entryList(QDir::Dirs)) {
                const QByteArray cmd = test::readFile(QStringLiteral("/proc/%1/cmdline").arg(pid));
                n += cmd.contains("voxsmith-import-helper") && cmd.contains(QFile::encodeName(input));
            }
            return n;
        };
        const QString hang = dir + QStringLiteral("/hang.ply");
        QProcess p;
        p.start(QStringLiteral(VOXSMITH_CLI), {QStringLiteral("voxelize"), hang, QStringLiteral("-r"), QStringLiteral("16"), QStringLiteral("-o"), dir + QStringLiteral("/hang.vdb")});
        QVERIFY(p.waitForStarted());
        QTRY_COMPARE_WITH_TIMEOUT(helpersOn(hang), 1, 10000);
        QCOMPARE(answerFiles(), answersBefore); // while the helper works
        ::kill(pid_t(p.processId()), SIGKILL);
        QVERIFY(p.waitForFinished(10000));
        QTRY_COMPARE_WITH_TIMEOUT(helpersOn(hang), 0, 5000);
        QCOMPARE(answerFiles(), answersBefore);
    }
    qunsetenv("VOXSMITH_IMPORT_TIME_LIMIT");
    // A .vdb on which OpenVDB overflows a heap buffer (tests/hostile/vdb): the .vdb helper ends.
    const QString crasher = QStringLiteral(VOXSMITH_SOURCE_DIR "/tests/hostile/vdb/leaf-byte-25810.vdb");
    const QString out = dir + QStringLiteral("/from-vdb.binvox");
    const Run vdb = cli({QStringLiteral("convert"), crasher, QStringLiteral("-o"), out});
    QCOMPARE(vdb.code, 1);
    QVERIFY2(vdb.err.contains(QStringLiteral("error: cannot read ") + crasher + QStringLiteral(": OpenVDB crashed on it (")), qPrintable(vdb.err));
    QVERIFY(!QFile::exists(out));
}

// A full disk (a 256 KiB tmpfs; mounting needs root, which CI has): the system's words, exit 1,
// no file, and the file that was there before is untouched.
void TestCli::fullDisk()
{
    if (::geteuid() != 0)
        QSKIP("mounting a small tmpfs needs root");
    const QString dir = test::scratchDir(QStringLiteral("fulldisk"));
    const QByteArray mount = QFile::encodeName(dir);
    QProcess m;
    m.start(QStringLiteral("mount"), {QStringLiteral("-t"), QStringLiteral("tmpfs"), QStringLiteral("-o"), QStringLiteral("size=256k"), QStringLiteral("tmpfs"), dir});
    QVERIFY(m.waitForFinished(30000));
    QVERIFY2(m.exitCode() == 0, m.readAllStandardError().constData());
    auto unmount = qScopeGuard([&] { QProcess::execute(QStringLiteral("umount"), {dir}); });
    const QString out = dir + QStringLiteral("/out.vdb");
    QVERIFY(test::writeFile(out, "the old file"));
    const Run r = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-r"), QStringLiteral("256"), QStringLiteral("-o"), out,
                       QStringLiteral("--backend"), QStringLiteral("cpu")});
    QCOMPARE(r.code, 1);
    QVERIFY2(r.err.contains(QStringLiteral("error: cannot write ") + out + QStringLiteral(": No space left on device")), qPrintable(r.err));
    QCOMPARE(test::readFile(out), QByteArray("the old file"));
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden), QStringList{QStringLiteral("out.vdb")});
}

// SIGKILL at any moment of a conversion that replaces a file: the old file or the whole new
// one, never a part, and nothing else left in the folder (the file is written unnamed, with
// O_TMPFILE, and linked in place when complete).
void TestCli::killedDuringExport()
{
    const QString dir = test::scratchDir(QStringLiteral("killed"));
    const QString out = dir + QStringLiteral("/out.vdb");
    int whole = 0, old = 0;
    for (int delay = 50; delay <= 1600; delay += 110) {
        QVERIFY(test::writeFile(out, "the old file"));
        QProcess p;
        p.start(QStringLiteral(VOXSMITH_CLI), {QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-r"), QStringLiteral("384"),
                                               QStringLiteral("-o"), out, QStringLiteral("--backend"), QStringLiteral("cpu")});
        QVERIFY(p.waitForStarted());
        QThread::msleep(std::uint64_t(delay));
        ::kill(pid_t(p.processId()), SIGKILL);
        p.waitForFinished(30000);
        const QByteArray bytes = test::readFile(out);
        if (bytes == "the old file") {
            ++old;
        } else {
            const Result<VoxelGrid> g = VdbFormat().read(out);
            QVERIFY2(g, qPrintable(QStringLiteral("killed after %1 ms: %2").arg(delay).arg(g ? QString() : g.error().message)));
            QVERIFY(g->voxelCount() > 0);
            ++whole;
        }
        QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden), QStringList{QStringLiteral("out.vdb")});
    }
    QVERIFY(old > 0); // some kills came before the end
}

// An .obj export is three files (the mesh, its .mtl and its .png) replaced together or not at
// all: over a file-size limit that the texture and the material fit in but the mesh does not,
// the old three stay as they were; killed at any moment, the folder holds the old three or
// the new three, never a mix, and nothing else.
void TestCli::objExportIsOneSet()
{
    const QString dir = test::scratchDir(QStringLiteral("objset"));
    const QStringList names{QStringLiteral("m.mtl"), QStringLiteral("m.obj"), QStringLiteral("m.png")};
    auto exportAt = [&](const QString &folder, int n) {
        return cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-r"), QString::number(n), QStringLiteral("-o"),
                    folder + QStringLiteral("/m.obj"), QStringLiteral("--backend"), QStringLiteral("cpu")});
    };
    auto setIn = [&](const QString &folder) {
        QList<QByteArray> set;
        for (const QString &n : names)
            set << test::readFile(folder + QLatin1Char('/') + n);
        return set;
    };
    QCOMPARE(exportAt(dir, 48).code, 0);
    const QList<QByteArray> old = setIn(dir);
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden), names);
    QVERIFY(old[2].size() < 4096 && old[0].size() < 4096); // the texture and the material fit under the limit
    QProcess p;
    p.start(QStringLiteral("bash"), {QStringLiteral("-c"), QStringLiteral("ulimit -f 8; exec \"$0\" voxelize --sample -r 200 --backend cpu -o \"$1\""),
                                     QStringLiteral(VOXSMITH_CLI), dir + QStringLiteral("/m.obj")});
    QVERIFY(p.waitForFinished(120000));
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QVERIFY2(p.exitCode() == 1 && err.contains(QStringLiteral("File too large")), qPrintable(err));
    QCOMPARE(setIn(dir), old);
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden), names);
    // The new set, made apart, for the kills to be compared with.
    const QString ref = test::scratchDir(QStringLiteral("objsetref"));
    QCOMPARE(exportAt(ref, 320).code, 0);
    const QList<QByteArray> fresh = setIn(ref);
    int olds = 0, news = 0, splits = 0;
    for (int delay = 40; delay <= 1500; delay += 120) {
        for (int i = 0; i < 3; ++i)
            QVERIFY(test::writeFile(dir + QLatin1Char('/') + names[i], old[i]));
        QProcess k;
        k.start(QStringLiteral(VOXSMITH_CLI), {QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-r"), QStringLiteral("320"),
                                               QStringLiteral("-o"), dir + QStringLiteral("/m.obj"), QStringLiteral("--backend"), QStringLiteral("cpu")});
        QVERIFY(k.waitForStarted());
        QThread::msleep(std::uint64_t(delay));
        ::kill(pid_t(k.processId()), SIGKILL);
        k.waitForFinished(30000);
        const QList<QByteArray> now = setIn(dir);
        // The one place a kill can split the set is between the renames, which follow one
        // another with nothing between (a fraction of a millisecond; the syncs all come
        // before): the texture in place, the material either way, the OBJ still the old one.
        // A kill may land there once in a run, by chance, never more.
        const bool inTheRenames = now[2] == fresh[2] && (now[0] == old[0] || now[0] == fresh[0]) && now[1] == old[1];
        if (now != old && now != fresh && inTheRenames) {
            qInfo("killed after %d ms, between the renames", delay);
            QVERIFY2(++splits == 1, "a second kill landed between the renames: they no longer follow one another at once");
            for (const QString &left : QDir(dir).entryList({QStringLiteral(".m.*.tmp")}, QDir::Files | QDir::Hidden))
                QFile::remove(dir + QLatin1Char('/') + left); // the temporaries not yet renamed, the old files' second names
        } else {
            QVERIFY2(now == old || now == fresh, qPrintable(QStringLiteral("killed after %1 ms: a mix of the old and the new files").arg(delay)));
            (now == old ? olds : news)++;
        }
        QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden), names);
    }
    qInfo("killed with the old set in place %d times, with the new %d times", olds, news);
    QVERIFY(olds > 0); // some kills came before the end
}

// voxelize --layers: two parts of one scene on one grid that holds both, each where its
// coordinates put it, in one file with a layer each: grid sets in a .vdb (which convert reads
// merged, and whose sets OpenVDB names by layer), scene layers in a .vox.
void TestCli::layersFromSeveralMeshes()
{
    const QString dir = test::scratchDir(QStringLiteral("clilayers"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/base.obj"), test::boxObj({0, 0, 0}, {4, 2, 2})));
    QVERIFY(test::writeFile(dir + QStringLiteral("/part.obj"), test::boxObj({6, 0.5, 0.5}, {7, 1.5, 1.5})));
    const QStringList meshes{dir + QStringLiteral("/base.obj"), dir + QStringLiteral("/part.obj")};
    const Run r = cli(QStringList{QStringLiteral("voxelize")} + meshes + QStringList{QStringLiteral("--layers"), QStringLiteral("-r"), QStringLiteral("40"),
                      QStringLiteral("--backend"), QStringLiteral("cpu"), QStringLiteral("-o"), dir + QStringLiteral("/scene.vdb")});
    QVERIFY2(r.code == 0, qPrintable(r.err));
    QVERIFY2(r.out.contains(QLatin1String("2 meshes -> 2 layers")), qPrintable(r.out));
    NullInterrupter none;
    const Result<VoxelGrid> base = readVdb(dir + QStringLiteral("/scene.vdb"), QStringLiteral("density"), none);
    const Result<VoxelGrid> part = readVdb(dir + QStringLiteral("/scene.vdb"), QStringLiteral("part/density"), none);
    QVERIFY_OK(base);
    QVERIFY_OK(part);
    QCOMPARE(base->spec().dims, part->spec().dims);
    const double v = 1.5 * base->spec().voxelSize; // (a face on a voxel boundary touches the voxels on both sides)
    const auto pb = part->activeBounds();
    const glm::dvec3 lo = part->spec().indexToWorld(pb->first) - 0.5 * part->spec().voxelSize;
    const glm::dvec3 hi = part->spec().indexToWorld(pb->second) + 0.5 * part->spec().voxelSize;
    QVERIFY2(std::abs(lo.x - 6) <= v && std::abs(hi.x - 7) <= v && std::abs(lo.y - 0.5) <= v && std::abs(hi.z - 1.5) <= v,
             qPrintable(QStringLiteral("the part spans %1 .. %2 in x").arg(lo.x).arg(hi.x)));
    const Result<VoxelGrid> merged = VdbFormat().read(dir + QStringLiteral("/scene.vdb"));
    QVERIFY_OK(merged);
    QCOMPARE(merged->voxelCount(), base->voxelCount() + part->voxelCount());
    // .vox: a scene layer each, named after the meshes.
    const Run x = cli(QStringList{QStringLiteral("voxelize")} + meshes + QStringList{QStringLiteral("--layers"), QStringLiteral("-r"), QStringLiteral("40"),
                      QStringLiteral("--backend"), QStringLiteral("cpu"), QStringLiteral("-o"), dir + QStringLiteral("/scene.vox")});
    QVERIFY2(x.code == 0, qPrintable(x.err));
    const Result<std::vector<ReadLayer>> layers = VoxFormat().readLayers(dir + QStringLiteral("/scene.vox"), none);
    QVERIFY_OK(layers);
    QCOMPARE(int(layers->size()), 2);
    QCOMPARE(layers->at(0).name, QStringLiteral("base"));
    QCOMPARE(layers->at(1).name, QStringLiteral("part"));
    QCOMPARE(layers->at(1).grid.voxelCount(), part->voxelCount());
    // Each layer's source mesh is in the .vdb's layer list.
    const QString list = base->metadata().value(QLatin1String(VdbFormat::LayersKey));
    QVERIFY2(list.contains(QFileInfo(meshes[1]).absoluteFilePath()), qPrintable(list));
    // convert keeps the layers where the output can: .vox -> .vdb (a grid set each) and back.
    const Run toVdb = cli({QStringLiteral("convert"), dir + QStringLiteral("/scene.vox"), QStringLiteral("-o"), dir + QStringLiteral("/back.vdb")});
    QVERIFY2(toVdb.code == 0, qPrintable(toVdb.err));
    const Result<std::vector<ReadLayer>> vdbLayers = VdbFormat().readLayers(dir + QStringLiteral("/back.vdb"), none);
    QVERIFY_OK(vdbLayers);
    QCOMPARE(int(vdbLayers->size()), 2);
    QCOMPARE(vdbLayers->at(1).name, QStringLiteral("part"));
    QCOMPARE(vdbLayers->at(1).grid.voxelCount(), part->voxelCount());
    const Run toVox = cli({QStringLiteral("convert"), dir + QStringLiteral("/scene.vdb"), QStringLiteral("-o"), dir + QStringLiteral("/again.vox")});
    QVERIFY2(toVox.code == 0, qPrintable(toVox.err));
    const Result<std::vector<ReadLayer>> voxLayers = VoxFormat().readLayers(dir + QStringLiteral("/again.vox"), none);
    QVERIFY_OK(voxLayers);
    QCOMPARE(int(voxLayers->size()), 2);
    QCOMPARE(voxLayers->at(0).grid.voxelCount(), base->voxelCount());
    // --vdb-layers merged: one set, the layers together.
    const Run flat = cli({QStringLiteral("convert"), dir + QStringLiteral("/scene.vox"), QStringLiteral("--vdb-layers"), QStringLiteral("merged"),
                          QStringLiteral("-o"), dir + QStringLiteral("/flat.vdb")});
    QVERIFY2(flat.code == 0, qPrintable(flat.err));
    const Result<std::vector<ReadLayer>> one = VdbFormat().readLayers(dir + QStringLiteral("/flat.vdb"), none);
    QVERIFY_OK(one);
    QCOMPARE(int(one->size()), 1);
    QCOMPARE(one->front().grid.voxelCount(), base->voxelCount() + part->voxelCount());
    // What --layers refuses, before any work.
    const Run folder = cli({QStringLiteral("voxelize"), dir, QStringLiteral("--layers"), QStringLiteral("-o"), dir + QStringLiteral("/x.vdb")});
    QCOMPARE(folder.code, 2);
    QVERIFY2(folder.err.contains(QLatin1String("not the folder")), qPrintable(folder.err));
    const Run sample = cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("--layers"), QStringLiteral("-o"), dir + QStringLiteral("/x.vdb")});
    QCOMPARE(sample.code, 2);
}

// Qt 6 takes arguments as UTF-8: a Latin-1 file name became another name, then "no such file".
// It is said for what it is. (QProcess passes UTF-8 only, so a shell makes the byte.)
void TestCli::namesThatAreNotUtf8()
{
    const QString dir = test::scratchDir(QStringLiteral("latin1cli"));
    QProcess p;
    p.start(QStringLiteral("/bin/sh"), {QStringLiteral("-c"), QStringLiteral("\"$0\" voxelize \"$(printf '%s/m\\374ll.obj')\" -o \"$1/out.vdb\"").arg(dir),
                                        QStringLiteral(VOXSMITH_CLI), dir});
    QVERIFY(p.waitForFinished(60000));
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QCOMPARE(p.exitCode(), 1);
    QVERIFY2(err.startsWith(QLatin1String("error: '")) && err.contains(QLatin1String("is not valid UTF-8")), qPrintable(err));
    QVERIFY(!QFile::exists(dir + QStringLiteral("/out.vdb")));
}

// The hostile-input table: every format we read, cut short, with bytes changed and as random
// bytes with its extension. Each run ends within its time limit with exit status 0 and a
// file, or 1, an error: line and no file (nor a temporary one); never a signal.
void TestCli::hostileInputTable_data()
{
    QTest::addColumn<QString>("source");
    QTest::addColumn<QString>("kind");
    const QString voxels = test::scratchDir(QStringLiteral("hostilesrc"));
    for (const char *ext : {"vdb", "vox", "binvox"}) {
        const QString out = voxels + QStringLiteral("/sample.") + QLatin1String(ext);
        if (!QFile::exists(out))
            cli({QStringLiteral("voxelize"), QStringLiteral("--sample"), QStringLiteral("-r"), QStringLiteral("16"), QStringLiteral("-o"), out,
                 QStringLiteral("--backend"), QStringLiteral("cpu")});
    }
    const QStringList sources{
        test::assimpModel(QStringLiteral("OBJ/box.obj")),
        test::assimpModel(QStringLiteral("PLY/cube.ply")),
        test::assimpModel(QStringLiteral("PLY/cube_binary.ply")),
        test::assimpModel(QStringLiteral("OFF/Cube.off")),
        test::assimpModel(QStringLiteral("STL/triangle.stl")),
        test::assimpModel(QStringLiteral("STL/Spider_binary.stl")),
        test::assimpModel(QStringLiteral("glTF2/BoxTextured-glTF-Binary/BoxTextured.glb")),
        test::assimpModel(QStringLiteral("glTF2/BoxTextured-glTF-Embedded/BoxTextured.gltf")),
        test::assimpModel(QStringLiteral("FBX/box.fbx")),
        test::assimpModel(QStringLiteral("Collada/cube_triangulate.dae")),
        voxels + QStringLiteral("/sample.vdb"),
        voxels + QStringLiteral("/sample.vox"),
        voxels + QStringLiteral("/sample.binvox"),
    };
    for (const QString &source : sources)
        for (const char *kind : {"cut at a half", "cut at a fifth", "bytes changed 1", "bytes changed 2", "bytes changed 3", "random bytes"})
            QTest::addRow("%s, %s", qPrintable(QFileInfo(source).fileName()), kind) << source << QString::fromLatin1(kind);
}

void TestCli::hostileInputTable()
{
    QFETCH(QString, source);
    QFETCH(QString, kind);
    const QByteArray whole = test::readFile(source);
    QVERIFY2(!whole.isEmpty(), qPrintable(source));
    QByteArray bytes = whole;
    std::mt19937 random(std::uint32_t(qHash(source) ^ qHash(kind)));
    if (kind == QLatin1String("cut at a half"))
        bytes = whole.left(whole.size() / 2);
    else if (kind == QLatin1String("cut at a fifth"))
        bytes = whole.left(whole.size() / 5);
    else if (kind.startsWith(QLatin1String("bytes changed")))
        for (int i = 0; i < 4; ++i)
            bytes[qsizetype(random() % std::uint32_t(bytes.size()))] = char(random());
    else
        for (char &c : bytes)
            c = char(random());
    const QString ext = QFileInfo(source).suffix();
    const QString dir = test::scratchDir(QStringLiteral("hostiletable"));
    const QString input = dir + QStringLiteral("/input.") + ext;
    QVERIFY(test::writeFile(input, bytes));
    const bool voxels = ext == QLatin1String("vdb") || ext == QLatin1String("vox") || ext == QLatin1String("binvox");
    const QString output = dir + (ext == QLatin1String("binvox") ? QStringLiteral("/out.vox") : QStringLiteral("/out.binvox"));
    QFile::remove(output);
    qputenv("VOXSMITH_IMPORT_TIME_LIMIT", "5");
    QElapsedTimer clock;
    clock.start();
    const Run r = voxels ? cli({QStringLiteral("convert"), input, QStringLiteral("-o"), output})
                         : cli({QStringLiteral("voxelize"), input, QStringLiteral("-r"), QStringLiteral("16"), QStringLiteral("-o"), output,
                                QStringLiteral("--backend"), QStringLiteral("cpu")});
    qunsetenv("VOXSMITH_IMPORT_TIME_LIMIT");
    QVERIFY2(r.code == 0 || r.code == 1, qPrintable(QStringLiteral("exit %1: %2").arg(r.code).arg(r.err)));
    QVERIFY2(clock.elapsed() < 60000, qPrintable(QStringLiteral("%1 ms").arg(clock.elapsed())));
    if (r.code == 1) {
        QVERIFY2(r.err.startsWith(QLatin1String("error: ")) || r.err.contains(QLatin1String("\nerror: ")), qPrintable(r.err));
        QVERIFY(!QFile::exists(output));
    } else {
        QVERIFY2(QFileInfo(output).size() > 0, qPrintable(r.err));
    }
    for (const QString &f : QDir(dir).entryList(QDir::Files | QDir::Hidden))
        QVERIFY2(f.startsWith(QLatin1String("input.")) || f == QFileInfo(output).fileName(), qPrintable(f));
}

void TestCli::appWithoutADisplaySaysSo()
{
    // The desktop app with no display: one line that points to the command-line tool, exit 1,
    // not Qt's abort (exit 134) with its advice to reinstall.
    QProcess p;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    for (const char *v : {"DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM"})
        env.remove(QString::fromLatin1(v));
    p.setProcessEnvironment(env);
    p.start(QStringLiteral(VOXSMITH_APP), {});
    QVERIFY(p.waitForFinished(30000));
    const QString err = QString::fromUtf8(p.readAllStandardError());
    QCOMPARE(p.exitStatus(), QProcess::NormalExit);
    QCOMPARE(p.exitCode(), 1);
    QCOMPARE(err.count(QLatin1Char('\n')), 1);
    QVERIFY2(err.contains(QLatin1String("no display")) && err.contains(QLatin1String("voxsmith-cli")), qPrintable(err));
    // --version still answers without one.
    p.start(QStringLiteral(VOXSMITH_APP), {QStringLiteral("--version")});
    QVERIFY(p.waitForFinished(30000));
    QCOMPARE(p.exitCode(), 0);
}

QTEST_GUILESS_MAIN(TestCli)
#include "test_cli.moc"
