// libFuzzer target: our OBJ reader (and the checks MeshImporter runs after it).
#include "fuzzinput.h"

#include "mesh/meshimporter.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const QString path = voxsmith::fuzz::writeInput(data, size, "input.obj");
    voxsmith::MeshImporter::Options options;
    options.loadTextures = false; // images are Qt's decoders, in the import module
    voxsmith::NullInterrupter none;
    (void)voxsmith::MeshImporter::load(path, options, none);
    return 0;
}
