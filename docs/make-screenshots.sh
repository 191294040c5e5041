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

# docs/voxelization.md: one Z slice of the sample at 40, voxelized on the GPU (llvmpipe will do)
# with plain raster and with conservative raster; each run starts from its own settings.
settings=$(mktemp -d)
trap 'rm -rf "$settings"' EXIT
for pic in none:none:conservative conservative:software:conservative; do
    IFS=: read -r name raster voxels <<<"$pic"
    printf '[General]\nbackend=gpu\nraster=%s\nvoxels=%s\nlayout=2\n' "$raster" "$voxels" >"$settings/$name.conf"
    run "$app" --size 1000x620 --resolution 40 --settings "$settings/$name.conf" --screenshot "$out/raster-$name.png"
done

# Editing and selecting, driven as a user would with xdotool (keys and mouse strokes in the
# real window); the app saves its own picture once the steps are done. drive OUT STEPS runs the
# app under its own Xvfb and the STEPS (shell, with at X Y and stroke X Y X Y ... to use).
command -v xdotool >/dev/null || { echo "installing xdotool for the editing screenshots"; apt-get install -y -q xdotool >/dev/null; }
drive() {
    xvfb-run -a -s "-screen 0 1600x1000x24" bash -c '
        "$0" --size 1400x860 --screenshot "$1" --screenshot-delay 12 &
        app=$!
        wid=$(xdotool search --sync --onlyvisible --name "Voxsmith" | head -1)
        sleep 4
        at() { xdotool mousemove --window "$wid" "$1" "$2"; sleep 0.1; }
        stroke() { at "$1" "$2"; xdotool mousedown 1; shift 2; while [ $# -gt 1 ]; do at "$1" "$2"; shift 2; done; xdotool mouseup 1; sleep 0.3; }
        eval "$2"
        wait $app' "$app" "$1" "$2"
}
drive "$out/editing.png" '
    at 900 300; xdotool click 1                         # focus the window, move the cursor
    xdotool key p key bracketright key bracketright    # Pencil, brush 3
    stroke 800 180 860 230 940 190 1020 240 1090 180   # a zigzag above the knot in the Z slice
    xdotool key i; at 894 266; xdotool click 1          # Eyedropper: the yellow ring
    xdotool key b key bracketright key bracketright    # Paint, brush 5
    stroke 440 322 480 310 520 298 560 285 600 270     # along the red arm of the knot in the 3D view
    xdotool key p                                       # Pencil again, to show the brush options
'
# Selecting: the magic wand (tolerance 60) on the yellow part of the knot in the Z slice,
# copied and pasted (it floats), and dragged: the picture is taken with the button still down,
# so the slice shows the pasted voxels where they would land.
drive "$out/selecting.png" '
    at 900 300; xdotool click 1                         # focus the window
    xdotool key v; sleep 0.3                            # Select
    at 507 38; xdotool click 1; sleep 0.5; xdotool key Down Down Return; sleep 0.3   # mode: Magic wand
    at 995 38; xdotool click 1; sleep 0.2; xdotool key End BackSpace BackSpace BackSpace; xdotool type 60; xdotool key Return
    at 894 266; xdotool click 1; sleep 0.8              # the yellow ring
    xdotool key ctrl+c ctrl+v; sleep 0.8                # copy, paste
    at 894 266; xdotool mousedown 1; sleep 0.2          # drag it down and to the right
    at 920 300; at 960 360; at 990 390
'
echo "screenshots written to $out"
