# voxelcore: mesh import, grid model, voxelizers, formats, headless GL. No QtWidgets here.
add_library(voxelcore STATIC
    error.h interrupter.h
    processmemory.h processmemory.cpp
    # mesh/: triangle meshes and where they come from
    mesh/trianglemesh.h mesh/trianglemesh.cpp
    mesh/meshimporter.h mesh/meshimporter.cpp mesh/objreader.cpp
    mesh/importmodule.h mesh/importmodule.cpp
    mesh/meshgen.h mesh/meshgen.cpp
    # grid/: the sparse voxel grid and what a voxel holds
    grid/colour.h grid/colour.cpp
    grid/gridspec.h grid/gridspec.cpp
    grid/voxelblock.h grid/voxelblock.cpp
    grid/voxelgrid.h grid/voxelgrid.cpp
    # voxelize/: the one frame, both backends, the predicates and the solid fill
    voxelize/voxelizeoptions.h voxelize/voxelizeoptions.cpp
    voxelize/voxelizer.h voxelize/voxelizer.cpp
    voxelize/cpuvoxelizer.h voxelize/cpuvoxelizer.cpp
    voxelize/gpuvoxelizer.h voxelize/gpuvoxelizer.cpp
    voxelize/trianglebox.h voxelize/trianglebox.cpp
    voxelize/insidetest.h voxelize/insidetest.cpp
    voxelize/solidfill.h voxelize/solidfill.cpp
    # formats/: what reads and writes grids
    formats/voxelformat.h formats/voxelformat.cpp
    formats/vdbformat.h formats/vdbformat.cpp
    # gl/: headless OpenGL contexts and what they offer
    gl/glcontext.h gl/glcontext.cpp
    gl/glcapabilities.h gl/glcapabilities.cpp
)
add_library(voxsmith::voxelcore ALIAS voxelcore)
target_include_directories(voxelcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxelcore
    PUBLIC Qt6::Core glm::glm TBB::tbb
    PRIVATE voxsmith_options PkgConfig::EPOXY PkgConfig::BLOSC ${CMAKE_DL_LIBS})
# Where the import module is looked for (importmodule.cpp): beside the build tree's binaries,
# and where it is installed, relative to the installed executables and absolute.
include(GNUInstallDirs)
set(VOXSMITH_MODULE_INSTALLDIR ${CMAKE_INSTALL_LIBDIR}/voxsmith)
file(RELATIVE_PATH VOXSMITH_MODULE_RELDIR ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR}/voxsmith)
target_compile_definitions(voxelcore PRIVATE
    VOXSMITH_MODULE_RELDIR="${VOXSMITH_MODULE_RELDIR}"
    VOXSMITH_MODULE_INSTALLDIR="${CMAKE_INSTALL_FULL_LIBDIR}/voxsmith")
set_target_properties(voxelcore PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The import module: assimp's importers and Qt's image decoders, loaded by voxelcore on first
# use, so that voxsmith-cli on an OBJ without textures starts without them (about 14 ms).
add_library(voxsmith-import MODULE mesh/importplugin.cpp)
target_link_libraries(voxsmith-import PRIVATE voxelcore voxsmith_options assimp::assimp Qt6::Gui)
set_target_properties(voxsmith-import PROPERTIES
    PREFIX "lib"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/voxsmith)
install(TARGETS voxsmith-import LIBRARY DESTINATION ${VOXSMITH_MODULE_INSTALLDIR})

# Reading .vdb files needs OpenVDB (about 45 ms of dynamic linking at start-up), so it lives
# in its own library: the GUI and the tests link it, voxsmith-cli does not.
add_library(voxsmith_openvdb STATIC formats/openvdbreader.h formats/openvdbreader.cpp)
add_library(voxsmith::openvdb ALIAS voxsmith_openvdb)
target_link_libraries(voxsmith_openvdb PUBLIC voxelcore PRIVATE voxsmith_options OpenVDB::openvdb)
set_target_properties(voxsmith_openvdb PROPERTIES POSITION_INDEPENDENT_CODE ON)

include(${PROJECT_SOURCE_DIR}/shaders/shaders.cmake)
list(TRANSFORM VOXSMITH_SHADERS PREPEND ${PROJECT_SOURCE_DIR}/shaders/)
qt_add_resources(voxelcore shaders
    PREFIX /shaders
    BASE ${PROJECT_SOURCE_DIR}/shaders
    FILES ${VOXSMITH_SHADERS})
