#!/usr/bin/env bash
# The GPU check, unattended, for a machine with an NVIDIA GPU (it runs on any OpenGL 4.5,
# llvmpipe included, and then reports the hardware rows as not available):
#   1. builds what it needs (test_gpuvoxelizer, voxsmith-bench, voxsmith-cli) if cmake is here;
#   2. runs the GPU test suite with software conservative raster and, where the GPU has
#      GL_NV_conservative_raster, with hardware conservative raster: voxel for voxel against
#      the CPU reference on the generated meshes and the assimp models;
#   3. times the GPU path: the bunny at 1024 and the 1M-triangle torus at 2048, GPU time and
#      whole process (a fresh voxsmith-cli), hardware and software raster;
#   4. prints one table (Markdown) for docs/performance.md.
# bench/gpu-check.sh --quick: one test row and small sizes, for the suite on llvmpipe
# (tests/gpu-check-script.sh). BUILD_DIR names the build (default build); GPU_CHECK_NO_BUILD=1
# skips step 1.
# The exit status is 1 when a test failed, 0 otherwise.
set -uo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
quick=0
[ "${1:-}" = "--quick" ] && quick=1
log=$(mktemp -d)
trap 'rm -rf "$log"' EXIT

if [ -n "${GPU_CHECK_NO_BUILD:-}" ]; then
    : # the suite's own run: everything is built
elif command -v cmake >/dev/null && [ -f "$build/CMakeCache.txt" ]; then
    cmake --build "$build" --target test_gpuvoxelizer voxsmith-bench voxsmith-cli >"$log/build.txt" 2>&1 || { cat "$log/build.txt"; exit 1; }
elif command -v cmake >/dev/null; then
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >"$log/build.txt" 2>&1 &&
        cmake --build "$build" --target test_gpuvoxelizer voxsmith-bench voxsmith-cli >>"$log/build.txt" 2>&1 || { cat "$log/build.txt"; exit 1; }
fi
bench=$build/bench/voxsmith-bench
tests=$build/tests/test_gpuvoxelizer
for f in "$bench" "$tests"; do
    [ -x "$f" ] || { echo "error: $f is missing: build the project first (./dev.sh build)"; exit 1; }
done

info=$("$bench" --gpu-info 2>/dev/null) || { echo "error: no OpenGL context on this machine"; exit 1; }
renderer=$(sed -n 's/^renderer: //p' <<<"$info")
hardware=$(sed -n 's/^hardware conservative raster: //p' <<<"$info")
failed=0
rows=()
row() { rows+=("| $1 | $2 |"); }
row "renderer" "$renderer"

# The test suite: every case, or one function with --quick.
only=()
[ $quick = 1 ] && only=(conservativeMatchesCpu:"sphere at 32")
suite() { # NAME RASTER
    if VOXSMITH_TEST_RASTER=$2 "$tests" "${only[@]}" >"$log/test-$2.txt" 2>&1; then
        row "$1" "pass ($(( $(grep -o 'Totals: [0-9]* passed' "$log/test-$2.txt" | grep -o '[0-9]*') - 2 )) test rows)"
    else
        failed=1
        row "$1" "**FAIL** (see below)"
        grep -E '^FAIL|Loc:' "$log/test-$2.txt" | head -20 >>"$log/failures.txt"
    fi
}
suite "software conservative raster = CPU reference" software
if [ "$hardware" = yes ]; then
    suite "hardware conservative raster = CPU reference" hardware
else
    row "hardware conservative raster = CPU reference" "not available (no GL_NV_conservative_raster)"
fi

# Timings: voxsmith-bench's table, GPU time (column 7) and whole process (column 13), medians.
bunny=../shared/meshes/stanford-bunny.obj
if [ $quick = 1 ]; then
    cases=("torus-10k 64" "torus-100k 128")
    runs=1
else
    cases=("$bunny 1024" "torus-1M 2048")
    runs=5
    [ -f "$bunny" ] || echo "note: $bunny is missing; its row is skipped"
fi
modes=gpu-software
[ "$hardware" = yes ] && modes=gpu-hardware,gpu-software
for c in "${cases[@]}"; do
    mesh=${c% *} n=${c##* }
    name=$(basename "$mesh" .obj)
    if [[ $mesh == */* ]] && [ ! -f "$mesh" ]; then
        row "$name at $n" "not measured (mesh missing)"
        continue
    fi
    "$bench" -r "$n" -n "$runs" --modes "$modes" --no-peer "$mesh" >"$log/bench.txt" 2>&1
    for m in gpu-hardware gpu-software; do
        line=$(awk -v m="$m" -v n="$n" '$3 == n && $4 == m' "$log/bench.txt" | tail -1)
        what="$name at $n, ${m#gpu-} raster: GPU time / whole process"
        if [ -n "$line" ]; then
            row "$what" "$(awk '{ printf "%.2f ms / %.2f s", $7 * 1000, $13 }' <<<"$line")"
        elif [ $m = gpu-hardware ] && [ "$hardware" != yes ]; then
            row "$what" "not available (no GL_NV_conservative_raster)"
        else
            row "$what" "**no result** ($(tail -1 "$log/bench.txt"))"
            failed=1
        fi
    done
done

echo "GPU check, $(date -u +%Y-%m-%d), $renderer"
echo
echo "| check | result |"
echo "|---|---|"
printf '%s\n' "${rows[@]}"
if [ -f "$log/failures.txt" ]; then
    echo
    cat "$log/failures.txt"
fi
exit $failed
