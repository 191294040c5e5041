#include "documentactions.h"

#include "backgroundtask.h"
#include "counttext.h"
#include "docks/voxelizedock.h"
#include "document/autosave.h"
#include "document/editorstate.h"
#include "formats/openvdbreader.h"
#include "formats/vdbformat.h"
#include "formats/voxelformat.h"
#include "mesh/meshgen.h"
#include "mesh/meshimporter.h"
#include "views/volumeview.h"
#include "voxelize/voxelizer.h"

#include <QComboBox>
#include <QDateTime>
#include <QDialog>
#include <QDialogButtonBox>
#include <QDir>
#include <QElapsedTimer>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QInputDialog>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <QTimer>
#include <QUndoStack>
#include <QVBoxLayout>

#include <memory>

namespace voxsmith {

DocumentActions::DocumentActions(QWidget *window, Document *document, EditorState *state, VoxelizeDock *dock, VolumeView *volume)
    : QObject(window), m_window(window), m_document(document), m_state(state), m_dock(dock), m_volume(volume), m_autosaver(new Autosaver(this))
{
    // Autosave: while there are unsaved changes, a recovery copy every few minutes; none
    // once the document is saved, discarded or closed.
    connect(m_autosaver, &Autosaver::due, this, &DocumentActions::autosave);
    connect(m_autosaver, &Autosaver::saved, this, [this](const QString &error) {
        if (!error.isEmpty()) {
            m_autosaveNeeded = true; // try again at the next interval
            Q_EMIT message(tr("Could not save a recovery copy: %1").arg(error), 10000);
        }
    });
    connect(m_document->undoStack(), &QUndoStack::indexChanged, this, [this] { m_autosaveNeeded = true; });
    connect(m_document->undoStack(), &QUndoStack::cleanChanged, this, [this](bool clean) {
        if (clean)
            m_autosaver->discard();
    });
    connect(m_dock, &VoxelizeDock::voxelizeRequested, this, [this] { voxelize(); });
}

DocumentActions::~DocumentActions()
{
    delete m_task; // waits for (and cancels) work in flight
}

QString DocumentActions::taskLabel() const { return m_task ? m_task->label() : QString(); }

int DocumentActions::taskPercent() const { return m_task ? m_task->percent() : -1; }

bool DocumentActions::taskEnded() const { return m_task && m_task->hasEnded(); }

void DocumentActions::cancelWork()
{
    if (m_task)
        m_task->cancel();
}

QString DocumentActions::lastVoxelizeSummary() const
{
    if (m_lastVoxelizeSeconds < 0.0)
        return QString();
    return tr("voxelized in %1 s (%2)").arg(m_lastVoxelizeSeconds, 0, 'f', 2).arg(m_lastBackend);
}

void DocumentActions::askNewDocument()
{
    if (m_task || !maybeSave(tr("starting a new document"), [this] { askNewDocument(); }))
        return;
    bool ok = false;
    const int n = QInputDialog::getInt(m_window, tr("New"), tr("Grid size (voxels along each side):"), 64, VoxelizeOptions::MinResolution,
                                       VoxelizeOptions::MaxResolution, 1, &ok);
    if (ok)
        makeEmptyDocument(n); // asked above already
}

void DocumentActions::askOpenMesh()
{
    const QStringList patterns = MeshImporter::nameFilters();
    const QString filter = tr("Meshes (%1)").arg(patterns.join(QLatin1Char(' '))) + QStringLiteral(";;") + tr("All files (*)");
    if (const QString path = askFile(tr("Open Mesh"), filter, false); !path.isEmpty())
        openFile(path);
}

void DocumentActions::askAddMeshAsLayer()
{
    if (!m_document->hasGrid()) {
        showError(tr("Nothing to add to"), tr("Open or voxelize a model first: a mesh added as a layer takes its voxel size."));
        return;
    }
    const QString filter = tr("Meshes (%1)").arg(MeshImporter::nameFilters().join(QLatin1Char(' '))) + QStringLiteral(";;") + tr("All files (*)");
    if (const QString path = askFile(tr("Add Mesh as Layer"), filter, false); !path.isEmpty())
        addMeshAsLayer(QFileInfo(path).absoluteFilePath());
}

void DocumentActions::addMeshAsLayer(const QString &abs)
{
    const QString name = QFileInfo(abs).completeBaseName();
    voxelizeOnGrid(abs, tr("Adding %1 as a layer").arg(QFileInfo(abs).fileName()), tr("Cannot add the mesh"),
                   [this, name, abs](VoxelGrid grid, const glm::ivec3 &low, const glm::ivec3 &high) {
                       return m_document->addGridAsLayer(std::move(grid), name, low, high, abs);
                   });
}

void DocumentActions::voxelizeLayerAgain()
{
    const int index = m_document->currentLayer();
    const QString title = tr("Cannot voxelize the layer again");
    if (const Result<void> ok = m_document->canRevoxelizeLayer(index); !ok) {
        showError(title, ok.error().message);
        return;
    }
    const QString abs = m_document->layerMeshPath(index), name = m_document->layer(index).name;
    if (!QFileInfo(abs).isFile()) {
        showError(title, tr("The layer \u201c%1\u201d was made from %2, which is not there any more.").arg(name, QDir::toNativeSeparators(abs)));
        return;
    }
    const int id = m_document->layer(index).id;
    voxelizeOnGrid(abs, tr("Voxelizing \u201c%1\u201d again").arg(name), title, [this, id](VoxelGrid grid, const glm::ivec3 &low, const glm::ivec3 &high) {
        for (int l = 0; l < m_document->layerCount(); ++l)
            if (m_document->layer(l).id == id)
                return m_document->revoxelizeLayer(l, std::move(grid), low, high);
        return Result<void>(makeError(Error::Kind::Input, tr("The layer was deleted meanwhile.")));
    });
}

void DocumentActions::voxelizeOnGrid(const QString &abs, const QString &doing, const QString &errorTitle,
                                     std::function<Result<void>(VoxelGrid, const glm::ivec3 &, const glm::ivec3 &)> place)
{
    // The mesh's box in its own units decides how far the grid grows; then it is voxelized
    // on that grid with the dock's settings.
    struct Out
    {
        std::optional<Result<VoxelGrid>> grid;
        glm::ivec3 low{0}, high{0};
    };
    auto out = std::make_shared<Out>();
    const MeshImporter::Options import = meshOptions();
    const GridSpec spec = m_document->grid().spec();
    VoxelizeOptions options = m_dock->options();
    runTask(doing,
            [=](Interrupter &i) {
                PhaseInterrupter loading(i, 0, 30), voxelizing(i, 30, 100);
                Result<TriangleMesh> mesh = MeshImporter::load(abs, import, loading);
                if (!mesh) {
                    out->grid.emplace(mesh.error());
                    return;
                }
                const Bounds b = mesh->bounds();
                VoxelizeOptions o = options;
                o.grid = Document::grownToHold(spec, b.min, b.max, out->low, out->high);
                out->grid.emplace(Voxelizer::run(mesh.value(), o, voxelizing));
            },
            [=, this] {
                Result<VoxelGrid> &g = *out->grid;
                if (m_cancelPressed || (!g && g.error().kind == Error::Kind::Cancelled))
                    return;
                if (!g) {
                    showError(errorTitle, g.error().message);
                    return;
                }
                if (const Result<void> r = place(std::move(g).value(), out->low, out->high); !r)
                    showError(errorTitle, r.error().message);
            });
}

void DocumentActions::askOpenVoxels()
{
    QStringList filters, patterns;
    for (const auto &f : FormatRegistry::all())
        if (f->capabilities() & VoxelFormat::Read) {
            filters << f->nameFilter();
            for (const QString &e : f->extensions())
                patterns << QStringLiteral("*.") + e;
        }
    filters.prepend(tr("Voxel files (%1)").arg(patterns.join(QLatin1Char(' '))));
    if (const QString path = askFile(tr("Open Voxels"), filters.join(QStringLiteral(";;")), false); !path.isEmpty())
        openFile(path);
}

void DocumentActions::askExportVdb()
{
    // Not the document's own name: an export there would replace the document (see exportTo()).
    const QString base = QFileInfo(m_document->sourcePath()).completeBaseName();
    const bool own = !m_document->filePath().isEmpty() && QFileInfo(m_document->filePath()).completeBaseName() == base;
    const QString suggested = base + (own ? QStringLiteral("-export.vdb") : QStringLiteral(".vdb"));
    const QString path = askFile(tr("Export VDB"), FormatRegistry::forName(QStringLiteral("vdb"))->nameFilter(), true, suggested);
    if (!path.isEmpty())
        exportTo(path.endsWith(QLatin1String(".vdb"), Qt::CaseInsensitive) ? path : path + QStringLiteral(".vdb"));
}

DocumentActions::Answer DocumentActions::confirm(const QString &title, const QString &boxName, const QString &question, const QString &detail,
                                                 bool discard, bool warning)
{
    if (m_confirmHook)
        return m_confirmHook(question + QLatin1Char(' ') + detail);
    QMessageBox box(warning ? QMessageBox::Warning : QMessageBox::Question, title, question,
                    QMessageBox::Save | (discard ? QMessageBox::Discard : QMessageBox::NoButton) | QMessageBox::Cancel, m_window);
    box.setObjectName(boxName);
    box.setInformativeText(detail);
    box.setDefaultButton(QMessageBox::Save);
    const int r = box.exec();
    return r == QMessageBox::Save ? Answer::Save : r == QMessageBox::Discard ? Answer::Discard : Answer::Cancel;
}

bool DocumentActions::maybeSave(const QString &doing, std::function<void()> retry)
{
    if (!m_document->hasEdits())
        return true;
    const int n = m_document->editCount();
    const QString question = tr("Save the changes to %1 before %2?").arg(m_document->displayName(), doing);
    const QString detail = n > 0 ? tr("%1 %2 in no file yet.").arg(countText(qulonglong(n), tr("edit"), tr("edits")), n == 1 ? tr("is") : tr("are")) : tr("The changes are in no file yet.");
    const Answer answer = confirm(tr("Unsaved Changes"), QStringLiteral("ConfirmBox"), question, detail, true, false);
    if (answer == Answer::Discard)
        return true;
    if (answer == Answer::Save)
        save(std::move(retry));
    return false;
}

void DocumentActions::save(std::function<void()> then)
{
    if (m_document->filePath().isEmpty())
        saveAs(std::move(then));
    else
        saveTo(m_document->filePath(), std::move(then));
}

void DocumentActions::saveAs(std::function<void()> then)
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

void DocumentActions::saveTo(const QString &path, std::function<void()> then)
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
    auto file = std::make_shared<const DocumentSnapshot>(m_document->snapshot(*m_state));
    const int index = m_document->undoStack()->index(); // the state written
    auto error = std::make_shared<QString>();
    runTask(tr("Saving %1").arg(QFileInfo(abs).fileName()),
            [file, abs, error](Interrupter &i) {
                if (Result<void> r = file->write(abs, i); !r)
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
                Q_EMIT fileUsed(abs);
                Q_EMIT message(tr("Saved %1").arg(QDir::toNativeSeparators(abs)), 8000);
                if (then)
                    then();
            });
}

