# Format readers/writers and the CLI. Everything that touches files lives here.
find_package(nlohmann_json 3.10 REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_library(gazebake_io
  src/formats/character_head_io.cpp
  src/formats/face_layout_io.cpp
  src/formats/scene_io.cpp
  src/formats/speech.cpp
  src/formats/face_regions.cpp
  src/formats/key_options.cpp
  src/formats/model_io.cpp
  src/formats/track_read.cpp
  src/formats/track_stream_writer.cpp
  src/formats/track_text.cpp
  src/formats/track_write.cpp
  src/formats/viewer_io.cpp
  src/gltf/blink_keys.cpp
  src/gltf/character_support.cpp
  src/gltf/glb_container.cpp
  src/gltf/gltf_animation_writer.cpp
  src/gltf/keyed_windows.cpp
  src/gltf/gltf_character.cpp
  src/gltf/gltf_viewer.cpp
  src/gltf/inspect_report.cpp
  src/gltf/rig_detection.cpp
  src/gltf/rig_file.cpp
  src/gltf/rig_names.cpp
  src/gltf/vrma_writer.cpp
  src/jobs/bake_job.cpp
  src/jobs/batch_job.cpp
  src/jobs/fit.cpp
  src/jobs/track_stats.cpp
  src/pictures/pictures.cpp
  src/pictures/view_page.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/preview_bundle.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/rig_names.cpp
  src/support/file_io.cpp
  src/support/gltf_extensions.cpp
  src/support/gltf_version.cpp
  src/support/json_fields.cpp
  src/support/json_stream.cpp
  src/support/line_reader.cpp
  src/support/progress_line.cpp
  src/support/text_escape.cpp
  src/support/text_fields.cpp
  src/support/tinygltf_support.cpp
)
# Public: the headers the CLI, the tests and the benchmarks use. Private: src/
# (support/, gltf/ helpers), reached as "support/json_fields.h" and the like.
target_include_directories(gazebake_io PUBLIC include PRIVATE src)
# The preview page's script (three.js and viewer.js, bundled by
# baker/preview/build.sh and committed) compiled in as bytes.
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/preview_bundle.cpp
  COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/preview/preview_bundle.js
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/preview_bundle.cpp -DNAME=PreviewBundle
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/preview/preview_bundle.js
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the preview page's script")
# The rig-name table the Blender add-on reads too: one table for both.
set(GAZEBAKE_RIG_NAMES ${PROJECT_SOURCE_DIR}/blender_addon/gazebake_blender/rig_names.json)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/rig_names.cpp
  COMMAND ${CMAKE_COMMAND} -DINPUT=${GAZEBAKE_RIG_NAMES}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/rig_names.cpp -DNAME=RigNames
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  DEPENDS ${GAZEBAKE_RIG_NAMES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed.cmake
  COMMENT "Embedding the rig-name table")
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# libsndfile reads the dialogue's recordings (WAV, FLAC, OGG, ...) for --speech.
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
target_link_libraries(gazebake_io PUBLIC gazebake_core PRIVATE nlohmann_json::nlohmann_json Threads::Threads PkgConfig::CAIRO
                      PkgConfig::SNDFILE)
target_compile_definitions(gazebake_io PUBLIC GAZEBAKE_VERSION="${PROJECT_VERSION}")

add_executable(gazebake src/cli/main.cpp)
target_include_directories(gazebake PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(gazebake PRIVATE gazebake_io nlohmann_json::nlohmann_json)
