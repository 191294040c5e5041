#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   ./dev.sh run [FILE]   install what is missing, build, start Voxsmith (built-in sample without FILE)
#   ./dev.sh test         install what is missing, build, run the whole test suite
#   ./dev.sh build        install what is missing and build only
#   ./dev.sh bench [...]  build and run voxsmith-bench with the given arguments
# Environment: BUILD_DIR (default ./build), CI=true turns warnings into errors.
set -euo pipefail
cd "$(dirname "$0")"
here=$(pwd)
build=${BUILD_DIR:-$here/build}

# Debian 12 packages the project needs to build, test and run.
packages=(
    build-essential cmake ninja-build ccache pkg-config
    qt6-base-dev libqt6opengl6-dev qt6-image-formats-plugins
    libglm-dev libassimp-dev
    libopenvdb-dev libtbb-dev libboost-dev libboost-iostreams-dev libimath-dev libblosc-dev zlib1g-dev
    libnanovdb-dev libopenvdb-tools libnanovdb-tools goxel
    libegl-dev libepoxy-dev libgl1-mesa-dri libegl-mesa0 libglx-mesa0 libgl-dev libgl1
    fonts-dejavu-core
    xvfb xauth assimp-testmodels
    parallel
    help2man lintian desktop-file-utils appstream shared-mime-info man-db file
)

install_missing() {
    local missing=()
    for p in "${packages[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
    done
    [ ${#missing[@]} -eq 0 ] && return 0
    echo "dev.sh: installing missing Debian packages: ${missing[*]}"
    local sudo=()
    if [ "$(id -u)" -ne 0 ]; then
        command -v sudo >/dev/null || { echo "dev.sh: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
        sudo=(sudo)
    fi
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
    "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
}

configure_and_build() {
    local werror=OFF
    [ "${CI:-}" = "true" ] && werror=ON
    if [ ! -f "$build/build.ninja" ]; then
        cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVOXSMITH_WERROR=$werror
    else
        cmake "$build" -DVOXSMITH_WERROR=$werror >/dev/null
    fi
    cmake --build "$build" --parallel "$(nproc)"
}

with_display() {
    if [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
        xvfb-run -a -s "-screen 0 1600x1000x24" "$@"
    else
        "$@"
    fi
}

cmd=${1:-run}
[ $# -gt 0 ] && shift
case "$cmd" in
    build) install_missing; configure_and_build ;;
    run)
        install_missing; configure_and_build
        if [ -x "$build/app/voxsmith" ] && { [ -n "${DISPLAY:-}" ] || [ -n "${WAYLAND_DISPLAY:-}" ]; }; then
            exec "$build/app/voxsmith" "$@"
        fi
        # No display (or no GUI yet): convert with the command-line tool and print the summary.
        if [ $# -gt 0 ]; then
            case "${1,,}" in
                *.vox|*.binvox) exec "$build/app/voxsmith-cli" convert "$1" -o "${1%.*}.vdb" ;;
                *.vdb) exec "$build/app/voxsmith-cli" convert "$1" -o "${1%.*}.vox" ;;
                *) exec "$build/app/voxsmith-cli" voxelize "$1" -o "${1%.*}.vdb" --stats ;;
            esac
        fi
        exec "$build/app/voxsmith-cli" voxelize --sample -o "$build/sample.vdb" --stats ;;
    test)
        install_missing; configure_and_build
        cd "$build"
        with_display ctest --output-on-failure --parallel "$(nproc)" --timeout 900 ;;
    bench)
        install_missing; configure_and_build
        exec "$build/bench/voxsmith-bench" "$@" ;;
    *) echo "usage: ./dev.sh run [FILE] | test | build | bench [ARGS]" >&2; exit 2 ;;
esac
