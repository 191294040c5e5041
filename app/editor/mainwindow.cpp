#include "mainwindow.h"

#include "backgroundtask.h"
#include "commands.h"
#include "inspectordock.h"
#include "meshgen.h"
#include "meshimporter.h"
#include "openvdbreader.h"
#include "sliceview.h"
#include "volumeview.h"
#include "voxelformat.h"
#include "voxelizedock.h"
#include "voxelizer.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressDialog>
#include <QPushButton>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTimer>
#include <QUndoStack>

#include <memory>

namespace voxsmith {

namespace {
constexpr int MaxRecent = 8;
QString settingsKey(const char *k) { return QString::fromLatin1(k); }
} // namespace

MainWindow::MainWindow(QWidget *parent) : QMainWindow(parent), m_document(new Document(this))
{
    installOpenVdbReader(); // File > Open reads .vdb files
    setObjectName(QStringLiteral("MainWindow"));
    setAcceptDrops(true);
    m_volume = new VolumeView(m_document, this);
    m_slices = new SlicePanel(m_document, this);
    auto *split = new QSplitter(Qt::Horizontal, this);
    split->setObjectName(QStringLiteral("ViewSplitter"));
    split->addWidget(m_volume);
    split->addWidget(m_slices);
    split->setStretchFactor(0, 3);
    split->setStretchFactor(1, 2);
    setCentralWidget(split);
    createDocks();
    createActions();
    m_statusLabel = new QLabel(this);
    m_rendererLabel = new QLabel(this);
    statusBar()->addWidget(m_statusLabel, 1);
    statusBar()->addPermanentWidget(m_rendererLabel);

    connect(m_volume, &VolumeView::rendererChanged, this, [this](const QString &r) {
        m_rendererLabel->setText(tr("Display: %1").arg(r));
    });
    connect(m_volume, &VolumeView::glProblem, this, [this](const QString &m) { showError(tr("3D view unavailable"), m); });
    auto select = [this](glm::ivec3 v, bool valid) {
        m_document->select(valid && m_document->grid().isOn(v) ? std::optional<glm::ivec3>(v) : std::nullopt);
    };
    connect(m_volume, &VolumeView::voxelClicked, this, select);
    connect(m_slices->view(), &SliceView::voxelClicked, this, select);
    connect(m_volume, &VolumeView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    connect(m_slices->view(), &SliceView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    connect(m_slices->view(), &SliceView::sliceChanged, m_volume, &VolumeView::setSlicePlane);
    connect(m_document, &Document::changed, this, [this](Document::Change c) {
        if (c != Document::Change::Selection)
            updateStatus();
        updateTitle();
    });
    connect(m_voxelizeDock, &VoxelizeDock::voxelizeRequested, this, &MainWindow::voxelize);
    probeGpu();
    readSettings();
    updateStatus();
    updateTitle();
}

MainWindow::~MainWindow()
{
    delete m_task; // waits for (and cancels) work in flight
}

void MainWindow::createDocks()
{
    m_voxelizeDock = new VoxelizeDock(m_document, this);
    addDockWidget(Qt::LeftDockWidgetArea, m_voxelizeDock);
    m_inspector = new InspectorDock(m_document, this);
    addDockWidget(Qt::RightDockWidgetArea, m_inspector);
}

void MainWindow::createActions()
{
    QMenu *file = menuBar()->addMenu(tr("&File"));
    m_openMesh = file->addAction(tr("&Open Mesh..."), this, [this] {
        QStringList patterns = MeshImporter::nameFilters();
        const QString filter = tr("Meshes (%1)").arg(patterns.join(QLatin1Char(' '))) + QStringLiteral(";;") + tr("All files (*)");
        const QString path = askFile(tr("Open Mesh"), filter, false);
        if (!path.isEmpty())
            openFile(path);
    });
    m_openMesh->setShortcut(QKeySequence::Open);
    m_openVoxels = file->addAction(tr("Open &Voxels..."), this, [this] {
        QStringList filters;
        for (const auto &f : FormatRegistry::all())
            if (f->capabilities() & VoxelFormat::Read)
                filters << f->nameFilter();
        const QString path = askFile(tr("Open Voxels"), filters.join(QStringLiteral(";;")), false);
        if (!path.isEmpty())
            openFile(path);
    });
    m_recentMenu = file->addMenu(tr("Recent &Files"));
    file->addSeparator();
    m_exportVdb = file->addAction(tr("&Export VDB..."), this, [this] {
        const QString suggested = QFileInfo(m_document->sourcePath()).completeBaseName() + QStringLiteral(".vdb");
        const QString path = askFile(tr("Export VDB"), FormatRegistry::forName(QStringLiteral("vdb"))->nameFilter(), true, suggested);
        if (!path.isEmpty())
            exportTo(path.endsWith(QLatin1String(".vdb"), Qt::CaseInsensitive) ? path : path + QStringLiteral(".vdb"));
    });
    m_exportVdb->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    m_exportAs = file->addAction(tr("Export &As..."), this, &MainWindow::exportAs);
    m_exportAs->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E));
    file->addSeparator();
    file->addAction(tr("Open &Sample"), this, &MainWindow::openSample);
    file->addSeparator();
    QAction *quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);

