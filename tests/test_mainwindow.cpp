// The real main window under Xvfb on llvmpipe: open, voxelize, slice, click, inspect, export.
#include "testutil.h"

#include "formats/voxformat.h"

#include "document/editorstate.h"
#include "document/editops.h"
#include "views/cellgrid.h"
#include "views/facebuffer.h"
#include "docks/inspectordock.h"
#include "docks/layersdock.h"
#include "docks/palettedock.h"
#include "document/autosave.h"
#include "documentactions.h"
#include "mainwindow.h"
#include "tools/edittool.h"
#include "formats/openvdbreader.h"
#include "views/sliceview.h"
#include "views/volumeview.h"
#include "docks/voxelizedock.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "voxelize/voxelizer.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <QAction>
#include <QUndoView>
#include <QMimeData>
#include <QClipboard>
#include <QDir>
#include <QTimer>
#include <QProgressBar>
#include <QStatusBar>
#include <QTableWidget>
#include <QTextBrowser>
#include <QApplication>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QLineEdit>
#include <QPushButton>
#include <QFile>
#include <QCheckBox>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QToolButton>
#include <QMenu>
#include <QMessageBox>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QSpinBox>
#include <QToolBar>
#include <QStatusBar>
#include <QStandardItemModel>
#include <QProcess>
#include <QRegularExpression>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QSurfaceFormat>
#include <QTest>

#include <csignal>

using namespace voxsmith;

namespace {
constexpr int Timeout = 120000;

void waitIdle(MainWindow &w)
{
    QTRY_VERIFY_WITH_TIMEOUT(!w.isBusy(), Timeout);
}

/// Chooses software raster on the GPU: the mode the issue asks to test here.
void useSoftwareGpu(MainWindow &w, int resolution)
{
    VoxelizeDock *dock = w.voxelizeDock();
    dock->backend()->setCurrentIndex(dock->backend()->findData(int(Backend::Gpu)));
    dock->raster()->setCurrentIndex(dock->raster()->findData(int(RasterMode::Software)));
    dock->resolution()->setValue(resolution);
}

/// Every voxel and attribute of @p a is in @p b, and nothing else.
void compareGrids(const VoxelGrid &a, const VoxelGrid &b)
{
    QCOMPARE(b.spec().dims, a.spec().dims);
    QCOMPARE(b.spec().voxelSize, a.spec().voxelSize);
    QVERIFY(glm::all(glm::lessThan(glm::abs(b.spec().origin - a.spec().origin), glm::dvec3(1e-12))));
    QCOMPARE(b.hasColour(), a.hasColour());
    QCOMPARE(b.hasNormals(), a.hasNormals());
    QCOMPARE(b.voxelCount(), a.voxelCount());
    std::uint64_t wrong = 0;
    a.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &va) { wrong += b.voxel(p) != std::optional<VoxelAttributes>(va); });
    QCOMPARE(wrong, std::uint64_t(0));
}

QMessageBox *visibleError(MainWindow &w)
{
    for (QMessageBox *b : w.findChildren<QMessageBox *>())
        if (b->isVisible())
            return b;
    return nullptr;
}
} // namespace

class TestMainWindow : public QObject
{
    Q_OBJECT
private Q_SLOTS:
    void initTestCase();
    void startUpShowsTheSample();
    void solidFillFromTheDock();
    void corruptFileShowsAnErrorAndKeepsRunning();
    void openVoxelizeSliceClickInspect();
    void exportAsOtherFormats();
    void xSliceFollowsTheUpAxis();
    void exportThroughTheFileMenu();
    void exportDoesNotReplaceTheDocument();
    void hardwareRasterIsDisabledHere();
    void volumeViewRenders();
    void volumeViewShadesOcclusionEdgesAndGround();
    void editsLeaveNoStrayFaces();
    void movingViewDrawsWithinItsBudget();
    void editsRedrawOnlyTheirRegion();
    void distantVoxelsShadeWithoutMoire();
    void bigGridsShowCoarseFirst();
    void meshOutlineFollowsTheSlice();
    void deleteVoxelIsUndoable();
    void selectionThroughMenusKeysAndMouse();
    void settingsAreRemembered();
    void sliceZoomIsKept();
    void clickInOneSliceMovesTheOtherTwo();
    void pencilStrokeInASliceView();
    void boxEraseInASliceView();
    void pencilOnAFaceInThe3DView();
    void boxAndFillInThe3DView();
    void toolsHaveShortcutsAndUndoIsNamed();
    void toolbarHasIconsAndKeepsStill();
    void toolOptionsFollowTheTool();
    void voxelizingAgainAsksFirst();
    void singleViewLayout();
    void firstWindowFitsTheScreen();
    void losingEditsAsksFirst();
    void savedDocumentReopensExactly();
    void failedSaveKeepsTheOldFile();
    void layersInTheDockSaveAndReopen();
    void addMeshAsLayerPlacesItByItsCoordinates();
    void exportLayersAsVolumes();
    void voxelizeLayerAgainFollowsItsMesh();
    void dimOtherLayersInTheViews();
    void recoveryAfterAKill();
    void twoInstancesKeepTheirOwnRecoveryFiles();
    void otherProgramsVdbFilesOpen();
    void brokenVoxFileOpensWithAWarning();
    void newDocumentIsAnEmptyGrid();
    void autosaveIntervalIsAPreference();
    void helpAndVersionNeedNoDisplay();
    void oldSettingsKeepTheInteriorColour();
    void sampleKeepsTheUsersResolution();
    void rasterChoiceFollowsTheBackend();
    void estimateMatchesTheVoxelization();
    void statusLineKeepsItsFigures();
    void slicesTakeKeysWithoutAClick();
    void yUpModelsStandUp();
    void helpMenuShowsTheGuideAndTheKeys();
    void cancelInTheLastStageKeepsTheOldGrid();
    void hoveringMovesNothing();
    void cameraPresetsAndOrthographic();
    void measurementsLeaveTheSettingsAlone();
    void editBenchmarkTimesEventToFrame();
    void cancelBenchmarkPressesInEachPhase();
};

namespace {
/// A window showing the sample at 128, with the Select tool.
/// Waits until the 3D view shows the document's voxels: it builds its faces when it next
/// paints, which on a loaded machine can come after the work is done.
void waitForView(MainWindow &w)
{
    QTRY_VERIFY_WITH_TIMEOUT(w.volumeView()->faceCount() > 0, Timeout);
}

void openSampleWindow(MainWindow &w)
{
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.files()->openSample();
    waitIdle(w);
    QVERIFY(w.document()->hasGrid());
    waitForView(w);
}

/// Shows @p grid (Z up) in @p w, looking straight down in parallel projection, with nothing
/// but the voxels (and the ground, as its option says) drawn.
void showFromAbove(MainWindow &w, VoxelGrid grid, const QString &name)
{
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.document()->setGrid(std::move(grid), name);
    w.document()->setUpAxis(2);
    waitForView(w);
    VolumeView *view = w.volumeView();
    view->setShowBounds(false);
    view->setShowAxes(false);
    view->setShowSlicePlanes(false);
    w.findChild<QAction *>(QStringLiteral("OrthographicAction"))->setChecked(true);
    w.findChild<QAction *>(QStringLiteral("CameraPreset%1").arg(int(VolumeView::Preset::Top)))->trigger();
}

/// A cell of @p view's slice, (u, v) from the slice's lower left corner.
glm::ivec3 sliceCell(SliceView *view, int u, int v)
{
    glm::ivec3 p;
    p[view->axis()] = view->index();
    p[view->axis() == 0 ? 1 : 0] = u;
    p[view->axis() == 2 ? 1 : 2] = v;
    return p;
}
} // namespace

void TestMainWindow::initTestCase()
{
    QStandardPaths::setTestModeEnabled(true);
    QSettings().clear();
    openvdb::initialize();
}

void TestMainWindow::startUpShowsTheSample()
{
    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.files()->openSample();
    waitIdle(w);
    QVERIFY(w.document()->hasGrid());
    QVERIFY(w.document()->grid().voxelCount() > 10000);
    QCOMPARE(std::max({w.document()->grid().spec().dims.x, w.document()->grid().spec().dims.y, w.document()->grid().spec().dims.z}), 128);
    QVERIFY2(w.statusSummary().contains(QLatin1String("voxels")) && w.statusSummary().contains(QLatin1String("triangles")), qPrintable(w.statusSummary()));
    QVERIFY(w.statusSummary().contains(QLatin1String("GPU:")));
}

void TestMainWindow::corruptFileShowsAnErrorAndKeepsRunning()
{
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.files()->openSample();
    waitIdle(w);
    const std::uint64_t before = w.document()->grid().voxelCount();
    const QString bad = test::scratchDir(QStringLiteral("guibad")) + QStringLiteral("/broken.obj");
    QVERIFY(test::writeFile(bad, QByteArray(3000, '\x01')));
    w.files()->openFile(bad);
    waitIdle(w);
    QVERIFY2(w.lastError().contains(QLatin1String("broken.obj")), qPrintable(w.lastError()));
    QMessageBox *box = visibleError(w);
    QVERIFY(box);
    QVERIFY(box->text().contains(QLatin1String("broken.obj")));
    box->accept();
    QVERIFY(w.isVisible());
    QCOMPARE(w.document()->grid().voxelCount(), before); // nothing already done is lost
    // A bad .vdb too.
    const QString badVdb = test::scratchDir(QStringLiteral("guibadvdb")) + QStringLiteral("/broken.vdb");
    QVERIFY(test::writeFile(badVdb, "not a vdb"));
    w.files()->openFile(badVdb);
    waitIdle(w);
    QVERIFY(w.lastError().startsWith(QLatin1String("cannot read")));
    QCOMPARE(w.document()->grid().voxelCount(), before);
    // A mesh that makes assimp abort ends the import helper, not the app.
    const QString crasher = test::scratchDir(QStringLiteral("guicrasher")) + QStringLiteral("/abort.ply");
    QVERIFY(test::writeFile(crasher, "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z junk\n"
                                     "element face 6\nproperty list uchar int vertex_index\nend_header\n0 0 0\n0 0 1\n"));
    w.files()->openFile(crasher);
    waitIdle(w);
    QVERIFY2(w.lastError().contains(QLatin1String("the importer (assimp) crashed on it")), qPrintable(w.lastError()));
    box = visibleError(w);
    QVERIFY(box);
    box->accept();
    QCOMPARE(w.document()->grid().voxelCount(), before);
    // A .vdb on which OpenVDB overflows a heap buffer ends the .vdb helper, not the app.
    w.files()->openFile(QStringLiteral(VOXSMITH_SOURCE_DIR "/tests/hostile/vdb/leaf-byte-9211.vdb"));
    waitIdle(w);
    QVERIFY2(w.lastError().contains(QLatin1String("leaf-byte-9211.vdb: OpenVDB crashed on it (")), qPrintable(w.lastError()));
    box = visibleError(w);
    QVERIFY(box);
    box->accept();
    QVERIFY(w.isVisible());
    QCOMPARE(w.document()->grid().voxelCount(), before);
}

void TestMainWindow::exportAsOtherFormats()
{
    MainWindow w;
    openSampleWindow(w);
    const QString dir = test::scratchDir(QStringLiteral("guiexport"));
    QString filters;
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &filter, bool save) {
        filters = filter;
        return save ? dir + QStringLiteral("/knot.vox") : dir + QStringLiteral("/knot.vox");
    });
    // File > Export As: the file, then the format's options.
    w.exportAsAction()->trigger();
    for (const auto &f : FormatRegistry::all())
        QVERIFY2(filters.contains(f->nameFilter()), qPrintable(filters));
    QDialog *dialog = nullptr;
    QTRY_VERIFY((dialog = w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog"))) && dialog->isVisible());
    auto *up = dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_up"));
    QVERIFY(up);
    QCOMPARE(up->currentData().toString(), QStringLiteral("z")); // MagicaVoxel is Z up; the knot is Z up
    QVERIFY(dialog->findChild<QLineEdit *>(QStringLiteral("ExportOption_palette")));
    for (QLabel *l : dialog->findChildren<QLabel *>())
        QVERIFY2(!l->text().contains(QLatin1String("--")), "no command-line flags in the GUI");
    for (QWidget *wdg : dialog->findChildren<QWidget *>())
        QVERIFY2(!wdg->toolTip().contains(QLatin1String("--")) && !wdg->toolTip().contains(QLatin1String("levelset")), qPrintable(wdg->toolTip()));
    QVERIFY(!up->toolTip().isEmpty());
    up->setCurrentIndex(up->findData(QStringLiteral("y")));
    auto *buttons = dialog->findChild<QDialogButtonBox *>();
    QTest::mouseClick(buttons->button(QDialogButtonBox::Ok), Qt::LeftButton);
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    const Result<VoxelGrid> vox = VoxFormat().read(dir + QStringLiteral("/knot.vox"));
    QVERIFY_OK(vox);
    QCOMPARE(vox->voxelCount(), w.document()->grid().voxelCount());
    const glm::ivec3 d = w.document()->grid().spec().dims;
    const glm::ivec3 extent = vox->activeBounds()->second - vox->activeBounds()->first + 1;
    const glm::ivec3 own = w.document()->grid().activeBounds()->second - w.document()->grid().activeBounds()->first + 1;
    QCOMPARE(extent, glm::ivec3(own.x, own.z, own.y)); // turned Z up -> Y up
    (void)d;
    // The up axis chosen is where the next export to .vox starts; other formats keep theirs.
    w.exportAsAction()->trigger();
    QTRY_VERIFY((dialog = w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog"))) && dialog->isVisible());
    up = dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_up"));
    QCOMPARE(up->currentData().toString(), QStringLiteral("y"));
    QVERIFY2(up->currentText().contains(QLatin1String("Houdini")), qPrintable(up->currentText()));
    QVERIFY2(up->itemText(up->findData(QStringLiteral("z"))).contains(QLatin1String("Blender")), qPrintable(up->itemText(1)));
    dialog->reject();
    QTRY_VERIFY(!w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog")));
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool) { return dir + QStringLiteral("/knot.stl"); });
    w.exportAsAction()->trigger();
    QTRY_VERIFY((dialog = w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog"))) && dialog->isVisible());
    QCOMPARE(dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_up"))->currentData().toString(), QStringLiteral("z"));
    dialog->reject();
    QTRY_VERIFY(!w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog")));
    QSettings().remove(QStringLiteral("exportUpAxis")); // the other tests start from the defaults
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &filter, bool) {
        filters = filter;
        return dir + QStringLiteral("/knot.vox");
    });
    // The document is not changed by an export.
    QVERIFY(!w.isWindowModified());
    // File > Open Voxels reads it back (and lists every format it reads).
    w.openVoxelsAction()->trigger();
    waitIdle(w);
    QVERIFY2(filters.contains(QLatin1String("*.vox")) && filters.contains(QLatin1String("*.binvox")), qPrintable(filters));
    QCOMPARE(w.document()->grid().voxelCount(), vox->voxelCount());
    QCOMPARE(w.document()->upAxis(), 1); // written Y up, and the file says so
    // A mesh export writes its companions; a bad palette is an error box, and no file.
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool) { return dir + QStringLiteral("/bad.vox"); });
    w.exportAsAction()->trigger();
    QTRY_VERIFY((dialog = w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog"))) && dialog->isVisible());
    dialog->findChild<QLineEdit *>(QStringLiteral("ExportOption_palette"))->setText(dir + QStringLiteral("/missing.png"));
    QTest::mouseClick(dialog->findChild<QDialogButtonBox *>()->button(QDialogButtonBox::Ok), Qt::LeftButton);
    waitIdle(w);
    QVERIFY2(w.lastError().contains(QLatin1String("missing.png")), qPrintable(w.lastError()));
    QVERIFY(!QFile::exists(dir + QStringLiteral("/bad.vox")));
}

void TestMainWindow::xSliceFollowsTheUpAxis()
{
    MainWindow w;
    openSampleWindow(w); // Z up
    SliceView *x = w.slicePanel(0)->view();
    QCOMPARE(x->axis(), 0);
    const glm::ivec3 d = w.document()->grid().spec().dims;
    const glm::ivec3 p(x->index(), d.y / 2, d.z / 2);
    auto step = [&](const glm::ivec3 &delta) { return x->centreOf(p + delta) - x->centreOf(p); };
    // Z up: Y runs across the X slice, Z up it.
    QVERIFY(step({0, 1, 0}).x() > 0 && std::abs(step({0, 1, 0}).y()) < 1e-9);
    QVERIFY(step({0, 0, 1}).y() < 0);
    QCOMPARE(x->image().size(), QSize(d.y, d.z));
    // View > Up Axis > Y: the model's Y points up in the X slice too, Z runs across.
    QAction *yUp = w.findChild<QAction *>(QStringLiteral("UpAxisY"));
    QVERIFY(yUp);
    yUp->trigger();
    QCOMPARE(w.document()->upAxis(), 1);
    QVERIFY(step({0, 1, 0}).y() < 0 && std::abs(step({0, 1, 0}).x()) < 1e-9);
    QVERIFY(step({0, 0, 1}).x() > 0);
    QCOMPARE(x->image().size(), QSize(d.z, d.y));
    QCOMPARE(x->image(), SliceView::render(w.document()->grid(), 0, x->index(), 1));
    // Clicks land on the voxel under the mouse, both ways round.
    const glm::ivec3 q = p + glm::ivec3(0, 3, -2);
    QCOMPARE(x->voxelAt(x->centreOf(q).toPoint()), std::optional<glm::ivec3>(q));
    // The Y and Z slices do not change.
    SliceView *z = w.slicePanel(2)->view();
    QVERIFY(z->centreOf(p + glm::ivec3(0, 1, 0)).y() < z->centreOf(p).y());
}

void TestMainWindow::openVoxelizeSliceClickInspect()
{
    MainWindow w;
    w.resize(1300, 850);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    useSoftwareGpu(w, 64);
    const QString model = test::assimpModel(QStringLiteral("Collada/duck.dae"));
    // File > Open Mesh, with the dialog answered by the hook.
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &filter, bool save) {
        return !save && filter.contains(QLatin1String("*.dae")) ? model : QString();
    });
    w.openMeshAction()->trigger();
    waitIdle(w); // loading
    QTRY_VERIFY_WITH_TIMEOUT(w.document()->hasGrid() && !w.isBusy(), Timeout); // voxelizing follows
    const VoxelGrid &grid = w.document()->grid();
    QCOMPARE(grid.metadata().value(QStringLiteral("backend")), QStringLiteral("gpu"));
    QCOMPARE(grid.metadata().value(QStringLiteral("raster")), QStringLiteral("software"));
    QVERIFY(grid.voxelCount() > 1000);

    // Step through slices with Page Up and the slider.
    SliceView *slice = w.slicePanel()->view();
    const int start = slice->index();
    QTest::keyClick(slice, Qt::Key_PageUp);
    QCOMPARE(slice->index(), start + 1);
    QCOMPARE(w.slicePanel()->slider()->value(), start + 1);
    w.slicePanel()->slider()->setValue(start - 3);
    QCOMPARE(slice->index(), start - 3);

    // Click an occupied voxel of this slice: the inspector shows exactly its values.
    std::optional<glm::ivec3> target;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        if (!target && p[slice->axis()] == slice->index())
            target = p;
    });
    QVERIFY(target);
    const QPoint at = slice->centreOf(*target).toPoint();
    QCOMPARE(slice->voxelAt(at), target);
    QTest::mouseMove(slice, at);
    QTest::mouseClick(slice, Qt::LeftButton, {}, at);
    QCOMPARE(w.document()->selection(), target);
    const VoxelAttributes a = *grid.voxel(*target);
    InspectorDock *ins = w.inspector();
    QCOMPARE(ins->field(QStringLiteral("index"))->text(), QStringLiteral("%1, %2, %3").arg(target->x).arg(target->y).arg(target->z));
    QCOMPARE(ins->field(QStringLiteral("state"))->text(), QStringLiteral("occupied"));
    QCOMPARE(ins->field(QStringLiteral("rgba"))->text(), QStringLiteral("%1, %2, %3, %4").arg(a.colour.r).arg(a.colour.g).arg(a.colour.b).arg(a.colour.a));
    QCOMPARE(ins->field(QStringLiteral("samples"))->text(), QString::number(a.samples));
    const glm::dvec3 world = grid.spec().indexToWorld(*target);
    QCOMPARE(ins->field(QStringLiteral("world"))->text(),
             QStringLiteral("%1, %2, %3").arg(world.x, 0, 'g', 6).arg(world.y, 0, 'g', 6).arg(world.z, 0, 'g', 6));
    QCOMPARE(ins->field(QStringLiteral("swatch"))->palette().color(QPalette::Window), QColor(a.colour.r, a.colour.g, a.colour.b));

    // The 3D view picks by ray: clicking where a voxel projects selects a voxel on that ray,
    // and every view shows the same selection.
    VolumeView *view = w.volumeView();
    const QPoint centre(view->width() / 2, view->height() / 2);
    const auto picked = view->pick(centre);
    QVERIFY2(picked, "the duck fills the middle of the view");
    QTest::mouseClick(view, Qt::LeftButton, {}, centre);
    QCOMPARE(w.document()->selection(), picked);
    QVERIFY(grid.isOn(*picked));
    // The slices go to the voxel picked in 3D.
    QCOMPARE(w.document()->cursor(), *picked);
    for (int axis = 0; axis < 3; ++axis)
        QCOMPARE(w.slicePanel(axis)->view()->index(), (*picked)[axis]);
    QCOMPARE(ins->field(QStringLiteral("index"))->text(), QStringLiteral("%1, %2, %3").arg(picked->x).arg(picked->y).arg(picked->z));
}

