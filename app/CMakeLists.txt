# The command-line tool links only voxelcore: proof that the core needs no GUI.
qt_add_executable(voxsmith-cli cli/main.cpp cli/cliinterrupter.h cli/cliinterrupter.cpp)
target_link_libraries(voxsmith-cli PRIVATE voxsmith::voxelcore voxsmith_options)
set_target_properties(voxsmith-cli PROPERTIES MACOSX_BUNDLE OFF WIN32_EXECUTABLE OFF)
install(TARGETS voxsmith-cli RUNTIME DESTINATION bin)