    QMenu *edit = menuBar()->addMenu(tr("&Edit"));
    QAction *undo = m_document->undoStack()->createUndoAction(this, tr("&Undo"));
    undo->setShortcut(QKeySequence::Undo);
    QAction *redo = m_document->undoStack()->createRedoAction(this, tr("&Redo"));
    redo->setShortcut(QKeySequence::Redo);
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    QAction *del = edit->addAction(tr("&Delete Voxel"), this, &MainWindow::deleteSelectedVoxel);
    del->setShortcut(QKeySequence::Delete);
    QAction *clear = edit->addAction(tr("Clear &Selection"), this, [this] { m_document->select(std::nullopt); });
    clear->setShortcut(Qt::Key_Escape);

    QMenu *view = menuBar()->addMenu(tr("&View"));
    QAction *frame = view->addAction(tr("&Frame All"), m_volume, &VolumeView::frameAll);
    frame->setShortcut(Qt::Key_F);
    auto toggle = [&](const QString &name, bool on, auto slot) {
        QAction *a = view->addAction(name);
        a->setCheckable(true);
        a->setChecked(on);
        connect(a, &QAction::toggled, m_volume, slot);
        return a;
    };
    toggle(tr("Mesh &Wireframe"), false, &VolumeView::setShowMesh);
    toggle(tr("Grid &Bounds"), true, &VolumeView::setShowBounds);
    toggle(tr("&Axes"), true, &VolumeView::setShowAxes);
    view->addSeparator();
    view->addAction(m_voxelizeDock->toggleViewAction());
    view->addAction(m_inspector->toggleViewAction());

    QMenu *help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&About Voxsmith"), this, &MainWindow::about);
}

void MainWindow::probeGpu()
{
    Result<GLCapabilities> caps = Voxelizer::probeGpu();
    if (caps) {
        m_gpu = caps.value();
        m_voxelizeDock->setGpu(&*m_gpu, QString());
    } else {
        m_gpuProblem = caps.error().message;
        m_voxelizeDock->setGpu(nullptr, m_gpuProblem);
    }
}

QString MainWindow::askFile(const QString &caption, const QString &filter, bool save, const QString &suggested)
{
    const QString folder = suggested.isEmpty() ? m_lastFolder : QDir(m_lastFolder).filePath(suggested);
    const QString path = m_fileDialogHook ? m_fileDialogHook(caption, folder, filter, save)
        : save ? QFileDialog::getSaveFileName(this, caption, folder, filter)
               : QFileDialog::getOpenFileName(this, caption, folder, filter);
    if (!path.isEmpty())
        m_lastFolder = QFileInfo(path).absolutePath();
    return path;
}