void DocumentActions::newDocument(int size)
{
    if (m_task || !maybeSave(tr("starting a new document"), [this, size] { newDocument(size); }))
        return;
    makeEmptyDocument(size);
}

void DocumentActions::makeEmptyDocument(int size)
{
    GridSpec spec;
    spec.dims = glm::ivec3(std::clamp(size, VoxelizeOptions::MinResolution, VoxelizeOptions::MaxResolution));
    spec.voxelSize = 1.0;
    spec.origin = glm::dvec3(0.0);
    VoxelGrid grid(spec);
    grid.setHasColour(true);
    m_document->setMesh(nullptr, QString());
    m_dock->setNote(QString());
    m_lastVoxelizeSeconds = -1.0;
    m_document->setGrid(std::move(grid));
}

QString DocumentActions::chooseShapeGrid(const QString &abs, const VdbFileInfo &info)
{
    const std::vector<VdbGridInfo> shapes = info.shapeGrids();
    const QString shape = info.defaultShapeGrid();
    if (shapes.size() <= 1 || info.isDocument() || info.hasLayers())
        return shape;
    QStringList choices;
    int current = 0;
    for (const VdbGridInfo &g : shapes) {
        if (g.name == shape)
            current = int(choices.size());
        const QString kind = g.gridClass.isEmpty() ? g.valueType : QStringLiteral("%1 %2").arg(g.valueType, g.gridClass);
        choices << (g.activeVoxels ? tr("%1 (%2, %3)").arg(g.name, kind, countText(g.activeVoxels, tr("voxel"), tr("voxels")))
                                   : tr("%1 (%2)").arg(g.name, kind));
    }
    int chosen = -1;
    if (m_gridChoiceHook) {
        chosen = m_gridChoiceHook(choices);
    } else {
        bool ok = false;
        const QString item = QInputDialog::getItem(m_window, tr("Open Voxels"), tr("%1 has several grids. Which one holds the voxels?").arg(QFileInfo(abs).fileName()),
                                                   choices, current, false, &ok);
        chosen = ok ? int(choices.indexOf(item)) : -1;
    }
    return chosen < 0 || chosen >= int(shapes.size()) ? QString() : shapes[std::size_t(chosen)].name;
}

