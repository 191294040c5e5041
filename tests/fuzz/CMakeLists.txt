# Fuzz targets for the readers we own (OBJ with its MTL, .vox, .binvox) and for the import path
# behind assimp (fuzz_scene: scenes made from the bytes, through the converter, the helper's
# encoding and a voxelization). With VOXSMITH_FUZZ
# (clang) they link libFuzzer and run-fuzzer.sh fuzzes each for a bounded time; otherwise they
# get standalone.cpp's main(). Either way the suite replays the seed corpus and every crasher
# found so far (regressions/<target>/) once per input.
set(VOXSMITH_FUZZ_SECONDS 60 CACHE STRING "How long run-fuzzer.sh fuzzes each target in the fuzz_*_run tests")
foreach(target obj vox binvox scene)
    if(target STREQUAL "obj")
        add_executable(fuzz_${target} fuzz_obj.cpp fuzzinput.h)
    elseif(target STREQUAL "scene")
        # The import module's scene converter, built in: the target makes the scenes itself.
        add_executable(fuzz_${target} fuzz_scene.cpp fuzzinput.h
                       ${PROJECT_SOURCE_DIR}/voxelcore/mesh/sceneconverter.h ${PROJECT_SOURCE_DIR}/voxelcore/mesh/sceneconverter.cpp)
        target_link_libraries(fuzz_${target} PRIVATE assimp::assimp Qt6::Gui)
    else()
        add_executable(fuzz_${target} fuzz_format.cpp fuzzinput.h)
        target_compile_definitions(fuzz_${target} PRIVATE VOXSMITH_FUZZ_EXTENSION="${target}")
    endif()
    target_link_libraries(fuzz_${target} PRIVATE voxsmith::voxelcore voxsmith_options)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
        list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    endif()
    if(VOXSMITH_FUZZ)
        target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
        add_test(NAME fuzz_${target}_replay COMMAND fuzz_${target} -runs=0 ${inputs})
        add_test(NAME fuzz_${target}_run COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-fuzzer.sh
                 $<TARGET_FILE:fuzz_${target}> ${target} ${VOXSMITH_FUZZ_SECONDS})
        set_tests_properties(fuzz_${target}_run PROPERTIES TIMEOUT 900 ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
    else()
        target_sources(fuzz_${target} PRIVATE standalone.cpp)
        add_test(NAME fuzz_${target}_replay COMMAND fuzz_${target} ${inputs})
    endif()
    set_tests_properties(fuzz_${target}_replay PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
endforeach()

# A target leaves nothing in /dev/shm once it exits (its inputs' folder goes with it).
if(VOXSMITH_FUZZ)
    set(replay_only -runs=0)
endif()
add_test(NAME fuzz_inputs_removed COMMAND bash -c
    "\"$0\" ${replay_only} \"$1\" >/dev/null 2>&1 & pid=$!; wait $pid || exit 1; for d in /dev/shm /tmp; do [ ! -e $d/voxsmith-fuzz-$pid ] || { echo \"left $d/voxsmith-fuzz-$pid\"; exit 1; }; done"
    $<TARGET_FILE:fuzz_vox> ${CMAKE_CURRENT_SOURCE_DIR}/corpus/vox)
set_tests_properties(fuzz_inputs_removed PROPERTIES ENVIRONMENT "QT_QPA_PLATFORM=offscreen")
