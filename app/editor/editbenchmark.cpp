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
#include <string>
#include <vector>

namespace voxsmith {

namespace {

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

/// Lets the views come to rest: nothing left to paint from before (the 3D view draws full
/// detail 300 ms after its camera stops). As a software renderer draws when the frame is
/// shown, the last frame is read back to wait for it.
void settle(MainWindow *w)
{
    QElapsedTimer settle;
    settle.start();
    (void)w->volumeView()->grabFramebuffer();
    for (int quiet = 0; settle.elapsed() < 30000 && (quiet < 10 || settle.elapsed() < 350);) {
        QElapsedTimer round;
        round.start();
        QApplication::processEvents(QEventLoop::AllEvents, 20);
        quiet = round.elapsed() < 5 ? quiet + 1 : 0;
        if (quiet == 0)
            QThread::msleep(20);
    }
}

/// Watches the four views for their next frame: the three slice views' paints and the 3D
/// view's frames reaching the screen.
class FrameWatch : public QObject
{
public:
    static constexpr unsigned Slices = 7u, Volume = 8u, All = 15u;
    explicit FrameWatch(MainWindow *w) : m_window(w)
    {
        for (int a = 0; a < 3; ++a)
            w->slicePanel(a)->view()->installEventFilter(this);
        connect(w->volumeView(), &VolumeView::frameSwapped, this, [this] { drew(3); });
        connect(w->document(), &Document::changed, this, [this](Document::Change what) {
            if (what != Document::Change::Hover)
                m_changed = true;
        });
    }
    ~FrameWatch() override
    {
        for (int a = 0; a < 3; ++a)
            m_window->slicePanel(a)->view()->removeEventFilter(this);
    }
    /// Runs the event loop until each view in @p views drew a frame after @p t started (none
    /// when the document did not change); returns the milliseconds to the last of them (and in
    /// @p slices and @p volume to each kind's last), or a negative number when a view drew
    /// none within 30 s.
    double wait(const QElapsedTimer &t, unsigned views, double *slices = nullptr, double *volume = nullptr)
    {
        if (!m_changed)
            views = 0;
        while ((m_drawn & views) != views && t.elapsed() < 30000)
            QApplication::processEvents(QEventLoop::AllEvents);
        const double all = (m_drawn & views) == views ? msSince(t) : -1.0;
        if (slices)
            *slices = m_slicesAt >= 0 ? m_slicesAt - m_startedAt : -1.0;
        if (volume)
            *volume = m_volumeAt >= 0 ? m_volumeAt - m_startedAt : -1.0;
        return all;
    }
    /// Forgets the frames drawn so far; @p t is the timer the next wait() is given.
    void reset(const QElapsedTimer &t)
    {
        m_timer = &t;
        m_drawn = 0;
        m_changed = false;
        m_startedAt = msSince(t);
        m_slicesAt = m_volumeAt = -1.0;
    }

protected:
    bool eventFilter(QObject *o, QEvent *e) override
    {
        if (e->type() == QEvent::Paint)
            for (int a = 0; a < 3; ++a)
                if (o == m_window->slicePanel(a)->view())
                    drew(a);
        return false;
    }

private:
    void drew(int view)
    {
        if (!m_timer)
            return;
        m_drawn |= 1u << view;
        (view == 3 ? m_volumeAt : m_slicesAt) = msSince(*m_timer) + m_startedAt;
    }
    MainWindow *m_window;
    const QElapsedTimer *m_timer = nullptr;
    unsigned m_drawn = 0;
    bool m_changed = false;
    double m_startedAt = 0.0, m_slicesAt = -1.0, m_volumeAt = -1.0;
};

/// Runs @p edit, then the event loop until every view in @p views drew its next frame: the
/// milliseconds from the edit's start to the last of those frames.
template<class F>
double toNextFrames(FrameWatch &watch, unsigned views, F &&edit)
{
    QElapsedTimer t;
    t.start();
    watch.reset(t);
    edit();
    return watch.wait(t, views);
}

std::string ms(double v) { return v < 0 ? std::string("no frame in 30 s") : QString::asprintf("%.0f ms", v).toStdString(); }

/// 1. A one-voxel edit (a Pencil click in the Z slice view where the three slices cross), its
///    undo and its redo, each from the event to the next frame of all four views; against a
///    full rebuild of the views' data.
void measureOneVoxelEdit(MainWindow *w)
{
    Document *doc = w->document();
    const VoxelGrid &grid = doc->grid();
    std::vector<double> full;
    for (int i = 0; i < 3; ++i) {
        QElapsedTimer t;
        t.start();
        w->volumeView()->rebuildGeometry();
        for (int a = 0; a < 3; ++a)
            (void)SliceView::render(grid, a, doc->cursor()[a], doc->upAxis());
        full.push_back(msSince(t));
    }
    // An empty cell on the model's surface, where the pencil adds one voxel: the one above a
    // voxel on the cursor's Z slice.
    std::optional<glm::ivec3> cell;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) {
        if (!cell && p.z == doc->cursor().z && !grid.isOn(p + glm::ivec3(0, 1, 0)) && p.y + 1 < grid.spec().dims.y)
            cell = p + glm::ivec3(0, 1, 0);
    });
    if (!cell) {
        std::printf("one-voxel edit: no empty cell beside the model on its slice\n");
        return;
    }
    doc->setCursor(*cell); // the edit crosses all three slices
    w->editorState()->setTool(QStringLiteral("pencil"));
    w->editorState()->setBrushSize(1);
    SliceView *z = w->slicePanel(2)->view();
    QAction *undo = w->findChild<QAction *>(QStringLiteral("UndoAction"));
    QAction *redo = w->findChild<QAction *>(QStringLiteral("RedoAction"));
    FrameWatch watch(w);
    std::vector<double> edits, undos, redos;
    for (int i = 0; i < 7; ++i) {
        settle(w);
        const QPointF pos = z->centreOf(*cell);
        edits.push_back(toNextFrames(watch, FrameWatch::All, [&] {
            sendMouse(z, QEvent::MouseButtonPress, pos, Qt::LeftButton);
            sendMouse(z, QEvent::MouseButtonRelease, pos, Qt::NoButton);
        }));
        settle(w);
        undos.push_back(toNextFrames(watch, FrameWatch::All, [&] { undo->trigger(); }));
        settle(w);
        redos.push_back(toNextFrames(watch, FrameWatch::All, [&] { redo->trigger(); }));
        settle(w);
        undo->trigger();
    }
    std::printf("one-voxel edit to the next frame: median %s; undo to the next frame: median %s; redo to the next frame: median %s "
                "(all four views; the views' data alone rebuilt in full: %.0f ms)\n",
                ms(median(edits)).c_str(), ms(median(undos)).c_str(), ms(median(redos)).c_str(), median(full));
}

