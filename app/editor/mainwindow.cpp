#include "mainwindow.h"

#include "document/autosave.h"
#include "backgroundtask.h"
#include "document/editorstate.h"
#include "docks/inspectordock.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "formats/openvdbreader.h"
#include "docks/palettedock.h"
#include "views/sliceview.h"
#include "tools/edittool.h"
#include "tools/tooloptionsbar.h"
#include "views/volumeview.h"
#include "formats/voxelformat.h"
#include "docks/voxelizedock.h"
#include "formats/vdbformat.h"
#include "voxelize/voxelizer.h"

#include <QAction>
#include <QActionGroup>
#include <QCheckBox>
#include <QComboBox>
#include <QDockWidget>
#include <QSpinBox>
#include <QToolBar>
#include <QUndoView>
#include <QApplication>
#include <QCloseEvent>
#include <QDragEnterEvent>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDropEvent>
#include <QFormLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLineEdit>
#include <QHBoxLayout>
#include <QTableWidget>
#include <QTextBrowser>
#include <QVBoxLayout>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QProgressDialog>
#include <QPushButton>
#include <QScreen>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTimer>
#include <QUndoStack>

#include <memory>

namespace voxsmith {

namespace {
constexpr int MaxRecent = 8;
constexpr int DefaultAutosaveMinutes = 2;
QString settingsKey(const char *k) { return QString::fromLatin1(k); }

} // namespace

MainWindow::MainWindow(QWidget *parent)
    : QMainWindow(parent), m_document(new Document(this)), m_state(new EditorState(this)), m_toolBox(new ToolBox(m_document, m_state, this))
{
    installOpenVdbReader(); // File > Open reads .vdb files
    setObjectName(QStringLiteral("MainWindow"));
    setAcceptDrops(true);
    m_volume = new VolumeView(m_document, m_toolBox, this);
    for (int axis = 0; axis < 3; ++axis)
        m_slices[axis] = new SlicePanel(m_document, m_toolBox, axis, this);
    // Four views, 3D and Z on top, X and Y below; each splitter can be dragged.
    auto *split = new QSplitter(Qt::Vertical, this);
    split->setObjectName(QStringLiteral("ViewSplitter"));
    for (int r = 0; r < 2; ++r) {
        m_rows[r] = new QSplitter(Qt::Horizontal, split);
        split->addWidget(m_rows[r]);
    }
    m_rows[0]->addWidget(m_volume);
    m_rows[0]->addWidget(m_slices[2]);
    m_rows[1]->addWidget(m_slices[0]);
    m_rows[1]->addWidget(m_slices[1]);
    setCentralWidget(split);
    createDocks();
    createActions();
    createToolBars();
    m_statusLabel = new QLabel(this);
    m_rendererLabel = new QLabel(this);
    statusBar()->addWidget(m_statusLabel, 1);
    statusBar()->addPermanentWidget(m_rendererLabel);

    connect(m_volume, &VolumeView::rendererChanged, this, [this](const QString &r) {
        m_rendererLabel->setText(tr("Display: %1").arg(r));
    });
    connect(m_volume, &VolumeView::glProblem, this, [this](const QString &m) { showError(tr("3D view unavailable"), m); });
    connect(m_volume, &VolumeView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    for (SlicePanel *panel : m_slices)
        connect(panel->view(), &SliceView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    // The status line counts voxels and the title names the source: neither follows the
    // mouse (hover, cursor, selection), which changes at every event of a stroke.
    connect(m_document, &Document::changed, this, [this](Document::Change c) {
        if (c == Document::Change::Mesh || c == Document::Change::Grid || c == Document::Change::Voxels)
            updateStatus();
        if (c == Document::Change::Mesh || c == Document::Change::Grid)
            updateTitle();
    });
    connect(m_voxelizeDock, &VoxelizeDock::voxelizeRequested, this, [this] { voxelize(); });
    connect(m_document->undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);
    connect(m_document, &Document::filePathChanged, this, &MainWindow::updateTitle);

    // Autosave: while there are unsaved changes, a recovery copy every few minutes; none
    // once the document is saved, discarded or closed.
    m_autosaver = new Autosaver(this);
    connect(m_autosaver, &Autosaver::due, this, &MainWindow::autosave);
    connect(m_autosaver, &Autosaver::saved, this, [this](const QString &error) {
        if (!error.isEmpty()) {
            m_autosaveNeeded = true; // try again at the next interval
            statusBar()->showMessage(tr("Could not save a recovery copy: %1").arg(error), 10000);
        }
    });
    connect(m_document->undoStack(), &QUndoStack::indexChanged, this, [this] { m_autosaveNeeded = true; });
    connect(m_document->undoStack(), &QUndoStack::cleanChanged, this, [this](bool clean) {
        if (clean)
            m_autosaver->discard();
    });
    probeGpu();
    // The views start with the keys, not the first spin box of a dock.
    m_slices[2]->view()->setFocus(Qt::OtherFocusReason);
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
    m_palette = new PaletteDock(m_document, m_state, this);
    addDockWidget(Qt::RightDockWidgetArea, m_palette);
    auto *history = new QDockWidget(tr("Undo History"), this);
    history->setObjectName(QStringLiteral("UndoHistoryDock"));
    auto *undoView = new QUndoView(m_document->undoStack(), history);
    undoView->setEmptyLabel(tr("<start>")); // as voxelized or opened
    history->setWidget(undoView);
    addDockWidget(Qt::LeftDockWidgetArea, history);
}

void MainWindow::createActions()
{
    createFileMenu();
    createEditMenu();
    createToolsMenu();
    createViewMenu();
    createHelpMenu();
}

void MainWindow::createFileMenu()
{
    QMenu *file = menuBar()->addMenu(tr("&File"));
    m_new = file->addAction(tr("&New..."), this, [this] {
        if (m_task || !maybeSave(tr("starting a new document"), [this] { m_new->trigger(); }))
            return;
        bool ok = false;
        const int n = QInputDialog::getInt(this, tr("New"), tr("Grid size (voxels along each side):"), 64, VoxelizeOptions::MinResolution,
                                           VoxelizeOptions::MaxResolution, 1, &ok);
        if (ok)
            makeEmptyDocument(n); // asked above already
    });
    m_new->setShortcut(QKeySequence::New);
    m_openMesh = file->addAction(tr("&Open Mesh..."), this, [this] {
        QStringList patterns = MeshImporter::nameFilters();
        const QString filter = tr("Meshes (%1)").arg(patterns.join(QLatin1Char(' '))) + QStringLiteral(";;") + tr("All files (*)");
        const QString path = askFile(tr("Open Mesh"), filter, false);
        if (!path.isEmpty())
            openFile(path);
    });
    m_openMesh->setShortcut(QKeySequence::Open);
    m_openVoxels = file->addAction(tr("Open &Voxels..."), this, [this] {
        QStringList filters, patterns;
        for (const auto &f : FormatRegistry::all())
            if (f->capabilities() & VoxelFormat::Read) {
                filters << f->nameFilter();
                for (const QString &e : f->extensions())
                    patterns << QStringLiteral("*.") + e;
            }
        filters.prepend(tr("Voxel files (%1)").arg(patterns.join(QLatin1Char(' '))));
        const QString path = askFile(tr("Open Voxels"), filters.join(QStringLiteral(";;")), false);
        if (!path.isEmpty())
            openFile(path);
    });
    m_recentMenu = file->addMenu(tr("Recent &Files"));
    file->addSeparator();
    m_save = file->addAction(tr("&Save"), this, [this] { save(); });
    m_save->setShortcut(QKeySequence::Save);
    m_saveAs = file->addAction(tr("Save &As..."), this, [this] { saveAs(); });
    m_saveAs->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
    file->addSeparator();
    m_exportVdb = file->addAction(tr("&Export VDB..."), this, [this] {
        const QString suggested = QFileInfo(m_document->sourcePath()).completeBaseName() + QStringLiteral(".vdb");
        const QString path = askFile(tr("Export VDB"), FormatRegistry::forName(QStringLiteral("vdb"))->nameFilter(), true, suggested);
        if (!path.isEmpty())
            exportTo(path.endsWith(QLatin1String(".vdb"), Qt::CaseInsensitive) ? path : path + QStringLiteral(".vdb"));
    });
    m_exportVdb->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    m_exportAs = file->addAction(tr("Export As &Other Format..."), this, &MainWindow::exportAs);
    m_exportAs->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E));
    file->addSeparator();
    file->addAction(tr("Open &Sample"), this, &MainWindow::openSample);
    file->addSeparator();
    QAction *quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);
}

