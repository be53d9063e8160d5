#!/usr/bin/env bash
# Configures and builds gazebake: tools/build.sh [DIR [--target T] [CMake -D options...]]
# (default DIR: build/).
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build}"
shift || true
target=()
if [ "${1:-}" = "--target" ]; then target=(--target "$2"); shift 2; fi
cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$dir" "${target[@]}"