void MainWindow::runTask(const QString &label, std::function<void(Interrupter &)> work, std::function<void()> done)
{
    if (m_task)
        return; // one piece of work at a time; the menus say so by being disabled
    m_task = new BackgroundTask(label, std::move(work), this);
    for (QAction *a : {m_openMesh, m_openVoxels, m_exportVdb, m_exportAs})
        a->setEnabled(false);
    m_voxelizeDock->voxelizeButton()->setEnabled(false);
    m_progress = new QProgressDialog(label, tr("Cancel"), 0, 100, this);
    m_progress->setWindowModality(Qt::WindowModal);
    m_progress->setMinimumDuration(400);
    m_progress->setAutoClose(false);
    m_progress->setAutoReset(false);
    connect(m_progress, &QProgressDialog::canceled, m_task, &BackgroundTask::cancel);
    auto *timer = new QTimer(m_progress);
    connect(timer, &QTimer::timeout, this, [this] {
        if (m_task && m_progress)
            m_progress->setValue(std::clamp(m_task->percent(), 0, 99));
    });
    timer->start(100);
    connect(m_task, &BackgroundTask::finished, this, [this, done = std::move(done)] {
        m_progress->deleteLater();
        m_progress = nullptr;
        m_task->deleteLater();
        m_task = nullptr;
        for (QAction *a : {m_openMesh, m_openVoxels, m_exportVdb, m_exportAs})
            a->setEnabled(true);
        done(); // may start the next task (loading a mesh goes on to voxelize it)
        if (m_task) {
            for (QAction *a : {m_openMesh, m_openVoxels, m_exportVdb, m_exportAs})
                a->setEnabled(false);
            return;
        }
        m_voxelizeDock->voxelizeButton()->setEnabled(m_document->mesh() != nullptr);
        updateStatus();
        Q_EMIT taskFinished();
    });
    m_task->start();
}

void MainWindow::openFile(const QString &path)
{
    const QString abs = QFileInfo(path).absoluteFilePath();
    if (auto format = FormatRegistry::forPath(path, VoxelFormat::Read)) {
        auto result = std::make_shared<std::unique_ptr<VoxelGrid>>();
        auto error = std::make_shared<QString>();
        auto fmt = std::shared_ptr<VoxelFormat>(std::move(format));
        runTask(tr("Reading %1").arg(QFileInfo(path).fileName()),
                [=](Interrupter &i) {
                    *result = fmt->read(abs, i);
                    if (!*result)
                        *error = fmt->errorString();
                },
                [=, this] {
                    if (!*result) {
                        showError(tr("Cannot open voxels"), *error);
                        return;
                    }
                    m_document->setGrid(std::move(**result), abs);
                    addRecent(abs);
                });
        return;
    }
    auto mesh = std::make_shared<std::optional<Result<TriangleMesh>>>();
    runTask(tr("Loading %1").arg(QFileInfo(path).fileName()),
            [=](Interrupter &i) { mesh->emplace(MeshImporter::load(abs, MeshImporter::Options{}, i)); },
            [=, this] {
                Result<TriangleMesh> &r = **mesh;
                if (!r) {
                    if (r.error().kind != Error::Kind::Cancelled)
                        showError(tr("Cannot open mesh"), r.error().message);
                    return;
                }
                const QStringList warnings = r->report().warnings;
                m_document->setMesh(std::make_shared<const TriangleMesh>(std::move(r).value()), abs);
                addRecent(abs);
                if (!warnings.isEmpty())
                    statusBar()->showMessage(warnings.join(QStringLiteral("; ")), 10000);
                voxelize(); // at once: the window is never idle between loading and voxelizing
            });
}

void MainWindow::openSample()
{
    m_document->setMesh(std::make_shared<const TriangleMesh>(meshgen::sample()), tr("Built-in sample"));
    if (!m_resolutionOverride) {
        VoxelizeOptions o = m_voxelizeDock->options();
        o.resolution = 128;
        m_voxelizeDock->setOptions(o);
    }
    voxelize();
}

void MainWindow::voxelizeDockResolution(int n)
{
    VoxelizeOptions o = m_voxelizeDock->options();
    o.resolution = std::clamp(n, VoxelizeOptions::MinResolution, VoxelizeOptions::MaxResolution);
    m_voxelizeDock->setOptions(o);
    m_resolutionOverride = true;
}

