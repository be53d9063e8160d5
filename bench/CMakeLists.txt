find_package(benchmark REQUIRED)
add_executable(gazebake_bench bench_bake.cpp)
target_link_libraries(gazebake_bench PRIVATE gazebake_io benchmark::benchmark)
target_compile_definitions(gazebake_bench PRIVATE GAZEBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
