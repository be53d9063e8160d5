find_package(GTest REQUIRED)
# Another build's gazebake (e.g. by Clang) to compare outputs with; empty: skipped.
set(GAZEBAKE_REFERENCE_CLI "" CACHE FILEPATH "gazebake built by another compiler")
# Chroots with newer Blenders (tools/blender-chroots.sh), ';'-separated; empty:
# the add-on is tested in this machine's Blender only.
set(GAZEBAKE_BLENDER_CHROOTS "" CACHE STRING "Chroots with other Blenders for the add-on tests")
string(REPLACE ";" ":" GAZEBAKE_BLENDER_CHROOT_PATHS "${GAZEBAKE_BLENDER_CHROOTS}")
include(GoogleTest)

add_executable(gazebake_tests
  batch_test.cpp
  blender_addon_test.cpp
  body_motion_test.cpp
  blink_test.cpp
  fixation_sequence_test.cpp
  cli_test.cpp
  compressed_character_test.cpp
  farm_test.cpp
  fit_test.cpp
  gaze_math_test.cpp
  gltf_container_test.cpp
  gltf_test.cpp
  hostile_input_test.cpp
  gaze_shift_test.cpp
  head_motion_test.cpp
  io_test.cpp
  key_reduction_gltf_test.cpp
  key_reduction_test.cpp
  look_at_origin_test.cpp
  model_test.cpp
  preview_page_test.cpp
  parts_test.cpp
  random_test.cpp
  retarget_test.cpp
  rig_file_test.cpp
  scene_test.cpp
  rig_names_test.cpp
  simulation_statistics_test.cpp
  simulation_test.cpp
  speech_test.cpp
  test_support.cpp
  text_escape_test.cpp
  track_read_test.cpp
  track_stats_test.cpp
  trajectory_test.cpp
  viewer_read_test.cpp
  vrm_runtime_test.cpp
)
# libsndfile: the speech tests write and read the dialogues they make.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TEST_SNDFILE REQUIRED IMPORTED_TARGET sndfile)
target_link_libraries(gazebake_tests PRIVATE gazebake_io GTest::gtest_main PkgConfig::TEST_SNDFILE)
# The simulation's parts are private to core; their unit tests reach them here.
target_include_directories(gazebake_tests PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
# GCC 12 at -O3 warns falsely on "literal" + std::string (GCC bug 105329), which
# the tests build their command lines with; the product's own code avoids it.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(gazebake_tests PRIVATE -Wno-restrict)
endif()
target_compile_definitions(gazebake_tests PRIVATE
  GAZEBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  GAZEBAKE_CLI="$<TARGET_FILE:gazebake>"
  GAZEBAKE_REFERENCE_CLI="${GAZEBAKE_REFERENCE_CLI}"
  GAZEBAKE_BLENDER_CHROOTS="${GAZEBAKE_BLENDER_CHROOT_PATHS}")
add_dependencies(gazebake_tests gazebake)
gtest_discover_tests(gazebake_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# Every fuzz target replayed, without libFuzzer, over its corpus and the
# regression inputs the fuzzers found: under ctest in every build (the
# sanitizer builds too), not only by tools/fuzz.sh.
include(${CMAKE_CURRENT_LIST_DIR}/fuzz/targets.cmake)
foreach(name IN LISTS GAZEBAKE_FUZZ_TARGETS)
  add_executable(fuzz_replay_${name} fuzz/fuzz_${name}.cpp fuzz/replay_main.cpp)
  target_link_libraries(fuzz_replay_${name} PRIVATE gazebake_io)
  target_compile_definitions(fuzz_replay_${name} PRIVATE GAZEBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set(replay_inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${name})
    list(APPEND replay_inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${name})
  endif()
  add_test(NAME FuzzReplay.${name} COMMAND fuzz_replay_${name} ${replay_inputs})
  set_tests_properties(FuzzReplay.${name} PROPERTIES TIMEOUT 300)
endforeach()
