#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The addon as a user installs it: the staged addons/cinetrack folder copied alone into a
# fresh Godot project in a temporary folder, with the levels and run scripts beside it, and
# one level played there with no LD_LIBRARY_PATH. Fails unless
#   - no libcinetrack is on the system's library path (it would hide a missing bundle);
#   - ldd resolves every library the copied glue and libcinetrack need, but glibc, the C++
#     runtime and the Vulkan loader, into the copied bin/;
#   - the run passes, and the dynamic loader's own log (LD_DEBUG=libs) shows libcinetrack,
#     Embree, oneTBB and Bullet loaded from the copied bin/ and from nowhere else.
#
#   run_copied_addon.sh STAGED_PROJECT LEVEL
set -euo pipefail
staged=${1:?staged project folder}
level=${2:?level}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
unset LD_LIBRARY_PATH LD_PRELOAD

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
game=$work/game
mkdir -p "$game/addons" "$work/ld"
cp -R "$staged/addons/cinetrack" "$game/addons/"
cp -R "$staged/tests" "$game/tests"
cat >"$game/project.godot" <<'PROJECT'
config_version=4

[application]
config/name="a fresh project with the cinetrack addon"
PROJECT
bin=$(cd "$game/addons/cinetrack/bin" && pwd -P)

failures=0
if ldconfig -p 2>/dev/null | grep -q 'libcinetrack'; then
  echo "copied_addon: the system's library path provides a libcinetrack:" >&2
  ldconfig -p | grep libcinetrack >&2
  failures=$((failures + 1))
fi
for lib in "$bin/libcinetrack_godot.so" "$bin/libcinetrack.so.0"; do
  while read -r soname arrow path _; do
    [ "$arrow" = "=>" ] || continue
    case "$soname" in
      libc.so.* | libm.so.* | libdl.so.* | libpthread.so.* | librt.so.* | libstdc++.so.* | libgcc_s.so.* | libvulkan.so.*) continue ;;
    esac
    if [ "$path" = "not" ]; then
      echo "copied_addon: $(basename "$lib") needs $soname: not found" >&2
      failures=$((failures + 1))
    elif [ "$(cd "$(dirname "$path")" && pwd -P)" != "$bin" ]; then
      echo "copied_addon: $(basename "$lib") resolves $soname to $path, outside the addon's bin/" >&2
      failures=$((failures + 1))
    else
      echo "copied_addon: ldd $(basename "$lib"): $soname => the addon's bin/"
    fi
  done < <(ldd "$lib")
done
[ $failures = 0 ] || exit 1

status=0
LD_DEBUG=libs LD_DEBUG_OUTPUT=$work/ld/log bash "$here/run_godot.sh" "$game" run.gd --level "$level" \
  --camera cinetrack --seconds 10 --csv "$work/run.csv" || status=$?
[ $status = 77 ] && exit 77
if [ $status != 0 ]; then
  echo "copied_addon: the run in the fresh project failed (exit $status)" >&2
  exit 1
fi

# "calling init: /path/lib.so" is written once for every object the loader initialises,
# whether linked or opened with dlopen.
cat "$work"/ld/log.* | sed -n 's/.*calling init: //p' | sort -u >"$work/loaded"
for lib in libcinetrack_godot.so libcinetrack.so.0 libembree3.so.3 libtbb.so.12 \
  libBulletDynamics.so.3.24 libBulletCollision.so.3.24 libLinearMath.so.3.24; do
  paths=$(grep "/$lib\$" "$work/loaded" || true)
  if [ -z "$paths" ]; then
    echo "copied_addon: $lib was never loaded" >&2
    failures=$((failures + 1))
    continue
  fi
  while read -r path; do
    if [ "$(cd "$(dirname "$path")" && pwd -P)" = "$bin" ]; then
      echo "copied_addon: $lib loaded from the copied addon's bin/"
    else
      echo "copied_addon: $lib loaded from $path, not from the copied addon's bin/" >&2
      failures=$((failures + 1))
    fi
  done <<<"$paths"
done
[ $failures = 0 ] || exit 1
echo "copied_addon: $level played in a fresh project from the copied addon alone"
