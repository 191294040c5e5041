#include "mainwindow.h"

#include "document/autosave.h"
#include "counttext.h"
#include "documentactions.h"
#include "selectionactions.h"
#include "document/editorstate.h"
#include "docks/inspectordock.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "formats/openvdbreader.h"
#include "docks/layersdock.h"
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
#include <QPointer>
#include <QProgressBar>
#include <QToolButton>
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
    m_files = new DocumentActions(this, m_document, m_state, m_voxelizeDock, m_volume);
    m_selectionActions = new SelectionActions(this, m_document, m_state, m_toolBox, m_files);
    createActions();
    createToolBars();
    m_statusLabel = new QLabel(this);
    m_rendererLabel = new QLabel(this);
    statusBar()->addWidget(m_statusLabel, 1);
    createTaskProgress();
    statusBar()->addPermanentWidget(m_rendererLabel);

    connect(m_volume, &VolumeView::rendererChanged, this, [this](const QString &r) {
        m_rendererLabel->setText(tr("Display: %1").arg(r));
    });
    connect(m_volume, &VolumeView::glProblem, this, [this](const QString &m) { m_files->showError(tr("3D view unavailable"), m); });
    connect(m_volume, &VolumeView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    for (SlicePanel *panel : m_slices)
        connect(panel->view(), &SliceView::voxelHovered, m_inspector, &InspectorDock::setHovered);
    // The status line counts voxels and the title names the source: neither follows the
    // mouse (hover, cursor, selection), which changes at every event of a stroke.
    connect(m_document, &Document::changed, this, [this](Document::Change c) {
        if (c == Document::Change::Mesh || c == Document::Change::Grid || c == Document::Change::Voxels || c == Document::Change::Selection)
            updateStatus();
        if (c == Document::Change::Mesh || c == Document::Change::Grid)
            updateTitle();
    });
    connect(m_document->undoStack(), &QUndoStack::cleanChanged, this, &MainWindow::updateTitle);
    connect(m_document, &Document::filePathChanged, this, &MainWindow::updateTitle);

    connect(m_files, &DocumentActions::busyChanged, this, [this](bool busy) { setFileActionsEnabled(!busy); });
    connect(m_files, &DocumentActions::fileUsed, this, &MainWindow::addRecent);
    connect(m_files, &DocumentActions::restoredFromRecovery, this, [this] {
        // The steps before the crash are gone with the instance that made them: say so.
        if (auto *view = findChild<QUndoView *>(QStringLiteral("UndoHistory")))
            view->setEmptyLabel(tr("<restored after a crash: the earlier steps are not kept>"));
    });
    connect(m_files, &DocumentActions::message, statusBar(), &QStatusBar::showMessage);
    connect(m_files, &DocumentActions::taskFinished, this, [this] {
        updateStatus();
        Q_EMIT taskFinished();
    });
    // Enter in the resolution field gives the keys back to the view that had them.
    connect(qApp, &QApplication::focusChanged, this, [this](QWidget *, QWidget *now) {
        if (now && (qobject_cast<SliceView *>(now) || now == m_volume || m_volume->isAncestorOf(now)))
            m_lastView = now;
    });
    connect(m_voxelizeDock->resolution(), &QSpinBox::editingFinished, this, [this] {
        if (focusWidget() == m_voxelizeDock->resolution()) // Enter, not the focus leaving
            (m_lastView ? m_lastView.data() : m_slices[2]->view())->setFocus(Qt::OtherFocusReason);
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
    delete m_files; // waits for (and cancels) work in flight, before the views go
}

void MainWindow::createDocks()
{
    m_voxelizeDock = new VoxelizeDock(m_document, this);
    addDockWidget(Qt::LeftDockWidgetArea, m_voxelizeDock);
    m_inspector = new InspectorDock(m_document, this);
    addDockWidget(Qt::RightDockWidgetArea, m_inspector);
    m_palette = new PaletteDock(m_document, m_state, this);
    addDockWidget(Qt::RightDockWidgetArea, m_palette);
    m_layers = new LayersDock(m_document, this);
    addDockWidget(Qt::RightDockWidgetArea, m_layers);
    connect(m_layers, &LayersDock::message, statusBar(), &QStatusBar::showMessage);
    auto *history = new QDockWidget(tr("Undo History"), this);
    history->setObjectName(QStringLiteral("UndoHistoryDock"));
    auto *undoView = new QUndoView(m_document->undoStack(), history);
    undoView->setEmptyLabel(tr("<start>")); // as voxelized or opened
    undoView->setObjectName(QStringLiteral("UndoHistory"));
    history->setWidget(undoView);
    connect(m_document, &Document::changed, undoView, [undoView](Document::Change c) {
        if (c == Document::Change::Mesh || c == Document::Change::Grid)
            undoView->setEmptyLabel(tr("<start>"));
    });
    addDockWidget(Qt::LeftDockWidgetArea, history);
}

void MainWindow::createActions()
{
    createFileMenu();
    createEditMenu();
    m_modelMenu = menuBar()->addMenu(tr("&Model"));
    m_selectionActions->fillModelMenu(m_modelMenu);
    createToolsMenu();
    createViewMenu();
    createHelpMenu();
}

void MainWindow::createFileMenu()
{
    QMenu *file = menuBar()->addMenu(tr("&File"));
    m_new = file->addAction(tr("&New..."), m_files, &DocumentActions::askNewDocument);
    m_new->setShortcut(QKeySequence::New);
    m_openMesh = file->addAction(tr("&Open Mesh..."), m_files, &DocumentActions::askOpenMesh);
    m_openMesh->setShortcut(QKeySequence::Open);
    m_openVoxels = file->addAction(tr("Open &Voxels..."), m_files, &DocumentActions::askOpenVoxels);
    m_addMeshLayer = file->addAction(tr("&Add Mesh as Layer..."), m_files, &DocumentActions::askAddMeshAsLayer);
    m_addMeshLayer->setObjectName(QStringLiteral("AddMeshAsLayerAction"));
    m_addMeshLayer->setToolTip(tr("Voxelize another mesh into a new layer at this document's voxel size, where its coordinates place it"));
    m_voxelizeLayer = file->addAction(tr("Voxelize &Layer Again"), m_files, &DocumentActions::voxelizeLayerAgain);
    m_voxelizeLayer->setObjectName(QStringLiteral("VoxelizeLayerAgainAction"));
    m_voxelizeLayer->setToolTip(tr("Voxelize the current layer's mesh again, as it is now on disk, with the Voxelize panel's settings at this document's voxel size"));
    auto follow = [this] { m_voxelizeLayer->setEnabled(!isBusy() && !m_document->layerMeshPath(m_document->currentLayer()).isEmpty()); };
    connect(m_document, &Document::layersChanged, m_voxelizeLayer, follow);
    connect(m_document, &Document::changed, m_voxelizeLayer, follow);
    follow();
    m_recentMenu = file->addMenu(tr("Recent &Files"));
    file->addSeparator();
    m_save = file->addAction(tr("&Save"), this, [this] { m_files->save(); });
    m_save->setShortcut(QKeySequence::Save);
    m_saveAs = file->addAction(tr("Save &As..."), this, [this] { m_files->saveAs(); });
    m_saveAs->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_S));
    file->addSeparator();
    m_exportVdb = file->addAction(tr("&Export VDB..."), m_files, &DocumentActions::askExportVdb);
    m_exportVdb->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_E));
    m_exportAs = file->addAction(tr("Export As &Other Format..."), m_files, &DocumentActions::exportAs);
    m_exportAs->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_E));
    file->addSeparator();
    file->addAction(tr("Open &Sample"), m_files, &DocumentActions::openSample);
    file->addSeparator();
    QAction *quit = file->addAction(tr("&Quit"), this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);
}

