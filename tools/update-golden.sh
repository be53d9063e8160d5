#!/usr/bin/env bash
# Rewrites the golden tracks (one per preset). Only for a deliberate change of
# a model or the format: say why in the commit message.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh build
./build/baker/gazebake bake --viewer examples/walkaround.json --model paper --seed 7 --duration 10 --fps 24 \
  --out tests/golden/walkaround_seed7_10s_24fps.json
for model in natural simple face-tracking random; do
  ./build/baker/gazebake bake --viewer examples/walkaround.json --model "$model" --seed 7 \
    --duration 10 --fps 24 --out "tests/golden/${model}_walkaround_seed7_10s_24fps.json"
done
