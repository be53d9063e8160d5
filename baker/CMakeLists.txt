# Format readers/writers and the CLI. Everything that touches files lives here.
find_package(nlohmann_json 3.10 REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)

add_library(gazebake_io
  src/bake_job.cpp
  src/character_head_io.cpp
  src/batch_job.cpp
  src/gltf_character.cpp
  src/gltf_viewer.cpp
  src/tinygltf_support.cpp
  src/face_layout_io.cpp
  src/face_regions.cpp
  src/file_io.cpp
  src/fit.cpp
  src/json_fields.cpp
  src/model_io.cpp
  src/pictures.cpp
  src/text_fields.cpp
  src/track_io.cpp
  src/viewer_io.cpp
)
target_include_directories(gazebake_io PUBLIC include)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
target_link_libraries(gazebake_io PUBLIC gazebake_core PRIVATE nlohmann_json::nlohmann_json Threads::Threads PkgConfig::CAIRO)
target_compile_definitions(gazebake_io PUBLIC GAZEBAKE_VERSION="${PROJECT_VERSION}")

add_executable(gazebake src/main.cpp)
target_include_directories(gazebake PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(gazebake PRIVATE gazebake_io nlohmann_json::nlohmann_json)
