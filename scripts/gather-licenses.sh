#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Copies the license texts of the libraries a folder ships into DEST: Debian's copyright
# file of each package a bundled library comes from (DEST/<package>.copyright), those of
# the header-only libraries compiled into libcinetrack (nlohmann/json, Eigen), and the
# common license texts those files refer to (Apache-2.0, MPL-2.0). Used by
# scripts/package.sh (the release tarball's licenses/) and by the Godot addon's staging
# (engines/godot/stage_addon.sh), so both ship the same texts for the same libraries.
#
#   scripts/gather-licenses.sh DEST LIBDIR
#
# LIBDIR is a folder filled by scripts/gather-libs.sh; cinetrack's own libraries in it
# (libcinetrack*) are under LICENSE and skipped. A bundled library no Debian package owns
# is an error: its license cannot be shipped.
set -euo pipefail
[ $# = 2 ] || { echo "usage: gather-licenses.sh DEST LIBDIR" >&2; exit 2; }
dest=$1
libdir=$2
mkdir -p "$dest"
for lib in "$libdir"/*.so*; do
  [ -L "$lib" ] && continue
  [ -f "$lib" ] || continue
  soname=$(basename "$lib")
  case "$soname" in libcinetrack*) continue ;; esac
  # dpkg knows the file under the path it installed (/usr/lib or /lib, merged /usr).
  package=$(dpkg -S "*/$soname" 2>/dev/null | grep -v -- '-dev' | head -n 1 | cut -d: -f1)
  if [ -z "$package" ]; then
    echo "gather-licenses: no Debian package owns $soname: cannot ship its license" >&2
    exit 1
  fi
  cp "/usr/share/doc/$package/copyright" "$dest/$package.copyright"
done
for package in nlohmann-json3-dev libeigen3-dev; do
  [ -f "/usr/share/doc/$package/copyright" ] && cp "/usr/share/doc/$package/copyright" "$dest/$package.copyright"
done
for text in Apache-2.0 MPL-2.0; do
  [ -f "/usr/share/common-licenses/$text" ] && cp "/usr/share/common-licenses/$text" "$dest/$text.txt"
done
exit 0
