cmake_minimum_required(VERSION 3.25)
project(gazebake VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GAZEBAKE_BUILD_TESTS "Build the tests" ON)
option(GAZEBAKE_BUILD_BENCHMARKS "Build the benchmarks (needs Google Benchmark)" ON)
option(GAZEBAKE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Warnings are errors in the project's own CI (tools/test.sh turns this on), never
# for a user building with another compiler or build type.
option(GAZEBAKE_WERROR "Treat compiler warnings as errors" OFF)
option(GAZEBAKE_FUZZ "Build the libFuzzer targets (needs Clang)" OFF)

# Determinism: no fused multiply-add contraction and no fast-math, so the same
# source gives the same floating-point results with GCC and Clang.
add_compile_options(-Wall -Wextra -Wshadow -ffp-contract=off -fno-fast-math)
if(GAZEBAKE_WERROR)
  add_compile_options(-Werror)
endif()
if(GAZEBAKE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GAZEBAKE_FUZZ needs Clang (libFuzzer)")
  endif()
  set(GAZEBAKE_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(GAZEBAKE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_subdirectory(core)
add_subdirectory(baker)

if(GAZEBAKE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GAZEBAKE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(GAZEBAKE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