/// 2. A pencil stroke of 200 events, brush 4, in the Z slice view: each event until the
///    Z slice and the 3D view drew their next frame.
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
    settle(w);
    const auto bounds = grid.activeBounds();
    const glm::ivec3 lo = bounds->first, hi = bounds->second;
    std::vector<double> events;
    const std::uint64_t before = grid.voxelCount();
    FrameWatch watch(w);
    for (int i = 0; i < 200; ++i) {
        // A zigzag over the model's extent in the slice, three cells per event.
        const double s = double(i) / 199.0;
        const int u = lo.x + int((hi.x - lo.x) * s);
        const int v = lo.y + int((hi.y - lo.y) * (0.5 + 0.4 * ((i / 20) % 2 ? 1.0 - (i % 20) / 20.0 : (i % 20) / 20.0) - 0.2));
        glm::ivec3 cell(u, v, z->index());
        const QPointF pos = z->centreOf(cell);
        events.push_back(toNextFrames(watch, (1u << 2) | FrameWatch::Volume, [&] {
            sendMouse(z, i == 0 ? QEvent::MouseButtonPress : i == 199 ? QEvent::MouseButtonRelease : QEvent::MouseMove, pos,
                      i == 199 ? Qt::NoButton : Qt::LeftButton);
        }));
    }
    const double release = events.back();
    events.pop_back();
    const double worst = *std::max_element(events.begin(), events.end());
    std::printf("pencil stroke, 200 events, brush 4, Z slice view %dx%d: each event to the next frame of the Z slice and the 3D view: "
                "median %s, max %s; the release %s (%llu voxels added, %d undo step)\n",
                z->width(), z->height(), ms(median(events)).c_str(), ms(worst).c_str(), ms(release).c_str(),
                static_cast<unsigned long long>(grid.voxelCount() - before), doc->undoStack()->index() - startIndex);
}

