// The GPU entry points of cuda_voxelizer, absent in a CPU-only build: initCuda() says no GPU,
// so main() takes its -cpu path.
#include <cstdio>
#include <cstdlib>
#include "util.h"
bool initCuda() { return false; }
void voxelize(const voxinfo &, float *, unsigned int *, bool) { std::fprintf(stderr, "no GPU path\n"); std::abort(); }
void voxelize_solid(const voxinfo &, float *, unsigned int *, bool) { std::fprintf(stderr, "no GPU path\n"); std::abort(); }