void MainWindow::createEditMenu()
{
    QMenu *edit = menuBar()->addMenu(tr("&Edit"));
    QAction *undo = m_document->undoStack()->createUndoAction(this, tr("&Undo"));
    undo->setObjectName(QStringLiteral("UndoAction"));
    undo->setIcon(QIcon::fromTheme(QStringLiteral("edit-undo"), QIcon(QStringLiteral(":/icons/undo.svg"))));
    undo->setShortcut(QKeySequence::Undo);
    QAction *redo = m_document->undoStack()->createRedoAction(this, tr("&Redo"));
    redo->setObjectName(QStringLiteral("RedoAction"));
    redo->setIcon(QIcon::fromTheme(QStringLiteral("edit-redo"), QIcon(QStringLiteral(":/icons/redo.svg"))));
    redo->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    QAction *del = edit->addAction(tr("&Delete Voxel"), this, &MainWindow::deleteSelectedVoxel);
    del->setShortcut(QKeySequence::Delete);
    QAction *clear = edit->addAction(tr("Clear &Selection"), this, [this] {
        m_document->select(std::nullopt);
        m_toolBox->cancel(); // and a box half picked in 3D
    });
    clear->setShortcut(Qt::Key_Escape);
    clear->setObjectName(QStringLiteral("ClearSelectionAction"));
    edit->addSeparator();
    edit->addAction(tr("&Preferences..."), this, &MainWindow::editPreferences)->setMenuRole(QAction::PreferencesRole);
}

void MainWindow::createToolsMenu()
{
    // Tools: one exclusive group, in the Tools menu and the toolbar, a key each, from the registry.
    QMenu *tools = menuBar()->addMenu(tr("&Tools"));
    m_toolActions = new QActionGroup(this);
    for (const ToolInfo &t : toolRegistry()) {
        QAction *a = tools->addAction(t.icon(), t.menuText());
        a->setCheckable(true);
        a->setShortcut(t.shortcut);
        a->setData(t.id);
        a->setObjectName(QStringLiteral("Tool-%1").arg(t.id));
        a->setToolTip(t.toolTip());
        a->setStatusTip(t.statusTip());
        a->setChecked(t.id == m_state->tool());
        m_toolActions->addAction(a);
        connect(a, &QAction::triggered, this, [this, id = t.id] { m_state->setTool(id); });
    }
    connect(m_toolBox, &ToolBox::currentChanged, this, [this](EditTool *t) {
        if (QAction *a = toolAction(t->objectName()))
            a->setChecked(true);
    });
    tools->addSeparator();
    QAction *bigger = tools->addAction(tr("&Larger Brush"), this, [this] { m_state->setBrushSize(m_state->brushSize() + 1); });
    bigger->setShortcut(Qt::Key_BracketRight);
    QAction *smaller = tools->addAction(tr("S&maller Brush"), this, [this] { m_state->setBrushSize(m_state->brushSize() - 1); });
    smaller->setShortcut(Qt::Key_BracketLeft);
}

