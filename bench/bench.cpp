// voxsmith-bench: time per stage and peak memory of every backend and mode, against OpenVDB's
// meshToVolume on the same mesh and resolution, in one process. Not part of the test suite.
#include "meshtovolume.h"
#include "plot.h"

#include "voxelize/cpuvoxelizer.h"
#include "gl/glcontext.h"
#include "voxelize/gpuvoxelizer.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "formats/openvdbreader.h"
#include "processmemory.h"
#include "formats/vdbformat.h"
#include "formats/voxelformat.h"
#include "voxelize/voxelizer.h"

#include <QCoreApplication>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QJsonArray>
#include <QJsonDocument>
#include <QJsonObject>
#include <QProcess>
#include <QRegularExpression>
#include <QTemporaryDir>

#include <algorithm>
#include <chrono>
#include <cstdio>



using namespace voxsmith;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Mode
{
    QString name;     // "cpu", "gpu software"...
    Backend backend;
    RasterMode raster;
};

struct Row
{
    QString mesh;
    std::size_t triangles = 0;
    int n = 0;
    QString mode;
    double load = 0, setup = 0, voxelize = 0, readback = 0, build = 0, write = 0, total = 0, peak = 0;
    std::uint64_t voxels = 0;
    double peerConvert = -1, peerWrite = -1, peerTotal = -1;
    std::uint64_t peerVoxels = 0;
    double cliSeconds = -1, cliPeakMib = -1; // the whole voxsmith-cli process, medians
};

/// voxsmith-cli beside this binary: build/app from build/bench, or the same bin/ when installed.
QString findCli()
{
    const QString dir = QCoreApplication::applicationDirPath();
    for (const QString &c : {dir + QStringLiteral("/../app/voxsmith-cli"), dir + QStringLiteral("/voxsmith-cli")})
        if (QFileInfo(c).isExecutable())
            return QFileInfo(c).canonicalFilePath();
    return {};
}

/// One fresh voxsmith-cli process: wall seconds, and its peak RSS in MiB as it reports it
/// with --stats (its own VmHWM: a parent's rusage would count the forked parent's pages too).
bool runCli(const QString &cli, QStringList args, double &seconds, double &peakMib)
{
    args << QStringLiteral("--stats");
    QProcess p;
    const auto t0 = Clock::now();
    p.start(cli, args);
    if (!p.waitForFinished(600000) || p.exitStatus() != QProcess::NormalExit || p.exitCode() != 0)
        return false;
    seconds = since(t0);
    const QRegularExpressionMatch m = QRegularExpression(QStringLiteral("peak process ([0-9.]+) MiB")).match(QString::fromUtf8(p.readAllStandardOutput()));
    peakMib = m.hasMatch() ? m.captured(1).toDouble() : -1.0;
    return m.hasMatch();
}

/// Loads each mesh once and calls f(path, mesh, n) for each resolution; the first non-zero
/// result (or a mesh that fails to load) ends the run.
template<typename F>
int forEachCase(const QStringList &meshes, const std::vector<int> &resolutions, F &&f)
{
    for (const QString &m : meshes) {
        Result<TriangleMesh> mesh = MeshImporter::load(m);
        if (!mesh) {
            std::fprintf(stderr, "error: %s\n", qPrintable(mesh.error().message));
            return 1;
        }
        for (int n : resolutions)
            if (const int rc = f(m, mesh.value(), n))
                return rc;
    }
    return 0;
}

