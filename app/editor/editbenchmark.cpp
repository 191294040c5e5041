#include "editbenchmark.h"

#include "mainwindow.h"
#include "views/sliceview.h"
#include "views/volumeview.h"

#include <QApplication>
#include <QCursor>
#include <QElapsedTimer>
#include <QMouseEvent>
#include <QThread>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace voxsmith {

namespace {
double median(std::vector<double> v)
{
    if (v.empty())
        return 0.0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

double msSince(const QElapsedTimer &t) { return double(t.nsecsElapsed()) * 1e-6; }

/// Brings every view's data up to date, as their next paint would, and sends it to the GPU.
void syncViews(MainWindow *w)
{
    w->volumeView()->syncGeometry();
    for (int a = 0; a < 3; ++a)
        w->slicePanel(a)->view()->image();
}

void sendMouse(QWidget *target, QEvent::Type type, const QPointF &pos, Qt::MouseButtons buttons)
{
    QMouseEvent e(type, pos, target->mapToGlobal(pos), Qt::LeftButton, buttons, Qt::NoModifier);
    QApplication::sendEvent(target, &e);
}

/// 1. Full rebuild of the view data (3D faces and levels, the three slice images) against a
///    one-voxel edit followed by the incremental update.
void measureOneVoxelEdit(MainWindow *w)
{
    Document *doc = w->document();
    const VoxelGrid &grid = doc->grid();
    std::vector<double> full, one;
    for (int i = 0; i < 5; ++i) {
        QElapsedTimer t;
        t.start();
        w->volumeView()->rebuildGeometry();
        for (int a = 0; a < 3; ++a)
            (void)SliceView::render(grid, a, doc->cursor()[a], doc->upAxis());
        full.push_back(msSince(t));
    }
    std::optional<glm::ivec3> on;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        if (!on && p.z == doc->cursor().z)
            on = p;
    });
    if (!on)
        grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!on) on = p; });
    doc->setCursor(*on); // the edit crosses all three slices
    syncViews(w);
    for (int i = 0; i < 21; ++i) {
        QElapsedTimer t;
        t.start();
        if (i % 2 == 0)
            doc->eraseVoxels({*on});
        else
            doc->undoStack()->undo();
        syncViews(w);
        one.push_back(msSince(t));
    }
    std::printf("one-voxel edit to current view data: median %.3f ms; full rebuild %.1f ms; ratio 1/%.0f\n", median(one), median(full),
                median(full) / std::max(1e-6, median(one)));
}