// After Save wrote duck.vdb, Export VDB suggests another name, and an export over the
// document's own file asks to Save instead: the document is never replaced by an export.
void TestMainWindow::exportDoesNotReplaceTheDocument()
{
    const QString dir = test::scratchDir(QStringLiteral("exportover"));
    const QString model = test::assimpModel(QStringLiteral("Collada/duck.dae"));
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    useSoftwareGpu(w, 32);
    w.files()->openFile(model);
    QTRY_VERIFY_WITH_TIMEOUT(w.document()->hasGrid() && !w.isBusy(), Timeout);
    const QString own = dir + QStringLiteral("/duck.vdb");
    QString suggested;
    QString answer = own;
    w.files()->setFileDialogHook([&](const QString &, const QString &folder, const QString &, bool save) {
        suggested = folder;
        return save ? answer : QString();
    });
    w.saveAsAction()->trigger();
    waitIdle(w);
    QCOMPARE(w.document()->filePath(), own);
    QFile f(own);
    QVERIFY(f.open(QIODevice::ReadOnly));
    const QByteArray saved = f.readAll();
    f.close();
    // The suggestion is not the document's name.
    answer.clear();
    w.exportVdbAction()->trigger();
    QCOMPARE(QFileInfo(suggested).fileName(), QStringLiteral("duck-export.vdb"));
    // Over the document's own file: asked, with what would be lost; Cancel leaves all as it was.
    QStringList asked;
    DocumentActions::Answer reply = DocumentActions::Answer::Cancel;
    w.files()->setConfirmHook([&](const QString &q) { asked << q; return reply; });
    answer = own;
    w.exportVdbAction()->trigger();
    waitIdle(w);
    QCOMPARE(asked.size(), 1);
    QVERIFY2(asked.front().contains(QLatin1String("own file")) && asked.front().contains(QLatin1String("source mesh")), qPrintable(asked.front()));
    QVERIFY(f.open(QIODevice::ReadOnly));
    QCOMPARE(f.readAll(), saved);
    f.close();
    QCOMPARE(w.document()->filePath(), own);
    // Export As to it (another type chosen, then .vdb typed) asks before any options; Save saves.
    std::optional<glm::ivec3> one;
    w.document()->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!one) one = p; });
    QVERIFY(w.document()->paintVoxels({*one}, Rgba8{1, 2, 3, 255}) == 1);
    QVERIFY(w.isWindowModified());
    reply = DocumentActions::Answer::Save;
    w.exportAsAction()->trigger();
    waitIdle(w);
    QCOMPARE(asked.size(), 2);
    QVERIFY(!w.isWindowModified()); // saved, as a document
    QCOMPARE(w.document()->filePath(), own);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
}

void TestMainWindow::exportThroughTheFileMenu()
{
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.files()->openSample();
    waitIdle(w);
    const QString out = test::scratchDir(QStringLiteral("guiexport")) + QStringLiteral("/exported"); // the action adds .vdb
    QString askedFilter;
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &filter, bool save) {
        askedFilter = filter;
        return save ? out : QString();
    });
    w.exportVdbAction()->trigger();
    waitIdle(w);
    QCOMPARE(askedFilter, QStringLiteral("OpenVDB (*.vdb)"));
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    openvdb::io::File file((out + QStringLiteral(".vdb")).toStdString());
    file.open();
    auto density = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("density"));
    auto cd = openvdb::gridPtrCast<openvdb::Vec3SGrid>(file.readGrid("Cd"));
    QVERIFY(density && cd);
    const VoxelGrid &grid = w.document()->grid();
    QCOMPARE(std::uint64_t(density->activeVoxelCount()), grid.voxelCount());
    auto dAcc = density->getConstAccessor();
    auto cAcc = cd->getConstAccessor();
    int wrong = 0;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &a) {
        const openvdb::Coord c(p.x, p.y, p.z);
        const glm::vec4 lin = decodeRgba8(a.colour);
        wrong += !dAcc.isValueOn(c) || cAcc.getValue(c) != openvdb::Vec3s(lin.r, lin.g, lin.b);
    });
    QCOMPARE(wrong, 0);
    const openvdb::Vec3d w0 = density->indexToWorld(openvdb::Coord(0, 0, 0));
    const glm::dvec3 ours = grid.spec().indexToWorld({0, 0, 0});
    QVERIFY(std::abs(w0.x() - ours.x) < 1e-9 && std::abs(w0.z() - ours.z) < 1e-9);
}

void TestMainWindow::hardwareRasterIsDisabledHere()
{
    MainWindow w;
    QComboBox *raster = w.voxelizeDock()->raster();
    const int hw = raster->findData(int(RasterMode::Hardware));
    auto *model = qobject_cast<QStandardItemModel *>(raster->model());
    QVERIFY(model);
    const Result<GLCapabilities> caps = Voxelizer::probeGpu();
    QVERIFY(caps);
    if (caps->hasHardwareConservativeRaster()) {
        QVERIFY(model->item(hw)->isEnabled()); // a GPU that has it offers it
        return;
    }
    QVERIFY(!model->item(hw)->isEnabled());
    QVERIFY2(model->item(hw)->toolTip().contains(QLatin1String("GL_NV_conservative_raster")), qPrintable(model->item(hw)->toolTip()));
    QVERIFY(model->item(hw)->toolTip().contains(QLatin1String("llvmpipe")));
    QVERIFY(model->item(raster->findData(int(RasterMode::Software)))->isEnabled());
}

void TestMainWindow::volumeViewRenders()
{
    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.files()->openSample();
    waitIdle(w);
    VolumeView *view = w.volumeView();
    const QImage img = view->grabFramebuffer();
    QVERIFY(!img.isNull());
    const QColor background(46, 48, 56);
    auto isBackground = [&](QColor c) { return std::abs(c.red() - background.red()) + std::abs(c.green() - background.green()) + std::abs(c.blue() - background.blue()) < 12; };
    // The knot's rainbow around the middle: saturated pixels of at least four of six hue
    // ranges (the slice plane and the box lines alone give one or two)...
    int total = 0;
    int hues[6] = {0, 0, 0, 0, 0, 0};
    for (int y = img.height() / 5; y < 4 * img.height() / 5; y += 3)
        for (int x = img.width() / 5; x < 4 * img.width() / 5; x += 3) {
            const QColor c = img.pixelColor(x, y);
            ++total;
            if (c.saturation() > 120 && c.value() > 60 && !isBackground(c))
                ++hues[std::clamp(c.hue(), 0, 359) / 60];
        }
    int ranges = 0;
    for (int h : hues)
        ranges += h * 200 > total;
    QVERIFY2(ranges >= 4, qPrintable(QStringLiteral("%1 %2 %3 %4 %5 %6 of %7").arg(hues[0]).arg(hues[1]).arg(hues[2]).arg(hues[3]).arg(hues[4]).arg(hues[5]).arg(total)));
    // ...and the background in the corners.
    for (QPoint p : {QPoint(3, 3), QPoint(img.width() - 4, 3)})
        QVERIFY2(isBackground(img.pixelColor(p)), qPrintable(img.pixelColor(p).name()));
    QVERIFY(view->instanceCount() > 0);
    // Translucent overlays (the slice plane) must leave the framebuffer opaque, or a
    // compositing window system shows the window through in odd colours.
    QCOMPARE(img.format(), QImage::Format_RGBA8888);
    int translucent = 0;
    for (int y = 0; y < img.height(); ++y)
        for (int x = 0; x < img.width(); ++x)
            translucent += qAlpha(img.pixel(x, y)) != 255;
    QCOMPARE(translucent, 0);
}

// The 3D view shades the way voxel editors do: corners shut in by neighbours darker (ambient
// occlusion), a line along voxel edges, and a grid on the ground; each can be seen in pixels.
// An edit that empties a block leaves holes in the view's face arrays (until they are
// compacted); the GPU must draw nothing for them. Looking down on an empty corner of the grid
// after a floor there was added and undone, the corner shows the background, as an untouched
// corner does.
void TestMainWindow::editsLeaveNoStrayFaces()
{
    GridSpec spec;
    spec.dims = {16, 16, 16};
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    VoxelAttributes a;
    a.samples = 1;
    a.colour = Rgba8{180, 180, 180, 255};
    grid.setVoxel({12, 12, 12}, a);
    grid.sortBlocks();
    MainWindow w;
    showFromAbove(w, std::move(grid), QStringLiteral("one voxel"));
    VolumeView *view = w.volumeView();
    w.findChild<QAction *>(QStringLiteral("Show_groundGrid"))->setChecked(false);
    auto rgb = [&](const QImage &img, glm::vec3 p) {
        const QPointF s = view->screenPosition(p) * img.devicePixelRatio();
        return img.pixel(int(s.x()), int(s.y())) & 0xffffffu;
    };
    const QImage before = view->grabFramebuffer();
    // A floor of 8 x 8 voxels in the block at the origin, then undone: its rectangles' slots
    // are holes now.
    std::vector<glm::ivec3> floor;
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y)
            floor.push_back({x, y, 0});
    QCOMPARE(w.document()->addVoxels(floor, Rgba8{200, 40, 40, 255}), floor.size());
    QImage img = view->grabFramebuffer();
    QVERIFY(rgb(img, {0.3f, 0.3f, 1.0f}) != rgb(before, {0.3f, 0.3f, 1.0f})); // the floor shows
    w.document()->undoStack()->undo();
    QVERIFY(view->faceBuffer().faces(1).size() > view->faceBuffer().rectangleCount(1)); // holes
    img = view->grabFramebuffer();
    for (const glm::vec3 p : {glm::vec3(0.3f, 0.3f, 1.0f), glm::vec3(0.7f, 0.2f, 1.0f), glm::vec3(4.5f, 4.5f, 1.0f)})
        QCOMPARE(rgb(img, p), rgb(before, p));
}

void TestMainWindow::volumeViewShadesOcclusionEdgesAndGround()
{
    // A grey 16 x 16 floor with one voxel standing on it, Z up.
    GridSpec spec;
    spec.dims = {16, 16, 2};
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    VoxelAttributes a;
    a.samples = 1;
    a.colour = Rgba8{180, 180, 180, 255};
    for (int x = 0; x < 16; ++x)
        for (int y = 0; y < 16; ++y)
            grid.setVoxel({x, y, 0}, a);
    grid.setVoxel({8, 8, 1}, a);
    grid.sortBlocks();
    MainWindow w;
    showFromAbove(w, std::move(grid), QStringLiteral("floor"));
    VolumeView *view = w.volumeView();
    QAction *edges = w.findChild<QAction *>(QStringLiteral("Show_voxelEdges"));
    QAction *ground = w.findChild<QAction *>(QStringLiteral("Show_groundGrid"));
    QVERIFY(edges && ground);
    ground->setChecked(true);
    edges->setChecked(false);
    const float top = 1.0f; // the floor's top
    auto grey = [&](const QImage &img, glm::vec3 p) {
        const QPointF s = view->screenPosition(p) * img.devicePixelRatio();
        return qGray(img.pixel(int(s.x()), int(s.y())));
    };
    // Voxels show at a good size: a voxel is many pixels across.
    QVERIFY2(view->screenPosition({1, 0, top}).x() - view->screenPosition({0, 0, top}).x() > 12.0,
             qPrintable(QString::number(view->screenPosition({1, 0, top}).x() - view->screenPosition({0, 0, top}).x())));
    QImage img = view->grabFramebuffer();
    // Occlusion: the floor right beside the standing voxel is darker than the open floor.
    const int open = grey(img, {12.5f, 4.5f, top}), besideVoxel = grey(img, {9.08f, 8.5f, top});
    QVERIFY2(besideVoxel < open - 12, qPrintable(QStringLiteral("beside %1, open %2").arg(besideVoxel).arg(open)));
    QCOMPARE(grey(img, {4.5f, 12.5f, top}), open); // open floor is even
    // Edges: with lines on, a face's border is darker than its middle; off, the same.
    QCOMPARE(grey(img, {12.03f, 4.5f, top}), open);
    edges->setChecked(true);
    QVERIFY(view->showEdges());
    img = view->grabFramebuffer();
    QVERIFY2(grey(img, {12.03f, 4.5f, top}) < grey(img, {12.5f, 4.5f, top}) - 20,
             qPrintable(QStringLiteral("%1 %2").arg(grey(img, {12.03f, 4.5f, top})).arg(grey(img, {12.5f, 4.5f, top}))));
    // Ground: lines around the model, on the floor's plane, that go with the option.
    auto around = [&](const QImage &im, glm::vec3 p) {
        const QPointF s = view->screenPosition(p) * im.devicePixelRatio();
        int sum = 0;
        for (int dy = -2; dy <= 2; ++dy)
            for (int dx = -2; dx <= 2; ++dx)
                sum += qGray(im.pixel(int(s.x()) + dx, int(s.y()) + dy));
        return sum;
    };
    QVERIFY(view->showGround());
    const int withGround = around(img, {-2.0f, 4.5f, 0.0f});
    ground->setChecked(false);
    QVERIFY(!view->showGround());
    img = view->grabFramebuffer();
    const int without = around(img, {-2.0f, 4.5f, 0.0f});
    QVERIFY2(withGround > without + 25, qPrintable(QStringLiteral("%1 %2").arg(withGround).arg(without)));
}

// On a software rasterizer the moving camera draws a coarse level of at most 60k faces, and full
// detail again once it rests; on a GPU it keeps full detail.
void TestMainWindow::movingViewDrawsWithinItsBudget()
{
    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.files()->overrideResolution(256);
    w.files()->openSample();
    waitIdle(w);
    VolumeView *view = w.volumeView();
    waitForView(w);
    QVERIFY2(view->faceCount() > 60000, qPrintable(QString::number(view->faceCount())));
    // Loading moves the slice, which draws coarse until it rests.
    QTRY_VERIFY(view->grabFramebuffer().width() > 0 && view->drawnFaceCount() == view->faceCount());
    view->setInteracting(true);
    QVERIFY(view->grabFramebuffer().width() > 0);
    if (Voxelizer::isSoftwareRenderer(view->renderer())) {
        QVERIFY2(view->drawnFaceCount() <= 60000 && view->drawnFaceCount() > 0, qPrintable(QString::number(view->drawnFaceCount())));
    } else {
        QCOMPARE(view->drawnFaceCount(), view->faceCount());
    }
    view->setInteracting(false);
    QVERIFY(view->grabFramebuffer().width() > 0);
    QCOMPARE(view->drawnFaceCount(), view->faceCount());
    // Full detail sends only the sides that can face the camera: from a corner, three of six.
    QVERIFY2(view->sentFaceCount() > view->faceCount() / 4 && view->sentFaceCount() < view->faceCount() * 3 / 4,
             qPrintable(QStringLiteral("%1 of %2").arg(view->sentFaceCount()).arg(view->faceCount())));
}

// An edit's frame draws the voxels again only in the screen region the edit can show in, and
// looks as a frame drawn whole does; the slice planes moving and the hover draw no voxels.
void TestMainWindow::editsRedrawOnlyTheirRegion()
{
    MainWindow w;
    openSampleWindow(w); // at 128
    waitForView(w);
    VolumeView *view = w.volumeView();
    Document *doc = w.document();
    QTRY_VERIFY(view->grabFramebuffer().width() > 0 && view->drawnFaceCount() == view->faceCount());
    (void)view->grabFramebuffer();
    QCOMPARE(view->lastVoxelPass(), VolumeView::VoxelPass::None); // nothing changed
    // The slice planes move: lines only.
    doc->setCursor(doc->cursor() + glm::ivec3(1, 1, 1));
    (void)view->grabFramebuffer();
    QCOMPARE(view->lastVoxelPass(), VolumeView::VoxelPass::None);
    // Voxels off and on where the camera sees them, in two places.
    const QPoint centre = view->rect().center();
    const auto hit = view->pick(centre);
    QVERIFY(hit);
    const auto other = view->pick(centre + QPoint(centre.x() / 2, 0));
    QVERIFY(other);
    QVERIFY(doc->eraseVoxels({*hit}) == 1);
    QVERIFY(doc->addVoxels({*other + glm::ivec3(0, 0, 1), *other + glm::ivec3(1, 0, 1)}, Rgba8{30, 200, 40, 255}) > 0);
    const QImage region = view->grabFramebuffer();
    QCOMPARE(view->lastVoxelPass(), VolumeView::VoxelPass::Region);
    QVERIFY2(view->sentFaceCount() * 10 < view->faceCount(), qPrintable(QStringLiteral("%1 of %2").arg(view->sentFaceCount()).arg(view->faceCount())));
    // A frame after it with nothing new shows the kept frame (voxels neither drawn nor shaded).
    QCOMPARE(view->grabFramebuffer(), region);
    QCOMPARE(view->lastVoxelPass(), VolumeView::VoxelPass::None);
    // The same frame drawn whole.
    view->rebuildGeometry();
    const QImage whole = view->grabFramebuffer();
    QCOMPARE(view->lastVoxelPass(), VolumeView::VoxelPass::Full);
    QCOMPARE(region.size(), whole.size());
    int differ = 0;
    for (int y = 0; y < whole.height(); ++y)
        for (int x = 0; x < whole.width(); ++x) {
            const QRgb a = region.pixel(x, y), b = whole.pixel(x, y);
            differ += std::abs(qRed(a) - qRed(b)) + std::abs(qGreen(a) - qGreen(b)) + std::abs(qBlue(a) - qBlue(b)) > 6;
        }
    QVERIFY2(differ == 0, qPrintable(QStringLiteral("%1 pixels differ").arg(differ)));
    // The edit undone shows the voxel again, as a whole frame does.
    doc->undoStack()->undo();
    doc->undoStack()->undo();
    const QImage undone = view->grabFramebuffer();
    QCOMPARE(view->lastVoxelPass(), VolumeView::VoxelPass::Region);
    view->rebuildGeometry();
    QCOMPARE(undone, view->grabFramebuffer());
}

namespace {
/// The mean of each @p k x @p k square's grey levels (a box filter, then every k-th pixel).
std::vector<double> downsampled(const QImage &img, int k, int &w, int &h)
{
    w = img.width() / k, h = img.height() / k;
    std::vector<double> out(std::size_t(w * h), 0.0);
    for (int y = 0; y < h * k; ++y)
        for (int x = 0; x < w * k; ++x)
            out[std::size_t(y / k * w + x / k)] += qGray(img.pixel(x, y)) / double(k * k);
    return out;
}
/// How much of the image is detail finer than three pixels: the mean difference between a
/// pixel's grey level and its 3 x 3 neighbourhood's mean, over the pixels that are not the
/// background (@p background) and not beside it.
double fineDetail(const QImage &img, QRgb background)
{
    double sum = 0.0;
    int n = 0;
    for (int y = 1; y + 1 < img.height(); ++y)
        for (int x = 1; x + 1 < img.width(); ++x) {
            double mean = 0.0;
            bool model = true;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const QRgb c = img.pixel(x + dx, y + dy);
                    model = model && (c & 0xffffffu) != (background & 0xffffffu);
                    mean += qGray(c) / 9.0;
                }
            if (model) {
                sum += std::abs(qGray(img.pixel(x, y)) - mean);
                ++n;
            }
        }
    return n ? sum / n : 0.0;
}
} // namespace

