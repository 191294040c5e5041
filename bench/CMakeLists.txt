# voxsmith-bench: speed and memory, outside the test suite's pass/fail. OpenVDB's own
# meshToVolume is compiled into meshtovolume.cpp alone.
qt_add_executable(voxsmith-bench bench.cpp meshtovolume.h meshtovolume.cpp plot.h plot.cpp)
target_link_libraries(voxsmith-bench PRIVATE voxsmith::voxelcore voxsmith::openvdb voxsmith_options OpenVDB::openvdb)
add_dependencies(voxsmith-bench voxsmith-import-helper) # and so the import module
target_compile_definitions(voxsmith-bench PRIVATE VOXSMITH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(voxsmith-bench PROPERTIES MACOSX_BUNDLE OFF WIN32_EXECUTABLE OFF)
