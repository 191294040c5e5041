#include "mainwindow.h"

#include "backgroundtask.h"
#include "editorstate.h"
#include "inspectordock.h"
#include "meshgen.h"
#include "meshimporter.h"
#include "openvdbreader.h"
#include "palettedock.h"
#include "sliceview.h"
#include "volumeview.h"
#include "voxelformat.h"
#include "voxelizedock.h"
#include "voxelizer.h"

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
QString settingsKey(const char *k) { return QString::fromLatin1(k); }
} // namespace

MainWindow::MainWindow(QWidget *parent)
    : QMainWindow(parent), m_document(new Document(this)), m_state(new EditorState(this))
{
    installOpenVdbReader(); // File > Open reads .vdb files
    setObjectName(QStringLiteral("MainWindow"));
    setAcceptDrops(true);
    m_volume = new VolumeView(m_document, m_state, this);
    for (int axis = 0; axis < 3; ++axis)
        m_slices[axis] = new SlicePanel(m_document, m_state, axis, this);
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
    auto select = [this](glm::ivec3 v, bool valid) {
        m_document->select(valid && m_document->grid().isOn(v) ? std::optional<glm::ivec3>(v) : std::nullopt);
    };
    connect(m_volume, &VolumeView::voxelClicked, this, select);
    connect(m_volume, &VolumeView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    for (SlicePanel *panel : m_slices) {
        connect(panel->view(), &SliceView::voxelClicked, this, select);
        connect(panel->view(), &SliceView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    }
    // The status line counts voxels and the title names the source: neither follows the
    // mouse (hover, cursor, selection), which changes at every event of a stroke.
    connect(m_document, &Document::changed, this, [this](Document::Change c) {
        if (c == Document::Change::Mesh || c == Document::Change::Grid || c == Document::Change::Voxels)
            updateStatus();
        if (c == Document::Change::Mesh || c == Document::Change::Grid)
            updateTitle();
    });
    connect(m_voxelizeDock, &VoxelizeDock::voxelizeRequested, this, &MainWindow::voxelize);
    connect(m_document->undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);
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
    undo->setObjectName(QStringLiteral("UndoAction"));
    undo->setShortcut(QKeySequence::Undo);
    QAction *redo = m_document->undoStack()->createRedoAction(this, tr("&Redo"));
    redo->setObjectName(QStringLiteral("RedoAction"));
    redo->setShortcuts({QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_Z), QKeySequence(Qt::CTRL | Qt::Key_Y)});
    edit->addAction(undo);
    edit->addAction(redo);
    edit->addSeparator();
    QAction *del = edit->addAction(tr("&Delete Voxel"), this, &MainWindow::deleteSelectedVoxel);
    del->setShortcut(QKeySequence::Delete);
    QAction *clear = edit->addAction(tr("Clear &Selection"), this, [this] {
        m_document->select(std::nullopt);
        m_volume->cancelBox(); // and a box half picked in 3D
    });
    clear->setShortcut(Qt::Key_Escape);

    // Tools: one exclusive group, in the Tools menu and the toolbar, a key each.
    QMenu *tools = menuBar()->addMenu(tr("&Tools"));
    m_tools = new QActionGroup(this);
    struct ToolInfo
    {
        EditorState::Tool tool;
        QString name, tip;
        Qt::Key key;
    };
    const ToolInfo infos[] = {
        {EditorState::Tool::Select, tr("&Select"), tr("Select and inspect voxels; click a slice to move the other two there"), Qt::Key_V},
        {EditorState::Tool::Pencil, tr("&Pencil"), tr("Add voxels in the current colour: on the face under the mouse in 3D, at the cell in a slice"), Qt::Key_P},
        {EditorState::Tool::Erase, tr("&Erase"), tr("Remove voxels"), Qt::Key_E},
        {EditorState::Tool::Paint, tr("P&aint"), tr("Recolour existing voxels"), Qt::Key_B},
        {EditorState::Tool::Box, tr("&Box"), tr("Add, erase or paint a box: drag a rectangle in a slice, or click two corners in 3D"), Qt::Key_R},
        {EditorState::Tool::Fill, tr("&Fill"), tr("Paint or erase the connected voxels under the mouse"), Qt::Key_G},
        {EditorState::Tool::Eyedropper, tr("E&yedropper"), tr("Take the colour of the voxel under the mouse"), Qt::Key_I},
    };
    for (const ToolInfo &t : infos) {
        QAction *a = tools->addAction(t.name);
        a->setCheckable(true);
        a->setShortcut(t.key);
        a->setData(int(t.tool));
        a->setObjectName(QStringLiteral("Tool%1").arg(int(t.tool)));
        a->setToolTip(QStringLiteral("%1 (%2): %3").arg(QString(t.name).remove(QLatin1Char('&')), QKeySequence(t.key).toString(QKeySequence::NativeText), t.tip));
        a->setStatusTip(t.tip);
        a->setChecked(t.tool == m_state->tool());
        m_tools->addAction(a);
        connect(a, &QAction::triggered, this, [this, tool = t.tool] { m_state->setTool(tool); });
    }
    connect(m_state, &EditorState::changed, this, [this] {
        if (QAction *a = toolAction(int(m_state->tool())))
            a->setChecked(true);
    });
    tools->addSeparator();
    QAction *bigger = tools->addAction(tr("&Larger Brush"), this, [this] { m_state->setBrushSize(m_state->brushSize() + 1); });
    bigger->setShortcut(Qt::Key_BracketRight);
    QAction *smaller = tools->addAction(tr("S&maller Brush"), this, [this] { m_state->setBrushSize(m_state->brushSize() - 1); });
    smaller->setShortcut(Qt::Key_BracketLeft);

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
    toggle(tr("Slice &Planes in 3D"), true, &VolumeView::setShowSlicePlanes);
    view->addSeparator();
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

    QMenu *help = menuBar()->addMenu(tr("&Help"));
    help->addAction(tr("&About Voxsmith"), this, &MainWindow::about);
}

void MainWindow::createToolBars()
{
    QToolBar *main = addToolBar(tr("Tools"));
    main->setObjectName(QStringLiteral("ToolsBar"));
    for (QAction *a : findChildren<QAction *>(QStringLiteral("UndoAction")))
        main->addAction(a);
    for (QAction *a : findChildren<QAction *>(QStringLiteral("RedoAction")))
        main->addAction(a);
    main->addSeparator();
    main->addActions(m_tools->actions());

    // The current tool's options, in the user's words; the others are hidden.
    m_optionsBar = addToolBar(tr("Tool Options"));
    m_optionsBar->setObjectName(QStringLiteral("ToolOptionsBar"));
    QList<QAction *> brushItems, boxItems, fillItems;
    auto label = [this](const QString &text) { return m_optionsBar->addWidget(new QLabel(text, m_optionsBar)); };
    brushItems << label(tr(" Brush "));
    auto *size = new QSpinBox(m_optionsBar);
    size->setObjectName(QStringLiteral("BrushSize"));
    size->setRange(1, EditorState::MaxBrush);
    size->setSuffix(tr(" voxels"));
    size->setToolTip(tr("Brush size ([ and ] change it)"));
    brushItems << m_optionsBar->addWidget(size);
    auto *shape = new QComboBox(m_optionsBar);
    shape->setObjectName(QStringLiteral("BrushShape"));
    shape->addItem(tr("Cube"), int(EditorState::Shape::Cube));
    shape->addItem(tr("Sphere"), int(EditorState::Shape::Sphere));
    shape->setToolTip(tr("Brush shape; in a slice it is a square or a disc"));
    brushItems << m_optionsBar->addWidget(shape);
    brushItems << label(tr(" Mirror "));
    QAction *mirror[3];
    for (int k = 0; k < 3; ++k) {
        mirror[k] = m_optionsBar->addAction(QString(QLatin1Char("XYZ"[k])));
        mirror[k]->setCheckable(true);
        mirror[k]->setObjectName(QStringLiteral("Mirror%1").arg(QLatin1Char("XYZ"[k])));
        mirror[k]->setToolTip(tr("Mirror edits across the grid's middle %1 plane").arg(QLatin1Char("XYZ"[k])));
        brushItems << mirror[k];
        connect(mirror[k], &QAction::toggled, this, [this, k](bool on) { m_state->setMirror(on ? m_state->mirror() | (1 << k) : m_state->mirror() & ~(1 << k)); });
    }
    auto modeBox = [this](const QString &name, bool withAdd) {
        auto *box = new QComboBox(m_optionsBar);
        box->setObjectName(name);
        if (withAdd)
            box->addItem(tr("Add"), int(EditorState::Mode::Add));
        box->addItem(tr("Paint"), int(EditorState::Mode::Paint));
        box->addItem(tr("Erase"), int(EditorState::Mode::Erase));
        return box;
    };
    boxItems << label(tr(" Box "));
    QComboBox *boxMode = modeBox(QStringLiteral("BoxMode"), true);
    boxItems << m_optionsBar->addWidget(boxMode);
    boxItems << label(tr(" Depth "));
    auto *depth = new QSpinBox(m_optionsBar);
    depth->setObjectName(QStringLiteral("BoxDepth"));
    depth->setRange(1, 4096);
    depth->setSuffix(tr(" layers"));
    depth->setToolTip(tr("Layers a box dragged in a slice covers, from the slice upwards"));
    boxItems << m_optionsBar->addWidget(depth);
    fillItems << label(tr(" Fill "));
    QComboBox *fillMode = modeBox(QStringLiteral("FillMode"), false);
    fillItems << m_optionsBar->addWidget(fillMode);
    auto *connectivity = new QComboBox(m_optionsBar);
    connectivity->setObjectName(QStringLiteral("FillConnectivity"));
    connectivity->addItem(tr("Faces (6)"), 6);
    connectivity->addItem(tr("Faces, edges, corners (26)"), 26);
    connectivity->setToolTip(tr("Which neighbours the fill spreads to"));
    fillItems << m_optionsBar->addWidget(connectivity);
    fillItems << label(tr(" Tolerance "));
    auto *tolerance = new QSpinBox(m_optionsBar);
    tolerance->setObjectName(QStringLiteral("FillTolerance"));
    tolerance->setRange(-1, 255);
    tolerance->setSpecialValueText(tr("any colour"));
    tolerance->setToolTip(tr("How far a voxel's colour may be from the clicked one's (per channel, 0 to 255)"));
    fillItems << m_optionsBar->addWidget(tolerance);
    auto *inPlane = new QCheckBox(tr("In slice only"), m_optionsBar);
    inPlane->setObjectName(QStringLiteral("FillInPlane"));
    inPlane->setToolTip(tr("In a slice view, fill only within the slice"));
    fillItems << m_optionsBar->addWidget(inPlane);

    connect(size, &QSpinBox::valueChanged, m_state, &EditorState::setBrushSize);
    connect(shape, &QComboBox::currentIndexChanged, this, [this, shape] { m_state->setBrushShape(EditorState::Shape(shape->currentData().toInt())); });
    connect(boxMode, &QComboBox::currentIndexChanged, this, [this, boxMode] { m_state->setBoxMode(EditorState::Mode(boxMode->currentData().toInt())); });
    connect(depth, &QSpinBox::valueChanged, m_state, &EditorState::setBoxDepth);
    connect(fillMode, &QComboBox::currentIndexChanged, this, [this, fillMode] { m_state->setFillMode(EditorState::Mode(fillMode->currentData().toInt())); });
    connect(connectivity, &QComboBox::currentIndexChanged, this, [this, connectivity] { m_state->setFillConnectivity(connectivity->currentData().toInt()); });
    connect(tolerance, &QSpinBox::valueChanged, m_state, &EditorState::setFillTolerance);
    connect(inPlane, &QCheckBox::toggled, m_state, &EditorState::setFillInPlane);
    auto sync = [=, this] {
        using Tool = EditorState::Tool;
        const Tool t = m_state->tool();
        const bool brush = t == Tool::Pencil || t == Tool::Erase || t == Tool::Paint;
        for (QAction *a : brushItems)
            a->setVisible(brush);
        for (QAction *a : boxItems)
            a->setVisible(t == Tool::Box);
        for (QAction *a : fillItems)
            a->setVisible(t == Tool::Fill);
        const QSignalBlocker b1(size), b2(shape), b3(boxMode), b4(depth), b5(fillMode), b6(connectivity), b7(tolerance), b8(inPlane);
        size->setValue(m_state->brushSize());
        shape->setCurrentIndex(shape->findData(int(m_state->brushShape())));
        boxMode->setCurrentIndex(boxMode->findData(int(m_state->boxMode())));
        depth->setValue(m_state->boxDepth());
        fillMode->setCurrentIndex(fillMode->findData(int(m_state->fillMode())));
        connectivity->setCurrentIndex(connectivity->findData(m_state->fillConnectivity()));
        tolerance->setValue(m_state->fillTolerance());
        inPlane->setChecked(m_state->fillInPlane());
        for (int k = 0; k < 3; ++k) {
            const QSignalBlocker b(mirror[k]);
            mirror[k]->setChecked(m_state->mirror() & (1 << k));
        }
    };
    connect(m_state, &EditorState::changed, this, sync);
    sync();
}

QAction *MainWindow::toolAction(int tool) const
{
    for (QAction *a : m_tools->actions())
        if (a->data().toInt() == tool)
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

bool MainWindow::confirmLosingEdits(const QString &title, const QString &question, const QString &go)
{
    if (!m_document->hasEdits())
        return true;
    if (m_confirmHook)
        return m_confirmHook(question);
    QMessageBox box(QMessageBox::Question, title, question, QMessageBox::NoButton, this);
    box.setObjectName(QStringLiteral("ConfirmBox"));
    box.setInformativeText(tr("File > Export VDB keeps them in a file."));
    QPushButton *goButton = box.addButton(go, QMessageBox::DestructiveRole);
    QPushButton *keep = box.addButton(tr("Keep Editing"), QMessageBox::RejectRole);
    box.setDefaultButton(keep);
    box.exec();
    return box.clickedButton() == goButton;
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
    if (m_task)
        return; // one piece of work at a time
    if (!confirmLosingEdits(tr("Open"), tr("Opening %1 replaces the grid and loses the %n edit(s) made to it.", nullptr, m_document->editCount())
                                            .arg(QFileInfo(path).fileName()),
                            tr("Discard Edits and Open")))
        return;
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
    if (m_task || !confirmLosingEdits(tr("Open Sample"), tr("Opening the sample replaces the grid and loses the %n edit(s) made to it.", nullptr,
                                                            m_document->editCount()),
                                      tr("Discard Edits and Open")))
        return;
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
    if (!confirmLosingEdits(tr("Voxelize Again"),
                            tr("Voxelizing again replaces the grid and loses the %n edit(s) made to it.", nullptr, m_document->editCount()),
                            tr("Voxelize Again")))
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
    auto stackIndex = std::make_shared<int>(m_document->undoStack()->index()); // the state written
    auto ok = std::make_shared<bool>(false);
    runTask(tr("Writing %1").arg(QFileInfo(path).fileName()), [=](Interrupter &i) { *ok = format->write(*grid, path, i); },
            [=, this] {
                if (!*ok) {
                    showError(tr("Cannot export"), format->errorString());
                    return;
                }
                statusBar()->showMessage(tr("Exported %1").arg(QDir::toNativeSeparators(path)), 8000);
                // The edits are in a file now: until documents are saved as such, an export
                // of the whole grid is what keeps them, so quitting need not ask.
                if (m_document->undoStack()->index() == *stackIndex)
                    m_document->undoStack()->setClean();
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
    parts << (m_gpu ? tr("GPU: %1").arg(m_gpu->renderer) : tr("GPU: none (%1)").arg(m_gpuProblem));
    m_statusLabel->setText(parts.join(QStringLiteral("   |   ")));
}

void MainWindow::updateTitle()
{
    const QString src = m_document->sourcePath();
    // "[*]" shows as "*" while there are edits that are in no file (Qt's modified marker).
    setWindowTitle(src.isEmpty() ? tr("Voxsmith[*]") : tr("%1[*] - Voxsmith").arg(QFileInfo(src).fileName()));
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

void MainWindow::readSettings()
{
    QSettings s;
    if (!restoreGeometry(s.value(settingsKey("geometry")).toByteArray())) {
        // A first start: a window that fits the screen it opens on, at a size the four views
        // and the docks can use, centred.
        const QScreen *screen = QGuiApplication::primaryScreen();
        const QRect avail = screen ? screen->availableGeometry() : QRect(0, 0, 1400, 900);
        const QSize want(std::min(avail.width(), std::max(1100, avail.width() * 4 / 5)),
                         std::min(avail.height(), std::max(720, avail.height() * 4 / 5)));
        resize(want);
        move(avail.center() - QPoint(want.width() / 2, want.height() / 2));
    }
    restoreState(s.value(settingsKey("windowState")).toByteArray());
    m_lastFolder = s.value(settingsKey("lastFolder"), QDir::homePath()).toString();
    setLayout(s.value(settingsKey("layout"), -1).toInt());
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
    s.setValue(settingsKey("layout"), m_single);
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
    if (!confirmLosingEdits(tr("Quit"), tr("The grid has %n edit(s) that are in no file yet. Quit and lose them?", nullptr, m_document->editCount()),
                            tr("Discard Edits and Quit"))) {
        e->ignore();
        return;
    }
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
