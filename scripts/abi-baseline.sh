#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Writes the ABI baseline capi/abi/cinetrack-<version>.abi from a build of the library:
# the ABI the check (ctest client.abi.compatible) compares every later build against.
# Run it once per release, when the version's ABI is final (docs/RELEASING.md):
#
#   scripts/abi-baseline.sh [build-dir (build/release)]
#
# The build must have CINETRACK_ABI_DEBUG_INFO=ON (the default): the baseline describes
# the public structs' layouts from the library's debug information.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build/release}
[ -f "$build/CMakeCache.txt" ] || { echo "abi-baseline: $build is not a configured build folder" >&2; exit 1; }
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
if grep -q '^CINETRACK_ABI_DEBUG_INFO:BOOL=OFF' "$build/CMakeCache.txt"; then
  echo "abi-baseline: $build has CINETRACK_ABI_DEBUG_INFO=OFF; reconfigure it with ON" >&2
  exit 1
fi
cmake --build "$build" --target cinetrack >/dev/null
out=$root/capi/abi/cinetrack-$version.abi
"$root/capi/abi/abi.sh" dump "$build/capi/libcinetrack.so" "$root/capi/include/cinetrack" "$out"
echo "abi-baseline: wrote ${out#"$root"/} ($(grep -c '<elf-symbol ' "$out") functions)"
