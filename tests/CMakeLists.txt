find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(gazebake_tests placeholder_test.cpp)
target_link_libraries(gazebake_tests PRIVATE gazebake_io GTest::gtest_main)