void DocumentActions::openVdb(const QString &abs, bool recovered)
{
    // Its description first, off the GUI thread too (the helper may take its time limit on a
    // hostile file), then the grid: two pieces of work, with a question between them where
    // several grids could be the voxels.
    const QString label = tr("Reading %1").arg(recovered ? tr("the recovered document") : QFileInfo(abs).fileName());
    auto info = std::make_shared<std::optional<Result<VdbFileInfo>>>();
    runTask(label, [=](Interrupter &i) { info->emplace(inspectVdb(abs, i)); },
            [=, this] {
                if (m_cancelPressed || !*info)
                    return;
                const Result<VdbFileInfo> &r = **info;
                if (!r) {
                    if (r.error().kind != Error::Kind::Cancelled)
                        showError(tr("Cannot open voxels"), r.error().message);
                    return;
                }
                if (r->shapeGrids().empty()) {
                    showError(tr("Cannot open voxels"), tr("Cannot open %1: %2").arg(QFileInfo(abs).fileName(), r->whyNoShape()));
                    return;
                }
                if (const QString shape = chooseShapeGrid(abs, r.value()); !shape.isEmpty())
                    readVdbGrid(abs, recovered, r.value(), shape, label);
            });
}

void DocumentActions::readVdbGrid(const QString &abs, bool recovered, const VdbFileInfo &info, const QString &shape, const QString &label)
{
    struct Out
    {
        std::unique_ptr<VoxelGrid> grid;
        std::vector<LayerFile> layers; // a document's layers past the first, whose grids follow
        std::vector<VoxelGrid> more;
        Error error;
        std::shared_ptr<const TriangleMesh> mesh;
        std::shared_ptr<VolumeView::Prepared> view;
    };
    auto out = std::make_shared<Out>();
    const bool document = info.isDocument(), layered = info.hasLayers();
    const std::size_t budget = m_volume->movingBudget();
    const MeshImporter::Options import = meshOptions();
    runTask(label,
            [=](Interrupter &i) {
                Result<VoxelGrid> read = readVdb(abs, shape, i);
                if (read)
                    out->grid = std::make_unique<VoxelGrid>(std::move(read).value());
                else
                    out->error = read.error();
                if (out->grid && (document || layered))
                    readLayers(abs, *out->grid, out->layers, out->more, out->error, i);
                if (!out->error.message.isEmpty())
                    out->grid.reset();
                // (With several layers the views make their data from what the layers show.)
                if (out->grid && out->more.empty())
                    out->view = VolumeView::prepare(*out->grid, budget, VolumeView::RestBudget, nullptr, true);
                // A document's source mesh comes back too, for Voxelize Again and the wireframe.
                const QString meshPath = out->grid && document ? out->grid->metadata().value(QStringLiteral("source_path")) : QString();
                if (!meshPath.isEmpty() && QFileInfo(meshPath).isFile()) {
                    Result<TriangleMesh> mesh = MeshImporter::load(meshPath, import, i);
                    if (mesh)
                        out->mesh = std::make_shared<const TriangleMesh>(std::move(mesh).value());
                }
            },
            [=, this] {
                if (!out->grid || m_cancelPressed) { // Cancel pressed as the reading ended keeps what there was too
                    if (!m_cancelPressed && out->error.kind != Error::Kind::Cancelled) // a cancelled open says nothing, as everywhere
                        showError(tr("Cannot open voxels"), out->error.message);
                    return;
                }
                VoxelGrid &grid = *out->grid;
                const QString filePath = recovered ? grid.metadata().value(QStringLiteral("voxsmith_file")) : abs;
                const QString source = recovered ? grid.metadata().value(QStringLiteral("voxsmith_source")) : QString();
                // Ours say which way is up, and so does the writer of some others' (the reader
                // takes Blender's as Z up, Houdini's as Y up); for the rest the user is asked.
                const bool askUp = !document && !hasDeclaredUpAxis(grid);
                m_document->setUpAxis(modelUpAxis(grid));
                const int current = currentLayerOf(grid.metadata());
                takeDocumentState(grid, document);
                const QString meshPath = m_document->meshPath();
                m_lastVoxelizeSeconds = -1.0; // the status line has no voxelize time for a file
                m_dock->setNote(QString());
                m_volume->adopt(out->view);
                const QString shownSource = !source.isEmpty() ? source : !meshPath.isEmpty() ? meshPath : abs;
                if (out->more.empty()) {
                    m_document->setGrid(std::move(grid), shownSource);
                } else {
                    out->more.insert(out->more.begin(), std::move(grid));
                    m_document->setLayers(std::move(out->more), out->layers, current, shownSource);
                }
                if (out->mesh)
                    m_document->attachMesh(out->mesh);
                // Only Voxsmith's own documents are saved over; another program's .vdb is
                // saved under a name the user chooses.
                m_document->setFilePath(document ? filePath : QString());
                if (recovered) {
                    m_document->markUnsaved();
                    Autosaver::remove(abs); // from now on this instance keeps the recovery copy
                    m_autosaveNeeded = true;
                    Q_EMIT restoredFromRecovery();
                } else {
                    Q_EMIT fileUsed(abs);
                }
                if (askUp)
                    askUpAxis(abs);
            });
}

