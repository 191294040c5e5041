#include "taskbenchmark.h"

#include "documentactions.h"
#include "editbenchmark.h"
#include "mainwindow.h"
#include "views/volumeview.h"

#include <QApplication>
#include <QElapsedTimer>
#include <QThread>
#include <QToolButton>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <vector>

namespace voxsmith {

namespace {

enum class Phase { Loading, Voxelizing, ViewData, None };

/// The phase of the work in flight: its name in the status bar tells loading (@p loading)
/// from voxelizing.
Phase phaseOf(const DocumentActions *f, const QString &loading)
{
    if (!f->isBusy())
        return Phase::None;
    if (!loading.isEmpty() && f->taskLabel() == loading)
        return Phase::Loading;
    return f->taskPercent() >= 80 ? Phase::ViewData : Phase::Voxelizing; // see DocumentActions::voxelize
}

/// Runs the event loop a little, as a window waiting for its work does.
void spin()
{
    QApplication::processEvents(QEventLoop::AllEvents);
    QThread::msleep(1);
}

/// No work in flight, and the 3D view has the grid's faces (it builds a big grid's itself).
bool settled(MainWindow *w)
{
    return !w->files()->isBusy() && (w->document()->grid().isEmpty() || w->volumeView()->faceCount() > 0);
}

/// Runs the event loop until it has answered within 30 ms for half a second (the view's
/// first full-detail frame and coarse levels drawn), so that a press is timed on its own.
void rest()
{
    QElapsedTimer all, quiet, round;
    all.start();
    quiet.start();
    round.start();
    while (all.elapsed() < 10000 && quiet.elapsed() < 500) {
        spin();
        if (round.restart() > 30)
            quiet.restart();
    }
}

/// When each phase of one run ended (ms after its start), and the longest the event loop did
/// not come back meanwhile, until the 3D view had its faces.
struct FullRun
{
    QString loading; ///< the loading work's name; empty for the sample
    double loaded = -1.0, voxelized = -1.0, done = -1.0, faces = -1.0;
    double longestStall = 0.0, takingIn = 0.0;
    double restingStall = 0.0; ///< the longest after the faces came, until the view is at rest
};

FullRun runToTheEnd(MainWindow *w, const QString &meshPath)
{
    DocumentActions *f = w->files();
    FullRun r;
    QElapsedTimer t, takeIn;
    const QMetaObject::Connection idle = QObject::connect(f, &DocumentActions::busyChanged, f, [&](bool busy) {
        if (!busy)
            takeIn.start();
    });
    const QMetaObject::Connection over = QObject::connect(f, &DocumentActions::taskFinished, f, [&] {
        if (takeIn.isValid())
            r.takingIn = std::max(r.takingIn, msSince(takeIn));
    });
    t.start();
    if (meshPath.isEmpty())
        f->voxelize();
    else
        f->openFile(meshPath);
    r.loading = meshPath.isEmpty() ? QString() : f->taskLabel();
    double last = 0.0;
    while (t.elapsed() < 120000 && !settled(w)) {
        const Phase p = phaseOf(f, r.loading);
        const double now = msSince(t);
        r.longestStall = std::max(r.longestStall, now - last);
        last = now;
        if (p != Phase::Loading && r.loaded < 0)
            r.loaded = meshPath.isEmpty() ? 0.0 : now;
        if ((p == Phase::ViewData || p == Phase::None) && r.voxelized < 0)
            r.voxelized = now;
        if (p == Phase::None && r.done < 0)
            r.done = now;
        spin();
    }
    r.faces = msSince(t);
    // The views can settle in the spin in which the work ended: a phase not seen to end
    // before then ended by then.
    for (double *at : {&r.loaded, &r.voxelized, &r.done})
        if (*at < 0)
            *at = r.faces;
    // Then the view comes to rest (full detail drawn, coarse levels made again): still the
    // window's time.
    const double until = r.faces + 3000.0;
    while (msSince(t) < until) {
        const double now = msSince(t);
        r.restingStall = std::max(r.restingStall, now - last);
        last = now;
        spin();
    }
    QObject::disconnect(idle);
    QObject::disconnect(over);
    return r;
}

/// Starts the work again, presses Cancel @p at ms after its start if it is still in @p phase
/// then, and returns the ms from the press until the work is over (none when the phase was
/// over by then: the work then runs to its end, which gives the same voxels).
std::optional<double> cancelAt(MainWindow *w, const QString &meshPath, const QString &loading, Phase phase, double at)
{
    DocumentActions *f = w->files();
    auto *button = w->findChild<QToolButton *>(QStringLiteral("TaskCancel"));
    rest();
    QElapsedTimer t;
    t.start();
    if (meshPath.isEmpty() || phase != Phase::Loading)
        f->voxelize();
    else
        f->openFile(meshPath);
    while (f->isBusy() && msSince(t) < at)
        spin();
    const bool inPhase = phaseOf(f, loading) == phase;
    QElapsedTimer pressed;
    pressed.start();
    if (inPhase)
        button->click();
    while (f->isBusy() && pressed.elapsed() < 60000)
        spin();
    const double ms = msSince(pressed);
    while (!settled(w) && t.elapsed() < 120000) // a missed phase's work ends as usual
        spin();
    if (!inPhase)
        return std::nullopt;
    return ms;
}

void printPhase(const char *name, const std::vector<double> &v, int tries)
{
    if (v.empty()) {
        std::printf("Cancel while %s: not caught in %d tries (the phase is too short)\n", name, tries);
        return;
    }
    std::printf("Cancel while %s: median %.0f ms, longest %.0f ms (%zu of %d presses in the phase)\n", name, median(v),
                *std::max_element(v.begin(), v.end()), v.size(), tries);
}

} // namespace

void measureCancel(MainWindow *w, const QString &meshPath)
{
    Document *doc = w->document();
    if (!doc->mesh()) {
        std::printf("Cancel: no mesh to voxelize (open a mesh)\n");
        return;
    }
    const FullRun full = runToTheEnd(w, meshPath);
    std::printf("opened and voxelized: mesh loaded at %.0f ms, voxelized at %.0f ms, views' data at %.0f ms, faces in the 3D view at %.0f ms; "
                "the window's longest wait for its event loop until then %.0f ms (taking the new voxels in: %.0f ms), "
                "in the 3 s after (the first full-detail frame) %.0f ms\n",
                full.loaded, full.voxelized, full.done, full.faces, full.longestStall, full.takingIn, full.restingStall);
    const std::size_t voxels = doc->grid().voxelCount();
    constexpr int Tries = 5;
    struct Span
    {
        const char *name;
        Phase phase;
        double from, to;
    };
    const Span spans[] = {{"loading the mesh", Phase::Loading, 0.0, full.loaded},
                          {"voxelizing", Phase::Voxelizing, 0.0, full.voxelized - full.loaded},
                          {"building the views' data", Phase::ViewData, full.voxelized - full.loaded, full.done - full.loaded}};
    bool kept = true;
    for (const Span &s : spans) {
        if (s.phase == Phase::Loading && meshPath.isEmpty())
            continue;
        std::vector<double> presses;
        for (int k = 0; k < Tries; ++k) {
            const double at = s.from + (s.to - s.from) * (k + 0.5) / Tries;
            if (const std::optional<double> ms = cancelAt(w, meshPath, full.loading, s.phase, at))
                presses.push_back(*ms);
            kept = kept && doc->grid().voxelCount() == voxels;
        }
        printPhase(s.name, presses, Tries);
    }
    std::printf("the voxels after every Cancel: %s\n", kept ? "those from before" : "CHANGED");
}

} // namespace voxsmith