void MainWindow::createViewMenu()
{
    QMenu *view = menuBar()->addMenu(tr("&View"));
    QAction *frame = view->addAction(tr("&Frame All"), m_volume, &VolumeView::frameAll);
    frame->setShortcut(Qt::Key_F);
    // What the 3D view shows, kept in the settings under the key.
    auto toggle = [&](const QString &name, const char *key, bool on, auto slot) {
        QAction *a = view->addAction(name);
        a->setObjectName(QStringLiteral("Show_%1").arg(QLatin1String(key)));
        a->setCheckable(true);
        a->setChecked(on);
        a->setData(on);
        connect(a, &QAction::toggled, m_volume, slot);
        m_viewToggles.emplace_back(QString::fromLatin1(key), a);
        return a;
    };
    toggle(tr("Mesh &Wireframe"), "meshWireframe", false, &VolumeView::setShowMesh);
    toggle(tr("Grid &Bounds"), "gridBounds", true, &VolumeView::setShowBounds);
    toggle(tr("&Axes"), "axes", true, &VolumeView::setShowAxes);
    toggle(tr("Slice &Planes in 3D"), "slicePlanes", true, &VolumeView::setShowSlicePlanes);
    toggle(tr("Voxel &Edges"), "voxelEdges", true, &VolumeView::setShowEdges);
    toggle(tr("&Ground Grid"), "groundGrid", true, &VolumeView::setShowGround);
    view->addSeparator();
    // Views along the axes, on the numeric keypad as in Blender (Ctrl for the opposite side).
    QMenu *camera = view->addMenu(tr("&Camera"));
    const std::tuple<VolumeView::Preset, QString, QKeySequence> presets[] = {
        {VolumeView::Preset::Front, tr("&Front"), QKeySequence(Qt::KeypadModifier | Qt::Key_1)},
        {VolumeView::Preset::Back, tr("&Back"), QKeySequence(Qt::ControlModifier | Qt::KeypadModifier | Qt::Key_1)},
        {VolumeView::Preset::Right, tr("&Right"), QKeySequence(Qt::KeypadModifier | Qt::Key_3)},
        {VolumeView::Preset::Left, tr("&Left"), QKeySequence(Qt::ControlModifier | Qt::KeypadModifier | Qt::Key_3)},
        {VolumeView::Preset::Top, tr("&Top"), QKeySequence(Qt::KeypadModifier | Qt::Key_7)},
        {VolumeView::Preset::Bottom, tr("B&ottom"), QKeySequence(Qt::ControlModifier | Qt::KeypadModifier | Qt::Key_7)},
    };
    for (const auto &[preset, name, key] : presets) {
        QAction *a = camera->addAction(name, this, [this, preset = preset] { m_volume->setPreset(preset); });
        a->setShortcut(key);
        a->setObjectName(QStringLiteral("CameraPreset%1").arg(int(preset)));
    }
    camera->addSeparator();
    m_ortho = camera->addAction(tr("&Orthographic"));
    m_ortho->setObjectName(QStringLiteral("OrthographicAction"));
    m_ortho->setCheckable(true);
    m_ortho->setShortcut(QKeySequence(Qt::KeypadModifier | Qt::Key_5));
    connect(m_ortho, &QAction::toggled, m_volume, &VolumeView::setOrthographic);
    // Which way is up: the file's convention at first, then the user's, kept with the document.
    QMenu *up = view->addMenu(tr("&Up Axis"));
    m_upAxes = new QActionGroup(this);
    for (const auto &[axis, name] : {std::pair{1, tr("&Y Up")}, std::pair{2, tr("&Z Up")}}) {
        QAction *a = up->addAction(name);
        a->setCheckable(true);
        a->setData(axis);
        a->setObjectName(QStringLiteral("UpAxis%1").arg(QLatin1Char("XYZ"[axis])));
        m_upAxes->addAction(a);
        connect(a, &QAction::triggered, this, [this, axis = axis] {
            m_document->setUpAxis(axis);
            m_volume->frameAll();
        });
    }
    auto syncUp = [this] {
        for (QAction *a : m_upAxes->actions())
            a->setChecked(a->data().toInt() == m_document->upAxis());
    };
    connect(m_document, &Document::upAxisChanged, this, syncUp);
    syncUp();
    QMenu *layout = view->addMenu(tr("&Layout"));
    m_layouts = new QActionGroup(this);
    const std::pair<int, QString> layouts[] = {{-1, tr("&Four Views")}, {3, tr("&3D View Only")}, {0, tr("&X Slice Only")},
                                               {1, tr("&Y Slice Only")}, {2, tr("&Z Slice Only")}};
    int n = 0;
    for (const auto &[which, name] : layouts) {
        QAction *a = layout->addAction(name);
        a->setCheckable(true);
        a->setChecked(which == -1);
        a->setData(which);
        a->setShortcut(QKeySequence(Qt::CTRL | Qt::Key(Qt::Key_1 + n++)));
        m_layouts->addAction(a);
        connect(a, &QAction::triggered, this, [this, which = which] { setLayout(which); });
    }
    view->addSeparator();
    view->addAction(m_voxelizeDock->toggleViewAction());
    view->addAction(m_inspector->toggleViewAction());
    view->addAction(m_palette->toggleViewAction());
    for (QDockWidget *d : findChildren<QDockWidget *>(QStringLiteral("UndoHistoryDock")))
        view->addAction(d->toggleViewAction());
}

void MainWindow::createHelpMenu()
{
    QMenu *help = menuBar()->addMenu(tr("&Help"));
    QAction *guide = help->addAction(tr("&User Guide"), this, &MainWindow::showUserGuide);
    guide->setShortcut(QKeySequence::HelpContents);
    guide->setObjectName(QStringLiteral("UserGuideAction"));
    help->addAction(tr("&Keyboard Shortcuts"), this, &MainWindow::showShortcuts)->setObjectName(QStringLiteral("ShortcutsAction"));
    help->addSeparator();
    help->addAction(tr("&About Voxsmith"), this, &MainWindow::about);
}

void MainWindow::createToolBars()
{
    QToolBar *main = addToolBar(tr("Tools"));
    main->setObjectName(QStringLiteral("ToolsBar"));
    // Icons only: the buttons keep their places when Undo's text names the last edit.
    main->setToolButtonStyle(Qt::ToolButtonIconOnly);
    for (QAction *a : findChildren<QAction *>(QStringLiteral("UndoAction")))
        main->addAction(a);
    for (QAction *a : findChildren<QAction *>(QStringLiteral("RedoAction")))
        main->addAction(a);
    main->addSeparator();
    main->addActions(m_toolActions->actions());

    // The current tool's options, in the user's words; the others are hidden.
    m_optionsBar = new ToolOptionsBar(m_state, this);
    addToolBar(m_optionsBar);
    QHash<EditTool *, QList<QAction *>> options;
    for (EditTool *t : m_toolBox->tools())
        options.insert(t, t->options(*m_optionsBar));
    auto show = [this, options](EditTool *t) { m_optionsBar->showOnly(options.value(t)); };
    connect(m_toolBox, &ToolBox::currentChanged, this, show);
    show(m_toolBox->current());
}

QAction *MainWindow::toolAction(const QString &id) const
{
    for (QAction *a : m_toolActions->actions())
        if (a->data().toString() == id)
            return a;
    return nullptr;
}

void MainWindow::setLayout(int single)
{
    m_single = single >= 0 && single <= 3 ? single : -1;
    QWidget *views[4] = {m_slices[0], m_slices[1], m_slices[2], m_volume};
    for (int i = 0; i < 4; ++i)
        views[i]->setVisible(m_single < 0 || m_single == i);
    m_rows[0]->setVisible(m_single < 0 || m_single == 2 || m_single == 3);
    m_rows[1]->setVisible(m_single < 0 || m_single == 0 || m_single == 1);
    for (QAction *a : m_layouts->actions())
        if (a->data().toInt() == m_single)
            a->setChecked(true);
}

bool MainWindow::maybeSave(const QString &doing, std::function<void()> retry)
{
    if (!m_document->hasEdits())
        return true;
    const int n = m_document->editCount();
    const QString question = tr("Save the changes to %1 before %2?").arg(m_document->displayName(), doing);
    const QString detail = n > 0 ? tr("%n edit(s) are in no file yet.", nullptr, n) : tr("The changes are in no file yet.");
    Answer answer = Answer::Cancel;
    if (m_confirmHook) {
        answer = m_confirmHook(question + QLatin1Char(' ') + detail);
    } else {
        QMessageBox box(QMessageBox::Question, tr("Unsaved Changes"), question, QMessageBox::Save | QMessageBox::Discard | QMessageBox::Cancel, this);
        box.setObjectName(QStringLiteral("ConfirmBox"));
        box.setInformativeText(detail);
        box.setDefaultButton(QMessageBox::Save);
        const int r = box.exec();
        answer = r == QMessageBox::Save ? Answer::Save : r == QMessageBox::Discard ? Answer::Discard : Answer::Cancel;
    }
    if (answer == Answer::Discard)
        return true;
    if (answer == Answer::Save)
        save(std::move(retry));
    return false;
}