void DocumentActions::askUpAxis(const QString &path)
{
    // One question at a time, about the file open now.
    for (QMessageBox *old : m_window->findChildren<QMessageBox *>(QStringLiteral("UpAxisQuestion")))
        old->close();
    auto *box = new QMessageBox(QMessageBox::Question, tr("Which Way Is Up?"),
                                tr("%1 does not say which of its axes points up. It is shown Y up, as Houdini and Maya "
                                   "write volumes; volumes from Blender are Z up.\n\nView > Up changes this later too.")
                                    .arg(QFileInfo(path).fileName()),
                                QMessageBox::NoButton, m_window);
    box->setObjectName(QStringLiteral("UpAxisQuestion"));
    box->setAttribute(Qt::WA_DeleteOnClose);
    QPushButton *y = box->addButton(tr("Y Up (Houdini, Maya)"), QMessageBox::AcceptRole);
    y->setObjectName(QStringLiteral("UpAxisY"));
    QPushButton *z = box->addButton(tr("Z Up (Blender)"), QMessageBox::AcceptRole);
    z->setObjectName(QStringLiteral("UpAxisZ"));
    box->setDefaultButton(y);
    box->setEscapeButton(y); // closing it keeps Y up (and lets it close at all)
    connect(z, &QPushButton::clicked, this, [this, path] {
        if (m_document->sourcePath() != path)
            return; // another file was opened meanwhile
        m_document->setUpAxis(2);
        m_volume->frameAll();
    });
    box->open();
}

