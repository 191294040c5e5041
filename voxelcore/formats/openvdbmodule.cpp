// The OpenVDB module, libvoxsmith-openvdb.so: what VdbFormat needs from OpenVDB (reading,
// level sets), for programs that do not link OpenVDB themselves (voxsmith-cli). VdbFormat
// loads it on first use (VdbFormat::openVdb()).
#include "formats/openvdbreader.h"
#include "moduleloader.h"

extern "C" {

VOXSMITH_MODULE_EXPORT const char *voxsmith_openvdb_version()
{
    return VOXSMITH_VERSION;
}

VOXSMITH_MODULE_EXPORT void voxsmith_openvdb_functions(voxsmith::VdbFormat::OpenVdb *out)
{
    *out = voxsmith::openVdbFunctions();
}

} // extern "C"
