#!/usr/bin/env bash
# Rewrites the golden track. Only for a deliberate change of the model or the
# format: say why in the commit message.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/build.sh build
./build/baker/gazebake bake --viewer examples/walkaround.json --seed 7 --duration 10 --fps 24 \
  --out tests/golden/walkaround_seed7_10s_24fps.json
