// libFuzzer target: one of our voxel format readers, the one for VOXSMITH_FUZZ_EXTENSION
// (CMakeLists.txt builds this file once per format: fuzz_vox, fuzz_binvox).
#include "fuzzinput.h"

#include "formats/voxelformat.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const QString path = voxsmith::fuzz::writeInput(data, size, "input." VOXSMITH_FUZZ_EXTENSION);
    static const auto format = voxsmith::FormatRegistry::forPath(path, voxsmith::VoxelFormat::Read);
    if (format)
        (void)format->read(path);
    return 0;
}