// Voxels much smaller than a pixel alias when each face is shaded as it is (a terrace of faces
// turned two ways makes rings and noise): the 3D view shades them from the surface they make
// instead. The same torus at 512 and at 2048 (cells of 2 voxels, each well under a pixel) then
// looks alike once both are reduced to squares of 8 pixels, and neither is grainy.
void TestMainWindow::distantVoxelsShadeWithoutMoire()
{
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    VolumeView *view = w.volumeView();
    view->setShowBounds(false);
    view->setShowAxes(false);
    view->setShowSlicePlanes(false);
    view->setShowGround(false);
    const TriangleMesh torus = meshgen::torus(1.0, 0.4, 192, 96);
    QImage shots[2];
    for (int i = 0; i < 2; ++i) {
        VoxelizeOptions o;
        o.resolution = i ? 2048 : 512;
        o.backend = Backend::Cpu;
        NullInterrupter none;
        Result<VoxelGrid> grid = Voxelizer::run(torus, o, none);
        QVERIFY(grid);
        w.document()->setGrid(std::move(grid).value(), QStringLiteral("torus"));
        waitForView(w);
        QTRY_VERIFY_WITH_TIMEOUT(view->grabFramebuffer().width() > 0 && view->drawnFaceCount() == view->faceCount(), Timeout);
        shots[i] = view->grabFramebuffer();
    }
    const QRgb background = shots[0].pixel(2, 2);
    int dw = 0, dh = 0;
    const std::vector<double> a = downsampled(shots[0], 8, dw, dh), b = downsampled(shots[1], 8, dw, dh);
    double differ = 0.0;
    int model = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::abs(a[i] - qGray(background)) > 2 || std::abs(b[i] - qGray(background)) > 2) {
            differ += std::abs(a[i] - b[i]);
            ++model;
        }
    differ /= std::max(1, model);
    const double fine512 = fineDetail(shots[0], background), fine2048 = fineDetail(shots[1], background);
    const QString figures = QStringLiteral("mean difference %1 grey levels in %2 squares; fine detail %3 at 512, %4 at 2048")
                                .arg(differ, 0, 'f', 1).arg(model).arg(fine512, 0, 'f', 1).arg(fine2048, 0, 'f', 1);
    qInfo("%s", qPrintable(figures));
    // Bounds: reduced to squares of 8 pixels the two differ by about 2 grey levels of 255 (6 is
    // well short of what a different picture gives: half a model's shade or its shape moved);
    // each face shaded on its own left fine detail of about 15.5 at both sizes, shaded from the
    // surface it is about 3 (the torus's outline and tessellation), so 6 tells the two apart.
    QVERIFY2(model > 500, qPrintable(figures));
    QVERIFY2(differ < 6.0, qPrintable(figures));
    QVERIFY2(fine2048 < 6.0 && fine512 < 6.0, qPrintable(figures));
}

// A big grid arrives with its cells and coarse levels only: the first frame shows the coarse
// level at once, the faces come from a thread of the view's, and edits made meanwhile show in
// them as a rebuild would have them.
void TestMainWindow::bigGridsShowCoarseFirst()
{
    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    VolumeView *view = w.volumeView();
    NullInterrupter none;
    VoxelizeOptions o;
    o.resolution = 256;
    o.backend = Backend::Cpu;
    Result<VoxelGrid> made = Voxelizer::run(meshgen::torus(1.0, 0.4, 96, 48), o, none);
    QVERIFY(made);
    const VoxelGrid &grid = made.value();
    // A rest budget a third of what shows: cells of 2 voxels, as a 2048 grid gets them.
    const std::uint64_t budget = FaceBuffer::exposedEstimate(grid) / 3;
    const auto data = VolumeView::prepare(grid, view->movingBudget(), budget, nullptr, true);
    QVERIFY(data->big() && data->facesPending && data->faces.faceCount() == 0 && !data->levels.empty());
    const std::size_t coarsest = data->levels.back().instances.size(), finest = data->levels.front().instances.size();
    view->adopt(data); // the view takes what it holds
    w.document()->setGrid(VoxelGrid(grid), QStringLiteral("torus"));
    QVERIFY(view->grabFramebuffer().width() > 0);
    QVERIFY2(view->drawnFaceCount() >= coarsest && view->drawnFaceCount() <= finest, qPrintable(QString::number(view->drawnFaceCount()))); // a coarse level
    // An edit while the faces may still be built.
    glm::ivec3 on(0);
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { on = p; });
    QVERIFY(w.document()->editBox(EditorState::Mode::Erase, on - 6, on + 6, Rgba8{}) > 20);
    QTRY_VERIFY_WITH_TIMEOUT(view->faceCount() > 0, Timeout);
    const CellGrid cells(w.document()->grid(), 2);
    FaceBuffer expected;
    expected.rebuild(cells.cells());
    QVERIFY(view->faceBuffer().sortedFaces() == expected.sortedFaces());
    QTRY_VERIFY_WITH_TIMEOUT(view->grabFramebuffer().width() > 0 && view->drawnFaceCount() == view->faceCount(), Timeout);
}

void TestMainWindow::meshOutlineFollowsTheSlice()
{
    // The sample's plate is a box: every slice through it along Z cuts its four side walls,
    // and the outline's segments lie on the plate's sides; slices above it cut the knot only.
    MainWindow w;
    w.show();
    w.files()->openSample();
    waitIdle(w);
    SlicePanel *panel = w.slicePanel();
    SliceView *view = panel->view();
    panel->outlineBox()->setChecked(true);
    QVERIFY(view->showMeshOutline());
    const GridSpec &spec = w.document()->grid().spec();
    const int plateZ = spec.voxelAt(glm::dvec3(0.0, 0.0, -1.75)).z; // inside the plate
    view->setIndex(plateZ);
    const auto &cut = view->meshOutline();
    QVERIFY(!cut.empty());
    const glm::dvec3 lo = spec.worldToIndex(glm::dvec3(-3.4, -3.4, 0.0)), hi = spec.worldToIndex(glm::dvec3(3.4, 3.4, 0.0));
    int onWalls = 0;
    for (const QLineF &l : cut) {
        auto near = [](double a, double b) { return std::abs(a - b) < 1e-3; };
        for (QPointF p : {l.p1(), l.p2()})
            onWalls += near(p.x(), lo.x) || near(p.x(), hi.x) || near(p.y(), lo.y) || near(p.y(), hi.y);
    }
    QVERIFY2(onWalls >= 8, qPrintable(QString::number(onWalls))); // the plate's four walls, two triangles each
    view->setIndex(spec.voxelAt(glm::dvec3(0.0, 0.0, 0.9)).z); // through the knot, above the plate
    for (const QLineF &l : view->meshOutline())
        QVERIFY(l.x1() > lo.x + 1.0 && l.x1() < hi.x - 1.0);
    view->repaint(); // and it paints
}

void TestMainWindow::deleteVoxelIsUndoable()
{
    MainWindow w;
    w.show();
    w.files()->openSample();
    waitIdle(w);
    Document *doc = w.document();
    std::optional<glm::ivec3> target;
    doc->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!target) target = p; });
    doc->select(target);
    const std::uint64_t before = doc->grid().voxelCount();
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    w.volumeView()->setFocus();
    QTest::keyClick(w.volumeView(), Qt::Key_Delete); // Edit > Delete's shortcut, with nothing selected
    QCOMPARE(doc->grid().voxelCount(), before - 1);
    QVERIFY(!doc->grid().isOn(*target));
    doc->undoStack()->undo();
    QCOMPARE(doc->grid().voxelCount(), before);
    QVERIFY(doc->grid().isOn(*target));
    doc->undoStack()->redo();
    QVERIFY(!doc->grid().isOn(*target));
}

void TestMainWindow::selectionThroughMenusKeysAndMouse()
{
    MainWindow w;
    openSampleWindow(w);
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    Document *doc = w.document();
    SliceView *z = w.slicePanel(2)->view();
    z->setFocus();
    const std::uint64_t voxels = doc->grid().voxelCount();
    const QImage plain = z->grab().toImage();
    // Ctrl+A selects every voxel: the status line counts them and the slice shows them.
    QTest::keyClick(z, Qt::Key_A, Qt::ControlModifier);
    QCOMPARE(doc->selectedCells().count(), voxels);
    QVERIFY2(w.statusSummary().contains(QStringLiteral("%1 voxels selected").arg(QLocale().toString(qulonglong(voxels)))), qPrintable(w.statusSummary()));
    QVERIFY(z->grab().toImage() != plain);
    // Esc drops it.
    QTest::keyClick(z, Qt::Key_Escape);
    QVERIFY(doc->selectedCells().empty());
    QVERIFY(!w.statusSummary().contains(QLatin1String("selected")));
    // The Select tool in Box mode (from its options bar): a rectangle dragged in the slice.
    w.toolAction(QStringLiteral("select"))->trigger();
    auto *mode = w.findChild<QComboBox *>(QStringLiteral("SelectMode"));
    QVERIFY(mode && mode->isVisible());
    mode->setCurrentIndex(mode->findData(int(EditorState::SelectMode::Box)));
    QCOMPARE(w.editorState()->selectMode(), EditorState::SelectMode::Box);
    std::optional<glm::ivec3> on;
    doc->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        if (!on && p.z == z->index())
            on = p;
    });
    QVERIFY(on);
    const glm::ivec3 a = *on - glm::ivec3(3, 3, 0), b = *on + glm::ivec3(3, 3, 0);
    QTest::mousePress(z, Qt::LeftButton, {}, z->centreOf(a).toPoint());
    QTest::mouseMove(z, z->centreOf(b).toPoint());
    QTest::mouseRelease(z, Qt::LeftButton, {}, z->centreOf(b).toPoint());
    const VoxelMask boxed = doc->selectedCells();
    QVERIFY(boxed.contains(*on));
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Select Box"));
    // The arrow keys move it in the slice's plane, Shift by 8; a move is one undo step.
    QTest::keyClick(z, Qt::Key_Right);
    QVERIFY(doc->selectedCells() == boxed.shifted({1, 0, 0}));
    QTest::keyClick(z, Qt::Key_Up, Qt::ShiftModifier);
    QVERIFY(doc->selectedCells() == boxed.shifted({1, 8, 0}));
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Move"));
    QTest::keyClick(z, Qt::Key_Z, Qt::ControlModifier);
    QTest::keyClick(z, Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(doc->selectedCells() == boxed);
    // A drag that starts on the selection moves it: the slice shows it where it would land
    // while the button is down, and the release makes the move, one step.
    const int stepsBeforeDrag = doc->undoStack()->count();
    const QImage selected = z->grab().toImage();
    std::optional<glm::ivec3> landing; // a cell the drag brings a selected voxel to, off the selection and the mouse
    boxed.forEach([&](const glm::ivec3 &c) {
        const glm::ivec3 to = c + glm::ivec3(4, 0, 0);
        if (!landing && c.z == z->index() && !boxed.contains(to) && to != *on + glm::ivec3(4, 0, 0))
            landing = to;
    });
    QVERIFY(landing);
    const QPoint landingPixel = z->centreOf(*landing).toPoint();
    QTest::mousePress(z, Qt::LeftButton, {}, z->centreOf(*on).toPoint());
    QTest::mouseMove(z, z->centreOf(*on + glm::ivec3(4, 0, 0)).toPoint());
    QVERIFY(z->grab().toImage().pixel(landingPixel) != selected.pixel(landingPixel));
    QCOMPARE(doc->undoStack()->count(), stepsBeforeDrag); // nothing moved yet
    QTest::mouseMove(z, z->centreOf(*on + glm::ivec3(5, 2, 0)).toPoint());
    QTest::mouseRelease(z, Qt::LeftButton, {}, z->centreOf(*on + glm::ivec3(5, 2, 0)).toPoint());
    QVERIFY(doc->selectedCells() == boxed.shifted({5, 2, 0}));
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Move"));
    QTest::keyClick(z, Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(doc->selectedCells() == boxed);
    // Copy, Delete, Paste through the system clipboard: the voxels come back where they were.
    const std::uint64_t before = doc->grid().voxelCount();
    QTest::keyClick(z, Qt::Key_C, Qt::ControlModifier);
    QVERIFY(QApplication::clipboard()->mimeData()->hasFormat(QString::fromLatin1(Document::ClipboardMime)));
    QTest::keyClick(z, Qt::Key_Delete);
    QCOMPARE(doc->grid().voxelCount(), before - boxed.count());
    QTest::keyClick(z, Qt::Key_V, Qt::ControlModifier);
    QCOMPARE(doc->grid().voxelCount(), before);
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Paste"));
    // The paste floats (the status line says how to place it): Esc takes it away, and a
    // second paste stays once another step places it.
    QVERIFY(doc->isFloating());
    QVERIFY2(w.statusSummary().contains(QLatin1String("float")), qPrintable(w.statusSummary()));
    QTest::keyClick(z, Qt::Key_Escape);
    QCOMPARE(doc->grid().voxelCount(), before - boxed.count());
    QTest::keyClick(z, Qt::Key_V, Qt::ControlModifier);
    QTest::keyClick(z, Qt::Key_Right); // moves the floating paste: still one step
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Paste"));
    QTest::keyClick(z, Qt::Key_Left);
    QCOMPARE(doc->grid().voxelCount(), before);
    w.findChild<QAction *>(QStringLiteral("PaintSelectionAction"))->trigger(); // places it
    QVERIFY(!doc->isFloating());
    QVERIFY(!w.statusSummary().contains(QLatin1String("float")));
    // Model > Turn Z with nothing selected turns the whole model and its grid.
    QTest::keyClick(z, Qt::Key_A, Qt::ControlModifier | Qt::ShiftModifier); // Select None
    QVERIFY(doc->selectedCells().empty());
    const glm::ivec3 dims = doc->grid().spec().dims;
    w.findChild<QAction *>(QStringLiteral("TurnZAction"))->trigger();
    QCOMPARE(doc->grid().spec().dims, glm::ivec3(dims.y, dims.x, dims.z));
    QCOMPARE(doc->grid().voxelCount(), before);
    // Model > Crop to Selection: the grid shrinks to the selection's box.
    doc->changeSelection(doc->occupiedInBox(glm::ivec3(2), glm::ivec3(40)), Document::SelectOp::Replace, QStringLiteral("Select"));
    const auto kept = doc->selectedCells().bounds();
    QVERIFY(kept);
    w.findChild<QAction *>(QStringLiteral("CropAction"))->trigger();
    QCOMPARE(doc->grid().spec().dims, kept->second - kept->first + 1);
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Crop"));
    // Paste with nothing of ours on the clipboard says so.
    QApplication::clipboard()->setText(QStringLiteral("not voxels"));
    w.findChild<QAction *>(QStringLiteral("PasteAction"))->trigger();
    QVERIFY(w.lastError().contains(QLatin1String("no voxels copied")));
}

void TestMainWindow::settingsAreRemembered()
{
    {
        MainWindow w;
        w.voxelizeDock()->resolution()->setValue(321);
        w.volumeView()->orbit(50.0f, 10.0f); // the camera's angle, and the projection
        w.findChild<QAction *>(QStringLiteral("OrthographicAction"))->setChecked(true);
        const QPointF angles = w.volumeView()->cameraAngles();
        w.close();
        MainWindow again;
        QCOMPARE(again.voxelizeDock()->resolution()->value(), 321);
        QCOMPARE(again.volumeView()->cameraAngles(), angles);
        QVERIFY(again.volumeView()->isOrthographic());
        again.findChild<QAction *>(QStringLiteral("OrthographicAction"))->setChecked(false);
        again.close();
    }
    QSettings().remove(QStringLiteral("camera")); // the other tests start from the default view
}

// A slice view's zoom and pan stay when the model is voxelized again at the same size and at
// the next start with the same grid; a grid of another size is fitted.
void TestMainWindow::sliceZoomIsKept()
{
    auto zoomIn = [](SliceView *v) {
        QWheelEvent e(QPointF(v->width() / 3.0, v->height() / 3.0), v->mapToGlobal(QPointF(v->width() / 3.0, v->height() / 3.0)), QPoint(),
                      QPoint(0, 240), Qt::NoButton, Qt::ControlModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(v, &e);
    };
    double zoom = 0.0;
    QPointF pan;
    {
        MainWindow w;
        openSampleWindow(w);
        SliceView *z = w.slicePanel(2)->view();
        QCOMPARE(z->zoom(), 1.0);
        zoomIn(z);
        QVERIFY(z->zoom() > 1.5 && z->pan() != QPointF(0, 0));
        zoom = z->zoom();
        pan = z->pan();
        const glm::ivec3 dims = w.document()->grid().spec().dims;
        w.files()->overrideResolution(std::max({dims.x, dims.y, dims.z}));
        w.files()->voxelize(); // the same resolution again: the same slice size
        QTRY_VERIFY_WITH_TIMEOUT(!w.isBusy(), Timeout);
        QVERIFY(w.document()->grid().spec().dims == dims);
        QCOMPARE(z->zoom(), zoom);
        QCOMPARE(z->pan(), pan);
        w.close();
    }
    {
        MainWindow again;
        openSampleWindow(again);
        SliceView *z = again.slicePanel(2)->view();
        QCOMPARE(z->zoom(), zoom);
        QCOMPARE(z->pan(), pan);
        QCOMPARE(again.slicePanel(0)->view()->zoom(), 1.0); // the others as they were
        again.files()->overrideResolution(40); // another size: fitted
        again.files()->voxelize();
        QTRY_VERIFY_WITH_TIMEOUT(!again.isBusy() && again.document()->grid().spec().dims.x == 40, Timeout);
        QCOMPARE(z->zoom(), 1.0);
        QCOMPARE(z->pan(), QPointF(0, 0));
        again.close();
    }
    QSettings().remove(QStringLiteral("sliceZoom")); // the other tests start fitted
}

void TestMainWindow::clickInOneSliceMovesTheOtherTwo()
{
    MainWindow w;
    openSampleWindow(w);
    SliceView *z = w.slicePanel(2)->view(), *x = w.slicePanel(0)->view(), *y = w.slicePanel(1)->view();
    QCOMPARE(x->axis(), 0);
    QCOMPARE(y->axis(), 1);
    const glm::ivec3 target = sliceCell(z, 37, 81);
    QVERIFY(x->index() != 37 && y->index() != 81);
    QTest::mouseClick(z, Qt::LeftButton, {}, z->centreOf(target).toPoint());
    QCOMPARE(w.document()->cursor(), target);
    QCOMPARE(x->index(), 37);
    QCOMPARE(y->index(), 81);
    QCOMPARE(w.slicePanel(0)->slider()->value(), 37);
    // Stepping a slice moves the cursor, and the views across it follow on their lines.
    QTest::keyClick(x, Qt::Key_PageUp);
    QCOMPARE(w.document()->cursor().x, 38);
    QCOMPARE(z->index(), target.z);
    x->repaint();
    y->repaint();
    z->repaint();
    // Other tools act on the click instead: the Eyedropper takes a colour, the cursor stays.
    std::optional<glm::ivec3> on;
    w.document()->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        if (!on && p.z == z->index() && p.x != w.document()->cursor().x)
            on = p;
    });
    QVERIFY(on);
    const glm::ivec3 cursor = w.document()->cursor();
    w.toolAction(QStringLiteral("eyedropper"))->trigger();
    QTest::mouseClick(z, Qt::LeftButton, {}, z->centreOf(*on).toPoint());
    QCOMPARE(w.editorState()->colour(), w.document()->grid().voxel(*on)->colour);
    QCOMPARE(w.document()->cursor(), cursor);
}

void TestMainWindow::pencilStrokeInASliceView()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    SliceView *z = w.slicePanel(2)->view();
    // A slice above the knot is empty: a stroke there adds exactly what it crossed.
    z->setIndex(z->sliceCount() - 2);
    const std::uint64_t before = doc->grid().voxelCount();
    const int steps = doc->undoStack()->count();
    w.toolAction(QStringLiteral("pencil"))->trigger();
    QCOMPARE(w.editorState()->tool(), QStringLiteral("pencil"));
    const Rgba8 colour{12, 200, 34, 255};
    w.editorState()->setColour(colour);
    // Press at (10, 20), move fast to (60, 20) in two events, then up to (60, 50): the stroke
    // is interpolated between events.
    const glm::ivec3 a = sliceCell(z, 10, 20), b = sliceCell(z, 60, 20), c = sliceCell(z, 60, 50);
    VolumeView *view = w.volumeView();
    QTRY_VERIFY(view->grabFramebuffer().width() > 0 && view->drawnFaceCount() == view->faceCount());
    int frames = 0;
    connect(view, &VolumeView::frameSwapped, &w, [&] { ++frames; });
    QTest::mousePress(z, Qt::LeftButton, {}, z->centreOf(a).toPoint());
    QTest::mouseMove(z, z->centreOf(sliceCell(z, 35, 20)).toPoint());
    // The 3D view follows the stroke as it goes (it does not wait for the release), drawing
    // only the region the stroke changed.
    QTRY_VERIFY(frames > 0);
    QCOMPARE(view->lastVoxelPass(), VolumeView::VoxelPass::Region);
    QVERIFY(doc->inStroke());
    QTest::mouseMove(z, z->centreOf(b).toPoint());
    QTest::mouseMove(z, z->centreOf(c).toPoint());
    QTest::mouseRelease(z, Qt::LeftButton, {}, z->centreOf(c).toPoint());
    QCOMPARE(doc->grid().voxelCount(), before + 51 + 30);
    for (int u = 10; u <= 60; ++u)
        QCOMPARE(doc->grid().voxel(sliceCell(z, u, 20))->colour, colour);
    for (int v = 20; v <= 50; ++v)
        QVERIFY(doc->grid().isOn(sliceCell(z, 60, v)));
    QCOMPARE(doc->undoStack()->count(), steps + 1); // one stroke, one step
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Pencil"));
    // The view shows it: the slice image has the colour where the stroke went.
    QCOMPARE(z->image().pixel(35, z->image().height() - 1 - 20), qRgb(12, 200, 34));
    doc->undoStack()->undo();
    QCOMPARE(doc->grid().voxelCount(), before);
    QVERIFY(!doc->grid().isOn(a));
    QCOMPARE(z->image(), SliceView::render(doc->grid(), 2, z->index(), doc->upAxis()));
    // Brush sizes, mirror and the band a wide brush covers are the tools' (test_tools).
}

