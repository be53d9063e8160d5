#!/usr/bin/env bash
# Rebuilds preview_bundle.js (committed; compiled into gazebake) from
# viewer.js and three.js, at the versions package-lock.json pins.
#   baker/preview/build.sh [OUT]      default OUT: baker/preview/preview_bundle.js
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/preview_bundle.js}"
if [ ! -x "$here/node_modules/.bin/esbuild" ]; then
  (cd "$here" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
"$here/node_modules/.bin/esbuild" "$here/viewer.js" --bundle --minify --format=iife \
  --target=es2020 --legal-comments=eof --log-level=warning --outfile="$out"
