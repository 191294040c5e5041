#!/usr/bin/env bash
# One entry point for a fresh Debian 12 machine:
#   ./dev.sh run [FILE]   install what is missing, build, start Voxsmith (built-in sample without FILE)
#   ./dev.sh test         install what is missing, build, run the whole test suite
#   ./dev.sh test --sanitize   the same, then the core and CLI tests built with ASan and UBSan
#                         (clang, build-sanitize/) and each fuzzer for VOXSMITH_FUZZ_SECONDS (60)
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
    qt6-base-dev libqt6opengl6-dev qt6-image-formats-plugins libqt6svg6
    libglm-dev libassimp-dev
    libopenvdb-dev libtbb-dev libboost-dev libboost-iostreams-dev libimath-dev libblosc-dev zlib1g-dev
    libnanovdb-dev libopenvdb-tools libnanovdb-tools goxel admesh
    libegl-dev libepoxy-dev libgl1-mesa-dri libegl-mesa0 libglx-mesa0 libgl-dev libgl1
    fonts-dejavu-core
    xvfb xauth assimp-testmodels
    parallel time git
    help2man lintian desktop-file-utils appstream shared-mime-info man-db file
)
# For ./dev.sh test --sanitize: clang with its sanitizer and libFuzzer runtimes.
sanitize_packages=(clang libclang-rt-14-dev)

install_missing() {
    local missing=()
    for p in "${packages[@]}" "$@"; do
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

# The core and CLI tests, built with clang, AddressSanitizer and UndefinedBehaviorSanitizer
# (every finding fatal), then each libFuzzer target: its corpus replayed, then fuzzed for
# VOXSMITH_FUZZ_SECONDS.
sanitize_suite() {
    local san=${SANITIZE_BUILD_DIR:-$here/build-sanitize}
    local seconds=${VOXSMITH_FUZZ_SECONDS:-60}
    if [ ! -f "$san/build.ninja" ]; then
        # -O1 and line tables only: a third less build time, and stack traces still name lines.
        CC=clang CXX=clang++ cmake -S "$here" -B "$san" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
            -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" \
            -DVOXSMITH_SANITIZE=ON -DVOXSMITH_FUZZ=ON -DVOXSMITH_BUILD_BENCH=OFF -DVOXSMITH_FUZZ_SECONDS="$seconds"
    else
        cmake "$san" -DVOXSMITH_FUZZ_SECONDS="$seconds" >/dev/null
    fi
    local tests=(test_voxelgrid test_cpuvoxelizer test_solidfill test_meshimport test_vdbformat test_formats test_cli)
    cmake --build "$san" --parallel "$(nproc)" --target "${tests[@]}" voxsmith voxsmith-cli fuzz_obj fuzz_vox fuzz_binvox fuzz_scene
    local pattern
    pattern="^($(IFS='|'; echo "${tests[*]}")|fuzz_.*)\$"
    # Leaks are looked for by the fuzzers (run-fuzzer.sh), not in the test programs: their GL
    # runs unload Mesa's llvmpipe at exit, whose allocations LeakSanitizer then cannot name.
    (cd "$san" && ASAN_OPTIONS=detect_leaks=0:strict_string_checks=1 \
        UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        with_display ctest --output-on-failure --parallel "$(nproc)" --timeout 1800 -R "$pattern")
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
        sanitize=false
        for a in "$@"; do
            case "$a" in
                --sanitize) sanitize=true ;;
                *) echo "usage: ./dev.sh test [--sanitize]" >&2; exit 2 ;;
            esac
        done
        if $sanitize; then install_missing "${sanitize_packages[@]}"; else install_missing; fi
        configure_and_build
        (cd "$build" && with_display ctest --output-on-failure --parallel "$(nproc)" --timeout 900)
        if $sanitize; then sanitize_suite; fi ;;
    bench)
        install_missing; configure_and_build
        exec "$build/bench/voxsmith-bench" "$@" ;;
    *) echo "usage: ./dev.sh run [FILE] | test [--sanitize] | build | bench [ARGS]" >&2; exit 2 ;;
esac
