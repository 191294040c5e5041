# The command-line tool links only voxelcore: proof that the core needs no GUI.
qt_add_executable(voxsmith-cli cli/main.cpp cli/cliinterrupter.h cli/cliinterrupter.cpp)
target_link_libraries(voxsmith-cli PRIVATE voxsmith::voxelcore voxsmith_options)
add_dependencies(voxsmith-cli voxsmith-import voxsmith-import-helper voxsmith-openvdb) # used at run time: non-OBJ meshes and textures; reading .vdb, level sets
set_target_properties(voxsmith-cli PROPERTIES MACOSX_BUNDLE OFF WIN32_EXECUTABLE OFF)

# The editor library: document, undo commands, views, docks, main window. Tests link it.
add_library(voxsmitheditor STATIC
    editor/document/autosave.h editor/document/autosave.cpp
    editor/backgroundtask.h editor/backgroundtask.cpp
    editor/document/commands.h editor/document/commands.cpp
    editor/document/document.h editor/document/document.cpp editor/document/documentstate.cpp editor/document/selection.cpp editor/document/layers.cpp
    editor/editbenchmark.h editor/editbenchmark.cpp
    editor/taskbenchmark.h editor/taskbenchmark.cpp
    editor/document/editops.h editor/document/editops.cpp
    editor/document/editorstate.h editor/document/editorstate.cpp
    editor/views/cellgrid.h editor/views/cellgrid.cpp
    editor/views/facebuffer.h editor/views/facebuffer.cpp
    editor/docks/inspectordock.h editor/docks/inspectordock.cpp
    editor/mainwindow.h editor/mainwindow.cpp
    editor/documentactions.h editor/documentactions.cpp
    editor/selectionactions.h editor/selectionactions.cpp
    editor/docks/palettedock.h editor/docks/palettedock.cpp
    editor/docks/layersdock.h editor/docks/layersdock.cpp
    editor/views/sliceview.h editor/views/sliceview.cpp
    editor/views/viewfocus.h
    editor/views/volumeview.h editor/views/volumeview.cpp
    editor/docks/voxelizedock.h editor/docks/voxelizedock.cpp
    editor/tools/edittool.h editor/tools/edittool.cpp
    editor/tools/registry.cpp
    editor/tools/tooloptionsbar.h editor/tools/tooloptionsbar.cpp
    editor/tools/brushtool.h editor/tools/brushtool.cpp
    editor/tools/select.cpp
    editor/tools/pencil.cpp
    editor/tools/erase.cpp
    editor/tools/paint.cpp
    editor/tools/box.cpp editor/tools/boxgesture.h
    editor/tools/fill.cpp
    editor/tools/eyedropper.cpp
    editor/tools/shape.cpp
    editor/tools/extrude.cpp
)
add_library(voxsmith::editor ALIAS voxsmitheditor)
set_target_properties(voxsmitheditor PROPERTIES AUTOMOC ON)
# Help > User Guide shows the guide of this very build, with its pictures.
qt_add_resources(voxsmitheditor userguide PREFIX /docs BASE ${PROJECT_SOURCE_DIR}/docs
    FILES ${PROJECT_SOURCE_DIR}/docs/user-guide.md ${PROJECT_SOURCE_DIR}/docs/images/sample.png ${PROJECT_SOURCE_DIR}/docs/images/editing.png
          ${PROJECT_SOURCE_DIR}/docs/images/selecting.png)
# Our icons for the tools and the toolbar (resources/icons, drawn for Voxsmith).
qt_add_resources(voxsmitheditor editoricons PREFIX /icons BASE ${PROJECT_SOURCE_DIR}/resources/icons
    FILES ${PROJECT_SOURCE_DIR}/resources/icons/undo.svg ${PROJECT_SOURCE_DIR}/resources/icons/redo.svg
          ${PROJECT_SOURCE_DIR}/resources/icons/tools/select.svg ${PROJECT_SOURCE_DIR}/resources/icons/tools/pencil.svg
          ${PROJECT_SOURCE_DIR}/resources/icons/tools/erase.svg ${PROJECT_SOURCE_DIR}/resources/icons/tools/paint.svg
          ${PROJECT_SOURCE_DIR}/resources/icons/tools/box.svg ${PROJECT_SOURCE_DIR}/resources/icons/tools/fill.svg
          ${PROJECT_SOURCE_DIR}/resources/icons/tools/eyedropper.svg ${PROJECT_SOURCE_DIR}/resources/icons/tools/shape.svg
          ${PROJECT_SOURCE_DIR}/resources/icons/tools/extrude.svg)
target_include_directories(voxsmitheditor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/editor)
target_link_libraries(voxsmitheditor
    PUBLIC voxsmith::voxelcore Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets
    PRIVATE voxsmith::openvdb voxsmith_options)

# The desktop app: little more than main.cpp.
qt_add_executable(voxsmith main.cpp)
target_link_libraries(voxsmith PRIVATE voxsmith::editor voxsmith_options)
add_dependencies(voxsmith voxsmith-import-helper) # and so the import module
qt_add_resources(voxsmith icons PREFIX /icons BASE ${PROJECT_SOURCE_DIR}/resources/icons
    FILES ${PROJECT_SOURCE_DIR}/resources/icons/voxsmith.svg)
set_target_properties(voxsmith PROPERTIES MACOSX_BUNDLE OFF WIN32_EXECUTABLE ON)

install(TARGETS voxsmith voxsmith-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
