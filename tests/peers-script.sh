#!/usr/bin/env bash
# bench/peers.sh works on this machine: a Markdown table with a row per case, Voxsmith's time
# and memory in it, each peer that is here with its figures and ratios, a peer that is not
# built reported as such, a batch row, and a second table of Voxsmith's stages and the app's
# first picture. Small cases, one run. Usage: peers-script.sh BUILD_DIR
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
fail() { echo "FAIL: $*"; exit 1; }
empty=$(mktemp -d)
trap 'rm -rf "$empty"' EXIT
out=$(BUILD_DIR=$1 PEERS=$empty CASES="torus-10k:64 torus-10k:128 batch:32" BATCH=2 BATCH_MESH=torus-10k bash "$here/bench/peers.sh" 1 2>&1)
rc=$?
echo "$out"
[ $rc = 0 ] || fail "peers.sh exited with $rc"
grep -q '^| mesh | N | voxsmith s | voxsmith MiB |' <<<"$out" || fail "no header"
for n in 64 128; do
    row=$(grep "^| torus-10k | $n | " <<<"$out") || fail "no row for torus-10k at $n"
    grep -q "^| torus-10k | $n | [0-9.]\+ | [1-9][0-9]* |" <<<"$row" || fail "no Voxsmith figures at $n: $row"
    if command -v vdb_tool >/dev/null; then
        grep -q '| [0-9.]\+x | [0-9.]\+x |$' <<<"$row" || fail "no ratios to vdb_tool at $n: $row"
    fi
done
# The batch: two copies of the torus, Voxsmith's own batch against each peer file by file.
row=$(grep "^| 2 x torus-10k | 32 | " <<<"$out") || fail "no batch row"
grep -q "^| 2 x torus-10k | 32 | [0-9.]\+ | [1-9][0-9]* |" <<<"$row" || fail "no Voxsmith figures for the batch: $row"
if command -v vdb_tool >/dev/null; then
    grep -q '| [0-9.]\+x | [0-9.]\+x |$' <<<"$row" || fail "no ratios to vdb_tool for the batch: $row"
fi
grep -q '^(cuda_voxelizer: not built; see bench/build-peers.sh)$' <<<"$out" || fail "a peer that is not built is not reported"
grep -q '^(obj2voxel: not built; see bench/build-peers.sh)$' <<<"$out" || fail "obj2voxel not built is not reported"
# The second table: Voxsmith's load, voxelize and write seconds from the same runs, and the
# app's first picture where it can run (under xvfb-run).
stages=$(sed -n "/^Voxsmith's stages in the same runs/,\$p" <<<"$out")
for n in 64 128; do
    row=$(grep "^| torus-10k | $n | " <<<"$stages") || fail "no stages row at $n"
    grep -q "2 x torus-10k" <<<"$stages" && fail "a stages row for the batch"
    if command -v xvfb-run >/dev/null; then
        grep -q "^| torus-10k | $n | [0-9.]\+ | [0-9.]\+ | [0-9.]\+ | [0-9.]\+ |$" <<<"$row" || fail "no stage or first-picture times at $n: $row"
    else
        grep -q "^| torus-10k | $n | [0-9.]\+ | [0-9.]\+ | [0-9.]\+ |$" <<<"$row" || fail "no stage times at $n: $row"
    fi
done
echo "PASS: peers.sh"
