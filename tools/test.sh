#!/usr/bin/env bash
# All tests: install what is missing, check formatting, build with Clang (whose
# outputs the tests compare with GCC's), build with GCC and run ctest, then again
# under AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh --test
echo "== clang-format"
git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run --Werror
echo "== build gazebake with Clang, to compare its outputs with GCC's"
CXX=clang++ tools/build.sh build-clang --target gazebake \
  -DGAZEBAKE_BUILD_TESTS=OFF -DGAZEBAKE_BUILD_BENCHMARKS=OFF
echo "== build (GCC) and test"
tools/build.sh build -DGAZEBAKE_REFERENCE_CLI="$PWD/build-clang/baker/gazebake"
ctest --test-dir build --output-on-failure -j"$(nproc)"
echo "== build and test with sanitizers"
tools/build.sh build-sanitize -DGAZEBAKE_SANITIZE=ON -DGAZEBAKE_BUILD_BENCHMARKS=OFF
LSAN_OPTIONS="suppressions=$PWD/tools/lsan-suppressions.txt:print_suppressions=0" \
  ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)"
