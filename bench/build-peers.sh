#!/usr/bin/env bash
# Fetches and builds the peers that bench/peers.sh runs, outside the repository (their code
# never enters it), in PEERS (default: ../peers beside this checkout):
#   - cuda_voxelizer's CPU path (Forceflow/cuda_voxelizer, with Forceflow/trimesh2), built
#     with g++ and OpenMP and the host-only stand-ins for the few CUDA types and calls it uses
#     (bench/peer-stubs; no CUDA toolkit needed, its GPU path is left out);
#   - OpenVDB's vdb_tool comes from Debian (libopenvdb-tools, which ./dev.sh installs);
#   - obj2voxel (Eisenwave/obj2voxel, with its three submodules Eisenwave/voxel-io,
#     Taywee/args and tinyobjloader/tinyobjloader at the commits it pins), built with CMake;
#     g++ 12 needs <limits>, <exception>, <cstdint> and <stdexcept> force-included, which its
#     sources forget.
#   bench/build-peers.sh                      clones from GitHub
#   TRIMESH2_GIT=DIR CUDA_VOXELIZER_GIT=DIR OBJ2VOXEL_GIT=DIR VOXELIO_GIT=DIR ARGS_GIT=DIR
#   TINYOBJLOADER_GIT=DIR bench/build-peers.sh                     from other clones
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
peers=${PEERS:-$here/../../peers}
mkdir -p "$peers"
peers=$(cd "$peers" && pwd)
stubs=$here/peer-stubs
fetch() { # NAME URL-OR-DIR
    [ -d "$peers/$1/.git" ] || git clone -q "$2" "$peers/$1"
}
fetch trimesh2 "${TRIMESH2_GIT:-https://github.com/Forceflow/trimesh2}"
fetch cuda_voxelizer "${CUDA_VOXELIZER_GIT:-https://github.com/Forceflow/cuda_voxelizer}"

jobs=$(nproc)
cxx() { g++ -O2 -fopenmp "$@"; }
# trimesh2: its library without the OpenGL parts.
mkdir -p "$peers/trimesh2/build"
if [ ! -f "$peers/trimesh2/build/libtrimesh.a" ]; then
    ls "$peers"/trimesh2/libsrc/*.cc | grep -v '/GL' |
        xargs -P "$jobs" -I{} sh -c 'g++ -O2 -fopenmp -I"$0"/include -c "$1" -o "$0"/build/$(basename "$1" .cc).o' "$peers/trimesh2" {}
    ar rcs "$peers/trimesh2/build/libtrimesh.a" "$peers"/trimesh2/build/*.o
fi
# cuda_voxelizer, CPU path: its helper_cuda.h is replaced in the clone (not here) by a stand-in.
src=$peers/cuda_voxelizer/src
out=$peers/cuda_voxelizer/build
mkdir -p "$out"
cp "$stubs/helper_cuda.h" "$src/libs/cuda/helper_cuda.h"
for f in main.cpp cpu_voxelizer.cpp util_io.cpp libs/magicavoxel_file_writer/VoxWriter.cpp "$stubs/gpu_stubs.cpp"; do
    case $f in /*) file=$f ;; *) file=$src/$f ;; esac
    cxx -std=c++17 -I"$stubs" -I"$src" -I"$peers/trimesh2/include" -c "$file" -o "$out/$(basename "${f%.cpp}").o" &
done
wait
cxx "$out"/*.o "$peers/trimesh2/build/libtrimesh.a" -o "$out/cuda_voxelizer"
echo "built $out/cuda_voxelizer"

# obj2voxel, its submodules cloned at the commits its tree pins.
fetch obj2voxel "${OBJ2VOXEL_GIT:-https://github.com/Eisenwave/obj2voxel}"
o2v=$peers/obj2voxel
submodule() { # PATH URL-OR-DIR
    local commit
    commit=$(git -C "$o2v" ls-tree HEAD "$1" | awk '{print $3}')
    if [ ! -e "$o2v/$1/.git" ]; then
        rm -rf "${o2v:?}/$1"
        git clone -q "$2" "$o2v/$1"
    fi
    git -C "$o2v/$1" checkout -q "$commit"
}
submodule voxelio "${VOXELIO_GIT:-https://github.com/Eisenwave/voxel-io}"
submodule tayweeargs "${ARGS_GIT:-https://github.com/Taywee/args}"
submodule tinyobjloader "${TINYOBJLOADER_GIT:-https://github.com/tinyobjloader/tinyobjloader}"
cmake -S "$o2v" -B "$o2v/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_FLAGS="-include limits -include exception -include cstdint -include stdexcept" >/dev/null
cmake --build "$o2v/build" --target obj2voxel-cli >/dev/null
echo "built $o2v/build/obj2voxel"
command -v vdb_tool >/dev/null && echo "vdb_tool: $(command -v vdb_tool)" || echo "vdb_tool: not installed (apt-get install libopenvdb-tools)"
