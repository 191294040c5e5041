#!/usr/bin/env bash
# The 3D view's frame rates and the time to the first picture, for one or two builds side by
# side (runs alternate, so both see the same machine): the table in docs/performance.md.
#   bench/measure-views.sh [MESH] [RUNS]          this build (build/app/voxsmith)
#   BEFORE=/path/to/other/voxsmith bench/measure-views.sh ...   and another, alternating
set -euo pipefail
cd "$(dirname "$0")/.."
mesh=${1:-../shared/meshes/stanford-bunny.obj}
runs=${2:-3}
apps=()
[ -n "${BEFORE:-}" ] && apps+=("before=$BEFORE")
apps+=("now=${APP:-build/app/voxsmith}")
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
echo "resolution build run first_picture_s full_detail_fps moving_fps"
for r in ${RESOLUTIONS:-128 256 512 1024}; do
    for k in $(seq "$runs"); do
        for a in "${apps[@]}"; do
            name=${a%%=*} app=${a#*=}
            out=$(XDG_CONFIG_HOME="$scratch" xvfb-run -a -s "-screen 0 1920x1200x24" "$app" --measure-fps --view-size 1280x720 --resolution "$r" "$mesh" 2>/dev/null)
            first=$(sed -n 's/^first picture of the voxels \([0-9.]*\) s.*/\1/p' <<<"$out")
            full=$(sed -n 's/.*: \([0-9.]*\) fps full detail.*/\1/p' <<<"$out")
            moving=$(sed -n 's/.*, \([0-9.]*\) fps while moving.*/\1/p' <<<"$out")
            echo "$r $name $k ${first:-?} ${full:-?} ${moving:-?}"
        done
    done
done
