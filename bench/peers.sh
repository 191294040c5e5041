#!/usr/bin/env bash
# Voxsmith against its peers, side by side on this machine: whole process (a fresh process
# per run, wall time taken around /usr/bin/time, the same for every tool) and peak memory
# (maximum resident set, from /usr/bin/time), for each mesh and resolution. The tools take
# turns (A B C, A B C, ...) so that all see the same machine, and each figure is the median of
# RUNS runs; every peer's ratio is Voxsmith's figure over its own.
#   bench/peers.sh [RUNS]            (default 5) prints one Markdown table
#   CASES="MESH:N ..."               the cases (default: the bunny at 256, 512, 1024, igea at
#                                    512 and 1024, the 1M-triangle torus at 256, 512, 1024,
#                                    and batch:256)
#   BATCH=K, BATCH_MESH=MESH         the batch: K copies (default 40) of MESH (default the
#                                    bunny; torus-* as in CASES)
#   PEERS=DIR                        where bench/build-peers.sh built them (default ../peers)
#   OBJ2VOXEL=FILE                   another obj2voxel binary than PEERS' build
#   GUI=0                            leaves out the app's first picture (below)
# The runs, each peer in its fastest mode: Voxsmith `voxsmith-cli voxelize MESH -o out.vdb -r
# N` (colour, default backend); cuda_voxelizer `-f MESH -s N -cpu -o morton` (its CPU path, no
# colour, its output a Morton-ordered bit blob), and as a second column `-o binvox`, the file
# users read (its writer walks every cell); vdb_tool `-read MESH -mesh2ls dim=N -write
# out.vdb` (a narrow-band level set); obj2voxel `MESH out.vl32 -r N` (its plainest format).
# A peer that is not built is reported as such. Torus meshes are written by voxsmith-bench.
# batch:N is BATCH copies of BATCH_MESH at N: Voxsmith's own batch, `voxsmith-cli
# voxelize DIR -o OUT -r N -j 2`, against each peer run on one file after another, two at a
# time (`xargs -P 2`); its memory is the largest process's.
# A second table gives Voxsmith's stages in the same runs (load, voxelize and write, from
# `--stats`) and the app's time to its first picture of the voxels (`voxsmith
# --measure-first-picture --resolution N MESH` under xvfb-run, taking its turn with the rest).
set -uo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
build=${BUILD_DIR:-build}
peers=${PEERS:-../peers}
cli=$build/app/voxsmith-cli
app=$build/app/voxsmith
bench=$build/bench/voxsmith-bench
[ -x "$cli" ] || { echo "error: $cli is missing: build the project first (./dev.sh build)"; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
bunny=../shared/meshes/stanford-bunny.obj
igea=../shared/meshes/igea.obj
cases=${CASES:-"$bunny:256 $bunny:512 $bunny:1024 $igea:512 $igea:1024 torus-1M:256 torus-1M:512 torus-1M:1024 batch:256"}
batch=${BATCH:-40}
batch_mesh=${BATCH_MESH:-$bunny}

tools=(voxsmith)
cuda=$peers/cuda_voxelizer/build/cuda_voxelizer
[ -x "$cuda" ] && tools+=(cuda_voxelizer cuda_voxelizer_binvox)
command -v vdb_tool >/dev/null && tools+=(vdb_tool)
obj2voxel=${OBJ2VOXEL:-$peers/obj2voxel/build/obj2voxel}
[ -x "$obj2voxel" ] && tools+=(obj2voxel)
gui=no
[ "${GUI:-1}" != 0 ] && [ -x "$app" ] && command -v xvfb-run >/dev/null && gui=yes

# The app's first picture of MESH at N, in seconds, or "failed".
first_picture() {
    local out
    out=$(XDG_CONFIG_HOME=$scratch/config xvfb-run -a -s "-screen 0 1920x1200x24" "$app" --measure-first-picture --size 1600x1000 --resolution "$2" "$1" 2>/dev/null)
    sed -n 's/^first picture of the voxels \([0-9.]*\) s.*/\1/p' <<<"$out" | grep . || echo failed
}

# Sets cmd to TOOL's command for the mesh DIR/NAME.obj at N (its output beside it).
command_of() { # TOOL DIR NAME N
    local dir=$2 name=$3 n=$4
    case $1 in
    voxsmith) cmd=("$(realpath "$cli")" voxelize "$dir/$name.obj" -o "$dir/$name.vdb" -r "$n" --stats) ;;
    cuda_voxelizer) cmd=("$(realpath "$cuda")" -f "$dir/$name.obj" -s "$n" -cpu -o morton) ;;
    cuda_voxelizer_binvox) cmd=("$(realpath "$cuda")" -f "$dir/$name.obj" -s "$n" -cpu -o binvox) ;;
    vdb_tool) cmd=(vdb_tool -read "$dir/$name.obj" -mesh2ls dim="$n" -write "$dir/$name.vdb") ;;
    obj2voxel) cmd=("$(realpath "$obj2voxel")" "$dir/$name.obj" "$dir/$name.vl32" -r "$n") ;;
    esac
}

