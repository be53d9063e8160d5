#!/usr/bin/env bash
# All tests, as CI runs them (.ci/run): install what is missing; check formatting;
# build gazebake as users do (Release and Debug, GCC and Clang); build with GCC
# and run ctest under AddressSanitizer and UndefinedBehaviorSanitizer; build
# with GCC (Release) and run ctest (with the Clang build's outputs compared byte
# for byte); run clang-tidy; then run every fuzz target for a bounded time.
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

# The chroots are made (first time only) in the background while the user
# builds and the sanitizers' build and tests run (which do not use them):
# making them waits mostly on the network and the disk.
stage "Blender 4.3 and 5.x in chroots (made once, outside the clone): started"
chroot_list="$(mktemp)"
tools/blender-chroots.sh >"$chroot_list" 2>"$chroot_list.log" &
chroots_pid=$!
trap 'kill "$chroots_pid" 2>/dev/null || true; wait "$chroots_pid" 2>/dev/null || true;
      tools/blender-chroots.sh --unmount; rm -f "$chroot_list" "$chroot_list.log"' EXIT

# RelWithDebInfo is built with GCC below, with assertions and sanitizers.
stage "build gazebake as users do: Release and Debug, Clang and GCC"
stage "  build-clang"
CXX=clang++ tools/build.sh build-clang "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=Release
stage "  build-clang-debug"
CXX=clang++ tools/build.sh build-clang-debug "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=Debug
stage "  build-gcc-debug"
CXX=g++ tools/build.sh build-gcc-debug "${only_cli[@]}" $werror -DCMAKE_BUILD_TYPE=Debug

stage "build and test with sanitizers and assertions"
# (with assertions: RelWithDebInfo without NDEBUG, so programming errors stop the
# tests; -O1 -g1 compiles 2.4 times faster than -O2 -g under the sanitizers and
# still names the line of every report)
CXX=g++ tools/build.sh build-sanitize $werror -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DGAZEBAKE_SANITIZE=ON -DGAZEBAKE_BUILD_BENCHMARKS=OFF
stage "  ctest (sanitizers)"
# The statistical tests (many seeds of long bakes, measured against stated
# rates) run in the Release build below: under the sanitizers they took a
# fifth of this stage (6.5 of 16.5 minutes), and the smaller tests of each of
# their suites run the same code under the sanitizers.
statistical='^(Conversation\.TheBundledExampleShows|TurnTaking\.|Conversation\.AnObjectThatStartsToMove'
statistical+='|Conversation\.PersonalitiesDiffer|SceneCli\.StatsMeasuresPersonalities|GazeShifts\.TheEyesStayNear'
statistical+='|GazeShifts\.LargeShiftsBetweenListeners|TrackStats\.NaturalPreset|Conversation\.AttentionReachesEach)'
ctest --test-dir build-sanitize --output-on-failure -j"$(nproc)" -E "$statistical"

stage "Blender chroots: waiting"
if ! wait "$chroots_pid"; then
  cat "$chroot_list.log"
  echo "the Blender chroots could not be made" >&2
  exit 1
fi
cat "$chroot_list.log"
chroots="$(paste -sd ';' "$chroot_list")"

stage "build (GCC, Release) and test"
CXX=g++ tools/build.sh build $werror -DGAZEBAKE_REFERENCE_CLI="$PWD/build-clang/baker/gazebake" \
  -DGAZEBAKE_BLENDER_CHROOTS="$chroots"
stage "  ctest"
ctest --test-dir build --output-on-failure -j"$(nproc)"

stage "clang-tidy"
tools/tidy.sh build

stage "fuzz every reader (Clang, libFuzzer, ASan + UBSan)"
tools/fuzz.sh "${GAZEBAKE_FUZZ_SECONDS:-15}"
stage "done"
