#!/usr/bin/env bash
# Fuzzes one target for SECONDS, starting from its seed corpus and regressions (copied: libFuzzer
# adds what it finds to its first corpus folder). Any crash, leak, timeout (10 s per input) or
# memory use over 2 GiB fails; the input that caused it is copied into
# tests/fuzz/regressions/TARGET/, where the suite replays it from then on.
# Usage: run-fuzzer.sh FUZZER TARGET SECONDS
set -uo pipefail
fuzzer=$1 target=$2 seconds=$3
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/corpus" "$work/artifacts"
# Leaks count here (our readers touch no GL, whose driver LeakSanitizer cannot follow).
export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cp "$here/corpus/$target/"* "$work/corpus/"
[ -d "$here/regressions/$target" ] && cp "$here/regressions/$target/"* "$work/corpus/" 2>/dev/null
"$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/" "$work/corpus" 2>"$work/log"
rc=$?
grep -E '^(#[0-9]+.*DONE|stat::number_of_executed_units|stat::new_units_added|stat::peak_rss_mb)' "$work/log"
echo "fuzz_$target: $(ls "$work/corpus" | wc -l) inputs in the corpus after ${seconds} s"
if [ $rc -ne 0 ] || [ -n "$(ls "$work/artifacts")" ]; then
    tail -60 "$work/log"
    mkdir -p "$here/regressions/$target"
    for a in "$work/artifacts/"*; do
        [ -f "$a" ] || continue
        cp "$a" "$here/regressions/$target/"
        echo "FAIL: $(basename "$a") kept as tests/fuzz/regressions/$target/$(basename "$a")"
    done
    exit 1
fi