# One run of TOOL on MESH at N (with COPIES, a batch of that many copies of MESH): prints
# "seconds KiB" (Voxsmith: and its load, voxelize and write seconds), or "failed".
run() { # TOOL MESH N [COPIES]
    local tool=$1 mesh=$2 n=$3 copies=${4:-0} dir=$scratch/run
    rm -rf "$dir" && mkdir -p "$dir"
    local cmd
    if [ "$copies" -gt 0 ]; then
        mkdir -p "$dir/in" "$dir/out"
        for i in $(seq -w "$copies"); do
            ln -s "$(realpath "$mesh")" "$dir/in/mesh$i.obj" # cuda_voxelizer writes beside its input
        done
        if [ "$tool" = voxsmith ]; then
            cmd=("$(realpath "$cli")" voxelize "$dir/in" -o "$dir/out" -r "$n" -j 2)
        else
            command_of "$tool" "$dir/in" "{}" "$n" # xargs puts each name in for {}
            # shellcheck disable=SC2016
            cmd=(sh -c 'cd "$0/in" && ls | sed -n "s/\.obj\$//p" | xargs -P 2 -I{} "$@"' "$dir" "${cmd[@]}")
        fi
    else
        ln -s "$(realpath "$mesh")" "$dir/mesh.obj" # cuda_voxelizer writes beside its input
        command_of "$tool" "$dir" mesh "$n"
    fi
    local t0=$EPOCHREALTIME
    if (cd "$dir" && /usr/bin/time -f "%M" -o "$dir/time" "${cmd[@]}" >"$dir/log" 2>&1); then
        local t1=$EPOCHREALTIME
        local stages=
        [ "$tool" = voxsmith ] && stages=$(awk '$1 == "load" || $1 == "voxelize" || $1 == "write" {printf " %s", $2}' "$dir/log")
        echo "$(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.3f", b - a}') $(cat "$dir/time")$stages"
    else
        echo failed
    fi
}
median() { sort -g | awk '{a[NR] = $1} END {if (NR == 0) print "?"; else if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# The median of a space-separated list of numbers ("?" for none).
median_of() { tr ' ' '\n' <<<"$1" | grep . | median; }

header="| mesh | N |"
rule="|---|---|"
for t in "${tools[@]}"; do
    header+=" $t s | $t MiB |"
    rule+="---|---|"
done
for t in "${tools[@]:1}"; do
    header+=" time / $t | memory / $t |"
    rule+="---|---|"
done
echo "$header"
echo "$rule"
stages=()
for c in $cases; do
    mesh=${c%:*} n=${c##*:} copies=0
    [ "$mesh" = batch ] && mesh=$batch_mesh copies=$batch
    name=$(basename "$mesh" .obj)
    [ "$copies" -gt 0 ] && name="$copies x $name"
    if [[ $mesh == torus-* ]]; then
        [ -f "$scratch/$mesh.obj" ] || "$bench" --write-mesh "$mesh" "$scratch/$mesh.obj" || { echo "error: cannot write $mesh"; exit 1; }
        mesh=$scratch/$mesh.obj
    fi
    [ -f "$mesh" ] || { echo "| $name | $n | (no such mesh) |"; continue; }
    declare -A secs=() kib=()
    loads= voxelizes= writes= firsts=
    for k in $(seq "$runs"); do
        for t in "${tools[@]}"; do
            r=$(run "$t" "$mesh" "$n" "$copies")
            [ "$r" = failed ] && continue
            read -r sec ki lo vo wr <<<"$r"
            secs[$t]+="$sec " kib[$t]+="$ki "
            [ "$t" = voxsmith ] && loads+="$lo " voxelizes+="$vo " writes+="$wr "
        done
        if [ $gui = yes ] && [ "$copies" = 0 ]; then
            f=$(first_picture "$mesh" "$n")
            [ "$f" = failed ] || firsts+="$f "
        fi
    done
    if [ "$copies" = 0 ]; then # a batch has no stages
        stage_row="| $name | $n |"
        for v in "$loads" "$voxelizes" "$writes"; do
            stage_row+=" $(median_of "$v") |"
        done
        if [ $gui = yes ]; then
            f=$(median_of "$firsts")
            stage_row+=" ${f/\?/failed} |"
        fi
        stages+=("$stage_row")
    fi
    row="| $name | $n |"
    declare -A s=() m=()
    for t in "${tools[@]}"; do
        s[$t]=$(median_of "${secs[$t]:-}")
        m[$t]=$(median_of "${kib[$t]:-}")
        [ "${s[$t]}" = "?" ] && row+=" failed | failed |" || row+=" ${s[$t]} | $(awk -v k="${m[$t]}" 'BEGIN {printf "%.0f", k / 1024}') |"
    done
    for t in "${tools[@]:1}"; do
        if [ "${s[$t]}" = "?" ] || [ "${s[voxsmith]}" = "?" ]; then
            row+=" - | - |"
        else
            row+=" $(awk -v a="${s[voxsmith]}" -v b="${s[$t]}" 'BEGIN {printf "%.2fx", a / b}') | $(awk -v a="${m[voxsmith]}" -v b="${m[$t]}" 'BEGIN {printf "%.2fx", a / b}') |"
        fi
    done
    echo "$row"
    unset secs kib s m
done
echo
echo "Voxsmith's stages in the same runs (medians, seconds):"
echo
if [ $gui = yes ]; then
    echo "| mesh | N | load | voxelize | write | app: first picture |"
    echo "|---|---|---|---|---|---|"
else
    echo "| mesh | N | load | voxelize | write |"
    echo "|---|---|---|---|---|"
fi
for r in "${stages[@]}"; do
    echo "$r"
done
[ $gui = yes ] || echo "(the app's first picture: left out; it needs build/app/voxsmith and xvfb-run)"
echo
for p in cuda_voxelizer obj2voxel; do
    [[ " ${tools[*]} " == *" $p "* ]] || echo "($p: not built; see bench/build-peers.sh)"
done
command -v vdb_tool >/dev/null || echo "(vdb_tool: not installed; apt-get install libopenvdb-tools)"
