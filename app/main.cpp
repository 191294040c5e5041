// voxsmith: the desktop app. Parses arguments, builds the main window, runs.
#include "document/autosave.h"
#include "document/document.h"
#include "documentactions.h"
#include "editbenchmark.h"
#include "taskbenchmark.h"
#include "mainwindow.h"
#include "processmemory.h"
#include "views/sliceview.h"
#include "views/volumeview.h"

#include <QApplication>
#include <QEventLoop>
#include <QPainter>
#include <QCommandLineParser>
#include <QElapsedTimer>
#include <QDir>
#include <QFile>
#include <QFileInfo>
#include <QScreen>
#include <QSettings>
#include <QTemporaryDir>
#include <QSlider>
#include <QSurfaceFormat>
#include <QTimer>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <functional>
#include <optional>
#include <unistd.h>
#include <string_view>
#include <vector>

using namespace voxsmith;

namespace {
/// Seconds since this process started (the kernel's start time, so dynamic linking counts).
double secondsSinceProcessStart()
{
    QFile stat(QStringLiteral("/proc/self/stat")), uptime(QStringLiteral("/proc/uptime"));
    if (!stat.open(QIODevice::ReadOnly) || !uptime.open(QIODevice::ReadOnly))
        return -1.0;
    const QByteArray s = stat.readAll();
    const QList<QByteArray> fields = s.mid(s.lastIndexOf(')') + 2).split(' '); // after the command name
    const double started = fields.size() > 19 ? fields[19].toDouble() / double(sysconf(_SC_CLK_TCK)) : 0.0;
    return uptime.readAll().split(' ').value(0).toDouble() - started;
}

double g_firstPicture = -1.0; // seconds from process start to the first frame showing voxels

/// Waits until the window has finished its background work, then runs @p then.
void whenIdle(MainWindow *w, std::function<void()> then)
{
    auto *timer = new QTimer(w);
    QObject::connect(timer, &QTimer::timeout, w, [w, timer, then] {
        if (w->isBusy())
            return;
        timer->stop();
        timer->deleteLater();
        then();
    });
    timer->start(200);
}

/// Frames per second of the 3D view over 3 s, where each frame that reaches the screen runs
/// @p step, which asks for the next one.
double framesPerSecond(VolumeView *v, const std::function<void()> &step)
{
    QElapsedTimer t;
    int frames = 0;
    QEventLoop loop;
    const QMetaObject::Connection next = QObject::connect(v, &VolumeView::frameSwapped, &loop, [&] {
        if (frames++ == 0)
            t.start();
        if (t.elapsed() >= 3000)
            loop.quit();
        else
            step();
    });
    step();
    QTimer::singleShot(20000, &loop, &QEventLoop::quit); // a hidden view shows no frames
    loop.exec();
    QObject::disconnect(next);
    return frames > 1 ? (frames - 1) * 1000.0 / double(t.elapsed()) : 0.0;
}

/// Frames per second of the 3D view orbiting, at full detail or the moving level.
double orbitFps(VolumeView *v, bool interacting)
{
    v->setInteracting(interacting);
    const double fps = framesPerSecond(v, [v] { v->orbit(2.0f, 0.0f); });
    v->setInteracting(false);
    return fps;
}

/// Frames per second of the 3D view when only its lines change (the slice planes follow a
/// cursor moved each frame, as when scrubbing a slice): the voxels' frame is kept.
double lineFps(MainWindow *w)
{
    Document *doc = w->document();
    const glm::ivec3 start = doc->cursor();
    const int depth = std::max(1, doc->grid().spec().dims.z);
    const double fps = framesPerSecond(w->volumeView(), [doc, start, depth] {
        doc->setCursor(glm::ivec3(start.x, start.y, (doc->cursor().z + 1) % depth));
    });
    doc->setCursor(start);
    return fps;
}

/// The line bench/measure-views.sh and bench/peers.sh read the first picture's time from.
void printFirstPicture()
{
    std::printf("first picture of the voxels %.2f s after the process started\n", g_firstPicture);
}

/// The GPU's own time of full-detail frames while orbiting (GL timer queries; each frame waits
/// for its result, so the frame rate is measured apart, before).
QString gpuFrameTimes(VolumeView *v)
{
    v->timeGpu(true);
    const VolumeView::GpuTimes &g = v->gpuTimes();
    if (!g.available) {
        v->timeGpu(false);
        return QStringLiteral("GPU time: the driver has no timer queries");
    }
    (void)orbitFps(v, false);
    std::vector<double> total(g.voxels.size());
    for (std::size_t i = 0; i < total.size(); ++i)
        total[i] = g.voxels[i] + g.compose[i] + g.lines[i];
    const QString line = QStringLiteral("GPU time per full-detail frame: median %1 ms (voxels %2 ms, shading %3 ms, lines %4 ms; %5 frames)")
                             .arg(median(total), 0, 'f', 1)
                             .arg(median(g.voxels), 0, 'f', 1)
                             .arg(median(g.compose), 0, 'f', 1)
                             .arg(median(g.lines), 0, 'f', 1)
                             .arg(total.size());
    v->timeGpu(false);
    return line;
}

/// Frames per second of the 3D view while it orbits, and of the slice view while scrubbing.
void measureFps(MainWindow *w)
{
    VolumeView *v = w->volumeView();
    const double still = orbitFps(v, false);
    const double moving = orbitFps(v, true);
    const double lines = lineFps(w);
    SliceView *s = w->slicePanel()->view();
    int frames = 0;
    QElapsedTimer t;
    t.start();
    while (t.elapsed() < 3000) {
        // grab() paints the widget for real: a new slice image and its scaled drawing.
        s->setIndex((s->index() + 1) % std::max(1, s->sliceCount()));
        const QPixmap frame = s->grab();
        ++frames;
    }
    const double slices = frames * 1000.0 / double(t.elapsed());
    printFirstPicture();
    std::size_t rectangles = 0;
    for (int side = 0; side < FaceBuffer::Sides; ++side)
        rectangles += v->faceBuffer().rectangleCount(side);
    std::printf("3D view %dx%d: %.1f fps full detail (%zu faces in %zu rectangles), %.1f fps while moving, %.1f fps with the slice planes moving; "
                "slice view %dx%d scrubbing %.1f fps; %s\n",
                v->width(), v->height(), still, v->faceCount(), rectangles, moving, lines, s->width(), s->height(), slices, qPrintable(w->statusSummary()));
    std::printf("%s\n", qPrintable(gpuFrameTimes(v)));
}
/// What a scripted run (a screenshot, a measurement) does once the window is idle.
struct ScriptedRun
{
    QString screenshot;
    bool measureFps = false, measureFirstPicture = false, measureEdits = false, measureCancel = false;
    QString file; ///< the file opened (the sample when empty)
    int delayMs = 500;
    QSize viewSize; ///< the 3D view's size to reach first, if valid
};

/// Saves the window to @p path, the 3D view's frame painted in (it draws in a native window of
/// its own, which a widget grab leaves out). False, said on stderr, when it cannot be written.
bool saveScreenshot(MainWindow &window, const QString &path)
{
    QPixmap pix = window.grab();
    if (window.volumeView()->isVisible()) {
        QPainter painter(&pix);
        painter.drawImage(window.volumeView()->mapTo(&window, QPoint(0, 0)), window.volumeView()->grabFramebuffer());
    }
    if (pix.save(path))
        return true;
    std::fprintf(stderr, "error: cannot write %s\n", qPrintable(path));
    return false;
}

/// Once the window's work is done (and @p run's delay has passed): sizes the 3D view, measures,
/// takes the screenshot and quits.
void scheduleScriptedRun(MainWindow &window, const ScriptedRun &run)
{
    whenIdle(&window, [&window, run] {
        QTimer::singleShot(run.delayMs, &window, [&window, run] {
            for (int i = 0; i < 12 && run.viewSize.isValid() && window.volumeView()->size() != run.viewSize; ++i) {
                window.resize(window.size() + run.viewSize - window.volumeView()->size());
                QApplication::processEvents();
            }
            if (run.measureFps)
                measureFps(&window);
            if (run.measureFirstPicture)
                printFirstPicture();
            if (run.measureEdits)
                measureEdits(&window);
            if (run.measureCancel)
                measureCancel(&window, run.file);
            if (!run.screenshot.isEmpty() && !saveScreenshot(window, run.screenshot)) {
                QApplication::exit(1);
                return;
            }
            QApplication::quit();
        });
    });
}

/// The command line's options, added to a parser.
struct AppOptions
{
    QCommandLineParser parser;
    QCommandLineOption resolution{QStringLiteral("resolution"), QStringLiteral("Voxelize at N."), QStringLiteral("N")};
    QCommandLineOption screenshot{QStringLiteral("screenshot"), QStringLiteral("Save a picture of the window to FILE and quit."), QStringLiteral("FILE")};
    QCommandLineOption shotDelay{QStringLiteral("screenshot-delay"), QStringLiteral("With --screenshot: wait S seconds after the work is done (for scripted input)."), QStringLiteral("S")};
    QCommandLineOption size{QStringLiteral("size"), QStringLiteral("Window size WxH."), QStringLiteral("WxH")};
    QCommandLineOption fps{QStringLiteral("measure-fps"), QStringLiteral("Print frames per second of the views and quit.")};
    QCommandLineOption viewSize{QStringLiteral("view-size"), QStringLiteral("With --measure-fps: size the window so that the 3D view is WxH."), QStringLiteral("WxH")};
    QCommandLineOption firstPicture{QStringLiteral("measure-first-picture"), QStringLiteral("Print how long the first picture of the voxels took and quit.")};
    QCommandLineOption edits{QStringLiteral("measure-edits"), QStringLiteral("Print how fast the views follow edits and quit.")};
    QCommandLineOption cancel{QStringLiteral("measure-cancel"), QStringLiteral("Print how fast Cancel stops opening and voxelizing the mesh, and quit.")};
    QCommandLineOption autosaveEvery{QStringLiteral("autosave-interval"),
                                     QStringLiteral("Write a recovery copy of unsaved changes every S seconds (0: never), for this run."), QStringLiteral("S")};
    // For the recovery test: paints N voxels once the model is voxelized, as a user would.
    QCommandLineOption testEdits{QStringLiteral("test-edits"), QStringLiteral("Paint N voxels after loading (tests)."), QStringLiteral("N")};
    // For the documentation's pictures (docs/make-screenshots.sh): a scripted run starts from
    // these settings (a Voxsmith.conf) instead of none.
    QCommandLineOption settingsFrom{QStringLiteral("settings"), QStringLiteral("Scripted runs start from these settings (docs)."), QStringLiteral("FILE")};