void DocumentActions::readLayers(const QString &path, const VoxelGrid &first, std::vector<LayerFile> &layers, std::vector<VoxelGrid> &more,
                                 Error &error, Interrupter &interrupter)
{
    layers = VdbFormat::layerList(first.metadata());
    Result<std::vector<VoxelGrid>> sets = VdbFormat::readLayerSets(path, first.spec(), layers, [&](const QString &grid) {
        return readVdb(path, grid, interrupter);
    });
    if (!sets)
        error = sets.error();
    else
        more = std::move(sets).value();
}

void DocumentActions::takeDocumentState(VoxelGrid &grid, bool document)
{
    if (!document) {
        m_document->setOrigin(QString());
        return;
    }
    m_document->restoreState(grid, *m_state, m_dock->options());
    // For Voxelize Again; the backend stays the user's: the file records the one that ran
    // ("cpu" for Automatic here), a machine's choice, not the document's.
    VoxelizeOptions shown = m_document->voxelizeOptions();
    shown.backend = m_dock->options().backend;
    m_dock->setOptions(shown);
}

void DocumentActions::autosave()
{
    if (!m_document->hasEdits() || !m_autosaveNeeded || !m_document->hasGrid() || m_autosaver->isSaving() || m_document->inStroke())
        return;
    auto file = std::make_shared<DocumentSnapshot>(m_document->snapshot(*m_state));
    file->metadata()[QStringLiteral("voxsmith_file")] = m_document->filePath();
    file->metadata()[QStringLiteral("voxsmith_source")] = m_document->sourcePath();
    file->metadata()[QStringLiteral("voxsmith_autosaved")] = QDateTime::currentDateTime().toString(Qt::ISODate);
    if (m_autosaver->save(file))
        m_autosaveNeeded = false;
}

bool DocumentActions::offerRecovery()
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
        QMessageBox box(QMessageBox::Question, tr("Restore Unsaved Changes"), question, QMessageBox::NoButton, m_window);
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

QString DocumentActions::askFile(const QString &caption, const QString &filter, bool save, const QString &suggested, QString *selectedFilter)
{
    const QString folder = suggested.isEmpty() ? m_lastFolder : QDir(m_lastFolder).filePath(suggested);
    const QString path = m_fileDialogHook ? m_fileDialogHook(caption, folder, filter, save)
        : save ? QFileDialog::getSaveFileName(m_window, caption, folder, filter, selectedFilter)
               : QFileDialog::getOpenFileName(m_window, caption, folder, filter, selectedFilter);
    if (!path.isEmpty())
        m_lastFolder = QFileInfo(path).absolutePath();
    return path;
}

