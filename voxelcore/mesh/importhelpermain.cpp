// voxsmith-import-helper INPUT ANSWER [--no-textures] [--assimp] [--any-folder] [--texture-bytes N]: reads INPUT with the import
// module (assimp) and writes the mesh, or the error, to ANSWER (importhelper.h's encoding).
// Run by importhelper::load() under memory and time limits, so that whatever assimp does with a
// hostile file (crash, abort, endless loop, gigabytes) ends only this process.
#include "mesh/importhelper.h"
#include "mesh/importmodule.h"
#include "processmemory.h"

#include <QFile>
#include <QString>

#include <csignal>
#include <cstdio>

int main(int argc, char **argv)
{
    using namespace voxsmith;
    std::signal(SIGXFSZ, SIG_IGN);
    useLargePagesForHeap(); // as voxsmith-cli does: assimp's many allocations fault in fewer pages
    if (argc < 3) {
        std::fprintf(stderr, "usage: voxsmith-import-helper INPUT ANSWER [--no-textures] [--assimp] [--any-folder] [--texture-bytes N]\n");
        return 2;
    }
    MeshImporter::Options options;
    for (int i = 3; i < argc; ++i) {
        const QByteArray a(argv[i]);
        if (a == "--no-textures")
            options.loadTextures = false;
        else if (a == "--assimp")
            options.forceAssimp = true;
        else if (a == "--any-folder")
            options.anyFolder = true;
        else if (a == "--texture-bytes" && i + 1 < argc)
            options.textureBytes = QByteArray(argv[++i]).toULongLong();
    }
    return helperprocess::serve(argv[2], [&](helperprocess::Writer &answer) {
        helperprocess::ProgressToCaller progress; // the caller cancels by ending this process
        importhelper::encode(importmodule::loadInProcess(QFile::decodeName(argv[1]), options, progress), answer);
    });
}