void MainWindow::voxelize()
{
    const std::shared_ptr<const TriangleMesh> mesh = m_document->sharedMesh();
    if (!mesh || m_task)
        return;
    const VoxelizeOptions options = m_voxelizeDock->options();
    struct Out
    {
        std::optional<Result<VoxelGrid>> grid;
        VoxelizeStats stats;
        QStringList notes;
        double seconds = 0.0;
    };
    auto out = std::make_shared<Out>();
    runTask(tr("Voxelizing at %1").arg(options.resolution),
            [=](Interrupter &i) {
                QElapsedTimer t;
                t.start();
                out->grid.emplace(Voxelizer::run(*mesh, options, i, &out->stats, &out->notes));
                out->seconds = double(t.nsecsElapsed()) * 1e-9;
            },
            [=, this] {
                Result<VoxelGrid> &g = *out->grid;
                if (!g) {
                    if (g.error().kind != Error::Kind::Cancelled)
                        showError(tr("Cannot voxelize"), g.error().message);
                    else
                        statusBar()->showMessage(tr("Voxelization cancelled; the previous voxels are kept"), 5000);
                    return;
                }
                if (m_document->sharedMesh() != mesh)
                    return; // a newer mesh arrived meanwhile
                g->metadata()[QStringLiteral("source")] = QFileInfo(m_document->sourcePath()).fileName();
                m_lastVoxelizeSeconds = out->seconds;
                m_lastBackend = out->stats.backend + (out->stats.raster.isEmpty() ? QString() : QStringLiteral(", ") + out->stats.raster);
                m_document->setGrid(std::move(g).value());
                if (!out->notes.isEmpty())
                    statusBar()->showMessage(out->notes.join(QStringLiteral("; ")), 10000);
            });
}

void MainWindow::exportTo(const QString &path)
{
    if (m_task)
        return; // the export actions are disabled while work runs
    if (!m_document->hasGrid()) {
        showError(tr("Nothing to export"), tr("Open and voxelize a mesh first."));
        return;
    }
    std::shared_ptr<VoxelFormat> format(FormatRegistry::forPath(path, VoxelFormat::Write).release());
    if (!format) {
        showError(tr("Cannot export"), tr("%1: unknown format; use one of the extensions %2")
                                           .arg(path, FormatRegistry::extensions(VoxelFormat::Write).join(QStringLiteral(", "))));
        return;
    }
    // The grid is copied so that edits during a long export cannot race with the writer.
    auto grid = std::make_shared<const VoxelGrid>(m_document->grid());
    auto ok = std::make_shared<bool>(false);
    runTask(tr("Writing %1").arg(QFileInfo(path).fileName()), [=](Interrupter &i) { *ok = format->write(*grid, path, i); },
            [=, this] {
                if (!*ok) {
                    showError(tr("Cannot export"), format->errorString());
                    return;
                }
                statusBar()->showMessage(tr("Exported %1").arg(QDir::toNativeSeparators(path)), 8000);
            });
}

void MainWindow::exportAs()
{
    QStringList filters;
    for (const auto &f : FormatRegistry::all())
        if (f->capabilities() & VoxelFormat::Write)
            filters << f->nameFilter();
    const QString suggested = QFileInfo(m_document->sourcePath()).completeBaseName();
    const QString path = askFile(tr("Export As"), filters.join(QStringLiteral(";;")), true, suggested);
    if (!path.isEmpty())
        exportTo(path);
}

void MainWindow::deleteSelectedVoxel()
{
    const auto &sel = m_document->selection();
    if (!sel || !m_document->grid().isOn(*sel))
        return;
    m_document->undoStack()->push(new SetVoxelsCommand(m_document, {{*sel, std::nullopt}}, tr("Delete Voxel")));
}

void MainWindow::showError(const QString &title, const QString &text)
{
    m_lastError = text;
    auto *box = new QMessageBox(QMessageBox::Warning, title, text, QMessageBox::Ok, this);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->setObjectName(QStringLiteral("ErrorBox"));
    box->open(); // window-modal, does not block the caller
}