/// --documents: what saving and autosaving a document costs, next to an export, for each
/// mesh and resolution (CPU voxelization, colour and normals on).
int documentCosts(const QStringList &meshes, const std::vector<int> &resolutions, int repeat, const QString &folder)
{
    installOpenVdbReader();
    std::printf("%-22s %5s %10s %9s %9s %9s %9s %9s %9s\n", "mesh", "res", "voxels", "copy s", "export s", "save s", "open s",
                "export MB", "save MB");
    return forEachCase(meshes, resolutions, [&](const QString &m, const TriangleMesh &mesh, int n) {
            VoxelizeOptions o;
            o.resolution = n;
            o.normals = true;
            Result<VoxelGrid> grid = CpuVoxelizer::voxelize(mesh, o);
            if (!grid) {
                std::fprintf(stderr, "error: %s\n", qPrintable(grid.error().message));
                return 1;
            }
            std::vector<double> copy, exported, saved, opened;
            const QString exportPath = folder + QStringLiteral("/export.vdb"), docPath = folder + QStringLiteral("/document.vdb");
            for (int r = 0; r < repeat; ++r) {
                auto t = Clock::now();
                const VoxelGrid snapshot(grid.value()); // what an autosave does on the GUI thread
                copy.push_back(since(t));
                VdbFormat plain, exact;
                exact.setExactAttributes(true);
                t = Clock::now();
                if (!plain.write(snapshot, exportPath))
                    return 1;
                exported.push_back(since(t));
                t = Clock::now();
                if (!exact.write(snapshot, docPath))
                    return 1;
                saved.push_back(since(t));
                t = Clock::now();
                NullInterrupter none;
                if (const Result<VoxelGrid> back = readVdb(docPath, QString(), none); !back) {
                    std::fprintf(stderr, "error: %s\n", qPrintable(back.error().message));
                    return 1;
                }
                opened.push_back(since(t));
            }
            std::printf("%-22s %5d %10llu %9.3f %9.3f %9.3f %9.3f %9.1f %9.1f\n", qPrintable(QFileInfo(m).fileName().left(22)), n,
                        static_cast<unsigned long long>(grid->voxelCount()), median(copy), median(exported), median(saved), median(opened),
                        double(QFileInfo(exportPath).size()) / 1e6, double(QFileInfo(docPath).size()) / 1e6);
            std::fflush(stdout);
            return 0;
        });
}

/// --solid: the whole voxsmith-cli process with --fill solid against OpenVDB's level set
/// turned fog volume (vdb_tool -mesh2ls -ls2fog, run in this process on the loaded mesh),
/// alternating runs, medians; Voxsmith's peak memory per surface voxel.
int solidCosts(const QStringList &meshes, const std::vector<int> &resolutions, int repeat, const QString &folder, const QString &cli)
{
    if (cli.isEmpty()) {
        std::fprintf(stderr, "error: --solid needs voxsmith-cli next to voxsmith-bench\n");
        return 1;
    }
    std::printf("%-16s %5s %12s %10s %9s %9s %11s %9s %7s %8s\n", "mesh", "res", "voxels", "tiles", "cli s", "cli MiB", "B/surface",
                "fog s", "ratio", "fog vox");
    return forEachCase(meshes, resolutions, [&](const QString &m, const TriangleMesh &mesh, int n) {
            VoxelizeOptions o;
            o.resolution = n;
            o.colour = false;
            Result<VoxelGrid> surface = CpuVoxelizer::voxelize(mesh, o);
            o.fill = FillMode::Solid;
            Result<VoxelGrid> solid = CpuVoxelizer::voxelize(mesh, o);
            if (!surface || !solid)
                return 1;
            std::vector<double> cliSeconds, cliMib, fogSeconds;
            std::uint64_t fogVoxels = 0;
            const QString out = folder + QStringLiteral("/solid.vdb");
            for (int r = 0; r < repeat; ++r) {
                double s = 0, mib = 0;
                if (!runCli(cli, {QStringLiteral("voxelize"), m, QStringLiteral("-o"), out, QStringLiteral("-r"), QString::number(n),
                                  QStringLiteral("--fill"), QStringLiteral("solid")}, s, mib))
                    return 1;
                cliSeconds.push_back(s), cliMib.push_back(mib);
                // The peer's load is not counted: it gets the mesh already in memory.
                const bench::PeerResult fog = bench::meshToFog(mesh, n, folder + QStringLiteral("/fog.vdb"));
                fogSeconds.push_back(fog.convertSeconds + fog.writeSeconds);
                fogVoxels = fog.activeVoxels;
            }
            const double mibPerRun = median(cliMib);
            std::printf("%-16s %5d %12llu %10zu %9.3f %9.0f %11.1f %9.3f %7.2f %8.2e\n", qPrintable(QFileInfo(m).fileName().left(16)), n,
                        static_cast<unsigned long long>(solid->voxelCount()), solid->tileCount(), median(cliSeconds), mibPerRun,
                        mibPerRun * 1048576.0 / double(std::max<std::uint64_t>(1, surface->voxelCount())), median(fogSeconds),
                        median(cliSeconds) / median(fogSeconds), double(fogVoxels));
            std::fflush(stdout);
            return 0;
        });
}

