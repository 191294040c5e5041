# voxelcore: mesh import, grid model, voxelizers, formats, headless GL. No QtWidgets here.
add_library(voxelcore STATIC
    error.h interrupter.h counttext.h
    processmemory.h processmemory.cpp
    moduleloader.h moduleloader.cpp
    helperprocess.h helperprocess.cpp
    # mesh/: triangle meshes and where they come from
    mesh/trianglemesh.h mesh/trianglemesh.cpp
    mesh/meshimporter.h mesh/meshimporter.cpp mesh/objreader.cpp
    mesh/importmodule.h mesh/importmodule.cpp
    mesh/importhelper.h mesh/importhelper.cpp
    mesh/meshgen.h mesh/meshgen.cpp
    # grid/: the sparse voxel grid and what a voxel holds
    grid/colour.h grid/colour.cpp
    grid/gridspec.h grid/gridspec.cpp
    grid/voxelblock.h grid/voxelblock.cpp
    grid/voxelgrid.h grid/voxelgrid.cpp
    grid/voxelmask.h grid/voxelmask.cpp
    # voxelize/: the one frame, both backends, the predicates and the solid fill
    voxelize/voxelizeoptions.h voxelize/voxelizeoptions.cpp
    voxelize/voxelizer.h voxelize/voxelizer.cpp
    voxelize/cpuvoxelizer.h voxelize/cpuvoxelizer.cpp
    voxelize/gpuvoxelizer.h voxelize/gpuvoxelizer.cpp
    voxelize/trianglebox.h voxelize/trianglebox.cpp
    voxelize/insidetest.h voxelize/insidetest.cpp
    voxelize/solidfill.h voxelize/solidfill.cpp
    # formats/: the format interface and registry (the formats themselves: voxelcore_formats below)
    formats/voxelformat.h formats/voxelformat.cpp
    formats/vdbfileinfo.h formats/vdbfileinfo.cpp
    formats/vdbhelper.h formats/vdbhelper.cpp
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

# The formats register themselves (VOXSMITH_REGISTER_FORMAT) and nothing names them, so the
# linker would drop them from a static library: every program takes the whole archive.
find_package(ZLIB REQUIRED)
add_library(voxelcore_formats STATIC
    formats/vdbformat.h formats/vdbformat.cpp
    formats/voxformat.h formats/voxformat.cpp
    formats/palette.h formats/palette.cpp
    formats/binvoxformat.h formats/binvoxformat.cpp
    formats/voxelmesh.h formats/voxelmesh.cpp
    formats/meshformats.h formats/meshformats.cpp
    formats/nanovdbformat.h formats/nanovdbformat.cpp
)
# It uses voxelcore but must not link it as a target: that would make a cycle, and the
# linker would take the whole archive twice. voxelcore's archive follows it on the line.
target_include_directories(voxelcore_formats PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxelcore_formats
    PRIVATE Qt6::Core glm::glm TBB::tbb voxsmith_options PkgConfig::BLOSC ZLIB::ZLIB
    INTERFACE $<TARGET_FILE:voxelcore>)
set_target_properties(voxelcore_formats PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(voxelcore INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,voxelcore_formats>")

# A module voxelcore loads on first use (moduleloader.h): lib<name>.so in build/lib/voxsmith
# and in the installed module folder, exporting only its entry points.
function(voxsmith_module name)
    add_library(${name} MODULE ${ARGN})
    set_target_properties(${name} PROPERTIES
        PREFIX "lib"
        CXX_VISIBILITY_PRESET hidden
        VISIBILITY_INLINES_HIDDEN ON
        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/voxsmith)
    install(TARGETS ${name} LIBRARY DESTINATION ${VOXSMITH_MODULE_INSTALLDIR})
endfunction()

# The import module: assimp's importers and Qt's image decoders, loaded by voxelcore on first
# use, so that voxsmith-cli on an OBJ without textures starts without them (about 14 ms).
voxsmith_module(voxsmith-import mesh/importplugin.cpp mesh/sceneconverter.h mesh/sceneconverter.cpp)
target_link_libraries(voxsmith-import PRIVATE voxelcore voxsmith_options assimp::assimp Qt6::Gui)

# The import helper: the import module run in a process of its own, under memory and time
# limits (importhelper.h), beside the modules it loads.
add_executable(voxsmith-import-helper mesh/importhelpermain.cpp)
target_link_libraries(voxsmith-import-helper PRIVATE voxelcore voxsmith_options)
set_target_properties(voxsmith-import-helper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/voxsmith)
add_dependencies(voxsmith-import-helper voxsmith-import)
install(TARGETS voxsmith-import-helper RUNTIME DESTINATION ${VOXSMITH_MODULE_INSTALLDIR})

# Reading .vdb files needs OpenVDB (about 45 ms of dynamic linking at start-up), so it lives
# in its own library: the GUI and the tests link it, voxsmith-cli does not.
add_library(voxsmith_openvdb STATIC formats/openvdbreader.h formats/openvdbreader.cpp formats/openvdblevelset.cpp)
add_library(voxsmith::openvdb ALIAS voxsmith_openvdb)
target_link_libraries(voxsmith_openvdb PUBLIC voxelcore PRIVATE voxsmith_options OpenVDB::openvdb)
set_target_properties(voxsmith_openvdb PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The .vdb helper: OpenVDB reading in a process of its own, under memory and time limits
# (vdbhelper.h), beside the modules.
add_executable(voxsmith-vdb-helper formats/vdbhelpermain.cpp)
target_link_libraries(voxsmith-vdb-helper PRIVATE voxsmith_openvdb voxsmith_options)
set_target_properties(voxsmith-vdb-helper PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib/voxsmith)
install(TARGETS voxsmith-vdb-helper RUNTIME DESTINATION ${VOXSMITH_MODULE_INSTALLDIR})

# The same, as a module that voxsmith-cli loads the first time it reads a .vdb or writes a
# level set (VdbFormat::openVdb()).
voxsmith_module(voxsmith-openvdb formats/openvdbmodule.cpp)
target_link_libraries(voxsmith-openvdb PRIVATE voxsmith_openvdb voxsmith_options)

include(${PROJECT_SOURCE_DIR}/shaders/shaders.cmake)
list(TRANSFORM VOXSMITH_SHADERS PREPEND ${PROJECT_SOURCE_DIR}/shaders/)
qt_add_resources(voxelcore shaders
    PREFIX /shaders
    BASE ${PROJECT_SOURCE_DIR}/shaders
    FILES ${VOXSMITH_SHADERS})