/// An edit's two times: its own step in the document, and from its start to the next frame
/// of every view.
struct Timing
{
    double step = 0.0, frames = 0.0;
    std::string text() const { return ms(frames) + QString::asprintf(" to the next frame (the document's step %.0f ms)", step).toStdString(); }
};

template<class F>
Timing timed(MainWindow *w, FrameWatch &watch, F &&edit)
{
    settle(w);
    QElapsedTimer t;
    t.start();
    watch.reset(t);
    edit();
    Timing out;
    out.step = msSince(t);
    out.frames = watch.wait(t, FrameWatch::All);
    return out;
}

/// 3. A box of 100^3 voxels and a flood fill over it (a million voxels), around the point where
///    the three slices cross.
void measureBoxAndFill(MainWindow *w)
{
    Document *doc = w->document();
    const glm::ivec3 dims = doc->grid().spec().dims;
    glm::ivec3 a = glm::clamp(doc->cursor() - 50, glm::ivec3(0), glm::max(dims - 100, glm::ivec3(0)));
    FrameWatch watch(w);
    // Cleared first, so that the box is a million voxels of one colour.
    doc->eraseBox(a, a + 99);
    std::size_t added = 0, filled = 0;
    const Timing box = timed(w, watch, [&] { added = doc->editBox(EditorState::Mode::Add, a, a + 99, Rgba8{200, 30, 30, 255}); });
    // Tolerance 0 from the box's colour: the fill covers the box, not the model it touches.
    const Timing fill = timed(w, watch, [&] {
        filled = doc->floodFill(a + 50, edit::FloodOptions{6, 0, -1}, EditorState::Mode::Paint, Rgba8{30, 200, 30, 255});
    });
    std::printf("box add: %zu voxels, %s; flood fill paint: %zu voxels, %s\n", added, box.text().c_str(), filled, fill.text().c_str());
}

/// 4. The selection at the model's size: Select All then a move by one voxel, copy and paste
///    of about a million voxels, a quarter turn of the whole model, the magic wand over the
///    whole connected surface; each to the next frame of every view.
void measureSelection(MainWindow *w)
{
    Document *doc = w->document();
    const VoxelGrid &grid = doc->grid();
    FrameWatch watch(w);
    const Timing selectAll = timed(w, watch, [&] { doc->selectAll(); });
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
    bool moved = false;
    const Timing move = timed(w, watch, [&] { moved = doc->moveSelection(step).ok(); });
    std::printf("select all: %llu voxels, %s; move %llu of them up by one voxel%s: %s\n", static_cast<unsigned long long>(all),
                selectAll.text().c_str(), static_cast<unsigned long long>(doc->selectedCells().count()), moved ? "" : " (refused)",
                move.text().c_str());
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
    QElapsedTimer t;
    t.start();
    const QByteArray copied = doc->copySelection();
    const double copy = msSince(t);
    doc->deleteSelection();
    std::size_t pasted = 0;
    const Timing paste = timed(w, watch, [&] { pasted = doc->paste(copied).value(); });
    std::printf("copy %llu voxels: %.0f ms; paste them: %zu voxels, %s\n", static_cast<unsigned long long>(part), copy, pasted, paste.text().c_str());
    doc->selectNone();
    const Timing turn = timed(w, watch, [&] { doc->turn(2, 1); });
    doc->undoStack()->undo();
    std::optional<glm::ivec3> seed;
    grid.forEachVoxel([&](const glm::ivec3 &p, const VoxelAttributes &) { if (!seed) seed = p; });
    const Timing wand = timed(w, watch, [&] {
        doc->changeSelection(doc->connectedTo(*seed, edit::FloodOptions{26, -1, -1}), Document::SelectOp::Replace, QStringLiteral("Magic Wand"));
    });
    std::printf("turn the whole model 90 degrees: %s; magic wand (26 neighbours, any colour): %llu voxels, %s\n", turn.text().c_str(),
                static_cast<unsigned long long>(doc->selectedCells().count()), wand.text().c_str());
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
    w->volumeView()->syncGeometry(); // a big grid's faces may still be on their way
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
