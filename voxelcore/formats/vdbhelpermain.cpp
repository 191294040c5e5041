// voxsmith-vdb-helper INPUT ANSWER [--inspect | --grid NAME]: reads INPUT with OpenVDB and
// writes what it holds (--inspect) or its grid, or the error, to ANSWER (vdbhelper.h's
// encoding). Run by vdbhelper::inspect() and read() under memory and time limits, so that
// whatever OpenVDB does with a hostile file (overflow, endless loop, gigabytes) ends only this
// process.
#include "formats/openvdbreader.h"
#include "formats/vdbhelper.h"
#include "processmemory.h"

#include <QFile>
#include <QFileInfo>
#include <QString>

#include <csignal>
#include <cstdio>

int main(int argc, char **argv)
{
    using namespace voxsmith;
    std::signal(SIGXFSZ, SIG_IGN);
    useLargePagesForHeap(); // as voxsmith-cli does: a grid's many blocks fault in fewer pages
    if (argc < 3) {
        std::fprintf(stderr, "usage: voxsmith-vdb-helper INPUT ANSWER [--inspect | --grid NAME]\n");
        return 2;
    }
    bool inspect = false;
    QString grid;
    for (int i = 3; i < argc; ++i) {
        const QByteArray a(argv[i]);
        if (a == "--inspect")
            inspect = true;
        else if (a == "--grid" && i + 1 < argc)
            grid = QString::fromUtf8(argv[++i]);
    }
    const QString input = QFile::decodeName(argv[1]);
    return helperprocess::serve(argv[2], [&](helperprocess::Writer &answer) {
        if (inspect) {
            helperprocess::ProgressToCaller progress;
            progress.reading(std::uint64_t(QFileInfo(input).size())); // the watchdog's time for it
            vdbhelper::encode(inspectVdbInProcess(input), answer);
        } else {
            helperprocess::ProgressToCaller progress; // the caller cancels by ending this process
            vdbhelper::encode(readVdbInProcess(input, grid, progress), answer);
        }
    });
}