void MainWindow::save(std::function<void()> then)
{
    if (m_document->filePath().isEmpty())
        saveAs(std::move(then));
    else
        saveTo(m_document->filePath(), std::move(then));
}

void MainWindow::saveAs(std::function<void()> then)
{
    if (!m_document->hasGrid()) {
        showError(tr("Nothing to save"), tr("Open a mesh or voxels, or start a new document, first."));
        return;
    }
    // First time: next to the source mesh (or the .vdb another program wrote), same name.
    QString suggested = m_document->filePath();
    if (suggested.isEmpty()) {
        const QFileInfo src(m_document->meshPath().isEmpty() ? m_document->sourcePath() : m_document->meshPath());
        suggested = src.isAbsolute() ? src.absolutePath() + QLatin1Char('/') + src.completeBaseName() + QStringLiteral(".vdb")
                                     : (src.fileName().isEmpty() ? tr("Untitled") : src.completeBaseName()) + QStringLiteral(".vdb");
    }
    QString path = askFile(tr("Save As"), tr("Voxsmith documents (*.vdb)"), true, suggested);
    if (path.isEmpty())
        return;
    if (!path.endsWith(QLatin1String(".vdb"), Qt::CaseInsensitive))
        path += QStringLiteral(".vdb");
    saveTo(path, std::move(then));
}

void MainWindow::saveTo(const QString &path, std::function<void()> then)
{
    if (m_task) {
        showError(tr("Cannot save now"), tr("Wait until the work in progress is done, then save again."));
        return;
    }
    if (!m_document->hasGrid()) {
        showError(tr("Nothing to save"), tr("Open a mesh or voxels, or start a new document, first."));
        return;
    }
    const QString abs = QFileInfo(path).absoluteFilePath();
    m_document->endStroke();
    std::shared_ptr<const VoxelGrid> grid = m_document->snapshot(*m_state);
    const int index = m_document->undoStack()->index(); // the state written
    auto error = std::make_shared<QString>();
    runTask(tr("Saving %1").arg(QFileInfo(abs).fileName()),
            [grid, abs, error](Interrupter &i) {
                VdbFormat format;
                format.setExactAttributes(true);
                if (Result<WriteReport> r = format.write(*grid, abs, {}, i); !r)
                    *error = r.error().message;
            },
            [=, this] {
                if (!error->isEmpty()) {
                    // The old file is untouched (the writer replaces it only when complete)
                    // and the document stays unsaved.
                    showError(tr("Cannot save"), tr("%1\n\nThe document was not saved; the file on disk is as it was.").arg(*error));
                    return;
                }
                m_document->setFilePath(abs);
                if (m_document->undoStack()->index() == index)
                    m_document->markSaved();
                addRecent(abs);
                statusBar()->showMessage(tr("Saved %1").arg(QDir::toNativeSeparators(abs)), 8000);
                if (then)
                    then();
            });
}

void MainWindow::newDocument(int size)
{
    if (m_task || !maybeSave(tr("starting a new document"), [this, size] { newDocument(size); }))
        return;
    makeEmptyDocument(size);
}

void MainWindow::makeEmptyDocument(int size)
{
    GridSpec spec;
    spec.dims = glm::ivec3(std::clamp(size, VoxelizeOptions::MinResolution, VoxelizeOptions::MaxResolution));
    spec.voxelSize = 1.0;
    spec.origin = glm::dvec3(0.0);
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    m_document->setMesh(nullptr, QString());
    m_voxelizeDock->setNote(QString());
    m_lastVoxelizeSeconds = -1.0;
    m_document->setGrid(std::move(grid));
}

void MainWindow::openVdb(const QString &abs, bool recovered)
{
    Result<VdbFileInfo> info = inspectVdb(abs);
    if (!info) {
        showError(tr("Cannot open voxels"), info.error().message);
        return;
    }
    const std::vector<VdbGridInfo> shapes = info->shapeGrids();
    if (shapes.empty()) {
        showError(tr("Cannot open voxels"), tr("Cannot open %1: %2").arg(QFileInfo(abs).fileName(), info->whyNoShape()));
        return;
    }
    QString shape = info->defaultShapeGrid();
    if (shapes.size() > 1 && !info->isDocument()) {
        QStringList choices;
        for (const VdbGridInfo &g : shapes) {
            QString kind = g.gridClass.isEmpty() ? g.valueType : QStringLiteral("%1 %2").arg(g.valueType, g.gridClass);
            choices << (g.activeVoxels ? tr("%1 (%2, %3 voxels)").arg(g.name, kind, QLocale().toString(qulonglong(g.activeVoxels)))
                                       : tr("%1 (%2)").arg(g.name, kind));
        }
        int current = 0;
        for (int i = 0; i < int(shapes.size()); ++i)
            if (shapes[std::size_t(i)].name == shape)
                current = i;
        int chosen = -1;
        if (m_gridChoiceHook) {
            chosen = m_gridChoiceHook(choices);
        } else {
            bool ok = false;
            const QString item = QInputDialog::getItem(this, tr("Open Voxels"), tr("%1 has several grids. Which one holds the voxels?").arg(QFileInfo(abs).fileName()),
                                                       choices, current, false, &ok);
            chosen = ok ? int(choices.indexOf(item)) : -1;
        }
        if (chosen < 0 || chosen >= int(shapes.size()))
            return;
        shape = shapes[std::size_t(chosen)].name;
    }
    struct Out
    {
        std::unique_ptr<VoxelGrid> grid;
        Error error;
        std::shared_ptr<const TriangleMesh> mesh;
        std::shared_ptr<VolumeView::Prepared> view;
    };
    auto out = std::make_shared<Out>();
    const bool document = info->isDocument();
    const std::size_t budget = m_volume->movingBudget();
    runTask(tr("Reading %1").arg(recovered ? tr("the recovered document") : QFileInfo(abs).fileName()),
            [=](Interrupter &i) {
                Result<VoxelGrid> read = readVdb(abs, shape, i);
                if (read)
                    out->grid = std::make_unique<VoxelGrid>(std::move(read).value());
                else
                    out->error = read.error();
                if (out->grid)
                    out->view = VolumeView::prepare(*out->grid, budget);
                // A document's source mesh comes back too, for Voxelize Again and the wireframe.
                const QString meshPath = out->grid && document ? out->grid->metadata().value(QStringLiteral("source_path")) : QString();
                if (!meshPath.isEmpty() && QFileInfo(meshPath).isFile()) {
                    Result<TriangleMesh> mesh = MeshImporter::load(meshPath, MeshImporter::Options{}, i);
                    if (mesh)
                        out->mesh = std::make_shared<const TriangleMesh>(std::move(mesh).value());
                }
            },
            [=, this] {
                if (!out->grid) {
                    if (out->error.kind != Error::Kind::Cancelled) // a cancelled open says nothing, as everywhere
                        showError(tr("Cannot open voxels"), out->error.message);
                    return;
                }
                VoxelGrid &grid = *out->grid;
                const QString filePath = recovered ? grid.metadata().value(QStringLiteral("voxsmith_file")) : abs;
                const QString source = recovered ? grid.metadata().value(QStringLiteral("voxsmith_source")) : QString();
                // Ours say which way is up; Houdini's, like most tools', are Y up.
                m_document->setUpAxis(modelUpAxis(grid));
                if (document) {
                    m_document->restoreState(grid, *m_state, m_voxelizeDock->options());
                    m_voxelizeDock->setOptions(m_document->voxelizeOptions()); // for Voxelize Again
                } else {
                    m_document->setOrigin(QString());
                }
                const QString meshPath = m_document->meshPath();
                m_lastVoxelizeSeconds = -1.0; // the status line has no voxelize time for a file
                m_voxelizeDock->setNote(QString());
                m_volume->adopt(out->view);
                m_document->setGrid(std::move(grid), !source.isEmpty() ? source : !meshPath.isEmpty() ? meshPath : abs);
                if (out->mesh)
                    m_document->attachMesh(out->mesh);
                // Only Voxsmith's own documents are saved over; another program's .vdb is
                // saved under a name the user chooses.
                m_document->setFilePath(document ? filePath : QString());
                if (recovered) {
                    m_document->markUnsaved();
                    Autosaver::remove(abs); // from now on this instance keeps the recovery copy
                    m_autosaveNeeded = true;
                } else {
                    addRecent(abs);
                }
            });
}