void MainWindow::addRecent(const QString &path)
{
    QSettings s;
    QStringList recent = s.value(settingsKey("recentFiles")).toStringList();
    recent.removeAll(path);
    recent.prepend(path);
    while (recent.size() > MaxRecent)
        recent.removeLast();
    s.setValue(settingsKey("recentFiles"), recent);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu()
{
    m_recentMenu->clear();
    const QStringList recent = QSettings().value(settingsKey("recentFiles")).toStringList();
    for (const QString &p : recent)
        m_recentMenu->addAction(QFileInfo(p).fileName(), this, [this, p] { openFile(p); })->setToolTip(p);
    m_recentMenu->setEnabled(!recent.isEmpty());
}

QString MainWindow::statusSummary() const { return m_statusLabel->text(); }

void MainWindow::updateStatus()
{
    QStringList parts;
    if (const TriangleMesh *m = m_document->mesh())
        parts << tr("%1 triangles").arg(QLocale().toString(qulonglong(m->triangleCount())));
    if (m_document->hasGrid()) {
        const glm::ivec3 d = m_document->grid().spec().dims;
        parts << tr("%1 voxels").arg(QLocale().toString(qulonglong(m_document->grid().voxelCount())));
        parts << tr("grid %1 x %2 x %3").arg(d.x).arg(d.y).arg(d.z);
    }
    if (m_lastVoxelizeSeconds >= 0.0)
        parts << tr("voxelized in %1 s (%2)").arg(m_lastVoxelizeSeconds, 0, 'f', 2).arg(m_lastBackend);
    parts << (m_gpu ? tr("GPU: %1").arg(m_gpu->renderer) : tr("GPU: none (%1)").arg(m_gpuProblem));
    m_statusLabel->setText(parts.join(QStringLiteral("   |   ")));
}

void MainWindow::updateTitle()
{
    const QString src = m_document->sourcePath();
    setWindowTitle(src.isEmpty() ? tr("Voxsmith") : tr("%1 - Voxsmith").arg(QFileInfo(src).fileName()));
}

void MainWindow::about()
{
    QMessageBox::about(this, tr("About Voxsmith"),
                       tr("<h3>Voxsmith %1</h3><p>Mesh to voxels on the GPU, exactly.</p>"
                          "<p>Qt %2<br>Display: %3<br>Voxelizer GPU: %4</p>")
                           .arg(QStringLiteral(VOXSMITH_VERSION), QString::fromLatin1(qVersion()), m_volume->renderer(),
                                m_gpu ? m_gpu->renderer + QStringLiteral(" (OpenGL ") + m_gpu->version + QStringLiteral(")") : m_gpuProblem));
}

void MainWindow::readSettings()
{
    QSettings s;
    restoreGeometry(s.value(settingsKey("geometry")).toByteArray());
    restoreState(s.value(settingsKey("windowState")).toByteArray());
    m_lastFolder = s.value(settingsKey("lastFolder"), QDir::homePath()).toString();
    VoxelizeOptions o = m_voxelizeDock->options();
    o.resolution = s.value(settingsKey("resolution"), o.resolution).toInt();
    o.backend = parseBackend(s.value(settingsKey("backend")).toString()).value_or(o.backend);
    o.raster = parseRasterMode(s.value(settingsKey("raster")).toString()).value_or(o.raster);
    o.voxels = parseVoxelMode(s.value(settingsKey("voxels")).toString()).value_or(o.voxels);
    o.colour = s.value(settingsKey("colour"), o.colour).toBool();
    o.normals = s.value(settingsKey("normals"), o.normals).toBool();
    m_voxelizeDock->setOptions(o);
    rebuildRecentMenu();
}

void MainWindow::writeSettings()
{
    QSettings s;
    s.setValue(settingsKey("geometry"), saveGeometry());
    s.setValue(settingsKey("windowState"), saveState());
    s.setValue(settingsKey("lastFolder"), m_lastFolder);
    const VoxelizeOptions o = m_voxelizeDock->options();
    s.setValue(settingsKey("resolution"), o.resolution);
    s.setValue(settingsKey("backend"), toString(o.backend));
    s.setValue(settingsKey("raster"), toString(o.raster));
    s.setValue(settingsKey("voxels"), toString(o.voxels));
    s.setValue(settingsKey("colour"), o.colour);
    s.setValue(settingsKey("normals"), o.normals);
}

void MainWindow::closeEvent(QCloseEvent *e)
{
    if (m_task)
        m_task->cancel();
    writeSettings();
    e->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent *e)
{
    if (e->mimeData()->hasUrls() && !e->mimeData()->urls().isEmpty() && e->mimeData()->urls().first().isLocalFile())
        e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent *e)
{
    const QList<QUrl> urls = e->mimeData()->urls();
    if (!urls.isEmpty() && urls.first().isLocalFile()) {
        e->acceptProposedAction();
        openFile(urls.first().toLocalFile());
    }
}

} // namespace voxsmith