void DocumentActions::runTask(const QString &label, std::function<void(Interrupter &)> work, std::function<void()> done)
{
    if (m_task)
        return; // one piece of work at a time; the menus say so by being disabled
    m_task = new BackgroundTask(label, std::move(work), this);
    // No dialog: the progress shows in the status bar (with Cancel), and the window stays
    // usable meanwhile, to look at and inspect the voxels; edits wait, as the work's result
    // may replace them.
    m_document->setLocked(tr("%1: the voxels can be looked at, not changed, until it is done.").arg(label));
    Q_EMIT busyChanged(true);
    m_dock->voxelizeButton()->setEnabled(false);
    auto *timer = new QTimer(m_task);
    connect(timer, &QTimer::timeout, this, [this] {
        if (m_task)
            Q_EMIT taskProgress(m_task->label(), std::clamp(m_task->percent(), 0, 99), m_task->isCancelled());
    });
    timer->start(100);
    connect(m_task, &BackgroundTask::finished, this, [this, done = std::move(done)] {
        m_document->setLocked(QString());
        const bool outOfMemory = m_task->ranOutOfMemory();
        const QString label = m_task->label();
        // Work that ended as Cancel was pressed: a read or a voxelization is dropped (done()
        // looks), a save or an export that got written is reported as written.
        m_cancelPressed = m_task->isCancelled();
        m_task->deleteLater();
        m_task = nullptr;
        Q_EMIT busyChanged(false);
        if (outOfMemory)
            showError(tr("Out of memory"), tr("%1 ran out of memory and stopped. Your document is as it was; a lower resolution needs less.").arg(label));
        else
            done(); // may start the next task (loading a mesh goes on to voxelize it)
        if (m_task) {
            Q_EMIT busyChanged(true);
            return;
        }
        m_dock->voxelizeButton()->setEnabled(m_document->mesh() != nullptr);
        Q_EMIT taskFinished();
    });
    m_task->start();
}

void DocumentActions::openFile(const QString &path)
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
    if (FormatRegistry::forPath(path, VoxelFormat::Read))
        openVoxelFile(abs);
    else
        openMesh(abs);
}

void DocumentActions::openVoxelFile(const QString &abs)
{
    auto result = std::make_shared<std::optional<Result<std::vector<ReadLayer>>>>();
    auto format = std::shared_ptr<VoxelFormat>(FormatRegistry::forPath(abs, VoxelFormat::Read));
    runTask(tr("Reading %1").arg(QFileInfo(abs).fileName()),
            [=](Interrupter &i) { result->emplace(format->readLayers(abs, i)); },
            [=, this] {
                Result<std::vector<ReadLayer>> &r = **result;
                if (!r || m_cancelPressed) {
                    if (!m_cancelPressed && r.error().kind != Error::Kind::Cancelled)
                        showError(tr("Cannot open voxels"), r.error().message);
                    return;
                }
                m_document->setUpAxis(modelUpAxis(r->front().grid));
                if (r->size() == 1) {
                    m_document->setGrid(std::move(r->front().grid), abs);
                } else { // a .vox scene's layers, as layers
                    std::vector<VoxelGrid> grids;
                    std::vector<LayerFile> layers;
                    for (ReadLayer &l : r.value()) {
                        layers.push_back({l.name, QString(), l.source, l.visible, l.locked});
                        grids.push_back(std::move(l.grid));
                    }
                    m_document->setLayers(std::move(grids), layers, 0, abs);
                }
                Q_EMIT fileUsed(abs);
                // A file that opened with something wrong in it says what was assumed.
                if (!format->lastRead().warnings.isEmpty())
                    showWarnings(tr("Opened, with a warning"), abs, tr("opened"), format->lastRead().warnings, QStringLiteral("OpenWarningBox"));
            });
}

MeshImporter::Options DocumentActions::meshOptions() const
{
    MeshImporter::Options o;
    o.anyFolder = m_anyFolder;
    return o;
}

void DocumentActions::openMesh(const QString &abs)
{
    auto mesh = std::make_shared<std::optional<Result<TriangleMesh>>>();
    const MeshImporter::Options import = meshOptions();
    runTask(tr("Loading %1").arg(QFileInfo(abs).fileName()),
            [=](Interrupter &i) { mesh->emplace(MeshImporter::load(abs, import, i)); },
            [=, this] {
                Result<TriangleMesh> &r = **mesh;
                if (!r || m_cancelPressed) { // (Cancel pressed as the loading ended: nothing follows)
                    if (!m_cancelPressed && r.error().kind != Error::Kind::Cancelled)
                        showError(tr("Cannot open mesh"), r.error().message);
                    return;
                }
                const QStringList warnings = r->report().warnings;
                m_document->setUpAxis(MeshImporter::upAxisOf(abs));
                m_document->setMesh(std::make_shared<const TriangleMesh>(std::move(r).value()), abs, abs, warnings);
                Q_EMIT fileUsed(abs);
                m_dock->setNote(warnings.join(QLatin1Char('\n')));
                voxelize(); // at once: the window is never idle between loading and voxelizing
            });
}

