#!/usr/bin/env bash
# Peak memory and wall time of 10-hour bakes at 60 fps (docs/performance.md,
# "Memory of long bakes"): bench/long_bake_memory.sh [GAZEBAKE [HOURS]].
# The viewer steps sideways every 10 s; outputs go to a scratch folder that is
# removed afterwards. Needs GNU time (/usr/bin/time).
set -euo pipefail
cd "$(dirname "$0")/.."
gazebake="$(realpath "${1:-build/baker/gazebake}")"
hours="${2:-10}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
python3 - "$work/viewer.csv" "$hours" <<'EOF'
import math, sys
with open(sys.argv[1], "w") as f:
    f.write("t,px,py,pz,qx,qy,qz,qw\n")
    for i in range(int(float(sys.argv[2]) * 360) + 1):
        f.write(f"{i * 10.0},{0.4 * math.sin(i * 0.7):.4f},1.65,1.2,0,0,0,1\n")
EOF
demo=examples/character/demo_head.glb
bones=tests/fuzz/corpus/head/head_with_bones.json
run() {
  local label="$1"
  shift
  /usr/bin/time -f "%M %e" -o "$work/time" "$gazebake" bake --viewer "$work/viewer.csv" \
    --fps 60 "$@" > /dev/null
  read -r kb seconds < "$work/time"
  local out="${*: -1}"
  printf '| %s | %s MB | %s MB | %s s |\n' "$label" "$(($(stat -c %s "$out") / 1000000))" \
    "$((kb / 1024))" "$seconds"
  rm -f "$out"
}
echo "| output | file | peak memory | time |"
echo "|---|---|---|---|"
run "track" --out "$work/take.json"
run "GLB, reduced keys" --character "$demo" --out "$work/take.glb"
run "GLB, --keys all" --character "$demo" --keys all --out "$work/take.glb"
run "VRM Animation, --keys all" --character "$demo" --keys all --out "$work/take.vrma"
run "track with four bones" --head "$bones" --out "$work/take.json"
