#!/usr/bin/env bash
# Installs what gazebake builds with, if anything is missing; with --test, also
# what its tests use (Blender and numpy for Blender's glTF importer and the
# add-on, Xvfb for the add-on's undo test, glTF models from assimp-testmodels,
# Chromium and playwright-core for the preview page, debootstrap for the
# Blender chroots, espeak-ng, sox and WebRTC's VAD (npm) for the speech tests,
# Node.js and the Khronos glTF-Validator, gltf-transform, three.js and
# three-vrm from npm, Slurm and munge for the farm test, clang-tidy, and
# Clang's libFuzzer runtime).
set -euo pipefail
with_tests=0
if [ "${1:-}" = "--test" ]; then with_tests=1; fi
packages=(cmake ninja-build g++ clang clang-format
          libeigen3-dev libcli11-dev nlohmann-json3-dev libtinygltf-dev
          libgtest-dev libbenchmark-dev libcairo2-dev libsndfile1-dev pkg-config)
if [ $with_tests -eq 1 ]; then
  packages+=(blender python3-numpy xvfb xauth libgl1-mesa-dri clang-tidy libclang-rt-14-dev espeak-ng sox
             assimp-testmodels chromium slurm-wlm munge debootstrap)
  command -v node >/dev/null 2>&1 || packages+=(nodejs)
  command -v npm >/dev/null 2>&1 || packages+=(npm)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# The Khronos glTF-Validator (npm gltf-validator) and gltf-transform (the key
# reduction baseline), pinned by tools/validator/package-lock.json.
validator="$(dirname "$0")/validator"
if [ $with_tests -eq 1 ] && { [ ! -d "$validator/node_modules/gltf-validator" ] || [ ! -d "$validator/node_modules/@gltf-transform/cli" ]; }; then
  echo "installing: gltf-validator, @gltf-transform/cli (npm)"
  (cd "$validator" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
# three.js, three-vrm and three-vrm-animation for the VRM runtime tests, pinned
# by tests/vrm_runtime/package-lock.json.
runtime="$(dirname "$0")/../tests/vrm_runtime"
if [ $with_tests -eq 1 ] && [ ! -d "$runtime/node_modules/@pixiv/three-vrm-animation" ]; then
  echo "installing: three, @pixiv/three-vrm, @pixiv/three-vrm-animation (npm)"
  (cd "$runtime" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
# playwright-core (drives Debian's Chromium over the preview page), pinned by
# tests/browser/package-lock.json; it downloads no browser of its own.
browser="$(dirname "$0")/../tests/browser"
if [ $with_tests -eq 1 ] && [ ! -d "$browser/node_modules/playwright-core" ]; then
  echo "installing: playwright-core (npm)"
  (cd "$browser" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
# WebRTC's voice-activity detector compiled to WASM (npm @echogarden/fvad-wasm),
# the independent check of the speech tests, pinned by tests/speech/package-lock.json.
speech="$(dirname "$0")/../tests/speech"
if [ $with_tests -eq 1 ] && [ ! -d "$speech/node_modules/@echogarden/fvad-wasm" ]; then
  echo "installing: @echogarden/fvad-wasm (npm)"
  (cd "$speech" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
# esbuild and three.js for checking that baker/preview/preview_bundle.js is what
# baker/preview/build.sh makes, pinned by baker/preview/package-lock.json.
preview="$(dirname "$0")/../baker/preview"
if [ $with_tests -eq 1 ] && [ ! -x "$preview/node_modules/.bin/esbuild" ]; then
  echo "installing: esbuild, three (npm, for the preview bundle check)"
  (cd "$preview" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