    AppOptions()
    {
        parser.setApplicationDescription(QStringLiteral("Voxsmith: turn meshes into voxels, inspect them, export them."));
        parser.addHelpOption();
        parser.addVersionOption();
        parser.addPositionalArgument(QStringLiteral("file"), QStringLiteral("A mesh or a .vdb to open (default: the built-in sample)."));
        testEdits.setFlags(QCommandLineOption::HiddenFromHelp);
        settingsFrom.setFlags(QCommandLineOption::HiddenFromHelp);
        parser.addOptions({resolution, screenshot, shotDelay, size, fps, viewSize, firstPicture, edits, cancel, autosaveEvery, testEdits, settingsFrom});
    }
    /// Measurements and screenshots: runs that quit by themselves.
    bool scripted() const { return parser.isSet(screenshot) || parser.isSet(fps) || parser.isSet(firstPicture) || parser.isSet(edits) || parser.isSet(cancel); }
};

/// --help and --version answer like any command-line tool, before (and without) a display:
/// prints and exits when one of them is on the command line.
void answerHelp(int argc, char **argv, QCommandLineParser &parser)
{
    for (int i = 1; i < argc; ++i) {
        const std::string_view a(argv[i]);
        if (a == "-h" || a == "--help" || a == "-?" || a == "--help-all" || a == "-v" || a == "--version") {
            // The usage line names the command as it is typed ("voxsmith"), not the path it ran
            // from: the manual page is made from this text.
            std::vector<char *> args(argv, argv + argc);
            char name[] = "voxsmith";
            args[0] = name;
            int count = argc;
            QCoreApplication core(count, args.data());
            parser.process(core); // prints and exits
        }
    }
}

/// Without a display Qt would abort with its platform plugin's advice; one line says what to
/// do instead. A platform asked for (QT_QPA_PLATFORM, -platform) is Qt's to try.
bool haveDisplay(int argc, char **argv)
{
    const bool platformGiven = !qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")
        || std::any_of(argv + 1, argv + argc, [](const char *a) { return std::string_view(a) == "-platform"; });
    if (qEnvironmentVariableIsEmpty("DISPLAY") && qEnvironmentVariableIsEmpty("WAYLAND_DISPLAY") && !platformGiven) {
        std::fprintf(stderr, "voxsmith: no display to show the window on (DISPLAY and WAYLAND_DISPLAY are not set); "
                             "voxsmith-cli converts files without one (voxsmith-cli --help)\n");
        return false;
    }
    return true;
}

/// Measurements and screenshots run in a scratch settings scope (made only for them: a
/// process that is killed leaves its temporary folder behind): they never change the window
/// size, layout or options a user gets at the next start. False if --settings cannot be read.
bool useScratchSettings(const AppOptions &o, std::optional<QTemporaryDir> &scratch)
{
    scratch.emplace();
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, scratch->path());
    if (!o.parser.isSet(o.settingsFrom))
        return true;
    const QString into = scratch->filePath(QStringLiteral("Voxsmith/Voxsmith.conf"));
    if (!QDir().mkpath(QFileInfo(into).path()) || !QFile::copy(o.parser.value(o.settingsFrom), into)) {
        std::fprintf(stderr, "error: cannot read the settings %s\n", qPrintable(o.parser.value(o.settingsFrom)));
        return false;
    }
    return true;
}