void MainWindow::createEditMenu()
{
    QMenu *edit = m_editMenu = menuBar()->addMenu(tr("&Edit"));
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
    m_selectionActions->addToEditMenu(edit);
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
    // In every view, the current layer's voxels stand out from the others'.
    QAction *dim = view->addAction(tr("&Dim Other Layers"));
    dim->setObjectName(QStringLiteral("Show_dimOtherLayers"));
    dim->setToolTip(tr("Fade the voxels of the layers other than the current one in every view"));
    dim->setCheckable(true);
    dim->setData(false);
    connect(dim, &QAction::toggled, m_document, &Document::setDimOtherLayers);
    m_viewToggles.emplace_back(QStringLiteral("dimOtherLayers"), dim);
    view->addSeparator();
    createCameraMenu(view->addMenu(tr("&Camera")));
    createUpAxisMenu(view->addMenu(tr("&Up Axis")));
    createLayoutMenu(view->addMenu(tr("&Layout")));
    view->addSeparator();
    view->addAction(m_voxelizeDock->toggleViewAction());
    view->addAction(m_inspector->toggleViewAction());
    view->addAction(m_palette->toggleViewAction());
    for (QDockWidget *d : findChildren<QDockWidget *>(QStringLiteral("UndoHistoryDock")))
        view->addAction(d->toggleViewAction());
}

