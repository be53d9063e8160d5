#!/usr/bin/env bash
# Packages the Blender add-on: a legacy add-on zip (Blender 3.4-4.1,
# Edit > Preferences > Add-ons > Install) and a Blender 4.2+ extension zip
# (drag into Blender, or Install from Disk), each with the baker in bin/ when
# the baker exists: tools/package-addon.sh [OUT_DIR [BAKER]] (default out/ and
# build/baker/gazebake).
set -euo pipefail
cd "$(dirname "$0")/.."
out_dir="${1:-out}"
baker="${2:-build/baker/gazebake}"
mkdir -p "$out_dir"
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
cp -r blender_addon/gazebake_blender "$stage/"
find "$stage" -name __pycache__ -prune -exec rm -rf {} +
if [ -x "$baker" ]; then
  mkdir -p "$stage/gazebake_blender/bin"
  cp "$baker" "$stage/gazebake_blender/bin/"
fi
out="$(cd "$out_dir" && pwd)"
rm -f "$out/gazebake_blender_addon.zip" "$out/gazebake_blender_extension.zip"
# The legacy add-on zip holds the package folder; the extension zip its contents.
(cd "$stage" && python3 -m zipfile -c "$out/gazebake_blender_addon.zip" gazebake_blender)
(cd "$stage/gazebake_blender" && python3 -m zipfile -c "$out/gazebake_blender_extension.zip" ./*)
echo "wrote $out/gazebake_blender_addon.zip and $out/gazebake_blender_extension.zip"