void TestMainWindow::boxEraseInASliceView()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    SliceView *z = w.slicePanel(2)->view();
    const VoxelGrid start = doc->grid();
    w.toolAction(QStringLiteral("box"))->trigger();
    w.editorState()->setBoxMode(EditorState::Mode::Erase);
    w.editorState()->setBoxDepth(2);
    const glm::ivec3 a = sliceCell(z, 20, 30), b = sliceCell(z, 90, 100);
    int inside = 0;
    start.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        inside += p.x >= 20 && p.x <= 90 && p.y >= 30 && p.y <= 100 && p.z >= a.z && p.z <= a.z + 1;
    });
    QVERIFY(inside > 50);
    QTest::mousePress(z, Qt::LeftButton, {}, z->centreOf(a).toPoint());
    QTest::mouseMove(z, z->centreOf(sliceCell(z, 50, 60)).toPoint());
    QTest::mouseMove(z, z->centreOf(b).toPoint());
    QTest::mouseRelease(z, Qt::LeftButton, {}, z->centreOf(b).toPoint());
    QCOMPARE(doc->grid().voxelCount(), start.voxelCount() - std::uint64_t(inside));
    QVERIFY(!doc->grid().isOn(a) && !doc->grid().isOn(b));
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Box Erase"));
    // Which voxels a box takes, and its undo, are the Box tool's (test_tools).
}

void TestMainWindow::pencilOnAFaceInThe3DView()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    VolumeView *view = w.volumeView();
    const QPoint centre(view->width() / 2, view->height() / 2);
    const auto hit = view->pickFace(centre);
    QVERIFY2(hit, "the sample fills the middle of the view");
    const glm::ivec3 added = hit->voxel + hit->normal;
    QVERIFY(!doc->grid().isOn(added));
    QCOMPARE(glm::abs(hit->normal.x) + glm::abs(hit->normal.y) + glm::abs(hit->normal.z), 1);
    w.toolAction(QStringLiteral("pencil"))->trigger();
    const std::uint64_t before = doc->grid().voxelCount();
    const std::size_t faces = view->faceCount();
    QTest::mouseClick(view, Qt::LeftButton, {}, centre);
    QCOMPARE(doc->grid().voxelCount(), before + 1);
    QVERIFY(doc->grid().isOn(added)); // on the face, towards the camera
    QCOMPARE(doc->grid().voxel(added)->colour, w.editorState()->colour());
    view->renderNow();
    // The view's faces were updated in place, and are those of a full rebuild, the new voxel's included.
    FaceBuffer full;
    full.rebuild(doc->grid());
    QVERIFY(view->faceBuffer().sortedFaces() == full.sortedFaces());
    const auto drawn = view->faceBuffer().sortedFaces();
    QVERIFY(std::any_of(drawn.begin(), drawn.end(), [&](const FaceBuffer::VoxelFace &f) { return f.voxel == added; }));
    QVERIFY2(view->pickFace(centre)->voxel == added, "the new voxel is what the mouse now hits");
    doc->undoStack()->undo();
    QVERIFY(!doc->grid().isOn(added));
    QCOMPARE(view->faceBuffer().faceCount(), faces);
    // Erase in 3D removes what is under the mouse; Eyedropper takes its colour.
    w.toolAction(QStringLiteral("eyedropper"))->trigger();
    QTest::mouseClick(view, Qt::LeftButton, {}, centre);
    QCOMPARE(w.editorState()->colour(), doc->grid().voxel(hit->voxel)->colour);
    w.toolAction(QStringLiteral("erase"))->trigger();
    QTest::mouseClick(view, Qt::LeftButton, {}, centre);
    QVERIFY(!doc->grid().isOn(hit->voxel));
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Erase"));
}

void TestMainWindow::boxAndFillInThe3DView()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    VolumeView *view = w.volumeView();
    const QPoint p1(view->width() / 2, view->height() / 2), p2 = p1 + QPoint(view->width() / 8, view->height() / 10);
    const auto a = view->pick(p1), b = view->pick(p2);
    QVERIFY(a && b && *a != *b);
    // Box, Paint: two clicks pick the corners; every occupied voxel between them is painted.
    w.toolAction(QStringLiteral("box"))->trigger();
    w.editorState()->setBoxMode(EditorState::Mode::Paint);
    const Rgba8 colour{7, 77, 177, 255};
    w.editorState()->setColour(colour);
    const VoxelGrid start = doc->grid();
    const auto corner = [&w] { return w.toolBox()->current()->preview().corner; };
    QTest::mouseClick(view, Qt::LeftButton, {}, p1);
    QCOMPARE(corner(), a);
    QCOMPARE(doc->grid().voxelCount(), start.voxelCount()); // nothing yet
    QTest::mouseClick(view, Qt::LeftButton, {}, p2);
    QVERIFY(!corner());
    const glm::ivec3 lo = glm::min(*a, *b), hi = glm::max(*a, *b);
    int painted = 0;
    bool right = true;
    start.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &v) {
        const bool in = glm::all(glm::greaterThanEqual(p, lo)) && glm::all(glm::lessThanEqual(p, hi));
        const Rgba8 now = doc->grid().voxel(p)->colour;
        painted += in;
        right = right && (in ? now == colour : now == v.colour);
    });
    QVERIFY(painted >= 2);
    QVERIFY(right);
    QCOMPARE(doc->grid().voxelCount(), start.voxelCount());
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Box Paint"));
    // Esc forgets a first corner.
    QTest::mouseClick(view, Qt::LeftButton, {}, p1);
    QVERIFY(corner());
    w.findChild<QAction *>(QStringLiteral("ClearSelectionAction"))->trigger(); // Esc
    QVERIFY(!corner());
    // Fill, Erase, 26 neighbours: the part of the model connected to the clicked voxel goes.
    w.toolAction(QStringLiteral("fill"))->trigger();
    w.editorState()->setFillMode(EditorState::Mode::Erase);
    w.editorState()->setFillConnectivity(26);
    w.editorState()->setFillTolerance(-1); // any colour (the default is the clicked one's)
    const auto seed = view->pick(p1);
    const std::size_t region = edit::floodFill(doc->grid(), *seed, {26, -1, -1}).size();
    QVERIFY(region > 100);
    const std::uint64_t before = doc->grid().voxelCount();
    QTest::mouseClick(view, Qt::LeftButton, {}, p1);
    QCOMPARE(doc->grid().voxelCount(), before - region);
    QVERIFY(!doc->grid().isOn(*seed));
    doc->undoStack()->undo();
    QCOMPARE(doc->grid().voxelCount(), before);
}

void TestMainWindow::toolbarHasIconsAndKeepsStill()
{
    MainWindow w;
    openSampleWindow(w);
    auto *bar = w.findChild<QToolBar *>(QStringLiteral("ToolsBar"));
    QVERIFY(bar);
    // Every tool in the registry is in the Tools menu and the toolbar, with an icon that draws
    // (our SVGs: the Qt SVG module must be there).
    QList<QAction *> actions;
    for (const ToolInfo &t : toolRegistry()) {
        QAction *a = w.toolAction(t.id);
        QVERIFY2(a, qPrintable(t.id));
        QVERIFY2(bar->actions().contains(a), qPrintable(t.id));
        const QImage icon = a->icon().pixmap(24, 24).toImage();
        QVERIFY2(!icon.isNull(), qPrintable(t.id));
        int inked = 0;
        for (int y = 0; y < icon.height(); ++y)
            for (int x = 0; x < icon.width(); ++x)
                inked += qAlpha(icon.pixel(x, y)) > 128;
        QVERIFY2(inked > 40, qPrintable(QStringLiteral("%1: %2 pixels drawn").arg(t.id).arg(inked)));
        actions << a;
    }
    actions << w.findChild<QAction *>(QStringLiteral("UndoAction")) << w.findChild<QAction *>(QStringLiteral("RedoAction"));
    auto places = [&] {
        QList<QRect> r;
        for (QAction *a : actions)
            r << bar->widgetForAction(a)->geometry();
        return r;
    };
    QCoreApplication::processEvents();
    const QList<QRect> before = places();
    // An edit names itself in Undo's text; the buttons stay where they were.
    std::optional<glm::ivec3> v;
    w.document()->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!v) v = p; });
    w.document()->paintVoxels({*v}, Rgba8{1, 2, 3, 255});
    QCOMPARE(w.findChild<QAction *>(QStringLiteral("UndoAction"))->text().remove(QLatin1Char('&')), QStringLiteral("Undo Paint"));
    QCoreApplication::processEvents();
    QCOMPARE(places(), before);
    w.document()->undoStack()->undo();
    QCoreApplication::processEvents();
    QCOMPARE(places(), before);
}

void TestMainWindow::toolOptionsFollowTheTool()
{
    // Each tool shows its own options and only those; the brush tools share one set.
    MainWindow w;
    openSampleWindow(w);
    auto visible = [&w](const char *name) {
        auto *bar = w.findChild<QToolBar *>(QStringLiteral("ToolOptionsBar"));
        for (QAction *a : bar->actions())
            if (auto *widget = bar->widgetForAction(a); widget && widget->objectName() == QLatin1String(name))
                return a->isVisible();
        for (QAction *a : bar->actions())
            if (a->objectName() == QLatin1String(name))
                return a->isVisible();
        qFatal("no option %s", name);
    };
    const struct { const char *tool; bool brush, box, fill; } rows[] = {
        {"select", false, false, false}, {"pencil", true, false, false}, {"erase", true, false, false}, {"paint", true, false, false},
        {"box", false, true, false},     {"fill", false, false, true},   {"eyedropper", false, false, false},
    };
    for (const auto &r : rows) {
        w.toolAction(QString::fromLatin1(r.tool))->trigger();
        QVERIFY2(visible("BrushSize") == r.brush && visible("MirrorX") == r.brush, r.tool);
        QVERIFY2(visible("BoxMode") == r.box && visible("BoxDepth") == r.box, r.tool);
        QVERIFY2(visible("FillMode") == r.fill && visible("FillInPlane") == r.fill, r.tool);
    }
    QCOMPARE(w.findChildren<QSpinBox *>(QStringLiteral("BrushSize")).size(), 1);
    // The options and the state follow each other.
    auto *size = w.findChild<QSpinBox *>(QStringLiteral("BrushSize"));
    w.editorState()->setBrushSize(1);
    QCOMPARE(size->text(), QStringLiteral("1 voxel")); // counts read right
    w.editorState()->setBrushSize(7);
    QCOMPARE(size->value(), 7);
    QCOMPARE(size->text(), QStringLiteral("7 voxels"));
    size->setValue(12);
    QCOMPARE(w.editorState()->brushSize(), 12);
    auto *mode = w.findChild<QComboBox *>(QStringLiteral("BoxMode"));
    mode->setCurrentIndex(mode->findData(int(EditorState::Mode::Erase)));
    QCOMPARE(w.editorState()->boxMode(), EditorState::Mode::Erase);
}

void TestMainWindow::toolsHaveShortcutsAndUndoIsNamed()
{
    MainWindow w;
    openSampleWindow(w);
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    w.volumeView()->setFocus();
    const std::pair<Qt::Key, const char *> keys[] = {{Qt::Key_P, "pencil"}, {Qt::Key_E, "erase"}, {Qt::Key_B, "paint"}, {Qt::Key_R, "box"},
                                                     {Qt::Key_G, "fill"}, {Qt::Key_I, "eyedropper"}, {Qt::Key_V, "select"}};
    for (const auto &[key, name] : keys) {
        const QString tool = QString::fromLatin1(name);
        QTest::keyClick(w.volumeView(), key);
        QCOMPARE(w.editorState()->tool(), tool);
        QCOMPARE(w.toolBox()->current()->objectName(), tool);
        QVERIFY(w.toolAction(tool)->isChecked());
        QVERIFY2(w.toolAction(tool)->toolTip().contains(QStringLiteral("(%1)").arg(QKeySequence(key).toString())), qPrintable(w.toolAction(tool)->toolTip()));
    }
    QTest::keyClick(w.volumeView(), Qt::Key_BracketRight);
    QTest::keyClick(w.volumeView(), Qt::Key_BracketRight);
    QCOMPARE(w.editorState()->brushSize(), 3);
    // Paint a voxel through the document; the Edit menu's actions say what they undo.
    std::optional<glm::ivec3> v;
    w.document()->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!v) v = p; });
    w.document()->paintVoxels({*v}, Rgba8{1, 2, 3, 255});
    QAction *undo = w.findChild<QAction *>(QStringLiteral("UndoAction"));
    QVERIFY(undo);
    QCOMPARE(undo->text().remove(QLatin1Char('&')), QStringLiteral("Undo Paint"));
    QTest::keyClick(w.volumeView(), Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(!w.document()->hasEdits());
    QTest::keyClick(w.volumeView(), Qt::Key_Y, Qt::ControlModifier);
    QCOMPARE(w.document()->grid().voxel(*v)->colour, (Rgba8{1, 2, 3, 255}));
    QTest::keyClick(w.volumeView(), Qt::Key_Z, Qt::ControlModifier);
    QTest::keyClick(w.volumeView(), Qt::Key_Z, Qt::ControlModifier | Qt::ShiftModifier);
    QVERIFY(w.document()->hasEdits());
    // The colours dock lists the model's colours; clicking one makes it current and recent.
    QListWidget *model = w.paletteDock()->modelColours();
    QVERIFY(model->count() > 3 && model->count() <= PaletteDock::MaxModelColours);
    const QColor first = model->item(2)->data(Qt::UserRole).value<QColor>();
    QTest::mouseClick(model->viewport(), Qt::LeftButton, {}, model->visualItemRect(model->item(2)).center());
    QCOMPARE(w.editorState()->colour(), (Rgba8{std::uint8_t(first.red()), std::uint8_t(first.green()), std::uint8_t(first.blue()), 255}));
    QCOMPARE(w.paletteDock()->recentColours()->count(), 1);
    // A model colour's context menu replaces it in the model with the current colour.
    const Rgba8 from{std::uint8_t(first.red()), std::uint8_t(first.green()), std::uint8_t(first.blue()), 255};
    const std::uint64_t ofIt = w.document()->withColour(from, PaletteDock::SwatchTolerance).count();
    QVERIFY(ofIt > 0);
    const Rgba8 to{3, 250, 250, 255};
    w.editorState()->setColour(to);
    QCOMPARE(model->currentItem(), model->item(2));
    QVERIFY(model->actions().contains(w.paletteDock()->replaceWithCurrentAction()));
    w.paletteDock()->replaceWithCurrentAction()->trigger();
    QCOMPARE(w.document()->withColour(from, PaletteDock::SwatchTolerance).count(), std::uint64_t(0));
    QCOMPARE(w.document()->withColour(to, 0).count(), ofIt);
    QCOMPARE(w.document()->undoStack()->undoText(), QStringLiteral("Replace Colour"));
}

void TestMainWindow::voxelizingAgainAsksFirst()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    QStringList asked;
    using Answer = DocumentActions::Answer;
    Answer answer = Answer::Cancel;
    w.files()->setConfirmHook([&](const QString &q) { asked << q; return answer; });
    w.files()->voxelize(); // no edits: no question
    waitIdle(w);
    QVERIFY(asked.isEmpty());
    doc->eraseBox({0, 0, 0}, doc->grid().spec().dims);
    QVERIFY(doc->grid().isEmpty());
    w.files()->voxelize(); // Cancel
    waitIdle(w);
    QCOMPARE(asked.size(), 1);
    QVERIFY2(asked[0].contains(QLatin1String("before voxelizing again")), qPrintable(asked[0]));
    QVERIFY(doc->grid().isEmpty());
    QVERIFY(doc->hasEdits());
    // Save: the edits go to a file first (Save As, the dialog answered), then it voxelizes.
    const QString saved = test::scratchDir(QStringLiteral("voxelizeagain")) + QStringLiteral("/erased.vdb");
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool save) { return save ? saved : QString(); });
    answer = Answer::Save;
    w.files()->voxelize();
    waitIdle(w);
    QCOMPARE(asked.size(), 2);
    QVERIFY(!doc->grid().isEmpty());
    QCOMPARE(doc->filePath(), saved);
    QVERIFY(doc->hasEdits()); // the new voxels are not what erased.vdb holds
    {
        NullInterrupter none;
        const Result<VoxelGrid> back = readVdb(saved, QString(), none);
        QVERIFY_OK(back);
        QVERIFY(back->isEmpty());
    }
    // Discard: voxelizes at once.
    doc->eraseBox({0, 0, 0}, doc->grid().spec().dims);
    answer = Answer::Discard;
    w.files()->voxelize();
    waitIdle(w);
    QCOMPARE(asked.size(), 3);
    QVERIFY(!doc->grid().isEmpty());
}

void TestMainWindow::singleViewLayout()
{
    MainWindow w;
    openSampleWindow(w);
    w.setLayout(0);
    QVERIFY(w.slicePanel(0)->isVisible());
    QVERIFY(!w.volumeView()->isVisible() && !w.slicePanel(1)->isVisible() && !w.slicePanel(2)->isVisible());
    QTRY_VERIFY(w.slicePanel(0)->width() > w.width() / 2);
    w.setLayout(-1);
    QVERIFY(w.volumeView()->isVisible() && w.slicePanel(0)->isVisible() && w.slicePanel(1)->isVisible() && w.slicePanel(2)->isVisible());
}

void TestMainWindow::firstWindowFitsTheScreen()
{
    QSettings().clear(); // a first start
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    const QRect avail = w.screen()->availableGeometry();
    QVERIFY2(w.width() >= std::min(1200, avail.width()) && w.height() >= std::min(800, avail.height()),
             qPrintable(QStringLiteral("%1 x %2").arg(w.width()).arg(w.height())));
    QVERIFY(w.width() <= avail.width() && w.height() <= avail.height());
    // Every view gets room.
    QVERIFY(w.volumeView()->height() >= 200 && w.slicePanel(0)->view()->height() >= 150);
    // Every widget in the docks and the slice panels is at least as big as it needs to be
    // (no slider shrunk to its handle, no estimate cut off), but those meant to shrink.
    QApplication::processEvents();
    QStringList cramped;
    for (QWidget *c : w.findChildren<QWidget *>()) {
        // Qt's own parts (dock title buttons, a spin box's line edit) are drawn smaller by design.
        if (!c->isVisible() || qobject_cast<QMenu *>(c) || c->objectName().startsWith(QLatin1String("qt_"))
            || c->sizePolicy().horizontalPolicy() == QSizePolicy::Ignored)
            continue;
        const QSize need = c->minimumSizeHint();
        if (need.isValid() && (c->width() < need.width() || c->height() < need.height()))
            cramped << QStringLiteral("%1 %2x%3 < %4x%5").arg(QString::fromLatin1(c->metaObject()->className()) + QLatin1Char('/') + c->objectName())
                           .arg(c->width()).arg(c->height()).arg(need.width()).arg(need.height());
    }
    QVERIFY2(cramped.isEmpty(), qPrintable(cramped.join(QStringLiteral("; "))));
}