void DocumentActions::openSample()
{
    if (m_task || !maybeSave(tr("opening the sample"), [this] { openSample(); }))
        return;
    m_document->setUpAxis(2); // the knot stands on a plate in the XY plane
    m_document->setMesh(std::make_shared<const TriangleMesh>(meshgen::sample()), tr("Built-in sample"));
    // The sample is small: 128 unless the command line said otherwise, without changing the
    // resolution the user set (and the settings keep).
    VoxelizeOptions o = m_dock->options();
    if (!m_resolutionOverride)
        o.resolution = 128;
    voxelize(o);
}

void DocumentActions::overrideResolution(int n)
{
    VoxelizeOptions o = m_dock->options();
    o.resolution = std::clamp(n, VoxelizeOptions::MinResolution, VoxelizeOptions::MaxResolution);
    m_dock->setOptions(o);
    m_resolutionOverride = true;
}

void DocumentActions::voxelize(std::optional<VoxelizeOptions> chosen)
{
    const std::shared_ptr<const TriangleMesh> mesh = m_document->sharedMesh();
    if (!mesh || m_task)
        return;
    if (!maybeSave(tr("voxelizing again"), [this, chosen] { voxelize(chosen); }))
        return;
    const VoxelizeOptions options = chosen.value_or(m_dock->options());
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
                // The voxels, then the 3D view's data, here rather than on the GUI thread; the
                // progress moves through both, and Cancel works until the new grid is shown.
                PhaseInterrupter voxelizing(i, 0, 80), viewData(i, 80, 100);
                out->grid.emplace(Voxelizer::run(*mesh, options, voxelizing, &out->stats, &out->notes));
                out->seconds = double(t.nsecsElapsed()) * 1e-9;
                if (*out->grid && !i.wasInterrupted())
                    out->view = VolumeView::prepare(out->grid->value(), budget, VolumeView::RestBudget, &viewData, true);
                if (i.wasInterrupted()) {
                    freeElsewhere(std::move(out->view));
                    if (*out->grid)
                        freeElsewhere(std::move(*out->grid).value());
                    out->grid.emplace(makeError(Error::Kind::Cancelled, QStringLiteral("cancelled")));
                }
            },
            [=, this] {
                Result<VoxelGrid> &g = *out->grid;
                if (m_cancelPressed || (!g && g.error().kind == Error::Kind::Cancelled)) {
                    // Cancel pressed as the work ended counts too: the user asked for the old voxels.
                    Q_EMIT message(m_document->grid().isEmpty() ? tr("Voxelization cancelled") : tr("Voxelization cancelled; the previous voxels are kept"), 5000);
                    return;
                }
                if (!g) {
                    showError(tr("Cannot voxelize"), g.error().message);
                    return;
                }
                if (m_document->sharedMesh() != mesh)
                    return; // a newer mesh arrived meanwhile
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
                m_dock->setNote(notes.join(QLatin1Char('\n')));
            });
}

void DocumentActions::exportTo(const QString &path, const QMap<QString, QString> &options)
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
    if (isDocumentFile(path)) {
        // An export there would turn the document into a plain file for other programs.
        const QString question = tr("%1 is this document's own file. Save the document instead?").arg(QFileInfo(path).fileName());
        const QString detail = tr("An export keeps only what other programs read: the link to the source mesh, the voxels' exact "
                                  "colours, normals and sample counts, and the document's colours would be lost from that file. "
                                  "To export, choose another name.");
        if (confirm(tr("Export Over the Document"), QStringLiteral("ExportOverDocumentBox"), question, detail, false, true) == Answer::Save)
            save();
        return;
    }
    // The grid is copied so that edits during a long export cannot race with the writer.
    auto grid = std::make_shared<VoxelGrid>(m_document->grid());
    setModelUpAxis(*grid, m_document->upAxis());
    // With several layers, each too, for the formats that keep layers (.vox).
    auto layers = std::make_shared<std::vector<std::pair<WriteLayer, VoxelGrid>>>();
    if (m_document->layerCount() > 1)
        for (int l = 0; l < m_document->layerCount(); ++l) {
            const Layer &layer = m_document->layer(l);
            layers->push_back({WriteLayer{layer.name, layer.visible, nullptr, layer.locked, m_document->layerMeshPath(l)}, *layer.grid});
            setModelUpAxis(layers->back().second, m_document->upAxis());
        }
    // The mesh, while the voxels are as voxelizing it gave them (a level set is then measured from it).
    std::shared_ptr<const TriangleMesh> mesh = m_document->isUntouchedVoxelization() ? m_document->sharedMesh() : nullptr;
    auto result = std::make_shared<std::optional<Result<WriteReport>>>();
    runTask(tr("Writing %1").arg(QFileInfo(path).fileName()),
            [=](Interrupter &i) {
                WriteOptions wo;
                wo.values = options;
                wo.mesh = mesh.get();
                for (auto &[layer, g] : *layers) {
                    wo.layers.push_back(layer);
                    wo.layers.back().grid = &g;
                }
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
                Q_EMIT message(tr("Exported %1").arg(files.join(QStringLiteral(", "))), 8000);
                if (!r->warnings.isEmpty())
                    showWarnings(tr("Exported, with a warning"), path, tr("written"), r->warnings, QStringLiteral("ExportWarningBox"));
                // An export is a file for other programs: the document stays unsaved.
            });
}