void MainWindow::autosave()
{
    if (!m_document->hasEdits() || !m_autosaveNeeded || !m_document->hasGrid() || m_autosaver->isSaving() || m_document->inStroke())
        return;
    std::shared_ptr<VoxelGrid> grid = m_document->snapshot(*m_state);
    grid->metadata()[QStringLiteral("voxsmith_file")] = m_document->filePath();
    grid->metadata()[QStringLiteral("voxsmith_source")] = m_document->sourcePath();
    grid->metadata()[QStringLiteral("voxsmith_autosaved")] = QDateTime::currentDateTime().toString(Qt::ISODate);
    if (m_autosaver->save(grid))
        m_autosaveNeeded = false;
}

bool MainWindow::offerRecovery()
{
    const std::vector<Autosaver::Orphan> orphans = m_autosaver->orphans();
    if (orphans.empty())
        return false;
    const Autosaver::Orphan &o = orphans.front();
    const QString name = o.name.isEmpty() ? tr("a document") : o.name;
    const QString question = tr("Voxsmith did not quit normally while you were editing %1. Restore the unsaved changes, as they were at %2?")
                                 .arg(name, QLocale().toString(o.time, QLocale::ShortFormat));
    Recovery answer = Recovery::Later;
    if (m_recoveryHook) {
        answer = m_recoveryHook(question);
    } else {
        QMessageBox box(QMessageBox::Question, tr("Restore Unsaved Changes"), question, QMessageBox::NoButton, this);
        box.setObjectName(QStringLiteral("RecoveryBox"));
        box.setInformativeText(tr("Discard deletes the recovery copy; Not Now keeps it for the next start."));
        QPushButton *restore = box.addButton(tr("Restore"), QMessageBox::AcceptRole);
        QPushButton *discard = box.addButton(tr("Discard"), QMessageBox::DestructiveRole);
        box.addButton(tr("Not Now"), QMessageBox::RejectRole);
        box.setDefaultButton(restore);
        box.exec();
        answer = box.clickedButton() == restore ? Recovery::Restore : box.clickedButton() == discard ? Recovery::Discard : Recovery::Later;
    }
    if (answer == Recovery::Discard)
        Autosaver::remove(o.path);
    if (answer != Recovery::Restore)
        return false;
    openVdb(o.path, true);
    return true;
}

void MainWindow::editPreferences()
{
    QDialog dialog(this);
    dialog.setObjectName(QStringLiteral("PreferencesDialog"));
    dialog.setWindowTitle(tr("Preferences"));
    auto *form = new QFormLayout(&dialog);
    auto *minutes = new QSpinBox(&dialog);
    minutes->setObjectName(QStringLiteral("AutosaveMinutes"));
    minutes->setRange(0, 60);
    minutes->setSuffix(tr(" min"));
    minutes->setSpecialValueText(tr("never"));
    minutes->setValue(QSettings().value(settingsKey("autosaveMinutes"), DefaultAutosaveMinutes).toInt());
    minutes->setToolTip(tr("How often a recovery copy of unsaved changes is written, for the next start after a crash"));
    form->addRow(tr("Save a recovery copy every"), minutes);
    auto *buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted)
        return;
    QSettings().setValue(settingsKey("autosaveMinutes"), minutes->value());
    m_autosaver->setInterval(minutes->value() * 60);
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

QString MainWindow::askFile(const QString &caption, const QString &filter, bool save, const QString &suggested, QString *selectedFilter)
{
    const QString folder = suggested.isEmpty() ? m_lastFolder : QDir(m_lastFolder).filePath(suggested);
    const QString path = m_fileDialogHook ? m_fileDialogHook(caption, folder, filter, save)
        : save ? QFileDialog::getSaveFileName(this, caption, folder, filter, selectedFilter)
               : QFileDialog::getOpenFileName(this, caption, folder, filter, selectedFilter);
    if (!path.isEmpty())
        m_lastFolder = QFileInfo(path).absolutePath();
    return path;
}

void MainWindow::setFileActionsEnabled(bool on)
{
    for (QAction *a : {m_new, m_openMesh, m_openVoxels, m_save, m_saveAs, m_exportVdb, m_exportAs})
        a->setEnabled(on);
}