void MainWindow::createCameraMenu(QMenu *camera)
{
    // Views along the axes, on the numeric keypad as in Blender (Ctrl for the opposite side).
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
}

void MainWindow::createUpAxisMenu(QMenu *up)
{
    // Which way is up: the file's convention at first, then the user's, kept with the document.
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
}

void MainWindow::createLayoutMenu(QMenu *layout)
{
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
    auto *anyFolder = new QCheckBox(tr("Read a mesh's materials and textures from any folder"), &dialog);
    anyFolder->setObjectName(QStringLiteral("MeshFilesAnyFolder"));
    anyFolder->setChecked(m_files->meshFilesFromAnyFolder());
    anyFolder->setToolTip(tr("Off: only files in the mesh's own folder and the folders below it are read, so that a downloaded "
                             "model cannot read other files on your computer; one kept elsewhere is named in a note"));
    form->addRow(anyFolder);
    auto *buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() != QDialog::Accepted)
        return;
    QSettings().setValue(settingsKey("autosaveMinutes"), minutes->value());
    m_files->autosaver()->setInterval(minutes->value() * 60);
    QSettings().setValue(settingsKey("meshFilesAnyFolder"), anyFolder->isChecked());
    m_files->setMeshFilesFromAnyFolder(anyFolder->isChecked());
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

void MainWindow::setFileActionsEnabled(bool on)
{
    for (QAction *a : {m_new, m_openMesh, m_openVoxels, m_addMeshLayer, m_save, m_saveAs, m_exportVdb, m_exportAs})
        a->setEnabled(on);
    m_voxelizeLayer->setEnabled(on && !m_document->layerMeshPath(m_document->currentLayer()).isEmpty());
}

void MainWindow::setEditActionsEnabled(bool on)
{
    // Off: every Edit and Model action that is on now, remembered; on: those again (what
    // enables them otherwise, the selection, the undo stack, cannot change meanwhile).
    if (!on) {
        for (QMenu *menu : {m_editMenu, m_modelMenu})
            for (QAction *a : menu->actions())
                if (a->isEnabled() && !a->isSeparator()) {
                    a->setEnabled(false);
                    m_heldActions.push_back(a);
                }
        return;
    }
    for (const QPointer<QAction> &a : std::exchange(m_heldActions, {}))
        if (a)
            a->setEnabled(true);
}