/// The window's options from the command line, then what it opens: the recovery copy where
/// one is restored, else the file named, else the sample.
void startWindow(MainWindow &window, const AppOptions &o)
{
    QObject::connect(window.volumeView(), &VolumeView::frameSwapped, &window, [&window] {
        if (g_firstPicture < 0.0 && !window.document()->grid().isEmpty())
            g_firstPicture = secondsSinceProcessStart();
    });
    const QCommandLineParser &parser = o.parser;
    if (o.scripted()) {
        window.files()->autosaver()->setInterval(0); // measurements leave no recovery files
        // Their edits are scripted (a screenshot's strokes, a measurement's): quitting drops
        // them instead of asking a question nobody is there to answer.
        window.files()->setConfirmHook([](const QString &) { return DocumentActions::Answer::Discard; });
    }
    if (parser.isSet(o.autosaveEvery))
        window.files()->autosaver()->setInterval(parser.value(o.autosaveEvery).toInt());
    if (parser.isSet(o.size)) {
        const QStringList wh = parser.value(o.size).split(QLatin1Char('x'));
        if (wh.size() == 2)
            window.resize(wh[0].toInt(), wh[1].toInt());
    }
    window.show();
    if (parser.isSet(o.resolution)) // applied before the first voxelization of the file or sample
        window.files()->overrideResolution(parser.value(o.resolution).toInt());
    // After a crash: offer the recovery copy first; restoring it replaces opening the file.
    const bool restored = !o.scripted() && window.files()->offerRecovery();
    const QStringList files = parser.positionalArguments();
    if (!restored) {
        if (files.isEmpty())
            window.files()->openSample();
        else
            window.files()->openFile(files.first());
    }
}

