#!/usr/bin/env bash
# All tests: install what is missing, check formatting, build and run ctest,
# then again under AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh --test
echo "== clang-format"
git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run --Werror
echo "== build and test"
tools/build.sh build
ctest --test-dir build --output-on-failure -j"$(nproc)"
echo "== build and test with sanitizers"
tools/build.sh build-sanitize -DGAZEBAKE_SANITIZE=ON -DGAZEBAKE_BUILD_BENCHMARKS=OFF
ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)"
