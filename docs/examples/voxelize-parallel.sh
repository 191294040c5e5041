#!/usr/bin/env bash
# Voxelize every mesh under a folder on one machine with GNU parallel, one mesh per job.
#   docs/examples/voxelize-parallel.sh MESHES OUT [voxsmith-cli voxelize options...]
# e.g. docs/examples/voxelize-parallel.sh ~/shapenet ~/voxels --format binvox -r 128
# --format picks the output format (default vdb); every other option goes to voxsmith-cli.
# Environment: JOBS (default: the number of cores / 2, each conversion is itself parallel),
# VOXSMITH_CLI (default: voxsmith-cli on the PATH). Writes OUT/jobs.log (GNU parallel's job
# log: one line per mesh with its exit status) and exits non-zero if any mesh failed;
# rerunning with the same OUT retries only the meshes that failed or were not done.
set -euo pipefail
[ $# -ge 2 ] || { sed -n '2,9p' "$0" >&2; exit 2; }
meshes=$1 out=$2
shift 2
ext=vdb
args=()
while [ $# -gt 0 ]; do
    if [ "$1" = --format ]; then ext=$2; shift 2; else args+=("$1"); shift; fi
done
cli=${VOXSMITH_CLI:-voxsmith-cli}
jobs=${JOBS:-$(( ($(nproc) + 1) / 2 ))}
mkdir -p "$out"
# Mesh files by extension (what assimp reads most often); NUL-separated for odd names.
find "$meshes" -type f \( -iname '*.obj' -o -iname '*.ply' -o -iname '*.stl' -o -iname '*.off' -o -iname '*.glb' \
    -o -iname '*.gltf' -o -iname '*.fbx' -o -iname '*.dae' -o -iname '*.3ds' \) -print0 |
    parallel -0 --jobs "$jobs" --joblog "$out/jobs.log" --resume-failed \
        "$cli" voxelize {} -o "$out/{/.}.$ext" "${args[@]}"
