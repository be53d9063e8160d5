#!/usr/bin/env bash
# The main job on the bundled example: install what is missing, build, and bake
# gaze for a viewer walking around the bundled demo character, into a copy of
# the character (GLB) and into a neutral track (JSON), and a page that plays it.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install-deps.sh
tools/build.sh build --target gazebake
mkdir -p out
./build/baker/gazebake bake --character examples/character/demo_head.glb \
  --viewer examples/walkaround.json --seed 1 --out out/demo_head_gaze.glb
./build/baker/gazebake bake --character examples/character/demo_head.glb \
  --viewer examples/walkaround.json --seed 1 --out out/demo_head_gaze_track.json
./build/baker/gazebake view out/demo_head_gaze.glb --track out/demo_head_gaze_track.json \
  --viewer examples/walkaround.json -o out/demo_head_gaze.html