void TestMainWindow::losingEditsAsksFirst()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    QStringList asked;
    using Answer = DocumentActions::Answer;
    Answer answer = Answer::Cancel;
    w.files()->setConfirmHook([&](const QString &q) { asked << q; return answer; });
    QVERIFY(!w.isWindowModified());
    QVERIFY(w.close()); // no edits: closes without a question
    QVERIFY(!w.isVisible());
    QVERIFY(asked.isEmpty());
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    std::optional<glm::ivec3> v;
    doc->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!v) v = p; });
    doc->deleteVoxel(*v);
    QVERIFY(w.isWindowModified()); // the title's "*"
    QVERIFY(w.windowTitle().contains(QLatin1String("[*]")));
    const std::uint64_t count = doc->grid().voxelCount();
    // Cancel: quitting, opening a file, opening the sample and New leave everything as it was.
    QVERIFY(!w.close());
    QVERIFY(w.isVisible());
    w.files()->openFile(test::assimpModel(QStringLiteral("Collada/duck.dae")));
    QVERIFY(!w.isBusy());
    w.files()->openSample();
    QVERIFY(!w.isBusy());
    w.files()->newDocument(32);
    QCOMPARE(asked.size(), 4);
    QVERIFY2(asked[0].contains(QLatin1String("before quitting")), qPrintable(asked[0]));
    QVERIFY(asked[1].contains(QLatin1String("before opening duck.dae")));
    QVERIFY(asked[2].contains(QLatin1String("before opening the sample")));
    QVERIFY(asked[3].contains(QLatin1String("before starting a new document")));
    QCOMPARE(doc->grid().voxelCount(), count);
    QCOMPARE(doc->undoStack()->count(), 1);
    QVERIFY(w.isVisible());
    // Undoing back to the voxelized state is not an edit any more.
    doc->undoStack()->undo();
    QVERIFY(!w.isWindowModified());
    doc->undoStack()->redo();
    QVERIFY(w.isWindowModified());
    // An export is a file for other programs: the document stays unsaved.
    const QString dir = test::scratchDir(QStringLiteral("losingedits"));
    w.files()->exportTo(dir + QStringLiteral("/exported.vdb"));
    waitIdle(w);
    QVERIFY(QFile::exists(dir + QStringLiteral("/exported.vdb")));
    QVERIFY(w.isWindowModified());
    // Save on quit: Save As asks for a name next to the source (the sample has none: a bare
    // name), saves, then the window closes.
    QString suggested;
    w.files()->setFileDialogHook([&](const QString &, const QString &folder, const QString &, bool save) {
        suggested = folder;
        return save ? dir + QStringLiteral("/edited") : QString(); // .vdb is added
    });
    answer = Answer::Save;
    QVERIFY(!w.close()); // not yet: saving runs first
    waitIdle(w);
    QTRY_VERIFY(!w.isVisible());
    QCOMPARE(asked.size(), 5);
    QVERIFY2(asked[4].contains(QLatin1String("1 edit")), qPrintable(asked[4]));
    QVERIFY2(suggested.endsWith(QLatin1String("/Built-in sample.vdb")), qPrintable(suggested));
    QCOMPARE(doc->filePath(), dir + QStringLiteral("/edited.vdb"));
    QVERIFY(!w.isWindowModified());
    QVERIFY2(w.windowTitle().startsWith(QLatin1String("edited.vdb")), qPrintable(w.windowTitle()));
    // Discard: the window closes and nothing is written.
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    const QByteArray before = test::readFile(dir + QStringLiteral("/edited.vdb"));
    doc->addVoxels({*v}, Rgba8{});
    QVERIFY(w.isWindowModified());
    answer = Answer::Discard;
    QVERIFY(w.close());
    QCOMPARE(asked.size(), 6);
    QCOMPARE(test::readFile(dir + QStringLiteral("/edited.vdb")), before);
}

void TestMainWindow::savedDocumentReopensExactly()
{
    const QString dir = test::scratchDir(QStringLiteral("reopen"));
    const QString model = test::assimpModel(QStringLiteral("Collada/duck.dae")); // textured
    VoxelGrid saved;
    QList<Rgba8> recent;
    {
        MainWindow w;
        w.resize(1300, 850);
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        useSoftwareGpu(w, 48);
        w.voxelizeDock()->normals()->setChecked(true);
        w.files()->openFile(model);
        QTRY_VERIFY_WITH_TIMEOUT(w.document()->hasGrid() && !w.isBusy(), Timeout);
        Document *doc = w.document();
        QVERIFY(doc->grid().hasColour() && doc->grid().hasNormals());
        // Edits of every kind: paint, add, erase, in two colours.
        std::vector<glm::ivec3> some;
        doc->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (some.size() < 200) some.push_back(p); });
        w.editorState()->setColour(Rgba8{10, 200, 30, 255});
        QVERIFY(doc->paintVoxels({some.begin(), some.begin() + 100}, w.editorState()->colour()) > 0);
        QVERIFY(doc->eraseVoxels({some.begin() + 100, some.end()}) > 0);
        w.editorState()->setColour(Rgba8{250, 5, 120, 128});
        QVERIFY(doc->editBox(EditorState::Mode::Add, {0, 0, 0}, {3, 3, 3}, w.editorState()->colour()) > 0);
        QVERIFY(w.isWindowModified());
        // Save As suggests a .vdb next to the mesh.
        QString suggested;
        w.files()->setFileDialogHook([&](const QString &, const QString &folder, const QString &filter, bool save) {
            suggested = folder;
            return save && filter.contains(QLatin1String("*.vdb")) ? dir + QStringLiteral("/duck.vdb") : QString();
        });
        w.saveAsAction()->trigger();
        waitIdle(w);
        QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
        QCOMPARE(suggested, QFileInfo(model).absolutePath() + QStringLiteral("/duck.vdb"));
        QVERIFY(!w.isWindowModified());
        QCOMPARE(w.windowTitle(), QStringLiteral("duck.vdb[*] - Voxsmith"));
        // Undoing after the save is a change; redoing back to the saved state is none.
        doc->undoStack()->undo();
        QVERIFY(w.isWindowModified());
        doc->undoStack()->redo();
        QVERIFY(!w.isWindowModified());
        saved = doc->grid();
        recent = w.editorState()->recentColours();
        // Save (Ctrl+S) writes to the same file without asking.
        w.files()->setFileDialogHook([](const QString &, const QString &, const QString &, bool) -> QString {
            qFatal("Save asked for a file name");
            return {};
        });
        QCOMPARE(w.saveAction()->shortcut(), QKeySequence(QKeySequence::Save));
        doc->addVoxels({{5, 5, 5}}, Rgba8{1, 2, 3, 255});
        w.saveAction()->trigger();
        waitIdle(w);
        QVERIFY(!w.isWindowModified());
        doc->undoStack()->undo();
        w.saveAction()->trigger();
        waitIdle(w);
        QVERIFY(!w.isWindowModified());
    }
    // Another window (a new start) opens it: every voxel, colour, normal and sample count,
    // the colours, the settings, the title, and the mesh for Voxelize Again.
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.voxelizeDock()->backend()->setCurrentIndex(w.voxelizeDock()->backend()->findData(int(Backend::Auto)));
    w.files()->openFile(dir + QStringLiteral("/duck.vdb"));
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    compareGrids(saved, w.document()->grid());
    QCOMPARE(w.document()->filePath(), dir + QStringLiteral("/duck.vdb"));
    QCOMPARE(w.windowTitle(), QStringLiteral("duck.vdb[*] - Voxsmith"));
    QVERIFY(!w.isWindowModified());
    QCOMPARE(w.editorState()->colour(), (Rgba8{250, 5, 120, 128}));
    QCOMPARE(w.editorState()->recentColours(), recent);
    QCOMPARE(w.voxelizeDock()->resolution()->value(), 48);
    QCOMPARE(w.voxelizeDock()->raster()->currentData().toInt(), int(RasterMode::Software));
    QCOMPARE(int(w.voxelizeDock()->options().backend), int(Backend::Auto)); // the user's, not the file's "gpu"
    QVERIFY(w.document()->mesh());
    QVERIFY(!w.document()->grid().metadata().contains(QStringLiteral("voxsmith_document"))); // an export is no document
    // The file is an OpenVDB file like any other to other programs.
    openvdb::io::File file((dir + QStringLiteral("/duck.vdb")).toStdString());
    file.open();
    QCOMPARE(std::uint64_t(file.readGrid("density")->activeVoxelCount()), saved.voxelCount());
    QVERIFY(file.hasGrid("Cd") && file.hasGrid("normal"));
}

void TestMainWindow::failedSaveKeepsTheOldFile()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    const QString dir = test::scratchDir(QStringLiteral("failedsave"));
    const QString path = dir + QStringLiteral("/kept.vdb");
    doc->eraseBox({0, 0, 0}, {10, 200, 200});
    w.files()->saveTo(path);
    waitIdle(w);
    QVERIFY(!w.isWindowModified());
    const QByteArray before = test::readFile(path);
    QVERIFY(before.size() > 64 * 1024);
    doc->addVoxels({{1, 1, 1}}, Rgba8{});
    {
        // A file size limit makes the write fail part-way, as a full disk does.
        test::FileSizeLimit full(32 * 1024);
        QVERIFY(full.isSet());
        w.files()->save();
        waitIdle(w);
    }
    QVERIFY2(w.lastError().contains(QLatin1String("cannot write")), qPrintable(w.lastError()));
    QCOMPARE(test::readFile(path), before);
    QCOMPARE(QDir(dir).entryList(QDir::Files | QDir::Hidden).size(), 1); // no temporary left
    QVERIFY(w.isWindowModified());
    QVERIFY(doc->hasEdits());
    // A folder that vanished: said, nothing lost.
    w.files()->saveTo(dir + QStringLiteral("/gone/x.vdb"));
    waitIdle(w);
    QVERIFY2(w.lastError().contains(QLatin1String("does not exist")), qPrintable(w.lastError()));
    QVERIFY(w.isWindowModified());
    QCOMPARE(doc->filePath(), path);
    for (QMessageBox *b : w.findChildren<QMessageBox *>())
        b->close();
}

// The Layers dock drives the document: add, rename by editing the item, pick a layer by
// clicking it, hide it by its checkbox, lock it (the Pencil then refuses in the status bar),
// undo; the document saves and reopens with its layers, and the inspector names the layer.
void TestMainWindow::layersInTheDockSaveAndReopen()
{
    MainWindow w;
    openSampleWindow(w);
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    Document *doc = w.document();
    LayersDock *dock = w.layersDock();
    QListWidget *list = dock->list();
    QCOMPARE(list->count(), 1);
    QVERIFY(!dock->button(QStringLiteral("delete"))->isEnabled());
    QTest::mouseClick(dock->button(QStringLiteral("add")), Qt::LeftButton);
    QCOMPARE(doc->layerCount(), 2);
    QCOMPARE(list->count(), 2);
    QCOMPARE(list->currentRow(), 0); // the new layer on top, current
    QCOMPARE(doc->currentLayer(), 1);
    // Renamed as a double click does: the item's editor, typed into.
    list->editItem(list->item(0));
    auto *editor = qobject_cast<QLineEdit *>(QApplication::focusWidget());
    QVERIFY(editor);
    editor->selectAll();
    QTest::keyClicks(editor, QStringLiteral("Hat"));
    QTest::keyClick(editor, Qt::Key_Return);
    QTRY_COMPARE(doc->layer(1).name, QStringLiteral("Hat"));
    QCOMPARE(list->item(0)->text(), QStringLiteral("Hat"));
    SliceView *z = w.slicePanel(2)->view();
    z->setIndex(z->sliceCount() - 2); // above the knot: empty
    const glm::ivec3 p = sliceCell(z, 30, 30);
    QVERIFY(!doc->grid().isOn(p));
    QCOMPARE(doc->addVoxels({p}, Rgba8{0, 255, 0, 255}), std::size_t(1));
    w.inspector()->setHovered(p, true); // as the views say when the mouse is over it
    const QLabel *state = w.inspector()->findChild<QLabel *>(QStringLiteral("state"));
    QVERIFY2(state->text().contains(QStringLiteral("\u201cHat\u201d")), qPrintable(state->text()));
    // The bottom layer, clicked, becomes current; its checkbox hides it.
    QTest::mouseClick(list->viewport(), Qt::LeftButton, {}, list->visualItemRect(list->item(1)).center());
    QCOMPARE(doc->currentLayer(), 0);
    const std::uint64_t all = doc->grid().voxelCount();
    list->item(1)->setCheckState(Qt::Unchecked);
    QVERIFY(!doc->layer(0).visible);
    QCOMPARE(doc->grid().voxelCount(), std::uint64_t(1));
    doc->undoStack()->undo();
    QVERIFY(doc->layer(0).visible);
    QCOMPARE(list->item(1)->checkState(), Qt::Checked);
    QCOMPARE(doc->grid().voxelCount(), all);
    // Locked: the Pencil refuses, and the status bar says why.
    QTest::mouseClick(dock->button(QStringLiteral("lock")), Qt::LeftButton);
    QVERIFY(doc->layer(0).locked);
    QCOMPARE(list->item(1)->text(), QStringLiteral("Layer 1 (locked)"));
    w.toolAction(QStringLiteral("pencil"))->trigger();
    QTest::mouseClick(z, Qt::LeftButton, {}, z->centreOf(sliceCell(z, 10, 20)).toPoint());
    QTRY_VERIFY2(w.statusBar()->currentMessage().contains(QLatin1String("is locked")), qPrintable(w.statusBar()->currentMessage()));
    QCOMPARE(doc->grid().voxelCount(), all);
    // So does Edit > Delete of a selection (the selection itself is no edit).
    w.statusBar()->clearMessage();
    QVERIFY(doc->selectAll());
    w.findChild<QAction *>(QStringLiteral("DeleteAction"))->trigger();
    QVERIFY2(w.statusBar()->currentMessage().contains(QLatin1String("is locked")), qPrintable(w.statusBar()->currentMessage()));
    QCOMPARE(doc->grid().voxelCount(), all);
    doc->selectNone();
    // A drag moves the row in the list's model: the layer moves (Hat to the bottom), and back.
    QVERIFY(list->model()->moveRow(QModelIndex(), 0, QModelIndex(), 2));
    QTRY_COMPARE(doc->layer(0).name, QStringLiteral("Hat"));
    QCOMPARE(list->item(1)->text(), QStringLiteral("Hat"));
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Move Layer"));
    doc->undoStack()->undo();
    QCOMPARE(doc->layer(1).name, QStringLiteral("Hat"));
    QCOMPARE(list->item(0)->text(), QStringLiteral("Hat"));

    const QString path = test::scratchDir(QStringLiteral("guilayers")) + QStringLiteral("/layers.vdb");
    w.files()->saveTo(path);
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    MainWindow again;
    again.show();
    QVERIFY(QTest::qWaitForWindowExposed(&again));
    again.files()->openFile(path);
    waitIdle(again);
    QVERIFY2(again.lastError().isEmpty(), qPrintable(again.lastError()));
    Document *back = again.document();
    QCOMPARE(back->layerCount(), 2);
    QCOMPARE(back->layer(1).name, QStringLiteral("Hat"));
    QVERIFY(back->layer(0).locked && !back->layer(1).locked);
    QCOMPARE(back->currentLayer(), 0);
    QCOMPARE(back->layer(1).grid->voxelCount(), std::uint64_t(1));
    QCOMPARE(back->layer(0).grid->voxelCount(), doc->layer(0).grid->voxelCount());
    QCOMPARE(back->grid().voxelCount(), all);
    QCOMPARE(again.layersDock()->list()->count(), 2);
    QCOMPARE(again.layersDock()->list()->item(0)->text(), QStringLiteral("Hat"));
    QVERIFY(!again.isWindowModified());

    // Exported as a .vox (a layer of the scene per layer) and opened: the same layers.
    const QString vox = test::scratchDir(QStringLiteral("guilayersvox")) + QStringLiteral("/layers.vox");
    again.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool) { return vox; });
    again.exportAsAction()->trigger();
    QDialog *dialog = nullptr;
    QTRY_VERIFY((dialog = again.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog"))) && dialog->isVisible());
    QTest::mouseClick(dialog->findChild<QDialogButtonBox *>()->button(QDialogButtonBox::Ok), Qt::LeftButton);
    waitIdle(again);
    QVERIFY2(again.lastError().isEmpty(), qPrintable(again.lastError()));
    MainWindow third;
    third.show();
    QVERIFY(QTest::qWaitForWindowExposed(&third));
    third.files()->openFile(vox);
    waitIdle(third);
    QVERIFY2(third.lastError().isEmpty(), qPrintable(third.lastError()));
    QCOMPARE(third.document()->layerCount(), 2);
    QCOMPARE(third.document()->layer(0).name, QStringLiteral("Layer 1"));
    QCOMPARE(third.document()->layer(1).name, QStringLiteral("Hat"));
    QCOMPARE(third.document()->layer(1).grid->voxelCount(), std::uint64_t(1));
    QCOMPARE(third.document()->layer(0).grid->voxelCount(), back->layer(0).grid->voxelCount());
}

// File > Add Mesh as Layer: a second part of one scene, voxelized at the document's voxel size
// into a layer of its own, lands where its coordinates put it; the grid grows to hold it; one
// undo step takes it all back.
void TestMainWindow::exportLayersAsVolumes()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    const std::uint64_t knot = doc->grid().voxelCount();
    const QString dir = test::scratchDir(QStringLiteral("guilayersvdb"));
    const QString path = dir + QStringLiteral("/knot.vdb");
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool) { return path; });
    auto openDialog = [&] {
        w.exportAsAction()->trigger();
        QDialog *dialog = nullptr;
        if (!QTest::qWaitFor([&] { return (dialog = w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog"))) && dialog->isVisible(); }))
            qFatal("no export dialog");
        return dialog;
    };
    // One layer: nothing to choose about layers.
    QDialog *dialog = openDialog();
    QVERIFY(!dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_vdb-layers")));
    dialog->reject();
    QTRY_VERIFY(!w.findChild<QDialog *>(QStringLiteral("ExportOptionsDialog")));
    // A layer voxelized from a mesh (its file need not exist to be remembered).
    const glm::ivec3 top = doc->grid().spec().dims - 1;
    VoxelGrid hat = doc->grid().emptyLike(doc->grid().spec());
    hat.setVoxel(top, VoxelAttributes{Rgba8{0, 255, 0, 255}});
    const QString hatMesh = dir + QStringLiteral("/hat.obj");
    QVERIFY(doc->addGridAsLayer(std::move(hat), QStringLiteral("Hat"), glm::ivec3(0), glm::ivec3(0), hatMesh));
    dialog = openDialog();
    auto *layers = dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_vdb-layers"));
    auto *kind = dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_vdb"));
    QVERIFY(layers && kind);
    QCOMPARE(layers->currentData().toString(), QStringLiteral("merged"));
    // A level set merges them: the choice is greyed while it is chosen.
    layers->setCurrentIndex(layers->findData(QStringLiteral("separate")));
    kind->setCurrentIndex(kind->findData(QStringLiteral("levelset")));
    QVERIFY(!layers->isEnabled());
    QCOMPARE(layers->currentData().toString(), QStringLiteral("merged"));
    kind->setCurrentIndex(kind->findData(QStringLiteral("fog")));
    QVERIFY(layers->isEnabled());
    layers->setCurrentIndex(layers->findData(QStringLiteral("separate")));
    QTest::mouseClick(dialog->findChild<QDialogButtonBox *>()->button(QDialogButtonBox::Ok), Qt::LeftButton);
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    {
        openvdb::io::File file(path.toStdString());
        file.open();
        QCOMPARE(std::uint64_t(file.readGrid("density")->activeVoxelCount()), knot);
        QCOMPARE(file.readGrid("Hat/density")->activeVoxelCount(), openvdb::Index64(1));
    }
    // Voxsmith opens it with its layers (the edits, exported, need no saving).
    w.files()->setConfirmHook([](const QString &) { return DocumentActions::Answer::Discard; });
    w.openVoxelsAction()->trigger();
    waitIdle(w);
    QCOMPARE(doc->layerCount(), 2);
    QCOMPARE(doc->layer(1).name, QStringLiteral("Hat"));
    QCOMPARE(doc->layer(0).grid->voxelCount(), knot);
    QVERIFY(doc->layer(1).grid->isOn(top));
    // ... and each layer's mesh, for Voxelize Layer Again.
    QCOMPARE(doc->layerMeshPath(1), hatMesh);
}

void TestMainWindow::addMeshAsLayerPlacesItByItsCoordinates()
{
    const QString dir = test::scratchDir(QStringLiteral("addmesh"));
    QVERIFY(test::writeFile(dir + QStringLiteral("/base.obj"), test::boxObj({0, 0, 0}, {4, 2, 2})));
    QVERIFY(test::writeFile(dir + QStringLiteral("/part.obj"), test::boxObj({6, 0.5, 0.5}, {7, 1.5, 1.5})));
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.voxelizeDock()->resolution()->setValue(40);
    w.files()->openFile(dir + QStringLiteral("/base.obj"));
    waitIdle(w);
    Document *doc = w.document();
    QVERIFY(doc->hasGrid());
    const GridSpec before = doc->grid().spec();
    const std::uint64_t baseVoxels = doc->grid().voxelCount();
    const int steps = doc->undoStack()->count();
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool) { return dir + QStringLiteral("/part.obj"); });
    w.findChild<QAction *>(QStringLiteral("AddMeshAsLayerAction"))->trigger();
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    QCOMPARE(doc->layerCount(), 2);
    QCOMPARE(doc->layer(1).name, QStringLiteral("part"));
    QCOMPARE(doc->currentLayer(), 1);
    QCOMPARE(doc->undoStack()->count(), steps + 1);
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Add Mesh as Layer"));
    const GridSpec &spec = doc->grid().spec();
    QCOMPARE(spec.voxelSize, before.voxelSize); // the document's voxel size
    QVERIFY(spec.dims.x > before.dims.x);        // grown along x to reach the part
    QCOMPARE(spec.dims.y, before.dims.y);
    // Each layer's voxels span its mesh's box, within a voxel and a half, in mesh units.
    auto worldBox = [&](const VoxelGrid &g) {
        const auto b = g.activeBounds();
        return std::pair(g.spec().indexToWorld(b->first) - 0.5 * g.spec().voxelSize, g.spec().indexToWorld(b->second) + 0.5 * g.spec().voxelSize);
    };
    const double v = 1.5 * spec.voxelSize; // (a face on a voxel boundary touches the voxels on both sides)
    const auto [partLo, partHi] = worldBox(*doc->layer(1).grid);
    QVERIFY2(std::abs(partLo.x - 6) <= v && std::abs(partHi.x - 7) <= v && std::abs(partLo.y - 0.5) <= v && std::abs(partHi.z - 1.5) <= v,
             qPrintable(QStringLiteral("the part spans %1 .. %2 in x").arg(partLo.x).arg(partHi.x)));
    const auto [baseLo, baseHi] = worldBox(*doc->layer(0).grid);
    QVERIFY(std::abs(baseLo.x) <= v && std::abs(baseHi.x - 4) <= v);
    QCOMPARE(doc->layer(0).grid->voxelCount(), baseVoxels); // the base kept its voxels
    QCOMPARE(doc->grid().voxelCount(), baseVoxels + doc->layer(1).grid->voxelCount());
    // Written as voxsmith-cli voxelize --layers writes (no document, a grid set per layer):
    // opened as layers, without asking which grid holds the voxels.
    {
        std::vector<WriteLayer> layers{{QStringLiteral("base"), true, doc->layer(0).grid.get()}, {QStringLiteral("part"), true, doc->layer(1).grid.get()}};
        QString list;
        const std::vector<std::string> prefixes = VdbFormat::layerSets(layers, list);
        VoxelGrid first = *doc->layer(0).grid;
        first.metadata()[QLatin1String(VdbFormat::LayersKey)] = list;
        NullInterrupter none;
        QVERIFY_OK(VdbFormat().writeSets({{prefixes[0], &first}, {prefixes[1], doc->layer(1).grid.get()}}, dir + QStringLiteral("/cli.vdb"), none));
        MainWindow other;
        other.show();
        QVERIFY(QTest::qWaitForWindowExposed(&other));
        bool asked = false;
        other.files()->setGridChoiceHook([&](const QStringList &) { asked = true; return 0; });
        other.files()->openFile(dir + QStringLiteral("/cli.vdb"));
        waitIdle(other);
        QVERIFY2(other.lastError().isEmpty(), qPrintable(other.lastError()));
        QVERIFY(!asked);
        QCOMPARE(other.document()->layerCount(), 2);
        QCOMPARE(other.document()->layer(1).name, QStringLiteral("part"));
        QCOMPARE(other.document()->grid().voxelCount(), doc->grid().voxelCount());
    }
    doc->undoStack()->undo();
    QCOMPARE(doc->layerCount(), 1);
    QCOMPARE(doc->grid().spec().dims, before.dims);
    QCOMPARE(doc->grid().voxelCount(), baseVoxels);
}

void TestMainWindow::dimOtherLayersInTheViews()
{
    MainWindow w;
    openSampleWindow(w);
    Document *doc = w.document();
    SliceView *z = w.slicePanel(2)->view();
    // A voxel of the knot in the Z slice, and its pixel there.
    std::optional<glm::ivec3> knot;
    doc->grid().forEachVoxel([&](const glm::ivec3 &v, const VoxelAttributes &) {
        if (!knot && v.z == z->index())
            knot = v;
    });
    QVERIFY(knot);
    auto pixel = [&] {
        z->update();
        QCoreApplication::processEvents();
        return z->grab().toImage().pixelColor(z->centreOf(*knot).toPoint());
    };
    const QColor plain = pixel();
    doc->addLayer(QStringLiteral("Hat"));
    QAction *dim = w.findChild<QAction *>(QStringLiteral("Show_dimOtherLayers"));
    QVERIFY(dim && dim->isCheckable() && !dim->isChecked());
    const QImage before3d = w.volumeView()->grabFramebuffer();
    dim->trigger();
    QVERIFY(doc->dimOtherLayers());
    const QColor faded = pixel();
    QVERIFY2(faded != plain, qPrintable(faded.name()));
    // Faded toward grey: every channel nearer 150.
    QVERIFY(std::abs(faded.red() - 150) <= std::abs(plain.red() - 150) && std::abs(faded.green() - 150) <= std::abs(plain.green() - 150) &&
            std::abs(faded.blue() - 150) <= std::abs(plain.blue() - 150));
    QTRY_VERIFY(w.volumeView()->grabFramebuffer() != before3d); // the 3D view too
    // The model's voxels themselves are untouched (exports, the inspector read them).
    QCOMPARE(VoxelGrid::ConstAccessor(doc->grid()).find(*knot)->colour, VoxelGrid::ConstAccessor(*doc->layer(0).grid).find(*knot)->colour);
    // The knot's layer current again: it stands out, as it was.
    doc->setCurrentLayer(0);
    QCOMPARE(pixel(), plain);
    doc->setCurrentLayer(1);
    QVERIFY(pixel() != plain);
    dim->trigger();
    QCOMPARE(pixel(), plain);
}

void TestMainWindow::voxelizeLayerAgainFollowsItsMesh()
{
    const QString dir = test::scratchDir(QStringLiteral("revoxelize"));
    const QString base = dir + QStringLiteral("/base.obj"), part = dir + QStringLiteral("/part.obj");
    QVERIFY(test::writeFile(base, test::boxObj({0, 0, 0}, {4, 2, 2})));
    QVERIFY(test::writeFile(part, test::boxObj({6, 0.5, 0.5}, {7, 1.5, 1.5})));
    MainWindow w;
    w.resize(1400, 900);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.voxelizeDock()->resolution()->setValue(40);
    w.files()->openFile(base);
    waitIdle(w);
    Document *doc = w.document();
    QAction *again = w.voxelizeLayerAgainAction();
    QVERIFY(again->isEnabled()); // the base layer's mesh is the document's
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool) { return part; });
    w.findChild<QAction *>(QStringLiteral("AddMeshAsLayerAction"))->trigger();
    waitIdle(w);
    QCOMPARE(doc->layerCount(), 2);
    QVERIFY(again->isEnabled());
    doc->addLayer(QStringLiteral("Drawn"));
    QVERIFY(!again->isEnabled()); // nothing to voxelize again
    doc->setCurrentLayer(1);
    QVERIFY(again->isEnabled());
    const std::uint64_t baseVoxels = doc->layer(0).grid->voxelCount();
    const double x0 = doc->grid().spec().origin.x, size = doc->grid().spec().voxelSize;
    auto partSpan = [&] {
        const VoxelGrid &g = *doc->layer(1).grid;
        const auto b = g.activeBounds();
        return std::pair(g.spec().indexToWorld(b->first).x - 0.5 * size, g.spec().indexToWorld(b->second).x + 0.5 * size);
    };
    // The part moved in its file: voxelized again, it lands where it now is, the grid grown.
    QVERIFY(test::writeFile(part, test::boxObj({8, 0.5, 0.5}, {9, 1.5, 1.5})));
    const int steps = doc->undoStack()->count();
    again->trigger();
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    QCOMPARE(doc->undoStack()->count(), steps + 1);
    QCOMPARE(doc->undoStack()->undoText(), QStringLiteral("Voxelize Layer Again"));
    auto [lo, hi] = partSpan();
    QVERIFY2(std::abs(lo - 8) <= 1.5 * size && std::abs(hi - 9) <= 1.5 * size, qPrintable(QStringLiteral("%1 .. %2").arg(lo).arg(hi)));
    QCOMPARE(doc->grid().spec().voxelSize, size);
    QCOMPARE(doc->grid().spec().origin.x, x0);
    QCOMPARE(doc->layer(0).grid->voxelCount(), baseVoxels);
    doc->undoStack()->undo();
    std::tie(lo, hi) = partSpan();
    QVERIFY(std::abs(lo - 6) <= 1.5 * size);
    doc->undoStack()->redo();
    // Saved and opened again, the layer still knows its mesh.
    w.files()->setFileDialogHook([&](const QString &, const QString &, const QString &, bool) { return dir + QStringLiteral("/scene.vdb"); });
    w.saveAsAction()->trigger();
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    MainWindow other;
    other.show();
    QVERIFY(QTest::qWaitForWindowExposed(&other));
    other.files()->openFile(dir + QStringLiteral("/scene.vdb"));
    waitIdle(other);
    QCOMPARE(other.document()->layerCount(), 3);
    QCOMPARE(other.document()->layerMeshPath(1), part);
    QCOMPARE(other.document()->layerMeshPath(0), base);
    // The mesh gone: a box says so, and the layer keeps its voxels.
    QVERIFY(QFile::remove(part));
    other.document()->setCurrentLayer(1);
    const std::uint64_t kept = other.document()->layer(1).grid->voxelCount();
    other.voxelizeLayerAgainAction()->trigger();
    QTRY_VERIFY(other.lastError().contains(QLatin1String("not there any more")));
    QCOMPARE(other.document()->layer(1).grid->voxelCount(), kept);
}

