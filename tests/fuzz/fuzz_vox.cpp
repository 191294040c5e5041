// libFuzzer target: our .vox reader.
#include "fuzzinput.h"

#include "formats/voxelformat.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
    const QString path = voxsmith::fuzz::writeInput(data, size, "input.vox");
    static const auto format = voxsmith::FormatRegistry::forPath(path, voxsmith::VoxelFormat::Read);
    if (format)
        (void)format->read(path);
    return 0;
}