void MainWindow::createTaskProgress()
{
    // Background work's progress, where it leaves the views usable: its name, a bar, Cancel.
    m_taskProgress = new QWidget(this);
    m_taskProgress->setObjectName(QStringLiteral("TaskProgress"));
    auto *layout = new QHBoxLayout(m_taskProgress);
    layout->setContentsMargins(0, 0, 0, 0);
    auto *label = new QLabel(m_taskProgress);
    auto *bar = new QProgressBar(m_taskProgress);
    bar->setRange(0, 100);
    bar->setMaximumWidth(160);
    auto *cancel = new QToolButton(m_taskProgress);
    cancel->setObjectName(QStringLiteral("TaskCancel"));
    cancel->setText(tr("Cancel"));
    cancel->setToolTip(tr("Stop this work; the voxels stay as they are"));
    layout->addWidget(label);
    layout->addWidget(bar);
    layout->addWidget(cancel);
    connect(cancel, &QToolButton::clicked, m_files, &DocumentActions::cancelWork);
    // Escape cancels too while work runs (the selection's Escape waits with the other edits).
    auto *escape = new QAction(tr("Cancel"), this);
    escape->setObjectName(QStringLiteral("CancelWorkAction"));
    escape->setShortcut(QKeySequence(Qt::Key_Escape));
    escape->setShortcutContext(Qt::WindowShortcut);
    escape->setEnabled(false);
    addAction(escape);
    connect(escape, &QAction::triggered, cancel, &QToolButton::click);
    connect(m_files, &DocumentActions::taskProgress, this, [this, label, bar, cancel](const QString &what, int percent, bool cancelling) {
        label->setText(cancelling ? tr("%1: cancelling").arg(what) : what);
        bar->setValue(percent);
        cancel->setEnabled(!cancelling);
        m_taskProgress->show();
    });
    statusBar()->addPermanentWidget(m_taskProgress);
    m_taskProgress->hide();
    // While it runs the voxels can be looked at, not edited.
    connect(m_files, &DocumentActions::busyChanged, this, [this, cancel, escape](bool busy) {
        setEditActionsEnabled(!busy);
        escape->setEnabled(busy);
        if (!busy)
            m_taskProgress->hide();
        else
            cancel->setEnabled(true); // the last work's Cancel left it disabled ("cancelling")
    });
    connect(m_toolBox, &ToolBox::refused, this, [this](const QString &why) { statusBar()->showMessage(why, 4000); });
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
        m_recentMenu->addAction(QFileInfo(p).fileName(), this, [this, p] { m_files->openFile(p); })->setToolTip(p);
    m_recentMenu->setEnabled(!recent.isEmpty());
}

bool MainWindow::isBusy() const { return m_files->isBusy(); }

const QString &MainWindow::lastError() const { return m_files->lastError(); }

QString MainWindow::statusSummary() const { return m_statusLabel->text(); }

void MainWindow::updateStatus()
{
    QStringList parts;
    if (const TriangleMesh *m = m_document->mesh())
        parts << countText(m->triangleCount(), tr("triangle"), tr("triangles"));
    if (m_document->hasGrid()) {
        const glm::ivec3 d = m_document->grid().spec().dims;
        parts << countText(m_document->grid().voxelCount(), tr("voxel"), tr("voxels"));
        parts << tr("grid %1 x %2 x %3").arg(d.x).arg(d.y).arg(d.z);
        if (const std::uint64_t n = m_document->selectedCells().count())
            parts << tr("%1 selected").arg(countText(n, tr("voxel"), tr("voxels")));
        if (m_document->isFloating())
            parts << tr("the paste floats: move it with the arrow keys or a drag, Esc takes it away");
    }
    if (const QString voxelized = m_files->lastVoxelizeSummary(); !voxelized.isEmpty())
        parts << voxelized;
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
        {QT_TR_NOOP("Slice view: move the selection"), QT_TR_NOOP("Arrow keys (with Shift: by 8)")},
        {QT_TR_NOOP("3D view: orbit"), QT_TR_NOOP("Arrow keys, or drag (right button with an editing tool)")},
        {QT_TR_NOOP("3D view: zoom"), QT_TR_NOOP("+ / -, or the mouse wheel")},
        {QT_TR_NOOP("3D view: pan"), QT_TR_NOOP("Middle button, or Shift + drag")},
        {QT_TR_NOOP("Cancel loading, voxelizing, saving or exporting"), QT_TR_NOOP("Esc, while it runs")},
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
    m_files->setLastFolder(s.value(settingsKey("lastFolder"), QDir::homePath()).toString());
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
    m_files->autosaver()->setInterval(s.value(settingsKey("autosaveMinutes"), DefaultAutosaveMinutes).toInt() * 60);
    m_files->setMeshFilesFromAnyFolder(s.value(settingsKey("meshFilesAnyFolder"), false).toBool());
}

void MainWindow::writeSettings()
{
    QSettings s;
    s.setValue(settingsKey("geometry"), saveGeometry());
    s.setValue(settingsKey("windowState"), saveState());
    s.setValue(settingsKey("lastFolder"), m_files->lastFolder());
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
    if (!m_files->maybeSave(tr("quitting"), [this] { close(); })) {
        e->ignore();
        return;
    }
    m_files->cancelWork();
    writeSettings();
    m_files->autosaver()->discard(); // a clean quit leaves no recovery file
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
        m_files->openFile(urls.first().toLocalFile());
    }
}

} // namespace voxsmith