void TestMainWindow::recoveryAfterAKill()
{
    // The real program, with a scratch data folder and a one-second autosave, paints voxels,
    // autosaves and is killed; the next start offers the recovery file and restores it.
    QTemporaryDir home;
    QVERIFY(home.isValid());
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("XDG_DATA_HOME"), home.filePath(QStringLiteral("data")));
    env.insert(QStringLiteral("XDG_CONFIG_HOME"), home.filePath(QStringLiteral("config")));
    // Its temporary folder: a killed process must leave nothing there (it made a scratch
    // settings folder at every start, which a kill left behind).
    QVERIFY(QDir().mkpath(home.filePath(QStringLiteral("tmp"))));
    env.insert(QStringLiteral("TMPDIR"), home.filePath(QStringLiteral("tmp")));
    const QString folder = home.filePath(QStringLiteral("data/Voxsmith/Voxsmith/recovery"));
    const QString model = test::assimpModel(QStringLiteral("Collada/duck.dae"));
    QProcess app;
    app.setProcessEnvironment(env);
    app.setProcessChannelMode(QProcess::ForwardedErrorChannel);
    app.start(QStringLiteral(VOXSMITH_APP), {QStringLiteral("--resolution"), QStringLiteral("40"), QStringLiteral("--autosave-interval"), QStringLiteral("1"),
                                              QStringLiteral("--test-edits"), QStringLiteral("25"), model});
    QVERIFY(app.waitForStarted());
    QByteArray out;
    QTRY_VERIFY_WITH_TIMEOUT((out += app.readAllStandardOutput()).contains("painted 25 voxels") || app.state() == QProcess::NotRunning, Timeout);
    QVERIFY2(app.state() == QProcess::Running, out.constData());
    QTRY_VERIFY_WITH_TIMEOUT(!QDir(folder).entryList({QStringLiteral("*.vdb")}, QDir::Files).isEmpty(), 30000);
    QTest::qWait(300);
    ::kill(pid_t(app.processId()), SIGKILL);
    QVERIFY(app.waitForFinished());
    QCOMPARE(QDir(folder).entryList({QStringLiteral("*.vdb")}, QDir::Files).size(), 1);
    // (Qt keeps its runtime folder there too when XDG_RUNTIME_DIR is not set: that one is reused.)
    const QStringList left = QDir(home.filePath(QStringLiteral("tmp"))).entryList({QStringLiteral("Voxsmith*")}, QDir::AllEntries | QDir::NoDotAndDotDot | QDir::Hidden);
    QVERIFY2(left.isEmpty(), qPrintable(left.join(QLatin1Char(' '))));

    // What the killed program had: the duck voxelized the same way, 25 voxels painted.
    MainWindow expected;
    expected.show();
    useSoftwareGpu(expected, 40);
    {
        // Its settings: the defaults (a fresh config folder) at 40.
        VoxelizeOptions o;
        o.resolution = 40;
        expected.voxelizeDock()->setOptions(o);
    }
    expected.files()->openFile(model);
    QTRY_VERIFY_WITH_TIMEOUT(expected.document()->hasGrid() && !expected.isBusy(), Timeout);
    std::vector<glm::ivec3> first;
    expected.document()->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (first.size() < 25) first.push_back(p); });
    expected.document()->paintVoxels(first, Rgba8{18, 52, 86, 255});

    MainWindow w;
    w.files()->autosaver()->setFolder(folder);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QString offered;
    w.files()->setRecoveryHook([&](const QString &q) { offered = q; return DocumentActions::Recovery::Restore; });
    QVERIFY(w.files()->offerRecovery());
    waitIdle(w);
    QVERIFY2(offered.contains(QLatin1String("duck.dae")), qPrintable(offered));
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    compareGrids(expected.document()->grid(), w.document()->grid());
    QVERIFY(w.isWindowModified()); // restored changes are in no file yet
    QVERIFY(w.document()->hasEdits());
    QVERIFY2(w.windowTitle().startsWith(QLatin1String("duck.dae")), qPrintable(w.windowTitle()));
    QVERIFY(w.document()->filePath().isEmpty()); // it was never saved
    // The Undo History says why it is empty.
    auto *history = w.findChild<QUndoView *>(QStringLiteral("UndoHistory"));
    QVERIFY(history && history->emptyLabel().contains(QLatin1String("restored after a crash")));
    // The orphan is gone: this instance keeps the recovery copy from now on.
    QVERIFY(w.files()->autosaver()->orphans().empty());
    QVERIFY(QDir(folder).entryList({QStringLiteral("*.vdb")}, QDir::Files).isEmpty());
    // Quitting with Discard leaves no recovery file.
    w.files()->autosaver()->setInterval(0);
    w.files()->setConfirmHook([](const QString &) { return DocumentActions::Answer::Discard; });
    QVERIFY(w.close());
    QVERIFY(QDir(folder).entryList({QStringLiteral("*.vdb")}, QDir::Files).isEmpty());
}

void TestMainWindow::twoInstancesKeepTheirOwnRecoveryFiles()
{
    const QString folder = test::scratchDir(QStringLiteral("tworecovery"));
    MainWindow a, b;
    for (MainWindow *w : {&a, &b}) {
        w->files()->autosaver()->setFolder(folder);
        openSampleWindow(*w);
    }
    a.document()->eraseBox({0, 0, 0}, {20, 200, 200});
    b.document()->eraseBox({0, 0, 0}, {40, 200, 200});
    for (MainWindow *w : {&a, &b}) {
        w->files()->autosaver()->setInterval(1);
        QTRY_VERIFY_WITH_TIMEOUT(QFile::exists(w->files()->autosaver()->recoveryPath()), 20000);
        QTRY_VERIFY(!w->files()->autosaver()->isSaving());
        w->files()->autosaver()->setInterval(0);
    }
    QVERIFY(a.files()->autosaver()->recoveryPath() != b.files()->autosaver()->recoveryPath());
    // Both are running: neither file is an orphan to the other, nor to a third start.
    QVERIFY(a.files()->autosaver()->orphans().empty());
    Autosaver third;
    third.setFolder(folder);
    QVERIFY(third.orphans().empty());
    // Each file holds its own instance's grid.
    for (MainWindow *w : {&a, &b}) {
        NullInterrupter none;
        Result<VoxelGrid> g = readVdb(w->files()->autosaver()->recoveryPath(), QString(), none);
        QVERIFY_OK(g);
        QCOMPARE(g->voxelCount(), w->document()->grid().voxelCount());
    }
    // Saving removes the recovery file; undoing back to the saved state keeps it away.
    a.files()->saveTo(folder + QStringLiteral("/a-saved.vdb"));
    waitIdle(a);
    QVERIFY(!QFile::exists(a.files()->autosaver()->recoveryPath()));
    QVERIFY(QFile::exists(b.files()->autosaver()->recoveryPath()));
    b.files()->setConfirmHook([](const QString &) { return DocumentActions::Answer::Discard; });
    QVERIFY(b.close());
    QVERIFY(!QFile::exists(b.files()->autosaver()->recoveryPath()));
}

void TestMainWindow::brokenVoxFileOpensWithAWarning()
{
    // A .vox of one model 300 voxels wide (positions wrap at 256), without a palette.
    auto i32 = [](std::int32_t v) { return QByteArray(reinterpret_cast<const char *>(&v), 4); };
    auto chunk = [&](const char *id, const QByteArray &content) { return QByteArray(id, 4) + i32(std::int32_t(content.size())) + i32(0) + content; };
    const QByteArray models = chunk("SIZE", i32(300) + i32(2) + i32(2)) + chunk("XYZI", i32(2) + QByteArray("\0\0\0\1\53\1\1\2", 8));
    const QString path = test::scratchDir(QStringLiteral("guivoxwarn")) + QStringLiteral("/wide.vox");
    QVERIFY(test::writeFile(path, QByteArray("VOX ") + i32(150) + QByteArray("MAIN") + i32(0) + i32(std::int32_t(models.size())) + models));
    MainWindow w;
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.files()->openFile(path);
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    QCOMPARE(w.document()->grid().voxelCount(), std::uint64_t(2)); // it opened
    QMessageBox *box = nullptr;
    QTRY_VERIFY((box = w.findChild<QMessageBox *>(QStringLiteral("OpenWarningBox"))) && box->isVisible());
    QVERIFY2(box->text().contains(QLatin1String("Model 1 is 300 x 2 x 2 voxels")) && box->text().contains(QLatin1String("no palette")), qPrintable(box->text()));
    QVERIFY(box->text().startsWith(QLatin1String("wide.vox was opened.")));
    box->accept();
}