void MainWindow::runTask(const QString &label, std::function<void(Interrupter &)> work, std::function<void()> done)
{
    if (m_task)
        return; // one piece of work at a time; the menus say so by being disabled
    m_task = new BackgroundTask(label, std::move(work), this);
    setFileActionsEnabled(false);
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
        const bool outOfMemory = m_task->ranOutOfMemory();
        const QString label = m_task->label();
        m_task->deleteLater();
        m_task = nullptr;
        setFileActionsEnabled(true);
        if (outOfMemory)
            showError(tr("Out of memory"), tr("%1 ran out of memory and stopped. Your document is as it was; a lower resolution needs less.").arg(label));
        else
            done(); // may start the next task (loading a mesh goes on to voxelize it)
        if (m_task) {
            setFileActionsEnabled(false);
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
    if (m_task)
        return; // one piece of work at a time
    if (!maybeSave(tr("opening %1").arg(QFileInfo(path).fileName()), [this, path] { openFile(path); }))
        return;
    const QString abs = QFileInfo(path).absoluteFilePath();
    if (path.endsWith(QLatin1String(".vdb"), Qt::CaseInsensitive)) {
        openVdb(abs, false);
        return;
    }
    if (auto format = FormatRegistry::forPath(path, VoxelFormat::Read)) {
        auto result = std::make_shared<std::optional<Result<VoxelGrid>>>();
        auto fmt = std::shared_ptr<VoxelFormat>(std::move(format));
        runTask(tr("Reading %1").arg(QFileInfo(path).fileName()),
                [=](Interrupter &i) { result->emplace(fmt->read(abs, i)); },
                [=, this] {
                    Result<VoxelGrid> &r = **result;
                    if (!r) {
                        if (r.error().kind != Error::Kind::Cancelled)
                            showError(tr("Cannot open voxels"), r.error().message);
                        return;
                    }
                    m_document->setUpAxis(modelUpAxis(r.value()));
                    m_document->setGrid(std::move(r).value(), abs);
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
                m_document->setUpAxis(MeshImporter::upAxisOf(abs));
                m_document->setMesh(std::make_shared<const TriangleMesh>(std::move(r).value()), abs, abs, warnings);
                addRecent(abs);
                m_voxelizeDock->setNote(warnings.join(QLatin1Char('\n')));
                voxelize(); // at once: the window is never idle between loading and voxelizing
            });
}

void MainWindow::openSample()
{
    if (m_task || !maybeSave(tr("opening the sample"), [this] { openSample(); }))
        return;
    m_document->setUpAxis(2); // the knot stands on a plate in the XY plane
    m_document->setMesh(std::make_shared<const TriangleMesh>(meshgen::sample()), tr("Built-in sample"));
    // The sample is small: 128 unless the command line said otherwise, without changing the
    // resolution the user set (and the settings keep).
    VoxelizeOptions o = m_voxelizeDock->options();
    if (!m_resolutionOverride)
        o.resolution = 128;
    voxelize(o);
}

void MainWindow::voxelizeDockResolution(int n)
{
    VoxelizeOptions o = m_voxelizeDock->options();
    o.resolution = std::clamp(n, VoxelizeOptions::MinResolution, VoxelizeOptions::MaxResolution);
    m_voxelizeDock->setOptions(o);
    m_resolutionOverride = true;
}

void MainWindow::voxelize(std::optional<VoxelizeOptions> chosen)
{
    const std::shared_ptr<const TriangleMesh> mesh = m_document->sharedMesh();
    if (!mesh || m_task)
        return;
    if (!maybeSave(tr("voxelizing again"), [this, chosen] { voxelize(chosen); }))
        return;
    const VoxelizeOptions options = chosen.value_or(m_voxelizeDock->options());
    struct Out
    {
        std::optional<Result<VoxelGrid>> grid;
        VoxelizeStats stats;
        QStringList notes;
        double seconds = 0.0;
        std::shared_ptr<VolumeView::Prepared> view;
    };
    auto out = std::make_shared<Out>();
    const std::size_t budget = m_volume->movingBudget();
    runTask(tr("Voxelizing at %1").arg(options.resolution),
            [=](Interrupter &i) {
                QElapsedTimer t;
                t.start();
                out->grid.emplace(Voxelizer::run(*mesh, options, i, &out->stats, &out->notes));
                out->seconds = double(t.nsecsElapsed()) * 1e-9;
                // The 3D view's data too, here rather than on the GUI thread; Cancel still
                // works until the new grid is shown.
                if (*out->grid)
                    out->view = VolumeView::prepare(out->grid->value(), budget);
                if (i.wasInterrupted())
                    out->grid.emplace(makeError(Error::Kind::Cancelled, QStringLiteral("cancelled")));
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
                g->metadata()[GridMetadata::Source] = QFileInfo(m_document->sourcePath()).fileName();
                m_lastVoxelizeSeconds = out->seconds;
                m_lastBackend = out->stats.backend + (out->stats.raster.isEmpty() ? QString() : QStringLiteral(", ") + out->stats.raster);
                m_volume->adopt(out->view);
                m_document->setVoxelization(std::move(g).value(), options);
                // A fresh voxelization loses nothing if dropped (the mesh makes it again),
                // but in a document it differs from what the document's file holds.
                if (!m_document->filePath().isEmpty())
                    m_document->markUnsaved();
                // Said in the dock, where the settings are: the status line keeps the figures.
                QStringList notes = m_document->loadNotes() + out->notes;
                for (QString &n : notes)
                    if (!n.isEmpty())
                        n[0] = n[0].toUpper();
                m_voxelizeDock->setNote(notes.join(QLatin1Char('\n')));
            });
}

void MainWindow::exportTo(const QString &path, const QMap<QString, QString> &options)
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
    auto grid = std::make_shared<VoxelGrid>(m_document->grid());
    setModelUpAxis(*grid, m_document->upAxis());
    // The mesh, while the voxels are as voxelizing it gave them (a level set is then measured from it).
    std::shared_ptr<const TriangleMesh> mesh = m_document->isUntouchedVoxelization() ? m_document->sharedMesh() : nullptr;
    auto result = std::make_shared<std::optional<Result<WriteReport>>>();
    runTask(tr("Writing %1").arg(QFileInfo(path).fileName()),
            [=](Interrupter &i) {
                WriteOptions wo;
                wo.values = options;
                wo.mesh = mesh.get();
                result->emplace(format->write(*grid, path, wo, i));
            },
            [=, this] {
                const Result<WriteReport> &r = **result;
                if (!r) {
                    if (r.error().kind != Error::Kind::Cancelled)
                        showError(tr("Cannot export"), r.error().message);
                    return;
                }
                QStringList files;
                for (const QString &f : r->files)
                    files << QDir::toNativeSeparators(f);
                statusBar()->showMessage(tr("Exported %1").arg(files.join(QStringLiteral(", "))), 8000);
                if (!r->warnings.isEmpty()) {
                    QStringList w = r->warnings;
                    for (QString &line : w)
                        line[0] = line[0].toUpper();
                    auto *box = new QMessageBox(QMessageBox::Information, tr("Exported, with a warning"),
                                                tr("%1 was written.\n\n%2").arg(QFileInfo(path).fileName(), w.join(QStringLiteral("\n\n"))), QMessageBox::Ok, this);
                    box->setAttribute(Qt::WA_DeleteOnClose);
                    box->setObjectName(QStringLiteral("ExportWarningBox"));
                    box->open();
                }
                // An export is a file for other programs: the document stays unsaved.
            });
}

void MainWindow::exportAs()
{
    QStringList filters;
    for (const auto &f : FormatRegistry::all())
        if (f->capabilities() & VoxelFormat::Write)
            filters << f->nameFilter();
    const QString suggested = QFileInfo(m_document->sourcePath()).completeBaseName();
    QString chosenFilter;
    QString path = askFile(tr("Export As"), filters.join(QStringLiteral(";;")), true, suggested, &chosenFilter);
    if (path.isEmpty())
        return;
    if (QFileInfo(path).suffix().isEmpty()) { // the type chosen in the dialog names the extension
        QString ext = QStringLiteral("vdb");
        for (const auto &f : FormatRegistry::all())
            if ((f->capabilities() & VoxelFormat::Write) && f->nameFilter() == chosenFilter)
                ext = f->extensions().first();
        path += QLatin1Char('.') + ext;
    }
    askExportOptions(path);
}

void MainWindow::askExportOptions(const QString &path)
{
    std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(path, VoxelFormat::Write);
    if (!format) {
        exportTo(path); // says which extensions work
        return;
    }
    auto *dialog = new QDialog(this);
    dialog->setObjectName(QStringLiteral("ExportOptionsDialog"));
    dialog->setWindowTitle(tr("Export %1").arg(format->name()));
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    auto *layout = new QVBoxLayout(dialog);
    auto *about = new QLabel(tr("%1\nFile: %2").arg(format->description(), QDir::toNativeSeparators(path)), dialog);
    about->setWordWrap(true);
    layout->addWidget(about);
    auto *form = new QFormLayout;
    layout->addLayout(form);
    struct Row { QString key; QComboBox *combo = nullptr; QLineEdit *edit = nullptr; };
    auto rows = std::make_shared<std::vector<Row>>();
    const int upDefault = format->defaultUpAxis(m_document->upAxis());
    for (const FormatOption &o : format->writeOptions()) {
        Row row{o.key};
        if (o.values.isEmpty()) {
            auto *line = new QWidget(dialog);
            auto *h = new QHBoxLayout(line);
            h->setContentsMargins(0, 0, 0, 0);
            row.edit = new QLineEdit(line);
            row.edit->setObjectName(QStringLiteral("ExportOption_") + o.key);
            row.edit->setPlaceholderText(tr("None"));
            auto *choose = new QPushButton(tr("Choose..."), line);
            h->addWidget(row.edit, 1);
            h->addWidget(choose);
            connect(choose, &QPushButton::clicked, dialog, [this, edit = row.edit, label = o.label] {
                const QString file = askFile(label, tr("Palettes (*.vox *.png *.gif *.bmp *.txt *.hex *.gpl);;All files (*)"), false);
                if (!file.isEmpty())
                    edit->setText(file);
            });
            line->setToolTip(o.tip);
            form->addRow(o.label + QLatin1Char(':'), line);
        } else {
            row.combo = new QComboBox(dialog);
            row.combo->setObjectName(QStringLiteral("ExportOption_") + o.key);
            for (int i = 0; i < o.values.size(); ++i)
                row.combo->addItem(o.valueLabels.value(i, o.values[i]), o.values[i]);
            QString initial = o.defaultValue;
            if (o.key == QLatin1String("up"))
                initial = upDefault == 2 ? QStringLiteral("z") : QStringLiteral("y");
            row.combo->setCurrentIndex(std::max(0, int(o.values.indexOf(initial))));
            row.combo->setToolTip(o.tip);
            form->addRow(o.label + QLatin1Char(':'), row.combo);
        }
        rows->push_back(row);
    }
    auto *buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, dialog);
    buttons->button(QDialogButtonBox::Ok)->setText(tr("Export"));
    layout->addWidget(buttons);
    connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::reject);
    connect(buttons, &QDialogButtonBox::accepted, dialog, [this, dialog, rows, path] {
        QMap<QString, QString> values;
        for (const Row &r : *rows) {
            const QString v = r.combo ? r.combo->currentData().toString() : r.edit->text().trimmed();
            if (!v.isEmpty())
                values[r.key] = v;
        }
        dialog->accept();
        exportTo(path, values);
    });
    dialog->open();
}

