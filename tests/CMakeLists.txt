# One Qt Test executable per unit, registered with CTest.
set(VOXSMITH_ASSIMP_MODELS /usr/share/assimp/models CACHE PATH "assimp-testmodels folder")

function(voxsmith_test name)
    cmake_parse_arguments(T "GUI" "TIMEOUT" "SOURCES;LIBS" ${ARGN})
    qt_add_executable(${name} ${name}.cpp testutil.h testutil.cpp ${T_SOURCES})
    add_dependencies(${name} voxsmith-import-helper voxsmith-vdb-helper) # and so the import module
    target_link_libraries(${name} PRIVATE Qt6::Test voxsmith::voxelcore voxsmith_options ${T_LIBS})
    target_compile_definitions(${name} PRIVATE
        VOXSMITH_ASSIMP_MODELS="${VOXSMITH_ASSIMP_MODELS}"
        VOXSMITH_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
        VOXSMITH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set_target_properties(${name} PROPERTIES MACOSX_BUNDLE OFF WIN32_EXECUTABLE OFF)
    add_test(NAME ${name} COMMAND ${name})
    set(env "")
    if(T_TIMEOUT)
        set_tests_properties(${name} PROPERTIES TIMEOUT ${T_TIMEOUT})
        # Qt Test stops one function after 300 s; on a machine loaded by other jobs a slow one
        # (llvmpipe at 2048) can take longer: the test's own limit bounds it instead.
        math(EXPR ms "${T_TIMEOUT} * 1000")
        list(APPEND env "QTEST_FUNCTION_TIMEOUT=${ms}")
    endif()
    if(NOT T_GUI)
        list(APPEND env "QT_QPA_PLATFORM=offscreen")
    endif()
    if(env)
        set_tests_properties(${name} PROPERTIES ENVIRONMENT "${env}")
    endif()
endfunction()

voxsmith_test(test_voxelgrid)
voxsmith_test(test_cpuvoxelizer TIMEOUT 600)
voxsmith_test(test_solidfill TIMEOUT 600)
voxsmith_test(test_meshimport TIMEOUT 600)
voxsmith_test(test_vdbformat LIBS voxsmith::openvdb OpenVDB::openvdb)
voxsmith_test(test_formats TIMEOUT 600 LIBS voxsmith::openvdb OpenVDB::openvdb)
voxsmith_test(test_cli LIBS voxsmith::openvdb OpenVDB::openvdb)
add_dependencies(test_cli voxsmith-cli)
add_dependencies(test_cli voxsmith) # the command-line reference covers the app's options too
target_compile_definitions(test_cli PRIVATE VOXSMITH_CLI="$<TARGET_FILE:voxsmith-cli>" VOXSMITH_APP="$<TARGET_FILE:voxsmith>")
voxsmith_test(test_gpuvoxelizer TIMEOUT 900)
voxsmith_test(test_editing TIMEOUT 600 LIBS voxsmith::editor)
voxsmith_test(test_tools LIBS voxsmith::editor)
voxsmith_test(test_selection LIBS voxsmith::editor)
voxsmith_test(test_layers LIBS voxsmith::editor voxsmith::openvdb OpenVDB::openvdb)
voxsmith_test(test_mainwindow GUI TIMEOUT 600 LIBS voxsmith::editor voxsmith::openvdb OpenVDB::openvdb)
add_dependencies(test_mainwindow voxsmith) # the recovery test runs the real program
target_compile_definitions(test_mainwindow PRIVATE VOXSMITH_APP="$<TARGET_FILE:voxsmith>")

# bench/gpu-check.sh, the prepared GPU run, works here too (hardware rows: not available).
add_test(NAME gpu_check_script COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gpu-check-script.sh ${CMAKE_BINARY_DIR})
set_tests_properties(gpu_check_script PROPERTIES TIMEOUT 600 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
add_test(NAME peers_script COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/peers-script.sh ${CMAKE_BINARY_DIR})
set_tests_properties(peers_script PROPERTIES TIMEOUT 300)
# Every program a script or test calls comes from a package that dev.sh installs or that a bare
# Debian 12 has (tests/script-programs.pl).
add_test(NAME script_programs COMMAND perl ${CMAKE_CURRENT_SOURCE_DIR}/script-programs.pl ${PROJECT_SOURCE_DIR})

# The Debian package: lintian, desktop entry, AppStream, MIME types, manual pages, and the
# unpacked programs converting on their own (tests/install-test.sh).
add_test(NAME install_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install-test.sh ${CMAKE_BINARY_DIR})
set_tests_properties(install_package PROPERTIES TIMEOUT 600)
add_subdirectory(fuzz)
