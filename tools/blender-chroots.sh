#!/usr/bin/env bash
# Creates (once) and reuses Debian chroots with newer Blenders, for the add-on's
# tests on every Blender gazebake supports: trixie (Blender 4.3) and sid
# (Blender 5.x), beside Debian 12's own Blender 3.4. They live outside the clone,
# in $GAZEBAKE_CHROOTS (default /work/chroots, else ~/.cache/gazebake/chroots):
#   tools/blender-chroots.sh [trixie] [sid]      # default: both
#   tools/blender-chroots.sh --unmount           # undo the bind mounts
# Each chroot also gets the runtime libraries the gazebake binary needs, so a
# binary built here runs inside it, and sees this machine's /proc, /dev, /tmp
# and this repository at the same paths (bind mounts, made again after a
# reboot). Prints each chroot's path on stdout; progress goes to stderr.
set -euo pipefail
root="${GAZEBAKE_CHROOTS:-}"
if [ -z "$root" ]; then
  if [ -d /work ] && [ -w /work ]; then root=/work/chroots; else root="$HOME/.cache/gazebake/chroots"; fi
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
if [ "${1:-}" = "--unmount" ]; then
  # Deepest first, so nothing stays pinned (a bound folder cannot be removed).
  if [ -d "$root" ]; then
    findmnt -rn -o TARGET | grep "^$root/" | sort -r | while read -r target; do
      $sudo umount "$target" || $sudo umount -l "$target"
    done
  fi
  exit 0
fi
suites=("$@")
[ ${#suites[@]} -gt 0 ] || suites=(trixie sid)
command -v debootstrap >/dev/null || $sudo apt-get install -y -qq debootstrap >/dev/null
mkdir -p "$root"
repo="$(cd "$(dirname "$0")/.." && pwd)"
# The chroot sees what the tests pass it by path: temporary folders, the build.
mount_into() {
  local dir="$1"
  local shares=(/proc /dev /tmp)
  # A repository under /tmp is already visible; binding it again would pin it
  # (its folder could no longer be removed while the chroot exists).
  case "$repo/" in /tmp/*) ;; *) shares+=("$repo") ;; esac
  for shared in "${shares[@]}"; do
    mkdir -p "$dir$shared"
    if ! mountpoint -q "$dir$shared"; then
      if [ "$shared" = /proc ]; then
        $sudo mount -t proc proc "$dir/proc"
      else
        $sudo mount --bind "$shared" "$dir$shared"
      fi
    fi
  done
}
echo "Blender chroots in $root (first run: a few minutes, the suites side by side)" >&2
# What each chroot installs: Blender, and what the gazebake binary and the
# tests need to run inside it. A chroot made with another list gets this one.
chroot_packages="blender python3-numpy libcairo2 libsndfile1 libstdc++6 xvfb xauth"
ready() {
  [ -x "$1/usr/bin/blender" ] && [ -f "$1/.gazebake-ready" ] &&
    [ "$(cat "$1/.gazebake-packages" 2>/dev/null)" = "$chroot_packages" ]
}
make_chroot() {
  local suite="$1" dir="$root/$1"
  if [ ! -x "$dir/usr/bin/apt-get" ]; then
    $sudo debootstrap --variant=minbase "$suite" "$dir" http://deb.debian.org/debian >"$root/$suite.log" 2>&1
  fi
  $sudo chroot "$dir" apt-get -o Acquire::Check-Valid-Until=false update -qq >>"$root/$suite.log" 2>&1
  # shellcheck disable=SC2086 # the list is words
  DEBIAN_FRONTEND=noninteractive $sudo chroot "$dir" apt-get install -y -qq --no-install-recommends \
    $chroot_packages >>"$root/$suite.log" 2>&1
  local version
  version="$($sudo chroot "$dir" blender --version 2>/dev/null | head -n 1)"
  [ -n "$version" ] || return 1
  echo "$version" | $sudo tee "$dir/.gazebake-ready" >/dev/null
  echo "$chroot_packages" | $sudo tee "$dir/.gazebake-packages" >/dev/null
}
# Made side by side: each waits mostly on the network and the disk.
pids=()
for suite in "${suites[@]}"; do
  ready "$root/$suite" || { make_chroot "$suite" & pids+=("$!"); }
done
failed=0
for pid in "${pids[@]}"; do wait "$pid" || failed=1; done
for suite in "${suites[@]}"; do
  dir="$root/$suite"
  if ! ready "$dir"; then
    echo "$suite: could not be made (see $root/$suite.log)" >&2
    failed=1
    continue
  fi
  echo "$suite: $dir ($(cat "$dir/.gazebake-ready"))" >&2
  mount_into "$dir"
  echo "$dir"
done
exit $failed