/// --export: the time each format takes to write one grid (CPU voxelization with colours),
/// and the files' size.
int exportCosts(const QStringList &meshes, const std::vector<int> &resolutions, int repeat, const QString &folder)
{
    installOpenVdbReader();
    std::printf("%-22s %5s %10s  %-16s %9s %10s\n", "mesh", "res", "voxels", "format", "write s", "size MB");
    return forEachCase(meshes, resolutions, [&](const QString &m, const TriangleMesh &mesh, int n) {
        VoxelizeOptions o;
        o.resolution = n;
        Result<VoxelGrid> grid = CpuVoxelizer::voxelize(mesh, o);
        if (!grid) {
            std::fprintf(stderr, "error: %s\n", qPrintable(grid.error().message));
            return 1;
        }
        setModelUpAxis(grid.value(), 2); // Z up, as every format but .glb writes it: no turning, the write alone
        struct Case { QString label, ext; QMap<QString, QString> options; };
        std::vector<Case> cases;
        for (const auto &f : FormatRegistry::all())
            if (f->capabilities() & VoxelFormat::Write)
                cases.push_back({f->shortName(), f->extensions().first(), {}});
        cases.push_back({QStringLiteral("vdb levelset"), QStringLiteral("vdb"), {{QStringLiteral("vdb"), QStringLiteral("levelset")}}});
        cases.push_back({QStringLiteral("ply points"), QStringLiteral("ply"), {{QStringLiteral("ply"), QStringLiteral("points")}}});
        for (const Case &c : cases) {
            std::vector<double> times;
            double bytes = 0;
            for (int r = 0; r < repeat; ++r) {
                const QString path = folder + QStringLiteral("/export.") + c.ext;
                WriteOptions wo;
                wo.values = c.options;
                wo.mesh = &mesh;
                const auto t = Clock::now();
                Result<WriteReport> w = FormatRegistry::forPath(path, VoxelFormat::Write)->write(grid.value(), path, wo);
                times.push_back(since(t));
                if (!w) {
                    std::fprintf(stderr, "error: %s\n", qPrintable(w.error().message));
                    return 1;
                }
                bytes = 0;
                for (const QString &f : w->files) {
                    bytes += double(QFileInfo(f).size());
                    if (r + 1 == repeat)
                        QFile::remove(f);
                }
            }
            std::printf("%-22s %5d %10llu  %-16s %9.3f %10.1f\n", qPrintable(QFileInfo(m).fileName().left(22)), n,
                        static_cast<unsigned long long>(grid->voxelCount()), qPrintable(c.label), median(times), bytes / 1e6);
            std::fflush(stdout);
        }
        return 0;
    });
}

void usage()
{
    std::fputs("usage: voxsmith-bench [options] [MESH...]\n"
                "  -r, --resolutions LIST   comma-separated, default 256,512,1024\n"
                "  -n, --repeat N           runs per case, the median is reported (default 3)\n"
                "  --modes LIST             cpu, gpu-software, gpu-none, gpu-hardware (default: all available)\n"
                "  --no-peer                skip OpenVDB's meshToVolume\n"
                "  --no-cli                 skip the whole-process runs of voxsmith-cli\n"
                "  --json FILE              write the results as JSON\n"
                "  --svg PREFIX             write PREFIX-resolution.svg and PREFIX-triangles.svg\n"
                "  --quick                  small generated meshes at 64 and 128, one run each\n"
                "  --documents              time saving, autosaving and opening documents instead\n"
                "  --export                 time writing every export format instead\n"
                "  --gpu-info               print the OpenGL renderer and whether it has hardware\n"
                "                           conservative raster, and quit\n"
                "  --write-mesh NAME FILE   write the generated torus NAME (torus-10k, torus-100k, torus-1M) as\n"
                "                           OBJ to FILE, and quit (for the peers' runs, bench/peers.sh)\n"
                "  --solid                  time solid fills (whole voxsmith-cli process) against OpenVDB's\n"
                "                           level set turned fog volume instead\n"
                "Without MESH: generated tori of 10k, 100k and 1M triangles (or name one: torus-1M), assimp test models, and\n"
                "the scans in ../shared/meshes when that folder exists.\n",
                stdout);
}

