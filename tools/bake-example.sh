#!/usr/bin/env bash
# The main job on the bundled example: install what is missing, build, and bake
# a gaze track for a viewer walking around the character.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh build --target gazebake
mkdir -p out
./build/baker/gazebake bake --viewer examples/walkaround.json --seed 1 --out out/walkaround_track.json
