#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Completes the staged addon folder (<project>/addons/cinetrack, with the glue already in
# its bin/) so that the folder works on its own when copied into any Godot 3 project on
# another x86-64 Linux machine, as scripts/package.sh makes the release tarball stand alone:
#
#   bin/        libcinetrack.so.0 beside the glue, and every library it needs that such a
#               machine cannot be expected to have (Embree, oneTBB, Bullet), gathered by
#               scripts/gather-libs.sh, each with RUNPATH $ORIGIN
#   licenses/   their license texts (scripts/gather-licenses.sh)
#   LICENSE, THIRD_PARTY_NOTICES.md
#
# and lists every library of bin/ but the glue under the .gdnlib's [dependencies], so that
# Godot's exporter ships them with the glue. Run by the build after each link of the glue.
#
#   stage_addon.sh ADDON_FOLDER LIBCINETRACK SOURCE_ROOT
set -euo pipefail
[ $# = 3 ] || { echo "usage: stage_addon.sh ADDON_FOLDER LIBCINETRACK SOURCE_ROOT" >&2; exit 2; }
addon=$1
library=$2
root=$3
bin=$addon/bin
[ -f "$bin/libcinetrack_godot.so" ] || { echo "stage_addon: no glue in $bin" >&2; exit 1; }

# What an earlier staging gathered goes first: a dependency this build no longer has must
# not stay behind.
find "$bin" -maxdepth 1 -name '*.so*' ! -name libcinetrack_godot.so -delete
rm -rf "$addon/licenses"
cp "$library" "$bin/libcinetrack.so.0"
chmod u+w "$bin/libcinetrack.so.0"
# gather-libs sets RUNPATH $ORIGIN on everything in bin/, libcinetrack's copy included;
# the glue has it from its link.
"$root/scripts/gather-libs.sh" --runpath "$bin" "$bin/libcinetrack.so.0" >/dev/null
"$root/scripts/gather-licenses.sh" "$addon/licenses" "$bin"
cp "$root/LICENSE" "$root/THIRD_PARTY_NOTICES.md" "$addon/"

deps=""
for lib in "$bin"/*.so*; do
  name=$(basename "$lib")
  [ "$name" = libcinetrack_godot.so ] && continue
  deps="$deps${deps:+, }\"res://addons/cinetrack/bin/$name\""
done
gdnlib=$addon/cinetrack.gdnlib
sed -i -E "/^\[dependencies\]/,/^\[/ s|^(X11\.64\|Server\.64)=\[.*\]$|\1=[ $deps ]|" "$gdnlib"
grep -q "libcinetrack.so.0" "$gdnlib" || { echo "stage_addon: $gdnlib lists no dependencies" >&2; exit 1; }
