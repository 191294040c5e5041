#!/usr/bin/env bash
# bench/gpu-check.sh works on this machine: its table has every row, the test suite passes in
# it, and without GL_NV_conservative_raster (llvmpipe) the hardware rows say not available
# while the software rows carry figures. Usage: gpu-check-script.sh BUILD_DIR
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=$(BUILD_DIR=$1 GPU_CHECK_NO_BUILD=1 bash "$here/bench/gpu-check.sh" --quick 2>&1)
rc=$?
echo "$out"
fail() { echo "FAIL: $*"; exit 1; }
[ $rc = 0 ] || fail "gpu-check.sh exited with $rc"
grep -q '^| renderer | .\+ |$' <<<"$out" || fail "no renderer row"
grep -q '^| software conservative raster = CPU reference | pass ([1-9][0-9]* test rows) |$' <<<"$out" || fail "the software raster suite did not pass"
for n in "torus-10k at 64" "torus-100k at 128"; do
    grep -q "^| $n, software raster: GPU time / whole process | [0-9.]* ms / [0-9.]* s |$" <<<"$out" || fail "no software timing for $n"
done
if grep -q '^| renderer | llvmpipe' <<<"$out"; then
    [ "$(grep -c '^| .*hardware.* | not available (no GL_NV_conservative_raster) |$' <<<"$out")" = 3 ] ||
        fail "llvmpipe: the three hardware rows must say not available"
else
    grep -q '^| hardware conservative raster = CPU reference | \(pass\|not available\)' <<<"$out" || fail "no hardware row"
fi
echo "PASS: gpu-check.sh --quick"