/// 2. A pencil stroke of 200 events, brush 4, in the Z slice view: each event until the
///    event loop is free again (the edit, the views' updates and their painting).
void measurePencilStroke(MainWindow *w, int startIndex)
{
    Document *doc = w->document();
    const VoxelGrid &grid = doc->grid();
    w->editorState()->setTool(QStringLiteral("pencil"));
    w->editorState()->setBrushSize(4);
    SliceView *z = w->slicePanel(2)->view();
    // The pointer rests over the slice, as a user's would: Qt sends the widget under it moves
    // of its own, and the 3D view would show those as hover.
    QCursor::setPos(z->mapToGlobal(z->rect().center()));
    // Nothing left to paint from before: the views come to rest (the 3D view draws full detail
    // 300 ms after the slices stop moving), and as a software renderer draws when the frame is
    // shown, the last frame is read back to wait for it.
    QElapsedTimer settle;
    settle.start();
    (void)w->volumeView()->grabFramebuffer();
    for (int quiet = 0; settle.elapsed() < 30000 && (quiet < 10 || settle.elapsed() < 800);) {
        QElapsedTimer round;
        round.start();
        QApplication::processEvents(QEventLoop::AllEvents, 20);
        quiet = round.elapsed() < 5 ? quiet + 1 : 0;
        if (quiet == 0)
            QThread::msleep(20);
    }
    const auto bounds = grid.activeBounds();
    const glm::ivec3 lo = bounds->first, hi = bounds->second;
    std::vector<double> events;
    const std::uint64_t before = grid.voxelCount();
    for (int i = 0; i < 200; ++i) {
        // A zigzag over the model's extent in the slice, three cells per event.
        const double s = double(i) / 199.0;
        const int u = lo.x + int((hi.x - lo.x) * s);
        const int v = lo.y + int((hi.y - lo.y) * (0.5 + 0.4 * ((i / 20) % 2 ? 1.0 - (i % 20) / 20.0 : (i % 20) / 20.0) - 0.2));
        glm::ivec3 cell(u, v, z->index());
        const QPointF pos = z->centreOf(cell);
        QElapsedTimer t;
        t.start();
        sendMouse(z, i == 0 ? QEvent::MouseButtonPress : i == 199 ? QEvent::MouseButtonRelease : QEvent::MouseMove, pos,
                  i == 199 ? Qt::NoButton : Qt::LeftButton);
        QApplication::processEvents();
        events.push_back(msSince(t));
    }
    // The release ends the stroke, and the 3D view, which waited for it, draws its frame then.
    const double release = events.back();
    events.pop_back();
    const double worst = *std::max_element(events.begin(), events.end());
    std::printf("pencil stroke, 200 events, brush 4, Z slice view %dx%d: press and moves median %.2f ms, max %.2f ms; release with the 3D view's "
                "frame %.1f ms (%llu voxels added, %d undo step)\n",
                z->width(), z->height(), median(events), worst, release, static_cast<unsigned long long>(grid.voxelCount() - before),
                doc->undoStack()->index() - startIndex);

}

/// 3. A box of 100^3 voxels and a flood fill over it (a million voxels).
void measureBoxAndFill(MainWindow *w)
{
    Document *doc = w->document();
    const glm::ivec3 dims = doc->grid().spec().dims;
    glm::ivec3 a = glm::clamp(doc->cursor() - 50, glm::ivec3(0), glm::max(dims - 100, glm::ivec3(0)));
    QElapsedTimer t;
    t.start();
    // Cleared first, so that the box is a million voxels of one colour.
    doc->eraseBox(a, a + 99);
    syncViews(w);
    t.restart();
    const std::size_t added = doc->editBox(EditorState::Mode::Add, a, a + 99, Rgba8{200, 30, 30, 255});
    syncViews(w);
    const double boxMs = msSince(t);
    t.restart();
    // Tolerance 0 from the box's colour: the fill covers the box, not the model it touches.
    const std::size_t filled = doc->floodFill(a + 50, edit::FloodOptions{6, 0, -1}, EditorState::Mode::Paint, Rgba8{30, 200, 30, 255});
    syncViews(w);
    const double fillMs = msSince(t);
    std::printf("box add: %zu voxels in %.1f ms; flood fill paint: %zu voxels in %.1f ms (to current view data)\n", added, boxMs, filled, fillMs);
}