bool DocumentActions::isDocumentFile(const QString &path) const
{
    if (m_document->filePath().isEmpty())
        return false;
    const QFileInfo a(path), b(m_document->filePath());
    if (a.exists() && b.exists())
        return a.canonicalFilePath() == b.canonicalFilePath(); // (links to it too)
    return a.absoluteFilePath() == b.absoluteFilePath();
}

void DocumentActions::exportAs()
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

namespace {

/// A level set is one surface: with it chosen, the layers of the export dialog are merged.
void mergeLayersOfLevelSets(QComboBox *kind, QComboBox *layers)
{
    if (!kind || !layers)
        return;
    auto follow = [kind, layers] {
        const bool levelSet = kind->currentData().toString() == QLatin1String("levelset");
        if (levelSet)
            layers->setCurrentIndex(std::max(0, layers->findData(QStringLiteral("merged"))));
        layers->setEnabled(!levelSet);
    };
    QObject::connect(kind, &QComboBox::currentIndexChanged, layers, follow);
    follow();
}

/// Where the export dialog keeps the up axis last chosen for @p format.
QString upAxisSettingsKey(const VoxelFormat &format)
{
    return QStringLiteral("exportUpAxis/") + format.shortName();
}

} // namespace

void DocumentActions::askExportOptions(const QString &path)
{
    if (isDocumentFile(path)) {
        exportTo(path); // which says why not, before any options are asked for
        return;
    }
    std::unique_ptr<VoxelFormat> format = FormatRegistry::forPath(path, VoxelFormat::Write);
    if (!format) {
        exportTo(path); // says which extensions work
        return;
    }
    auto *dialog = new QDialog(m_window);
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
        if (o.layersOnly && m_document->layerCount() < 2)
            continue;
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
                initial = QSettings().value(upAxisSettingsKey(*format), upDefault == 2 ? QStringLiteral("z") : QStringLiteral("y")).toString();
            row.combo->setCurrentIndex(std::max(0, int(o.values.indexOf(initial))));
            row.combo->setToolTip(o.tip);
            form->addRow(o.label + QLatin1Char(':'), row.combo);
        }
        rows->push_back(row);
    }
    mergeLayersOfLevelSets(dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_vdb")),
                           dialog->findChild<QComboBox *>(QStringLiteral("ExportOption_vdb-layers")));
    auto *buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, dialog);
    buttons->button(QDialogButtonBox::Ok)->setText(tr("Export"));
    layout->addWidget(buttons);
    connect(buttons, &QDialogButtonBox::rejected, dialog, &QDialog::reject);
    connect(buttons, &QDialogButtonBox::accepted, dialog, [this, dialog, rows, path, upKey = upAxisSettingsKey(*format)] {
        QMap<QString, QString> values;
        for (const Row &r : *rows) {
            const QString v = r.combo ? r.combo->currentData().toString() : r.edit->text().trimmed();
            if (!v.isEmpty())
                values[r.key] = v;
        }
        // The up axis suits the program the file is for: the next export to this format starts there.
        if (values.contains(QStringLiteral("up")))
            QSettings().setValue(upKey, values.value(QStringLiteral("up")));
        dialog->accept();
        exportTo(path, values);
    });
    dialog->open();
}

void DocumentActions::showWarnings(const QString &title, const QString &file, const QString &done, QStringList warnings, const QString &objectName)
{
    for (QString &line : warnings)
        line[0] = line[0].toUpper();
    auto *box = new QMessageBox(QMessageBox::Information, title,
                                tr("%1 was %2.\n\n%3").arg(QFileInfo(file).fileName(), done, warnings.join(QStringLiteral(".\n\n")) + QLatin1Char('.')),
                                QMessageBox::Ok, m_window);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->setObjectName(objectName);
    box->open();
}

void DocumentActions::showError(const QString &title, const QString &text)
{
    m_lastError = text;
    auto *box = new QMessageBox(QMessageBox::Warning, title, text, QMessageBox::Ok, m_window);
    box->setAttribute(Qt::WA_DeleteOnClose);
    box->setObjectName(QStringLiteral("ErrorBox"));
    box->open(); // window-modal, does not block the caller
}

} // namespace voxsmith
