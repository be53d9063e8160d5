# libFuzzer targets, one per reader (docs/development.md, "Fuzzing"). Built by
# tools/fuzz.sh with Clang and -DGAZEBAKE_FUZZ=ON, which also instruments the
# libraries (AddressSanitizer, UndefinedBehaviorSanitizer, coverage).
include(${CMAKE_CURRENT_LIST_DIR}/targets.cmake)
foreach(name IN LISTS GAZEBAKE_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE gazebake_io)
  target_compile_definitions(fuzz_${name} PRIVATE GAZEBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
