# Voxsmith: GPU mesh voxelizer and voxel editor.
cmake_minimum_required(VERSION 3.25)
project(Voxsmith VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Turn triangle meshes into voxels on the GPU, inspect, edit and export them")

option(VOXSMITH_BUILD_TESTS "Build the Qt Test suite and register it with CTest" ON)
option(VOXSMITH_BUILD_BENCH "Build the voxsmith-bench tool" ON)
option(VOXSMITH_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# OpenVDB 10 on Debian ships only a Find module.
list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB)

# Debian keeps a program's private libraries under the multiarch folder
# (/usr/lib/x86_64-linux-gnu/voxsmith): there, unlike /usr/lib/voxsmith, CPack adds no needless
# ldconfig calls to the package's scripts. An explicit CMAKE_INSTALL_LIBDIR wins. Before Qt's
# project setup, which includes GNUInstallDirs.
if(CMAKE_LIBRARY_ARCHITECTURE AND NOT DEFINED CACHE{CMAKE_INSTALL_LIBDIR})
    set(CMAKE_INSTALL_LIBDIR lib/${CMAKE_LIBRARY_ARCHITECTURE} CACHE PATH "Object code libraries (LIBDIR)")
endif()
include(GNUInstallDirs)

find_package(Qt6 6.4 REQUIRED COMPONENTS Core Gui Widgets OpenGL OpenGLWidgets Test)
qt_standard_project_setup()
find_package(glm REQUIRED)
find_package(assimp REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenVDB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)

# Warnings and strict Qt defines for every target of ours.
add_library(voxsmith_options INTERFACE)
target_compile_options(voxsmith_options INTERFACE -Wall -Wextra $<$<BOOL:${VOXSMITH_WERROR}>:-Werror>)
target_compile_definitions(voxsmith_options INTERFACE
    QT_NO_CAST_FROM_ASCII QT_NO_CAST_TO_ASCII QT_NO_URL_CAST_FROM_STRING QT_NO_KEYWORDS
    QT_DISABLE_DEPRECATED_BEFORE=0x060400
    VOXSMITH_VERSION="${PROJECT_VERSION}")
# The hardening Debian builds its packages with (dpkg-buildflags, hardening=+all): a stack
# protector, checked libc calls, read-only relocations bound at start-up.
option(VOXSMITH_HARDENING "Build with Debian's hardening flags" ON)
# AddressSanitizer and UndefinedBehaviorSanitizer (float-cast-overflow included), every finding
# fatal; ./dev.sh test --sanitize builds the suite this way with clang. _FORTIFY_SOURCE gets in
# the way of ASan's interceptors, so the hardening flags stay off there.
option(VOXSMITH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer targets (tests/fuzz, clang): coverage instrumentation for everything of ours.
option(VOXSMITH_FUZZ "Build the libFuzzer targets of tests/fuzz (needs clang)" OFF)
if(VOXSMITH_SANITIZE)
    # tests/sanitizers/ignorelist.txt: other projects' headers only (TBB's hash map, which
    # OpenVDB's trees instantiate in our code).
    set(VOXSMITH_SANITIZER_FLAGS -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        list(APPEND VOXSMITH_SANITIZER_FLAGS -fsanitize-ignorelist=${PROJECT_SOURCE_DIR}/tests/sanitizers/ignorelist.txt)
    endif()
    target_compile_options(voxsmith_options INTERFACE ${VOXSMITH_SANITIZER_FLAGS})
    target_link_options(voxsmith_options INTERFACE ${VOXSMITH_SANITIZER_FLAGS})
    target_compile_definitions(voxsmith_options INTERFACE VOXSMITH_ASAN=1)
endif()
if(VOXSMITH_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
        message(FATAL_ERROR "VOXSMITH_FUZZ needs clang (CXX=clang++)")
    endif()
    target_compile_options(voxsmith_options INTERFACE -fsanitize=fuzzer-no-link)
endif()
if(VOXSMITH_HARDENING AND NOT VOXSMITH_SANITIZE)
    target_compile_options(voxsmith_options INTERFACE -fstack-protector-strong -Wformat -Werror=format-security)
    target_compile_definitions(voxsmith_options INTERFACE $<$<NOT:$<CONFIG:Debug>>:_FORTIFY_SOURCE=2>)
    target_link_options(voxsmith_options INTERFACE LINKER:-z,relro LINKER:-z,now)
endif()


add_subdirectory(voxelcore)
add_subdirectory(app)
if(VOXSMITH_BUILD_BENCH)
    add_subdirectory(bench)
endif()
if(VOXSMITH_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
add_subdirectory(packaging)