void MainWindow::deleteSelectedVoxel()
{
    if (const auto &sel = m_document->selection())
        m_document->deleteVoxel(*sel);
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
    if (!m_gpu)
        parts << tr("GPU: none (%1)").arg(m_gpuProblem);
    else if (Voxelizer::isSoftwareRenderer(m_gpu->renderer))
        parts << tr("GPU: none, software OpenGL (%1)").arg(m_gpu->renderer.section(QLatin1Char(' '), 0, 0));
    else
        parts << tr("GPU: %1").arg(m_gpu->renderer);
    m_statusLabel->setText(parts.join(QStringLiteral("   |   ")));
}

void MainWindow::updateTitle()
{
    // "[*]" shows as "*" while there are changes that are in no file (Qt's modified marker).
    setWindowTitle(m_document->hasGrid() || m_document->mesh() ? tr("%1[*] - Voxsmith").arg(m_document->displayName()) : tr("Voxsmith[*]"));
    setWindowModified(m_document->hasEdits());
}

void MainWindow::about()
{
    QMessageBox::about(this, tr("About Voxsmith"),
                       tr("<h3>Voxsmith %1</h3><p>Mesh to voxels on the GPU, exactly.</p>"
                          "<p>Qt %2<br>Display: %3<br>Voxelizer GPU: %4</p>")
                           .arg(QStringLiteral(VOXSMITH_VERSION), QString::fromLatin1(qVersion()), m_volume->renderer(),
                                m_gpu ? m_gpu->renderer + QStringLiteral(" (OpenGL ") + m_gpu->version + QStringLiteral(")") : m_gpuProblem));
}

void MainWindow::showUserGuide()
{
    // The guide built into this program (docs/user-guide.md and its pictures), so it always
    // describes the version that shows it.
    auto *dialog = new QDialog(this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    dialog->setObjectName(QStringLiteral("UserGuide"));
    dialog->setWindowTitle(tr("Voxsmith User Guide"));
    auto *browser = new QTextBrowser(dialog);
    browser->setObjectName(QStringLiteral("UserGuideText"));
    browser->setOpenExternalLinks(true);
    browser->setSearchPaths({QStringLiteral(":/docs")});
    browser->setSource(QUrl(QStringLiteral("qrc:/docs/user-guide.md")), QTextDocument::MarkdownResource);
    auto *layout = new QVBoxLayout(dialog);
    layout->addWidget(browser);
    auto *buttons = new QDialogButtonBox(QDialogButtonBox::Close, dialog);
    connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::close);
    layout->addWidget(buttons);
    dialog->resize(std::min(900, width()), std::min(800, height()));
    dialog->show();
}