/// --test-edits N: paints N voxels once the model is there, as a user would.
void paintTestEdits(MainWindow &window, int n)
{
    whenIdle(&window, [&window, n] {
        std::vector<glm::ivec3> voxels;
        window.document()->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
            if (int(voxels.size()) < n)
                voxels.push_back(p);
        });
        window.document()->paintVoxels(voxels, Rgba8{18, 52, 86, 255});
        std::printf("painted %zu voxels\n", voxels.size());
        std::fflush(stdout);
    });
}

ScriptedRun scriptedRun(const AppOptions &o)
{
    const QCommandLineParser &parser = o.parser;
    ScriptedRun run;
    run.screenshot = parser.value(o.screenshot);
    run.measureFps = parser.isSet(o.fps);
    run.measureFirstPicture = parser.isSet(o.firstPicture) && !run.measureFps; // --measure-fps prints it too
    run.measureEdits = parser.isSet(o.edits);
    run.measureCancel = parser.isSet(o.cancel);
    run.file = parser.positionalArguments().value(0);
    run.delayMs = 500 + int(1000.0 * std::max(0.0, parser.value(o.shotDelay).toDouble()));
    const QStringList vwh = parser.value(o.viewSize).split(QLatin1Char('x'));
    run.viewSize = vwh.size() == 2 ? QSize(vwh[0].toInt(), vwh[1].toInt()) : QSize();
    return run;
}

} // namespace

int main(int argc, char **argv)
{
    // Over a file-size limit a save or export fails with a message instead of killing the app.
    std::signal(SIGXFSZ, SIG_IGN);
    keepMemoryReserve(); // out of memory in background work ends in a message, not an abort
    QSurfaceFormat format;
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    format.setSwapInterval(0);
    QSurfaceFormat::setDefaultFormat(format);
    QCoreApplication::setOrganizationName(QStringLiteral("Voxsmith"));
    QCoreApplication::setApplicationName(QStringLiteral("Voxsmith"));
    QCoreApplication::setApplicationVersion(QStringLiteral(VOXSMITH_VERSION));

    AppOptions options;
    answerHelp(argc, argv, options.parser);
    if (!haveDisplay(argc, argv))
        return 1;
    QApplication app(argc, argv);
    QApplication::setWindowIcon(QIcon(QStringLiteral(":/icons/voxsmith.svg")));
    options.parser.process(app);
    std::optional<QTemporaryDir> scratchSettings;
    if (options.scripted() && !useScratchSettings(options, scratchSettings))
        return 1;

    MainWindow window;
    startWindow(window, options);
    if (options.parser.isSet(options.testEdits))
        paintTestEdits(window, options.parser.value(options.testEdits).toInt());
    if (options.scripted())
        scheduleScriptedRun(window, scriptedRun(options));
    return app.exec();
}
