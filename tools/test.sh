#!/usr/bin/env bash
# All tests, as CI runs them (.ci/run): install what is missing; check formatting;
# build gazebake as users do (Release and Debug, GCC and Clang); build with GCC
# and run ctest (with the Clang build's outputs compared byte for byte); run
# clang-tidy; build and run ctest again under AddressSanitizer and
# UndefinedBehaviorSanitizer; then run every fuzz target for a bounded time.
# The add-on's tests run in Debian 12's Blender 3.4 and, in chroots made by
# tools/blender-chroots.sh, in Blender 4.3 (trixie) and 5.x (sid).
# Warnings are errors in every build here (GAZEBAKE_WERROR), never for users.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each stage prints the minutes and seconds since the start, so a slow CI run
# shows where its time went.
start=$SECONDS
stage() { printf '== [%dm%02ds] %s\n' $(((SECONDS - start) / 60)) $(((SECONDS - start) % 60)) "$*"; }
stage "install what is missing"
tools/install-deps.sh --test
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan-suppressions.txt:print_suppressions=0"
werror=-DGAZEBAKE_WERROR=ON
only_cli=(--target gazebake -DGAZEBAKE_BUILD_TESTS=OFF -DGAZEBAKE_BUILD_BENCHMARKS=OFF)

stage "clang-format"
git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run --Werror

stage "build gazebake as users do: Release, Debug and RelWithDebInfo, Clang and GCC"
stage "  build-clang"
CXX=clang++ tools/build.sh build-clang "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=Release
stage "  build-clang-debug"
CXX=clang++ tools/build.sh build-clang-debug "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=Debug
stage "  build-clang-relwithdebinfo"
CXX=clang++ tools/build.sh build-clang-relwithdebinfo "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=RelWithDebInfo
stage "  build-gcc-relwithdebinfo"
CXX=g++ tools/build.sh build-gcc-relwithdebinfo "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=RelWithDebInfo
stage "  build-gcc-debug"
CXX=g++ tools/build.sh build-gcc-debug "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=Debug

stage "Blender 4.3 and 5.x in chroots (made once, outside the clone)"
trap 'tools/blender-chroots.sh --unmount' EXIT
chroots="$(tools/blender-chroots.sh | paste -sd ';' -)"

stage "build (GCC, Release) and test"
CXX=g++ tools/build.sh build $werror -DGAZEBAKE_REFERENCE_CLI="$PWD/build-clang/baker/gazebake" \
  -DGAZEBAKE_BLENDER_CHROOTS="$chroots"
stage "  ctest"
ctest --test-dir build --output-on-failure -j"$(nproc)"

stage "clang-tidy"
tools/tidy.sh build

stage "build and test with sanitizers and assertions"
# (with assertions: RelWithDebInfo without NDEBUG, so programming errors stop the tests)
CXX=g++ tools/build.sh build-sanitize $werror -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DGAZEBAKE_SANITIZE=ON -DGAZEBAKE_BUILD_BENCHMARKS=OFF
stage "  ctest (sanitizers)"
ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)"

stage "fuzz every reader (Clang, libFuzzer, ASan + UBSan)"
tools/fuzz.sh "${GAZEBAKE_FUZZ_SECONDS:-15}"
stage "done"