QList<QPair<QString, QString>> MainWindow::shortcutList() const
{
    QList<QPair<QString, QString>> out;
    std::function<void(QMenu *, const QString &)> walk = [&](QMenu *menu, const QString &path) {
        for (QAction *a : menu->actions()) {
            const QString name = path + QString(a->text()).remove(QLatin1Char('&')).remove(QStringLiteral("..."));
            if (a->menu()) {
                walk(a->menu(), name + QStringLiteral(" > "));
                continue;
            }
            QStringList keys;
            for (const QKeySequence &k : a->shortcuts())
                keys << k.toString(QKeySequence::NativeText);
            if (!keys.isEmpty())
                out << qMakePair(name, keys.join(tr(" or ")));
        }
    };
    for (QAction *a : menuBar()->actions())
        if (a->menu())
            walk(a->menu(), QString(a->text()).remove(QLatin1Char('&')) + QStringLiteral(" > "));
    // The views' own keys, which are not menu actions.
    const std::pair<const char *, const char *> views[] = {
        {QT_TR_NOOP("Slice view: next / previous slice"), QT_TR_NOOP("Page Up / Page Down, or the mouse wheel")},
        {QT_TR_NOOP("Slice view: first / last slice"), QT_TR_NOOP("Home / End")},
        {QT_TR_NOOP("Slice view: fit the slice"), QT_TR_NOOP("0")},
        {QT_TR_NOOP("Slice view: zoom"), QT_TR_NOOP("Ctrl + mouse wheel")},
        {QT_TR_NOOP("3D view: orbit"), QT_TR_NOOP("Arrow keys, or drag (right button with an editing tool)")},
        {QT_TR_NOOP("3D view: zoom"), QT_TR_NOOP("+ / -, or the mouse wheel")},
        {QT_TR_NOOP("3D view: pan"), QT_TR_NOOP("Middle button, or Shift + drag")},
    };
    for (const auto &[what, keys] : views)
        out << qMakePair(tr(what), tr(keys));
    return out;
}

void MainWindow::showShortcuts()
{
    auto *dialog = new QDialog(this);
    dialog->setAttribute(Qt::WA_DeleteOnClose);
    dialog->setObjectName(QStringLiteral("ShortcutsWindow"));
    dialog->setWindowTitle(tr("Keyboard Shortcuts"));
    const auto list = shortcutList();
    auto *table = new QTableWidget(int(list.size()), 2, dialog);
    table->setObjectName(QStringLiteral("ShortcutsTable"));
    table->setHorizontalHeaderLabels({tr("Action"), tr("Keys")});
    table->verticalHeader()->hide();
    table->setEditTriggers(QAbstractItemView::NoEditTriggers);
    for (int i = 0; i < list.size(); ++i) {
        table->setItem(i, 0, new QTableWidgetItem(list[i].first));
        table->setItem(i, 1, new QTableWidgetItem(list[i].second));
    }
    table->resizeColumnsToContents();
    table->horizontalHeader()->setStretchLastSection(true);
    auto *layout = new QVBoxLayout(dialog);
    layout->addWidget(table);
    auto *buttons = new QDialogButtonBox(QDialogButtonBox::Close, dialog);
    connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::close);
    layout->addWidget(buttons);
    dialog->resize(640, std::min(760, height()));
    dialog->show();
}

void MainWindow::readSettings()
{
    QSettings s;
    if (!restoreGeometry(s.value(settingsKey("geometry")).toByteArray())) {
        // A first start: a window that fits the screen it opens on, at a size the four views
        // and the docks can use, centred.
        const QScreen *screen = QGuiApplication::primaryScreen();
        const QRect avail = screen ? screen->availableGeometry() : QRect(0, 0, 1400, 900);
        const QSize want(std::min(avail.width(), std::max(1200, avail.width() * 4 / 5)),
                         std::min(avail.height(), std::max(800, avail.height() * 4 / 5)));
        resize(want);
        move(avail.center() - QPoint(want.width() / 2, want.height() / 2));
    }
    restoreState(s.value(settingsKey("windowState")).toByteArray());
    m_lastFolder = s.value(settingsKey("lastFolder"), QDir::homePath()).toString();
    setLayout(s.value(settingsKey("layout"), -1).toInt());
    m_ortho->setChecked(s.value(settingsKey("orthographic"), false).toBool());
    for (const auto &[key, action] : m_viewToggles)
        action->setChecked(s.value(QStringLiteral("show/") + key, action->data()).toBool());
    if (s.contains(settingsKey("camera")))
        m_volume->setCameraAngles(s.value(settingsKey("camera")).toPointF());
    for (int axis = 0; axis < 3; ++axis)
        if (const QString z = s.value(QStringLiteral("sliceZoom/%1").arg(axis)).toString(); !z.isEmpty())
            m_slices[axis]->view()->restoreZoomState(z);
    // The voxelize options in their text form, a key each (optionsToText()).
    VoxelizeOptions o = m_voxelizeDock->options();
    for (const QString &key : s.childKeys())
        setOptionFromText(o, key, s.value(key).toString());
    // Settings written before the text form kept the interior colour as "interiorColour",
    // packed as documents keep colours; writeSettings() replaces it with "interior".
    if (!s.contains(settingsKey("interior")))
        if (const auto old = parsePackedColourName(s.value(settingsKey("interiorColour")).toString()))
            o.fillColour = old;
    m_voxelizeDock->setOptions(o);
    rebuildRecentMenu();
    m_autosaver->setInterval(s.value(settingsKey("autosaveMinutes"), DefaultAutosaveMinutes).toInt() * 60);
}

void MainWindow::writeSettings()
{
    QSettings s;
    s.setValue(settingsKey("geometry"), saveGeometry());
    s.setValue(settingsKey("windowState"), saveState());
    s.setValue(settingsKey("lastFolder"), m_lastFolder);
    s.setValue(settingsKey("layout"), m_single);
    s.setValue(settingsKey("orthographic"), m_ortho->isChecked());
    for (const auto &[key, action] : m_viewToggles)
        s.setValue(QStringLiteral("show/") + key, action->isChecked());
    s.setValue(settingsKey("camera"), m_volume->cameraAngles());
    for (int axis = 0; axis < 3; ++axis)
        s.setValue(QStringLiteral("sliceZoom/%1").arg(axis), m_slices[axis]->view()->zoomState());
    // What the options leave out (no interior colour, no voxel size) is not kept either.
    s.remove(QStringLiteral("interiorColour")); // the old settings' key
    s.remove(QStringLiteral("interior"));
    s.remove(QStringLiteral("voxelSize"));
    for (const auto &[key, value] : optionsToText(m_voxelizeDock->options()))
        s.setValue(key, value);
}

void MainWindow::closeEvent(QCloseEvent *e)
{
    if (!maybeSave(tr("quitting"), [this] { close(); })) {
        e->ignore();
        return;
    }
    if (m_task)
        m_task->cancel();
    writeSettings();
    m_autosaver->discard(); // a clean quit leaves no recovery file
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