/// 4. The selection at the model's size: Select All then a move by one voxel, copy and paste
///    of about a million voxels, a quarter turn of the whole model, the magic wand over the
///    whole connected surface; each until every view's data is up to date.
void measureSelection(MainWindow *w)
{
    Document *doc = w->document();
    const VoxelGrid &grid = doc->grid();
    QElapsedTimer t;
    t.start();
    doc->selectAll();
    syncViews(w);
    const double selectAll = msSince(t);
    const std::uint64_t all = doc->selectedCells().count();
    // The move a key makes, up by one. A voxelized model fills its grid along the longest
    // axis, so a move of all of it would leave the grid (refused): the top layer's voxels
    // are taken out of the selection first (they are overwritten by the move).
    const int up = doc->upAxis();
    const glm::ivec3 dims = grid.spec().dims;
    if (doc->selectedCells().bounds()->second[up] + 1 >= dims[up]) {
        glm::ivec3 lo(0), hi = dims - 1;
        lo[up] = dims[up] - 1;
        VoxelMask topLayer;
        topLayer.insertBox(lo, hi);
        doc->changeSelection(topLayer, Document::SelectOp::Subtract, QStringLiteral("Select"));
    }
    glm::ivec3 step(0);
    step[up] = 1;
    t.restart();
    const bool moved = doc->moveSelection(step).ok();
    const double moveDocument = msSince(t);
    syncViews(w);
    QApplication::processEvents();
    const double move = msSince(t);
    std::printf("select all: %llu voxels in %.0f ms; move %llu of them up by one voxel%s: %.0f ms to current view data (the document's step %.0f ms)\n",
                static_cast<unsigned long long>(all), selectAll, static_cast<unsigned long long>(doc->selectedCells().count()),
                moved ? "" : " (refused)", move, moveDocument);
    doc->undoStack()->undo();
    // About a million voxels: the lowest layers along Z that hold that many.
    std::vector<std::uint64_t> perLayer(std::size_t(grid.spec().dims.z), 0);
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { ++perLayer[std::size_t(p.z)]; });
    int top = 0;
    for (std::uint64_t n = 0; top < int(perLayer.size()) && n + perLayer[std::size_t(top)] <= 1000000; ++top)
        n += perLayer[std::size_t(top)];
    doc->changeSelection(doc->occupiedInBox(glm::ivec3(0), glm::ivec3(grid.spec().dims.x - 1, grid.spec().dims.y - 1, std::max(0, top - 1))),
                         Document::SelectOp::Replace, QStringLiteral("Select"));
    const std::uint64_t part = doc->selectedCells().count();
    t.restart();
    const QByteArray copied = doc->copySelection();
    const double copy = msSince(t);
    doc->deleteSelection();
    syncViews(w);
    t.restart();
    const std::size_t pasted = doc->paste(copied).value();
    const double pasteDocument = msSince(t);
    syncViews(w);
    const double paste = msSince(t);
    std::printf("copy %llu voxels: %.0f ms; paste them: %zu voxels in %.0f ms to current view data (the document's step %.0f ms)\n",
                static_cast<unsigned long long>(part), copy, pasted, paste, pasteDocument);
    doc->selectNone();
    t.restart();
    doc->turn(2, 1);
    const double turnDocument = msSince(t);
    syncViews(w);
    const double turn = msSince(t);
    doc->undoStack()->undo();
    syncViews(w);
    std::optional<glm::ivec3> seed;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!seed) seed = p; });
    t.restart();
    doc->changeSelection(doc->connectedTo(*seed, edit::FloodOptions{26, -1, -1}), Document::SelectOp::Replace, QStringLiteral("Magic Wand"));
    const double wandDocument = msSince(t);
    syncViews(w);
    const double wand = msSince(t);
    std::printf("turn the whole model 90 degrees: %.0f ms to current view data (the document's step %.0f ms); magic wand (26 neighbours, any "
                "colour): %llu voxels in %.0f ms to current view data (the document's step %.0f ms)\n",
                turn, turnDocument, static_cast<unsigned long long>(doc->selectedCells().count()), wand, wandDocument);
}

} // namespace

void measureEdits(MainWindow *w)
{
    Document *doc = w->document();
    if (!doc->hasGrid() || doc->grid().isEmpty()) {
        std::fprintf(stderr, "error: nothing to edit\n");
        return;
    }
    QApplication::processEvents();
    const int startIndex = doc->undoStack()->index();
    const VoxelGrid &grid = doc->grid();
    const glm::ivec3 dims = grid.spec().dims;
    std::printf("grid %d x %d x %d, %llu voxels, %zu faces\n", dims.x, dims.y, dims.z, static_cast<unsigned long long>(grid.voxelCount()),
                w->volumeView()->faceCount());
    measureOneVoxelEdit(w);
    doc->undoStack()->setIndex(startIndex);
    syncViews(w);
    measurePencilStroke(w, startIndex);
    measureBoxAndFill(w);
    doc->undoStack()->setIndex(startIndex);
    measureSelection(w);
    doc->undoStack()->setIndex(startIndex);
    QApplication::processEvents();
}

} // namespace voxsmith