// The generated tori, written as OBJ so that loading is measured like any file's.
const struct Torus
{
    const char *name;
    int segments, rings;
} tori[] = {{"torus-10k.obj", 100, 50}, {"torus-100k.obj", 316, 158}, {"torus-1M.obj", 1000, 500}};

} // namespace

int main(int argc, char **argv)
{
    useLargePagesForHeap(); // as voxsmith-cli runs
    QCoreApplication app(argc, argv);
    QStringList args = app.arguments().mid(1);
    std::vector<int> resolutions{256, 512, 1024};
    int repeat = 3;
    bool peer = true, quick = false, wholeProcess = true, documents = false, solid = false, exports = false, gpuInfo = false;
    QString json, svg;
    QStringList meshes, modeNames;
    for (int i = 0; i < args.size(); ++i) {
        const QString a = args[i];
        auto next = [&]() { return i + 1 < args.size() ? args[++i] : QString(); };
        if (a == QLatin1String("-h") || a == QLatin1String("--help")) {
            usage();
            return 0;
        } else if (a == QLatin1String("-r") || a == QLatin1String("--resolutions")) {
            resolutions.clear();
            for (const QString &s : next().split(QLatin1Char(','), Qt::SkipEmptyParts))
                resolutions.push_back(s.toInt());
        } else if (a == QLatin1String("-n") || a == QLatin1String("--repeat")) {
            repeat = std::max(1, next().toInt());
        } else if (a == QLatin1String("--modes")) {
            modeNames = next().split(QLatin1Char(','), Qt::SkipEmptyParts);
        } else if (a == QLatin1String("--no-peer")) {
            peer = false;
        } else if (a == QLatin1String("--no-cli")) {
            wholeProcess = false;
        } else if (a == QLatin1String("--json")) {
            json = next();
        } else if (a == QLatin1String("--svg")) {
            svg = next();
        } else if (a == QLatin1String("--quick")) {
            quick = true;
        } else if (a == QLatin1String("--documents")) {
            documents = true;
        } else if (a == QLatin1String("--solid")) {
            solid = true;
        } else if (a == QLatin1String("--export")) {
            exports = true;
        } else if (a == QLatin1String("--gpu-info")) {
            gpuInfo = true;
        } else if (a == QLatin1String("--write-mesh")) {
            const QString name = next(), file = next();
            for (const Torus &t : tori)
                if (name + QLatin1String(".obj") == QLatin1String(t.name))
                    return meshgen::writeObj(meshgen::torus(1.0, 0.35, t.segments, t.rings), file).ok() ? 0 : 1;
            std::fprintf(stderr, "error: --write-mesh takes torus-10k, torus-100k or torus-1M and a file\n");
            return 2;
        } else if (a.startsWith(QLatin1Char('-'))) {
            std::fprintf(stderr, "error: unknown option %s\n", qPrintable(a));
            usage();
            return 2;
        } else {
            meshes << a;
        }
    }
    QTemporaryDir tmp;
    if (quick) {
        resolutions = {64, 128};
        repeat = 1;
    }
    // A MESH argument torus-10k, torus-100k or torus-1M names a generated torus.
    for (QString &m : meshes)
        for (const auto &t : tori)
            if (m + QLatin1String(".obj") == QLatin1String(t.name) && !QFile::exists(m)) {
                m = tmp.filePath(QString::fromLatin1(t.name));
                meshgen::writeObj(meshgen::torus(1.0, 0.35, t.segments, t.rings), m);
            }
    if (meshes.isEmpty()) {
        for (const auto &t : tori) {
            if (quick && t.segments > 316)
                continue;
            const QString path = tmp.filePath(QString::fromLatin1(t.name));
            meshgen::writeObj(meshgen::torus(1.0, 0.35, t.segments, t.rings), path);
            meshes << path;
        }
        if (!quick) {
            for (const char *m : {"OBJ/spider.obj", "PLY/Wuson.ply", "Collada/duck.dae"})
                if (QFile::exists(QStringLiteral("/usr/share/assimp/models/") + QLatin1String(m)))
                    meshes << QStringLiteral("/usr/share/assimp/models/") + QLatin1String(m);
            const QDir shared(QStringLiteral(VOXSMITH_SOURCE_DIR "/../shared/meshes"));
            for (const QString &f : shared.entryList({QStringLiteral("*.obj")}, QDir::Files, QDir::Name))
                meshes << shared.filePath(f);
        }
    }

    if (documents)
        return documentCosts(meshes, resolutions, repeat, tmp.path());
    if (exports)
        return exportCosts(meshes, resolutions, repeat, tmp.path());
    if (solid)
        return solidCosts(meshes, resolutions, repeat, tmp.path(), findCli());

    // Which modes this machine has.
    std::unique_ptr<HeadlessGLContext> context;
    std::unique_ptr<GpuVoxelizer> gpu;
    if (auto ctx = HeadlessGLContext::create()) {
        context = std::move(ctx).value();
        gpu = std::make_unique<GpuVoxelizer>();
    }
    if (gpuInfo) {
        // For scripts (bench/gpu-check.sh): what this machine's OpenGL is and can do.
        std::printf("renderer: %s\nhardware conservative raster: %s\n", gpu ? qPrintable(gpu->capabilities().renderer) : "none",
                    gpu && gpu->capabilities().hasHardwareConservativeRaster() ? "yes" : "no");
        return gpu ? 0 : 1;
    }
    std::vector<Mode> modes{{QStringLiteral("cpu"), Backend::Cpu, RasterMode::Best}};
    if (gpu) {
        if (gpu->capabilities().hasHardwareConservativeRaster())
            modes.push_back({QStringLiteral("gpu-hardware"), Backend::Gpu, RasterMode::Hardware});
        modes.push_back({QStringLiteral("gpu-software"), Backend::Gpu, RasterMode::Software});
        modes.push_back({QStringLiteral("gpu-none"), Backend::Gpu, RasterMode::None});
    }
    if (!modeNames.isEmpty())
        modes.erase(std::remove_if(modes.begin(), modes.end(), [&](const Mode &m) { return !modeNames.contains(m.name); }), modes.end());
    std::printf("voxsmith-bench %s; GPU: %s; %d run(s) per case, medians\n", VOXSMITH_VERSION,
                gpu ? qPrintable(gpu->capabilities().renderer) : "none", repeat);
    const QString cli = wholeProcess ? findCli() : QString();
    if (wholeProcess && cli.isEmpty())
        std::fprintf(stderr, "note: voxsmith-cli not found beside voxsmith-bench; no whole-process figures\n");
    std::printf("In process: stages (s), then OpenVDB's meshToVolume total and the ratio of totals.\n"
                "Whole process: a fresh voxsmith-cli per run (wall s, peak RSS MiB, bytes per voxel).\n");
    std::printf("%-22s %9s %5s %-13s %7s %8s %7s %7s %7s %10s %9s %6s %7s %7s %6s\n", "mesh", "tris", "N", "mode", "load", "voxelize",
                "gpu", "export", "total", "voxels", "meshToVol", "ratio", "cli s", "cli MiB", "B/vox");

    std::vector<Row> rows;
    const QString out = tmp.filePath(QStringLiteral("out.vdb"));
    for (const QString &path : meshes) {
        for (int n : resolutions) {
            double peerTotal = -1, peerConvert = -1, peerWrite = -1;
            std::uint64_t peerVoxels = 0;
            for (const Mode &mode : modes) {
                std::vector<double> load, setup, vox, gpuTime, readback, build, write, total, peak;
                Row row;
                row.mesh = QFileInfo(path).fileName();
                row.n = n;
                row.mode = mode.name;
                bool failed = false;
                for (int r = 0; r < repeat && !failed; ++r) {
                    resetPeakResident();
                    const auto t0 = Clock::now();
                    Result<TriangleMesh> mesh = MeshImporter::load(path);
                    if (!mesh) {
                        std::fprintf(stderr, "error: %s\n", qPrintable(mesh.error().message));
                        failed = true;
                        break;
                    }
                    load.push_back(since(t0));
                    row.triangles = mesh->triangleCount();
                    VoxelizeOptions o;
                    o.resolution = n;
                    o.backend = mode.backend;
                    o.raster = mode.raster;
                    VoxelizeStats stats;
                    NullInterrupter none;
                    const auto t1 = Clock::now();
                    Result<VoxelGrid> grid = mode.backend == Backend::Cpu ? CpuVoxelizer::voxelize(mesh.value(), o, none, &stats)
                                                                          : gpu->voxelize(mesh.value(), o, none, &stats);
                    const double v = since(t1);
                    if (!grid) {
                        std::fprintf(stderr, "error: %s\n", qPrintable(grid.error().message));
                        failed = true;
                        break;
                    }
                    vox.push_back(v);
                    setup.push_back(stats.setupSeconds);
                    gpuTime.push_back(stats.voxelizeSeconds);
                    readback.push_back(stats.readbackSeconds);
                    build.push_back(stats.buildSeconds);
                    const auto t2 = Clock::now();
                    VdbFormat().write(grid.value(), out);
                    write.push_back(since(t2));
                    total.push_back(since(t0));
                    peak.push_back(double(peakResidentBytes()) / 1048576.0);
                    row.voxels = grid->voxelCount();
                    if (peer && peerTotal < 0 && r == 0) {
                        const bench::PeerResult p = bench::meshToVolume(mesh.value(), n, tmp.filePath(QStringLiteral("peer.vdb")));
                        peerConvert = p.convertSeconds;
                        peerWrite = p.writeSeconds;
                        peerTotal = load.back() + p.convertSeconds + p.writeSeconds;
                        peerVoxels = p.activeVoxels;
                    }
                }
                if (failed)
                    continue;
                if (!cli.isEmpty()) {
                    QStringList cliArgs{QStringLiteral("voxelize"), path, QStringLiteral("-o"), out, QStringLiteral("-r"), QString::number(n),
                                        QStringLiteral("--backend"), mode.backend == Backend::Gpu ? QStringLiteral("gpu") : QStringLiteral("cpu")};
                    if (mode.backend == Backend::Gpu)
                        cliArgs << QStringLiteral("--raster") << toString(mode.raster);
                    std::vector<double> secs, mibs;
                    for (int r = 0; r < repeat; ++r) {
                        double t = 0, m = 0;
                        if (runCli(cli, cliArgs, t, m))
                            secs.push_back(t), mibs.push_back(m);
                    }
                    if (!secs.empty())
                        row.cliSeconds = median(secs), row.cliPeakMib = median(mibs);
                }
                row.load = median(load), row.setup = median(setup), row.voxelize = median(vox), row.readback = median(readback);
                row.build = median(build), row.write = median(write), row.total = median(total), row.peak = median(peak);
                row.peerConvert = peerConvert, row.peerWrite = peerWrite, row.peerTotal = peerTotal, row.peerVoxels = peerVoxels;
                const QString peerText = peerTotal > 0 ? QString::number(peerTotal, 'f', 3) : QStringLiteral("-");
                const QString ratioText = peerTotal > 0 ? QString::number(row.total / peerTotal, 'f', 2) : QStringLiteral("-");
                const bool haveCli = row.cliSeconds >= 0;
                const QString cliText = haveCli ? QString::number(row.cliSeconds, 'f', 3) : QStringLiteral("-");
                const QString cliMib = haveCli ? QString::number(row.cliPeakMib, 'f', 1) : QStringLiteral("-");
                const QString bpv = haveCli && row.voxels ? QString::number(row.cliPeakMib * 1048576.0 / double(row.voxels), 'f', 1) : QStringLiteral("-");
                std::printf("%-22s %9zu %5d %-13s %7.3f %8.3f %7.4f %7.3f %7.3f %10llu %9s %6s %7s %7s %6s\n", qPrintable(row.mesh.left(22)),
                            row.triangles, n, qPrintable(mode.name), row.load, row.voxelize,
                            mode.backend == Backend::Gpu ? median(gpuTime) : 0.0, row.write, row.total,
                            static_cast<unsigned long long>(row.voxels), qPrintable(peerText), qPrintable(ratioText),
                            qPrintable(cliText), qPrintable(cliMib), qPrintable(bpv));
                std::fflush(stdout);
                rows.push_back(row);
            }
        }
    }

    if (!json.isEmpty()) {
        QJsonArray arr;
        for (const Row &r : rows)
            arr.append(QJsonObject{{QStringLiteral("mesh"), r.mesh}, {QStringLiteral("triangles"), qint64(r.triangles)},
                                   {QStringLiteral("resolution"), r.n}, {QStringLiteral("mode"), r.mode},
                                   {QStringLiteral("load"), r.load}, {QStringLiteral("upload"), r.setup},
                                   {QStringLiteral("voxelize"), r.voxelize}, {QStringLiteral("readback"), r.readback},
                                   {QStringLiteral("sparse_build"), r.build}, {QStringLiteral("export"), r.write},
                                   {QStringLiteral("total"), r.total}, {QStringLiteral("voxels"), qint64(r.voxels)},
                                   {QStringLiteral("peak_mib"), r.peak}, {QStringLiteral("meshtovolume_convert"), r.peerConvert},
                                   {QStringLiteral("meshtovolume_write"), r.peerWrite}, {QStringLiteral("meshtovolume_total"), r.peerTotal},
                                   {QStringLiteral("meshtovolume_voxels"), qint64(r.peerVoxels)},
                                   {QStringLiteral("cli_seconds"), r.cliSeconds}, {QStringLiteral("cli_peak_mib"), r.cliPeakMib}});
        QFile f(json);
        if (!f.open(QIODevice::WriteOnly) || f.write(QJsonDocument(arr).toJson()) < 0) {
            std::fprintf(stderr, "error: cannot write %s\n", qPrintable(json));
            return 1;
        }
    }
    if (!svg.isEmpty()) {
        // Total time against resolution, one line per (mesh, mode); and against triangles for
        // the generated tori at each resolution (cpu).
        std::vector<bench::Series> byRes, byTris;
        for (const Row &r : rows) {
            const QString key = r.mesh + QLatin1Char(' ') + r.mode;
            auto it = std::find_if(byRes.begin(), byRes.end(), [&](const bench::Series &s) { return s.name == key; });
            if (it == byRes.end())
                it = byRes.insert(byRes.end(), bench::Series{key, {}});
            it->points.emplace_back(r.n, r.voxelize);
            if (r.mesh.startsWith(QLatin1String("torus-")) && r.mode == QLatin1String("cpu")) {
                const QString k = QStringLiteral("N = %1").arg(r.n);
                auto jt = std::find_if(byTris.begin(), byTris.end(), [&](const bench::Series &s) { return s.name == k; });
                if (jt == byTris.end())
                    jt = byTris.insert(byTris.end(), bench::Series{k, {}});
                jt->points.emplace_back(double(r.triangles), r.voxelize);
            }
        }
        bench::writeSvg(svg + QStringLiteral("-resolution.svg"), QStringLiteral("Voxelize time against resolution"),
                        QStringLiteral("voxels along the longest side"), QStringLiteral("seconds"), byRes);
        bench::writeSvg(svg + QStringLiteral("-triangles.svg"), QStringLiteral("CPU voxelize time against triangle count (tori)"),
                        QStringLiteral("triangles"), QStringLiteral("seconds"), byTris);
    }
    gpu.reset();
    context.reset();
    return 0;
}
