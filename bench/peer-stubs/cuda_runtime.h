// Host-only stand-ins for the CUDA runtime types cuda_voxelizer's CPU path uses (written for
// Voxsmith's side-by-side benchmark; no CUDA code, no GPU path).
#pragma once
#include <cstdlib>
#include <cstddef>
#define __host__
#define __device__
#define __forceinline__ inline
struct float2 { float x, y; };
struct float3 { float x, y, z; };
struct float4 { float x, y, z, w; };
struct int2 { int x, y; };
struct int3 { int x, y, z; };
struct int4 { int x, y, z, w; };
struct uint2 { unsigned int x, y; };
struct uint3 { unsigned int x, y, z; };
struct uint4 { unsigned int x, y, z, w; };
inline float2 make_float2(float x, float y) { return {x, y}; }
inline float3 make_float3(float x, float y, float z) { return {x, y, z}; }
inline float4 make_float4(float x, float y, float z, float w) { return {x, y, z, w}; }
inline int2 make_int2(int x, int y) { return {x, y}; }
inline int3 make_int3(int x, int y, int z) { return {x, y, z}; }
inline int4 make_int4(int x, int y, int z, int w) { return {x, y, z, w}; }
inline uint2 make_uint2(unsigned x, unsigned y) { return {x, y}; }
inline uint3 make_uint3(unsigned x, unsigned y, unsigned z) { return {x, y, z}; }
inline uint4 make_uint4(unsigned x, unsigned y, unsigned z, unsigned w) { return {x, y, z, w}; }
typedef int cudaError_t;
enum { cudaSuccess = 0, cudaMemcpyDefault = 4, cudaHostAllocDefault = 0 };
inline const char *cudaGetErrorString(cudaError_t) { return "no CUDA in this build"; }
inline cudaError_t cudaMallocManaged(void **p, size_t n) { *p = std::malloc(n); return *p ? 0 : 2; }
inline cudaError_t cudaMalloc(void **p, size_t n) { *p = std::malloc(n); return *p ? 0 : 2; }
inline cudaError_t cudaHostAlloc(void **p, size_t n, int) { *p = std::malloc(n); return *p ? 0 : 2; }
inline cudaError_t cudaMemcpy(void *d, const void *s, size_t n, int) { for (size_t i = 0; i < n; ++i) static_cast<char *>(d)[i] = static_cast<const char *>(s)[i]; return 0; }
inline cudaError_t cudaFree(void *p) { std::free(p); return 0; }
inline cudaError_t cudaFreeHost(void *p) { std::free(p); return 0; }
inline cudaError_t cudaDeviceSynchronize() { return 0; }
