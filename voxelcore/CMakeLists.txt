# voxelcore: mesh import, grid model, voxelizers, formats, headless GL. No QtWidgets here.
add_library(voxelcore STATIC
    colour.h colour.cpp
    cpuvoxelizer.h cpuvoxelizer.cpp
    error.h
    glcapabilities.h glcapabilities.cpp
    glcontext.h glcontext.cpp
    gpuvoxelizer.h gpuvoxelizer.cpp
    gridspec.h gridspec.cpp
    interrupter.h
    meshgen.h meshgen.cpp
    meshimporter.h meshimporter.cpp objreader.cpp
    processmemory.h processmemory.cpp
    trianglebox.h trianglebox.cpp
    trianglemesh.h trianglemesh.cpp
    vdbformat.h vdbformat.cpp
    voxelblock.h voxelblock.cpp
    voxelformat.h voxelformat.cpp
    voxelgrid.h voxelgrid.cpp
    voxelizeoptions.h voxelizeoptions.cpp
    voxelizer.h voxelizer.cpp
)
add_library(voxsmith::voxelcore ALIAS voxelcore)
target_include_directories(voxelcore PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voxelcore
    PUBLIC Qt6::Core Qt6::Gui glm::glm TBB::tbb
    PRIVATE voxsmith_options assimp::assimp OpenVDB::openvdb PkgConfig::EPOXY)
set_target_properties(voxelcore PROPERTIES POSITION_INDEPENDENT_CODE ON)

include(${PROJECT_SOURCE_DIR}/shaders/shaders.cmake)
list(TRANSFORM VOXSMITH_SHADERS PREPEND ${PROJECT_SOURCE_DIR}/shaders/)
qt_add_resources(voxelcore shaders
    PREFIX /shaders
    BASE ${PROJECT_SOURCE_DIR}/shaders
    FILES ${VOXSMITH_SHADERS})
