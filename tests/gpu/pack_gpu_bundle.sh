#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Packs what run_on_gpu_machine.sh needs on a machine with an NVIDIA GPU that has none of
# our Debian dependencies and no network: the parity, unit and benchmark programs of a
# build with the Vulkan backend, every non-glibc shared library they load (Embree, TBB,
# Bullet, the C++ runtime, libcinetrack) and the Vulkan loader, which the library opens
# at run time, so ldd does not list it. One xz tarball, checked to stay under 64 MiB.
#
#   tests/gpu/pack_gpu_bundle.sh [build-dir (build/release)] [output (<build-dir>/cinetrack-gpu.tar.xz)]
#
# There: tar xf cinetrack-gpu.tar.xz && cinetrack-gpu/run_on_gpu_machine.sh
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$(cd "${1:-$root/build/release}" && pwd)
out=${2:-$build/cinetrack-gpu.tar.xz}
limit=$((64 * 1024 * 1024))
mkdir -p "$(dirname "$out")"
out=$(cd "$(dirname "$out")" && pwd)/$(basename "$out")

programs=(
  tests/cinetrack_parity_tests
  tests/cinetrack_unit_tests
  tests/benchmark/vulkan_classification_benchmark
  tests/benchmark/plan_benchmark
)
for p in "${programs[@]}"; do
  [ -x "$build/$p" ] || { echo "pack: $build/$p is missing: build it first" >&2; exit 1; }
done
# Each reader below reads its input to the end: one that stops at its first match (grep
# -q, awk's exit) can leave the writer on a closed pipe, and pipefail then ends the
# script with 141 and no message, depending on timing.
if ! "$build/tests/cinetrack_parity_tests" --gtest_list_tests | grep '^VulkanParity' >/dev/null; then
  echo "pack: $build has no Vulkan parity test: configure it with CINETRACK_WITH_VULKAN=ON" >&2
  exit 1
fi

stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
bundle=$stage/cinetrack-gpu
mkdir -p "$bundle/bin" "$bundle/lib"
cp "$root/tests/gpu/run_on_gpu_machine.sh" "$bundle/"
for p in "${programs[@]}"; do cp "$build/$p" "$bundle/bin/"; done

# glibc's own libraries must come from the machine that runs them; everything else
# travels, the C++ runtime included, under its soname (scripts/gather-libs.sh, which the
# release tarball uses too).
"$root/scripts/gather-libs.sh" --with-cxx-runtime "$bundle/lib" "${programs[@]/#/$build/}" >/dev/null
loader=$(ldconfig -p | awk '$1 == "libvulkan.so.1" && /x86-64/ && !found { print $NF; found = 1 }')
[ -n "$loader" ] || { echo "pack: no libvulkan.so.1 on this machine (install libvulkan1)" >&2; exit 1; }
cp -L "$loader" "$bundle/lib/libvulkan.so.1"

XZ_OPT=-9 tar -C "$stage" -cJf "$out" cinetrack-gpu
size=$(stat -c %s "$out")
printf 'pack: %s: %d files, %.1f MiB unpacked, %.1f MiB packed (limit 64 MiB)\n' "$out" \
  "$(find "$bundle" -type f | wc -l)" "$(du -sb "$bundle" | awk '{ print $1 / 1048576 }')" \
  "$(awk -v s="$size" 'BEGIN { print s / 1048576 }')"
if [ "$size" -ge "$limit" ]; then
  echo "pack: the bundle is over 64 MiB" >&2
  exit 1
fi
