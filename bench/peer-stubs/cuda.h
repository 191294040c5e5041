// Empty stand-in for CUDA's cuda.h in a CPU-only build of cuda_voxelizer (bench/build-peers.sh).
#pragma once
