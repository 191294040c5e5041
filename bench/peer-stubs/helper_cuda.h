// Stand-in for CUDA's helper_cuda.h in a CPU-only build of cuda_voxelizer.
#pragma once
#include "cuda_runtime.h"
#include <cstdio>
#define checkCudaErrors(val) (void)(val)
