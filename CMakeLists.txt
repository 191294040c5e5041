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
