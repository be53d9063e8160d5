#!/usr/bin/env bash
# clang-tidy with the committed .clang-tidy over core/ and baker/ (any finding
# fails): tools/tidy.sh [BUILD_DIR] (a configured build, for compile_commands.json;
# default build/).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
git ls-files 'core/src/*.cpp' 'baker/src/*.cpp' 'baker/src/*/*.cpp' | xargs -P "$(nproc)" -n 4 clang-tidy -p "$build" --quiet
