#!/usr/bin/env bash
# Regenerates the user guide's screenshots from the real app (under Xvfb when there is no
# display), so that they show what the current build shows. Run after ./dev.sh build.
set -euo pipefail
cd "$(dirname "$0")/.."
app=${BUILD_DIR:-build}/app/voxsmith
out=docs/images
mkdir -p "$out"
run() {
    if [ -z "${DISPLAY:-}" ]; then xvfb-run -a -s "-screen 0 1600x1000x24" "$@"; else "$@"; fi
}
export QT_QPA_PLATFORMTHEME=
run "$app" --size 1400x860 --screenshot "$out/sample.png"
run "$app" --size 1400x860 --resolution 96 --screenshot "$out/duck.png" /usr/share/assimp/models/Collada/duck.dae
echo "screenshots written to $out"