void TestMainWindow::otherProgramsVdbFilesOpen()
{
    // Files OpenVDB itself wrote: several grids to choose from, a level set, colour in "color".
    const QString dir = test::scratchDir(QStringLiteral("foreignvdb"));
    const QString several = dir + QStringLiteral("/several.vdb");
    {
        auto fog = openvdb::FloatGrid::create(0.0f);
        fog->setName("smoke");
        fog->setGridClass(openvdb::GRID_FOG_VOLUME);
        auto mask = openvdb::BoolGrid::create(false);
        mask->setName("mask");
        auto color = openvdb::Vec3SGrid::create();
        color->setName("color");
        auto fa = fog->getAccessor();
        auto ma = mask->getAccessor();
        auto ca = color->getAccessor();
        for (int i = 0; i < 10; ++i) {
            fa.setValue(openvdb::Coord(i, 0, 0), 0.5f);
            ca.setValue(openvdb::Coord(i, 0, 0), openvdb::Vec3s(1.0f, 0.0f, 0.0f));
        }
        for (int i = 0; i < 4; ++i)
            ma.setValue(openvdb::Coord(0, i, 7), true);
        auto vel = openvdb::Vec3SGrid::create();
        vel->setName("vel");
        vel->getAccessor().setValue(openvdb::Coord(1, 1, 1), openvdb::Vec3s(1.0f));
        openvdb::io::File f(several.toStdString());
        f.write({fog, mask, color, vel});
    }
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    QStringList offered;
    QString wanted = QStringLiteral("mask (bool");
    w.files()->setGridChoiceHook([&](const QStringList &choices) {
        offered = choices;
        for (int i = 0; i < choices.size(); ++i)
            if (choices[i].startsWith(wanted))
                return i;
        return -1;
    });
    w.files()->openFile(several);
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    QCOMPARE(offered.size(), 2); // smoke and mask; vel and color give no voxels
    QVERIFY2(offered.filter(QStringLiteral("smoke (float fog volume, 10 voxels)")).size() == 1, qPrintable(offered.join(QLatin1Char('|'))));
    QVERIFY2(offered.filter(QStringLiteral("mask (bool, 4 voxels)")).size() == 1, qPrintable(offered.join(QLatin1Char('|'))));
    QCOMPARE(w.document()->grid().voxelCount(), std::uint64_t(4));
    QVERIFY(w.document()->filePath().isEmpty()); // not ours: Save asks for a name
    wanted = QStringLiteral("smoke");
    w.files()->openFile(several);
    waitIdle(w);
    QCOMPARE(w.document()->grid().voxelCount(), std::uint64_t(10));
    // It does not say which way is up: shown Y up, and the user is asked.
    QCOMPARE(w.document()->upAxis(), 1);
    QMessageBox *question = nullptr;
    QTRY_VERIFY((question = w.findChild<QMessageBox *>(QStringLiteral("UpAxisQuestion"))) && question->isVisible());
    QVERIFY2(question->text().contains(QLatin1String("several.vdb does not say")), qPrintable(question->text()));
    QTest::mouseClick(question->findChild<QPushButton *>(QStringLiteral("UpAxisZ")), Qt::LeftButton);
    QTRY_COMPARE(w.document()->upAxis(), 2);
    QTRY_VERIFY(!w.findChild<QMessageBox *>(QStringLiteral("UpAxisQuestion"))); // one question, answered
    QVERIFY(w.document()->grid().hasColour());
    QCOMPARE(w.document()->grid().voxel({0, 0, 0})->colour, (Rgba8{255, 0, 0, 255}));
    // Cancel opens nothing.
    const std::uint64_t before = w.document()->grid().voxelCount();
    wanted = QStringLiteral("nothing");
    w.files()->openFile(several);
    QVERIFY(w.isBusy()); // its description is read in the background too
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError())); // a choice cancelled says nothing
    QCOMPARE(w.document()->grid().voxelCount(), before);
    // A file with no grid that can give voxels: the message names the grids and types.
    const QString velocity = dir + QStringLiteral("/velocity.vdb");
    {
        auto vel = openvdb::Vec3SGrid::create();
        vel->setName("vel");
        vel->getAccessor().setValue(openvdb::Coord(1, 1, 1), openvdb::Vec3s(1.0f));
        openvdb::io::File f(velocity.toStdString());
        f.write({vel});
    }
    w.files()->openFile(velocity);
    waitIdle(w);
    QVERIFY2(w.lastError().contains(QLatin1String("'vel' (vec3s)")), qPrintable(w.lastError()));
    QCOMPARE(w.document()->grid().voxelCount(), before);
    for (QMessageBox *b : w.findChildren<QMessageBox *>())
        b->close();
}

void TestMainWindow::newDocumentIsAnEmptyGrid()
{
    MainWindow w;
    openSampleWindow(w);
    w.document()->eraseBox({0, 0, 0}, {8, 200, 200});
    QVERIFY(w.document()->hasEdits());
    int asked = 0;
    w.files()->setConfirmHook([&asked](const QString &) { ++asked; return DocumentActions::Answer::Discard; });
    // File > New asks for the size in a dialog: answer it as a user would, once it shows.
    QAction *newAction = nullptr;
    for (QAction *a : w.findChildren<QAction *>())
        if (a->shortcut() == QKeySequence(QKeySequence::New))
            newAction = a;
    QVERIFY(newAction);
    QTimer answer;
    QObject::connect(&answer, &QTimer::timeout, &w, [] {
        for (QWidget *top : QApplication::topLevelWidgets())
            if (auto *dialog = qobject_cast<QInputDialog *>(top); dialog && dialog->isVisible()) {
                QTest::keyClick(dialog, Qt::Key_A, Qt::ControlModifier);
                QTest::keyClicks(dialog->focusWidget(), QStringLiteral("32"));
                QTest::keyClick(dialog->focusWidget(), Qt::Key_Return);
            }
    });
    answer.start(50);
    newAction->trigger();
    QVERIFY(w.document()->hasGrid());
    QCOMPARE(w.document()->grid().spec().dims, glm::ivec3(32));
    QVERIFY(w.document()->grid().isEmpty());
    QVERIFY(!w.document()->mesh());
    QCOMPARE(w.windowTitle(), QStringLiteral("Untitled[*] - Voxsmith"));
    QCOMPARE(asked, 1); // once, before the size
    // The Pencil draws on the floor in the 3D view: there is nothing else to click on.
    w.toolAction(QStringLiteral("pencil"))->trigger();
    VolumeView *view = w.volumeView();
    view->renderNow();
    const int up = w.document()->upAxis();
    glm::ivec3 floorCell(16);
    floorCell[up] = 0;
    const QPoint at = view->project(floorCell).toPoint();
    QVERIFY(view->rect().contains(at));
    QTest::mouseClick(view, Qt::LeftButton, {}, at);
    QCOMPARE(w.document()->grid().voxelCount(), std::uint64_t(1));
    std::optional<glm::ivec3> drawn;
    w.document()->grid().forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { drawn = p; });
    QCOMPARE((*drawn)[up], 0); // on the floor
    QVERIFY(glm::length(glm::vec3(*drawn - floorCell)) < 3.0f);
    w.document()->undoStack()->undo();
    QVERIFY(w.document()->addVoxels({{3, 4, 5}}, w.editorState()->colour()) == 1);
    QVERIFY(w.isWindowModified());
}

void TestMainWindow::autosaveIntervalIsAPreference()
{
    QSettings().remove(QStringLiteral("autosaveMinutes"));
    QSettings().remove(QStringLiteral("meshFilesAnyFolder"));
    {
        MainWindow w;
        QCOMPARE(w.files()->autosaver()->interval(), 120); // 2 minutes unless changed
        w.show();
        QVERIFY(QTest::qWaitForWindowExposed(&w));
        // Edit > Preferences, answered as a user would once it shows: 5 minutes.
        QTimer answer;
        QObject::connect(&answer, &QTimer::timeout, &w, [&] {
            for (QWidget *top : QApplication::topLevelWidgets())
                if (top->objectName() == QLatin1String("PreferencesDialog") && top->isVisible()) {
                    auto *minutes = top->findChild<QSpinBox *>(QStringLiteral("AutosaveMinutes"));
                    minutes->setValue(5);
                    auto *anyFolder = top->findChild<QCheckBox *>(QStringLiteral("MeshFilesAnyFolder"));
                    QVERIFY(anyFolder && !anyFolder->isChecked());
                    anyFolder->setChecked(true);
                    QTest::keyClick(minutes, Qt::Key_Return);
                }
        });
        answer.start(50);
        QAction *prefs = nullptr;
        for (QAction *a : w.findChildren<QAction *>())
            if (a->menuRole() == QAction::PreferencesRole)
                prefs = a;
        QVERIFY(prefs);
        prefs->trigger();
        QCOMPARE(w.files()->autosaver()->interval(), 300);
        QVERIFY(w.files()->meshFilesFromAnyFolder());
    }
    MainWindow again; // the next start
    QCOMPARE(again.files()->autosaver()->interval(), 300);
    QVERIFY(again.files()->meshFilesFromAnyFolder());
    QSettings().remove(QStringLiteral("autosaveMinutes"));
    QSettings().remove(QStringLiteral("meshFilesAnyFolder"));
}

void TestMainWindow::helpAndVersionNeedNoDisplay()
{
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.remove(QStringLiteral("DISPLAY"));
    env.remove(QStringLiteral("WAYLAND_DISPLAY"));
    env.remove(QStringLiteral("QT_QPA_PLATFORM"));
    for (const char *option : {"--help", "--version"}) {
        QProcess app;
        app.setProcessEnvironment(env);
        app.start(QStringLiteral(VOXSMITH_APP), {QString::fromLatin1(option)});
        QVERIFY(app.waitForFinished(30000));
        const QByteArray out = app.readAllStandardOutput(), err = app.readAllStandardError();
        QVERIFY2(app.exitStatus() == QProcess::NormalExit && app.exitCode() == 0, err.constData());
        QVERIFY2(out.contains(qstrcmp(option, "--help") == 0 ? "--autosave-interval" : "Voxsmith " VOXSMITH_VERSION), out.constData());
    }
}

void TestMainWindow::oldSettingsKeepTheInteriorColour()
{
    // Settings from before the options' text form: the interior colour packed as #aabbggrr
    // under "interiorColour". It reads as that colour, and is written back as "interior".
    QSettings().setValue(QStringLiteral("interiorColour"), QStringLiteral("#80c04020"));
    {
        MainWindow w;
        QCOMPARE(w.voxelizeDock()->options().fillColour, std::optional<Rgba8>(Rgba8{0x20, 0x40, 0xc0, 0x80}));
        QVERIFY(w.close());
    }
    QVERIFY(!QSettings().contains(QStringLiteral("interiorColour")));
    QCOMPARE(QSettings().value(QStringLiteral("interior")).toString(), QStringLiteral("#2040c080"));
    {
        MainWindow w; // and the new key reads back the same
        QCOMPARE(w.voxelizeDock()->options().fillColour, std::optional<Rgba8>(Rgba8{0x20, 0x40, 0xc0, 0x80}));
        QVERIFY(w.close());
    }
    QSettings().remove(QStringLiteral("interior"));
}

void TestMainWindow::sampleKeepsTheUsersResolution()
{
    QSettings().setValue(QStringLiteral("resolution"), 300);
    {
        MainWindow w;
        openSampleWindow(w);
        const glm::ivec3 d = w.document()->grid().spec().dims;
        QCOMPARE(std::max({d.x, d.y, d.z}), 128);
        QCOMPARE(w.voxelizeDock()->resolution()->value(), 300);
        QVERIFY(w.close());
    }
    QCOMPARE(QSettings().value(QStringLiteral("resolution")).toInt(), 300);
    QSettings().remove(QStringLiteral("resolution"));
}

void TestMainWindow::rasterChoiceFollowsTheBackend()
{
    MainWindow w;
    VoxelizeDock *dock = w.voxelizeDock();
    auto pick = [](QComboBox *box, int value) { box->setCurrentIndex(box->findData(value)); };
    pick(dock->voxels(), int(VoxelMode::Conservative));
    pick(dock->backend(), int(Backend::Cpu));
    QVERIFY(!dock->raster()->isEnabled());
    pick(dock->backend(), int(Backend::Gpu));
    QVERIFY(dock->raster()->isEnabled());
    pick(dock->voxels(), int(VoxelMode::Thin));
    QVERIFY(!dock->raster()->isEnabled());
    QVERIFY(dock->raster()->toolTip().contains(QLatin1String("Thin")));
    pick(dock->voxels(), int(VoxelMode::Conservative));
    // Automatic on llvmpipe runs on the CPU, so the raster mode would be ignored.
    pick(dock->backend(), int(Backend::Auto));
    QVERIFY(!Voxelizer::autoUsesGpu(nullptr));
    const Result<GLCapabilities> caps = Voxelizer::probeGpu();
    QCOMPARE(dock->raster()->isEnabled(), Voxelizer::autoUsesGpu(caps ? &caps.value() : nullptr));
}

void TestMainWindow::solidFillFromTheDock()
{
    const QString dir = test::scratchDir(QStringLiteral("solidgui"));
    // The other tests start from surface voxels (the window writes its settings as it goes).
    struct Restore
    {
        ~Restore()
        {
            for (const char *k : {"fill", "inside", "interior", "interiorColour", "resolution", "backend"})
                QSettings().remove(QString::fromLatin1(k));
        }
    } restore;
    MainWindow w;
    w.resize(1300, 850);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    VoxelizeDock *dock = w.voxelizeDock();
    dock->backend()->setCurrentIndex(dock->backend()->findData(int(Backend::Cpu)));
    dock->resolution()->setValue(96);
    w.files()->openFile(test::assimpModel(QStringLiteral("STL/sphereWithHole.stl")));
    QTRY_VERIFY_WITH_TIMEOUT(w.document()->hasGrid() && !w.isBusy(), Timeout);
    const std::uint64_t surface = w.document()->grid().voxelCount();
    // Inside and Interior mean something only for a solid; a solid has conservative voxels.
    QVERIFY(!dock->inside()->isEnabled() && !dock->interiorColour()->isEnabled() && dock->voxels()->isEnabled());
    dock->fill()->setFocus();
    QTest::keyClick(dock->fill(), Qt::Key_Down);
    QVERIFY(FillMode(dock->fill()->currentData().toInt()) == FillMode::Solid);
    QVERIFY(dock->inside()->isEnabled() && dock->interiorColour()->isEnabled() && !dock->voxels()->isEnabled());
    dock->setInteriorColour(Rgba8{255, 128, 0, 255});
    const auto e = dock->estimate();
    QVERIFY(e);
    QTest::mouseClick(dock->voxelizeButton(), Qt::LeftButton);
    waitIdle(w);
    const VoxelGrid &g = w.document()->grid();
    QVERIFY(g.voxelCount() > 3 * surface);
    QVERIFY2(g.tileCount() > 100, qPrintable(QStringLiteral("%1 tiles, %2 voxels, surface %3").arg(g.tileCount()).arg(g.voxelCount()).arg(surface)));
    QVERIFY2(std::abs(e->voxels / double(g.voxelCount()) - 1.0) < 0.25,
             qPrintable(QStringLiteral("%1 estimated, %2 voxelized").arg(e->voxels).arg(g.voxelCount())));
    // The dock says which inside test ran, in words (the sphere has a hole).
    QVERIFY2(dock->note()->text().contains(QLatin1String("Inside: winding number")) && dock->note()->text().contains(QLatin1String("open edges")),
             qPrintable(dock->note()->text()));
    QVERIFY(!dock->note()->text().contains(QLatin1String("--")));
    const glm::ivec3 centre = g.spec().dims / 2;
    QCOMPARE(g.voxel(centre)->colour, (Rgba8{255, 128, 0, 255}));
    // Carving into the solid splits a tile; undo puts the voxel back.
    Document *doc = w.document();
    QCOMPARE(doc->eraseBox(centre - 2, centre + 2), std::size_t(125));
    QVERIFY(!g.isOn(centre));
    doc->undoStack()->undo();
    QVERIFY(g.isOn(centre));
    doc->undoStack()->redo();
    // Saved and reopened: the same voxels, the interior still tiles.
    const VoxelGrid saved = g;
    w.files()->saveTo(dir + QStringLiteral("/solid.vdb"));
    waitIdle(w);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
    w.files()->openFile(dir + QStringLiteral("/solid.vdb"));
    QTRY_VERIFY_WITH_TIMEOUT(!w.isBusy() && w.document()->filePath().endsWith(QLatin1String("solid.vdb")), Timeout);
    compareGrids(saved, w.document()->grid());
    QCOMPARE(w.document()->grid().tileCount(), saved.tileCount());
    QVERIFY(FillMode(dock->fill()->currentData().toInt()) == FillMode::Solid);
}

void TestMainWindow::estimateMatchesTheVoxelization()
{
    // The preview's count and memory within a fifth of what a voxelization gives, for both
    // voxel definitions (the duck: a real textured model, not the meshes the factors came from).
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    VoxelizeDock *dock = w.voxelizeDock();
    dock->backend()->setCurrentIndex(dock->backend()->findData(int(Backend::Cpu)));
    dock->resolution()->setValue(200);
    w.files()->openFile(test::assimpModel(QStringLiteral("Collada/duck.dae")));
    QTRY_VERIFY_WITH_TIMEOUT(w.document()->hasGrid() && !w.isBusy(), Timeout);
    for (VoxelMode mode : {VoxelMode::Conservative, VoxelMode::Thin}) {
        dock->voxels()->setCurrentIndex(dock->voxels()->findData(int(mode)));
        w.files()->voxelize();
        waitIdle(w);
        const auto e = dock->estimate();
        QVERIFY(e);
        const VoxelGrid &g = w.document()->grid();
        const double count = double(g.voxelCount()), bytes = double(g.memoryUsage());
        QVERIFY2(std::abs(e->voxels / count - 1.0) < 0.2, qPrintable(QStringLiteral("%1 estimated, %2 voxelized").arg(e->voxels).arg(count)));
        QVERIFY2(std::abs(e->memoryBytes / bytes - 1.0) < 0.2, qPrintable(QStringLiteral("%1 estimated, %2 bytes").arg(e->memoryBytes).arg(bytes)));
        QVERIFY(dock->preview()->text().contains(QLatin1String("MiB in memory")));
    }
}

void TestMainWindow::statusLineKeepsItsFigures()
{
    MainWindow w;
    w.voxelizeDock()->backend()->setCurrentIndex(w.voxelizeDock()->backend()->findData(int(Backend::Auto)));
    openSampleWindow(w);
    // Automatic picked the CPU here and says so in the dock; the status line keeps the figures.
    QVERIFY2(w.statusBar()->currentMessage().isEmpty(), qPrintable(w.statusBar()->currentMessage()));
    QVERIFY(w.statusSummary().contains(QLatin1String("voxelized in")));
    const QString count = QLocale().toString(qulonglong(w.document()->grid().voxelCount()));
    QVERIFY2(w.statusSummary().contains(count + QLatin1String(" voxels")), qPrintable(w.statusSummary()));
    const Result<GLCapabilities> caps = Voxelizer::probeGpu();
    if (!Voxelizer::autoUsesGpu(caps ? &caps.value() : nullptr)) {
        QVERIFY(w.voxelizeDock()->note()->isVisible());
        QVERIFY2(w.voxelizeDock()->note()->text().contains(QLatin1String("CPU backend")), qPrintable(w.voxelizeDock()->note()->text()));
        QVERIFY2(!w.voxelizeDock()->note()->text().contains(QLatin1String("--")), "no command-line flags in the GUI");
    }
    if (caps && Voxelizer::isSoftwareRenderer(caps->renderer))
        QVERIFY2(w.statusSummary().contains(QLatin1String("GPU: none, software OpenGL")), qPrintable(w.statusSummary()));
    // A .vdb has no voxelize time, nor the notes of the last voxelization.
    const QString path = test::scratchDir(QStringLiteral("statusline")) + QStringLiteral("/s.vdb");
    w.files()->exportTo(path);
    waitIdle(w);
    w.files()->openFile(path);
    waitIdle(w);
    QVERIFY2(!w.statusSummary().contains(QLatin1String("voxelized in")), qPrintable(w.statusSummary()));
    QVERIFY(!w.voxelizeDock()->note()->isVisible());
}

void TestMainWindow::slicesTakeKeysWithoutAClick()
{
    MainWindow w;
    openSampleWindow(w);
    SliceView *slice = w.slicePanel(2)->view();
    // Drag the slider, then move over the slice: its keys work without a click.
    QSlider *slider = w.slicePanel(2)->slider();
    // Through the window, as the X server delivers it: the views see the mouse enter.
    auto moveTo = [&](QWidget *widget, QPoint at) { QTest::mouseMove(w.windowHandle(), widget->mapTo(&w, at)); };
    moveTo(w.slicePanel(0)->view(), QPoint(20, 20));
    QTRY_COMPARE(w.focusWidget(), w.slicePanel(0)->view()); // the keys elsewhere first
    QTest::mouseClick(slider, Qt::LeftButton, {}, QPoint(slider->width() / 3, slider->height() / 2));
    QVERIFY(w.focusWidget() != slider);
    QVERIFY(w.focusWidget() != slice);
    moveTo(slice, slice->centreOf(glm::ivec3(w.document()->grid().spec().dims.x / 2, w.document()->grid().spec().dims.y / 2, slice->index())).toPoint());
    QTRY_COMPARE(w.focusWidget(), slice); // the widget that gets the keys (Xvfb may not activate the window)
    const int before = slice->index();
    QTest::keyClick(w.focusWidget(), Qt::Key_PageUp);
    QCOMPARE(slice->index(), before + 1);
    // The header's voxel follows the slice: the hovered voxel is in the new slice.
    QVERIFY(w.document()->hovered());
    QCOMPARE((*w.document()->hovered())[2], before + 1);
    // After typing in a number field, Enter gives the keys back to the view that had them,
    // and so does the mouse coming back into a view: Ctrl+Z and the tools' keys work again.
    w.activateWindow(); // shortcuts (Ctrl+Z) go to the active window
    QVERIFY(QTest::qWaitForWindowActive(&w));
    QSpinBox *resolution = w.voxelizeDock()->resolution();
    resolution->setFocus();
    QTest::keyClick(resolution, Qt::Key_A, Qt::ControlModifier);
    QTest::keyClicks(resolution, QStringLiteral("100"));
    QCOMPARE(w.focusWidget(), resolution);
    QTest::keyClick(resolution, Qt::Key_Return);
    QCOMPARE(resolution->value(), 100);
    QCOMPARE(w.focusWidget(), slice);
    resolution->setFocus();
    moveTo(w.volumeView(), QPoint(10, 10));
    moveTo(slice, QPoint(slice->width() / 2, slice->height() / 2));
    QTRY_COMPARE(w.focusWidget(), slice);
    w.document()->eraseBox({0, 0, 0}, {200, 200, 200});
    QTest::keyClick(w.focusWidget(), Qt::Key_Z, Qt::ControlModifier);
    QVERIFY(!w.document()->hasEdits());
    QTest::keyClick(w.focusWidget(), Qt::Key_P); // the Pencil's key
    QCOMPARE(w.editorState()->tool(), QStringLiteral("pencil"));
}

namespace {
/// A glTF file (Y up by definition): a pyramid with its apex at +Y, 2 high on a 1 x 1 base.
QString writePyramidGltf(const QString &path)
{
    const float positions[] = {-0.5f, 0, -0.5f, 0.5f, 0, -0.5f, 0.5f, 0, 0.5f, -0.5f, 0, 0.5f, 0, 2, 0};
    const std::uint16_t indices[] = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4, 0, 2, 1, 0, 3, 2};
    QByteArray bin(reinterpret_cast<const char *>(positions), sizeof positions);
    bin.append(reinterpret_cast<const char *>(indices), sizeof indices);
    const QString json = QStringLiteral(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
"buffers":[{"byteLength":%1,"uri":"data:application/octet-stream;base64,%2"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":60},{"buffer":0,"byteOffset":60,"byteLength":36}],
"accessors":[{"bufferView":0,"componentType":5126,"count":5,"type":"VEC3","min":[-0.5,0,-0.5],"max":[0.5,2,0.5]},
{"bufferView":1,"componentType":5123,"count":18,"type":"SCALAR"}]})")
                             .arg(bin.size())
                             .arg(QString::fromLatin1(bin.toBase64()));
    test::writeFile(path, json.toUtf8());
    return path;
}

/// A window showing the pyramid (written to @p dir) voxelized at 32.
void openPyramidWindow(MainWindow &w, const QString &dir)
{
    w.resize(1200, 800);
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    useSoftwareGpu(w, 32);
    w.files()->openFile(writePyramidGltf(dir + QStringLiteral("/pyramid.gltf")));
    QTRY_VERIFY_WITH_TIMEOUT(w.document()->hasGrid() && !w.isBusy(), Timeout);
    QVERIFY2(w.lastError().isEmpty(), qPrintable(w.lastError()));
}
} // namespace

void TestMainWindow::yUpModelsStandUp()
{
    const QString dir = test::scratchDir(QStringLiteral("yup"));
    MainWindow w;
    openPyramidWindow(w, dir);
    QCOMPARE(w.document()->upAxis(), 1);
    const GridSpec &spec = w.document()->grid().spec();
    auto screen = [&](glm::dvec3 world) { return w.volumeView()->screenPosition(glm::vec3(spec.worldToIndex(world))); };
    // The apex shows well above the base's centre, and about as far right.
    QPointF apex = screen({0, 2, 0}), base = screen({0, 0, 0});
    QVERIFY2(base.y() - apex.y() > 0.2 * w.volumeView()->height(), qPrintable(QStringLiteral("apex %1, base %2").arg(apex.y()).arg(base.y())));
    QVERIFY(std::abs(base.x() - apex.x()) < 0.1 * w.volumeView()->width());
    // View > Up Axis > Z Up lays it down, as a Z-up viewer showed it before.
    w.findChild<QAction *>(QStringLiteral("UpAxisZ"))->trigger();
    QCOMPARE(w.document()->upAxis(), 2);
    apex = screen({0, 2, 0});
    base = screen({0, 0, 0});
    QVERIFY2(base.y() - apex.y() < 0.1 * w.volumeView()->height(), qPrintable(QStringLiteral("apex %1, base %2").arg(apex.y()).arg(base.y())));
    // The choice is the document's: saved and reopened with it.
    w.files()->saveTo(dir + QStringLiteral("/pyramid.vdb"));
    waitIdle(w);
    MainWindow again;
    again.files()->openFile(dir + QStringLiteral("/pyramid.vdb"));
    waitIdle(again);
    QCOMPARE(again.document()->upAxis(), 2);
    QVERIFY(again.findChild<QAction *>(QStringLiteral("UpAxisZ"))->isChecked());
    // STL is Z up.
    QCOMPARE(MeshImporter::upAxisOf(QStringLiteral("part.STL")), 2);
}

void TestMainWindow::helpMenuShowsTheGuideAndTheKeys()
{
    MainWindow w;
    w.show();
    QVERIFY(QTest::qWaitForWindowExposed(&w));
    w.findChild<QAction *>(QStringLiteral("UserGuideAction"))->trigger();
    auto *guide = w.findChild<QTextBrowser *>(QStringLiteral("UserGuideText"));
    QVERIFY(guide);
    QVERIFY(guide->toPlainText().contains(QLatin1String("Save your work")));
    // Its pictures come with it.
    QVERIFY(guide->document()->toHtml().contains(QLatin1String("images/sample.png")));
    QVERIFY(!QImage(QStringLiteral(":/docs/images/sample.png")).isNull());
    guide->window()->close();
    w.findChild<QAction *>(QStringLiteral("ShortcutsAction"))->trigger();
    auto *table = w.findChild<QTableWidget *>(QStringLiteral("ShortcutsTable"));
    QVERIFY(table);
    QStringList rows;
    for (int r = 0; r < table->rowCount(); ++r)
        rows << table->item(r, 0)->text() + QLatin1String(" = ") + table->item(r, 1)->text();
    const QString all = rows.join(QLatin1Char('\n'));
    QVERIFY2(all.contains(QLatin1String("File > Save = Ctrl+S")), qPrintable(all));
    QVERIFY2(all.contains(QLatin1String("Tools > Pencil = P")), qPrintable(all));
    QVERIFY(all.contains(QLatin1String("Page Up / Page Down")));
    QVERIFY(table->rowCount() >= 20);
    table->window()->close();
}

// Voxelizing shows its progress in the status bar, with Cancel, through both its phases (the
// voxels, then the views' data); the window stays usable to look at the old voxels, edits wait
// with a word why; Cancel in either phase keeps the old grid.
void TestMainWindow::cancelInTheLastStageKeepsTheOldGrid()
{
    MainWindow w;
    openSampleWindow(w);
    const std::uint64_t before = w.document()->grid().voxelCount();
    VoxelizeDock *dock = w.voxelizeDock();
    dock->backend()->setCurrentIndex(dock->backend()->findData(int(Backend::Cpu)));
    dock->resolution()->setValue(1024);
    QWidget *progress = w.findChild<QWidget *>(QStringLiteral("TaskProgress"));
    QVERIFY(progress && !progress->isVisible());
    QProgressBar *bar = progress->findChild<QProgressBar *>();
    QToolButton *cancel = progress->findChild<QToolButton *>(QStringLiteral("TaskCancel"));
    QVERIFY(bar && cancel);
    QAction *selectAll = w.findChild<QAction *>(QStringLiteral("SelectAllAction"));
    QVERIFY(selectAll && selectAll->isEnabled());
    for (const bool late : {false, true}) {
        w.files()->voxelize();
        QVERIFY(w.isBusy());
        QTRY_VERIFY_WITH_TIMEOUT(progress->isVisible(), Timeout);
        QVERIFY(!w.findChild<QAction *>(QStringLiteral("UndoAction"))->isEnabled());
        QVERIFY(!selectAll->isEnabled());
        if (!late) {
            // Meanwhile the old voxels are there to look at; a Pencil click waits, and says so.
            w.editorState()->setTool(QStringLiteral("pencil"));
            SliceView *slice = w.slicePanel()->view();
            std::optional<glm::ivec3> empty;
            for (int x = 0; x < 128 && !empty; ++x)
                if (!w.document()->grid().isOn(glm::ivec3(x, 0, slice->index())))
                    empty = glm::ivec3(x, 0, slice->index());
            QVERIFY(empty);
            QTest::mouseClick(slice, Qt::LeftButton, {}, slice->centreOf(*empty).toPoint());
            QVERIFY(!w.document()->grid().isOn(*empty));
            QVERIFY2(w.statusBar()->currentMessage().contains(QLatin1String("not changed")), qPrintable(w.statusBar()->currentMessage()));
            QTRY_VERIFY_WITH_TIMEOUT(bar->value() > 0 && bar->value() < 80, Timeout); // the voxels
        } else {
            QTRY_VERIFY_WITH_TIMEOUT(bar->value() >= 80, Timeout); // the views' data
        }
        QElapsedTimer t;
        t.start();
        cancel->click(); // as a user presses it
        waitIdle(w);
        qInfo("cancelled %s in %lld ms", late ? "while the views' data was made" : "while voxelizing", static_cast<long long>(t.elapsed()));
        QVERIFY(!progress->isVisible());
        QCOMPARE(w.document()->grid().voxelCount(), before);
        QCOMPARE(std::max({w.document()->grid().spec().dims.x, w.document()->grid().spec().dims.y, w.document()->grid().spec().dims.z}), 128);
        QVERIFY(!w.document()->isLocked());
        QVERIFY(selectAll->isEnabled());
    }
    // Escape cancels as the button does (the selection's Escape waits with the other edits).
    w.activateWindow();
    QVERIFY(QTest::qWaitForWindowActive(&w));
    w.slicePanel()->view()->setFocus();
    w.files()->voxelize();
    QTRY_VERIFY_WITH_TIMEOUT(progress->isVisible() && bar->value() > 0, Timeout);
    QVERIFY(!w.findChild<QAction *>(QStringLiteral("ClearSelectionAction"))->isEnabled());
    {
        QElapsedTimer t;
        t.start();
        QTest::keyClick(w.slicePanel()->view(), Qt::Key_Escape);
        waitIdle(w);
        qInfo("cancelled by Escape in %lld ms", static_cast<long long>(t.elapsed()));
    }
    QCOMPARE(w.document()->grid().voxelCount(), before);
    QVERIFY(!w.findChild<QAction *>(QStringLiteral("CancelWorkAction"))->isEnabled());
    // Cancel pressed as the work ends (its result waits for the window): the old voxels stay
    // too, and a mesh loaded then is not taken, nor voxelized. (A Cancel leaves its button
    // disabled, "cancelling", when the work outlasts the progress's 100 ms tick, as the loop's
    // may: the next work enables it again, before any tick.)
    cancel->setEnabled(false);
    w.files()->voxelize();
    QVERIFY(cancel->isEnabled());
    QElapsedTimer t;
    t.start();
    while (!w.files()->taskEnded() && t.elapsed() < Timeout)
        QThread::msleep(5); // no events: the result cannot be taken meanwhile
    QVERIFY(w.files()->taskEnded());
    cancel->click();
    waitIdle(w);
    QCOMPARE(w.document()->grid().voxelCount(), before);
    QVERIFY2(w.statusBar()->currentMessage().contains(QLatin1String("cancelled")), qPrintable(w.statusBar()->currentMessage()));
    const QString source = w.document()->sourcePath();
    w.files()->openFile(test::assimpModel(QStringLiteral("OBJ/box.obj")));
    QVERIFY(w.isBusy());
    t.start();
    while (!w.files()->taskEnded() && t.elapsed() < Timeout)
        QThread::msleep(5);
    cancel->click();
    waitIdle(w);
    QVERIFY(!w.isBusy());
    QCOMPARE(w.document()->sourcePath(), source);
    QCOMPARE(w.document()->grid().voxelCount(), before);
}

void TestMainWindow::hoveringMovesNothing()
{
    MainWindow w;
    openSampleWindow(w);
    QTest::qWait(100);
    SliceView *slice = w.slicePanel(2)->view();
    const QRect views[] = {w.volumeView()->geometry(), slice->geometry(), w.slicePanel(0)->geometry(), w.inspector()->geometry()};
    // Sweep the mouse over the slice (empty and occupied voxels, short and long numbers) and
    // out of it: the inspector's texts change, the layout does not.
    for (int x = 5; x < slice->width(); x += 23) {
        QTest::mouseMove(w.windowHandle(), slice->mapTo(&w, QPoint(x, slice->height() / 2 + (x % 7) * 9)));
        QCoreApplication::processEvents();
    }
    QTest::mouseMove(w.windowHandle(), w.volumeView()->mapTo(&w, QPoint(5, 5)));
    QTest::qWait(50);
    QCOMPARE(w.volumeView()->geometry(), views[0]);
    QCOMPARE(slice->geometry(), views[1]);
    QCOMPARE(w.slicePanel(0)->geometry(), views[2]);
    QCOMPARE(w.inspector()->geometry(), views[3]);
}

void TestMainWindow::cameraPresetsAndOrthographic()
{
    MainWindow w;
    openPyramidWindow(w, test::scratchDir(QStringLiteral("presets")));
    const GridSpec &spec = w.document()->grid().spec();
    auto screen = [&](glm::dvec3 world) { return w.volumeView()->screenPosition(glm::vec3(spec.worldToIndex(world))); };
    auto near = [](QPointF a, QPointF b) { return (a - b).manhattanLength() < 1.5; };
    QAction *ortho = w.findChild<QAction *>(QStringLiteral("OrthographicAction"));
    QCOMPARE(ortho->shortcut(), QKeySequence(Qt::KeypadModifier | Qt::Key_5));
    ortho->setChecked(true);
    QVERIFY(w.volumeView()->isOrthographic());
    // Front (keypad 1), Y up: the view looks along -Z, so points along Z coincide and the apex is straight above.
    w.findChild<QAction *>(QStringLiteral("CameraPreset%1").arg(int(VolumeView::Preset::Front)))->trigger();
    QVERIFY(near(screen({0, 0, 0}), screen({0, 0, 1})));
    QVERIFY(std::abs(screen({0, 2, 0}).x() - screen({0, 0, 0}).x()) < 1.5 && screen({0, 2, 0}).y() < screen({0, 0, 0}).y());
    // Right: along -X. Top: down -Y, the apex over the base's centre.
    w.findChild<QAction *>(QStringLiteral("CameraPreset%1").arg(int(VolumeView::Preset::Right)))->trigger();
    QVERIFY(near(screen({0, 0, 0}), screen({1, 0, 0})));
    w.findChild<QAction *>(QStringLiteral("CameraPreset%1").arg(int(VolumeView::Preset::Top)))->trigger();
    QVERIFY(near(screen({0, 0, 0}), screen({0, 2, 0})));
    // In perspective, points off the view's axis at different depths land apart; parallel, together.
    ortho->setChecked(false);
    w.findChild<QAction *>(QStringLiteral("CameraPreset%1").arg(int(VolumeView::Preset::Front)))->trigger();
    QVERIFY(!near(screen({0.5, 0, 0}), screen({0.5, 0, 1})));
    ortho->setChecked(true);
    QVERIFY(near(screen({0.5, 0, 0}), screen({0.5, 0, 1})));
}

void TestMainWindow::measurementsLeaveTheSettingsAlone()
{
    // A user's settings file; measurement and screenshot runs of the real program, with
    // their own window sizes and resolutions, leave it byte for byte (and leave no recovery file).
    QTemporaryDir home;
    const QString config = home.filePath(QStringLiteral("config/Voxsmith/Voxsmith.conf"));
    QVERIFY(QDir().mkpath(QFileInfo(config).absolutePath()));
    const QByteArray user = "[General]\nresolution=333\nlayout=-1\n";
    QVERIFY(test::writeFile(config, user));
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("XDG_CONFIG_HOME"), home.filePath(QStringLiteral("config")));
    env.insert(QStringLiteral("XDG_DATA_HOME"), home.filePath(QStringLiteral("data")));
    const QStringList runs[] = {
        {QStringLiteral("--measure-fps"), QStringLiteral("--view-size"), QStringLiteral("700x400"), QStringLiteral("--resolution"), QStringLiteral("40")},
        {QStringLiteral("--screenshot"), home.filePath(QStringLiteral("shot.png")), QStringLiteral("--size"), QStringLiteral("900x500")},
    };
    for (const QStringList &args : runs) {
        QProcess app;
        app.setProcessEnvironment(env);
        app.start(QStringLiteral(VOXSMITH_APP), args);
        QVERIFY(app.waitForFinished(120000));
        QVERIFY2(app.exitCode() == 0, app.readAllStandardError().constData());
        QCOMPARE(test::readFile(config), user);
    }
    QVERIFY(!QImage(home.filePath(QStringLiteral("shot.png"))).isNull());
    QVERIFY(!QDir(home.filePath(QStringLiteral("data/Voxsmith/Voxsmith/recovery"))).exists()
            || QDir(home.filePath(QStringLiteral("data/Voxsmith/Voxsmith/recovery"))).isEmpty());
}

namespace {
/// Runs the app with @p args (a scripted run: it quits by itself) in a scratch home; its
/// standard output in @p out. False, said, when it did not end well within 3 minutes.
bool runScripted(const QStringList &args, QString &out)
{
    QTemporaryDir home;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert(QStringLiteral("XDG_CONFIG_HOME"), home.filePath(QStringLiteral("config")));
    env.insert(QStringLiteral("XDG_DATA_HOME"), home.filePath(QStringLiteral("data")));
    QProcess app;
    app.setProcessEnvironment(env);
    app.start(QStringLiteral(VOXSMITH_APP), args);
    const bool ended = app.waitForFinished(180000);
    out = QString::fromUtf8(app.readAllStandardOutput());
    if (ended && app.exitStatus() == QProcess::NormalExit && app.exitCode() == 0)
        return true;
    qWarning("%s: %s", qPrintable(args.first()), app.readAllStandardError().constData());
    return false;
}
} // namespace

// The edit benchmark times each edit, undo and redo from its event to the next frame of every
// view, and says so where a view drew none (its figures go to docs/performance.md, not here).
void TestMainWindow::editBenchmarkTimesEventToFrame()
{
    QString out;
    QVERIFY(runScripted({QStringLiteral("--measure-edits"), QStringLiteral("--size"), QStringLiteral("900x600"), QStringLiteral("--resolution"),
                         QStringLiteral("40")},
                        out));
    for (const char *what : {"one-voxel edit", "undo", "redo"}) {
        const QRegularExpression line(QStringLiteral("%1 to the next frame: median (\\d+) ms").arg(QLatin1String(what)));
        QVERIFY2(line.match(out).hasMatch(), qPrintable(out));
    }
    QVERIFY2(out.contains(QStringLiteral("each event to the next frame of the Z slice and the 3D view: median ")), qPrintable(out));
    for (const char *what : {"box add", "select all", "paste them", "turn the whole model 90 degrees", "magic wand"})
        QVERIFY2(out.contains(QRegularExpression(QStringLiteral("%1[^;\\n]*[,:] \\d+ ms to the next frame").arg(QLatin1String(what)))),
                 qPrintable(QStringLiteral("%1 in %2").arg(QLatin1String(what), out)));
    QVERIFY2(!out.contains(QStringLiteral("no frame")), qPrintable(out));
}

// `voxsmith --measure-cancel` on a small mesh: its lines, and the voxels kept after every Cancel.
void TestMainWindow::cancelBenchmarkPressesInEachPhase()
{
    QString out;
    QVERIFY(runScripted({QStringLiteral("--measure-cancel"), QStringLiteral("--size"), QStringLiteral("900x600"), QStringLiteral("--resolution"),
                         QStringLiteral("200"), test::assimpModel(QStringLiteral("OBJ/spider.obj"))},
                        out));
    QVERIFY2(out.contains(QRegularExpression(QStringLiteral("mesh loaded at \\d+ ms, voxelized at \\d+ ms, views' data at \\d+ ms"))), qPrintable(out));
    for (const char *phase : {"loading the mesh", "voxelizing", "building the views' data"})
        QVERIFY2(out.contains(QRegularExpression(QStringLiteral("Cancel while %1: (median \\d+ ms|not caught)").arg(QLatin1String(phase)))),
                 qPrintable(out));
    QVERIFY2(out.contains(QStringLiteral("the voxels after every Cancel: those from before")), qPrintable(out));
}

int main(int argc, char **argv)
{
    QSurfaceFormat format;
    format.setVersion(3, 3);
    format.setProfile(QSurfaceFormat::CoreProfile);
    format.setDepthBufferSize(24);
    QSurfaceFormat::setDefaultFormat(format);
    QApplication app(argc, argv);
    QApplication::setOrganizationName(QStringLiteral("VoxsmithTests"));
    QApplication::setApplicationName(QStringLiteral("test_mainwindow"));
    TestMainWindow t;
    return QTest::qExec(&t, argc, argv);
}

#include "test_mainwindow.moc"
