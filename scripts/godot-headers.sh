#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Provides Godot 3's GDNative C headers for engines/godot, from Debian's own source
# package; nothing of Godot is ever committed. Safe to run again: once the cache holds
# the generated header it does nothing.
#
#   scripts/godot-headers.sh [CACHE]   default CACHE: .cache/godot (ignored by git)
#
# What it leaves in CACHE/include: modules/gdnative/include/ as the engine ships it, plus
# gdnative_api_struct.gen.h generated from gdnative_api.json by the engine's own
# modules/gdnative/gdnative_builders.py. CMake finds it there (CINETRACK_GODOT_HEADERS).
#
# The source package needs a deb-src entry; it is derived from the machine's own Debian
# entry (whatever mirror that uses), so no host name is written anywhere.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cache=${1:-$root/.cache/godot}
log() { printf 'godot-headers: %s\n' "$*" >&2; }

if [ -f "$cache/include/gdnative_api_struct.gen.h" ]; then
  log "headers present in $cache/include"
  exit 0
fi

if [ "$(id -u)" != 0 ]; then SUDO=sudo; else SUDO=; fi
. /etc/os-release
codename=${VERSION_CODENAME:?cannot tell the Debian codename from /etc/os-release}
export DEBIAN_FRONTEND=noninteractive

if ! apt-get indextargets --format '$(TARGET_OF)' "Release: $codename" | grep -qx deb-src; then
  uri=$(apt-get indextargets --format '$(REPO_URI)' "Release: $codename" "Target-Of: deb" | head -n 1)
  [ -n "$uri" ] || { log "no Debian entry for '$codename' found to derive a deb-src entry from"; exit 1; }
  log "adding a deb-src entry for $codename from the machine's own Debian entry"
  printf 'Types: deb-src\nURIs: %s\nSuites: %s\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
    "$uri" "$codename" | $SUDO tee /etc/apt/sources.list.d/cinetrack-src.sources >/dev/null
  $SUDO apt-get update -q
fi

dl="$cache/download"
mkdir -p "$dl"
if ! ls "$dl"/godot_*.orig.tar.* >/dev/null 2>&1; then
  log "fetching Debian's godot3 source package"
  (cd "$dl" && apt-get source --download-only -q godot3)
fi
tarball=$(ls "$dl"/godot_*.orig.tar.* | head -n 1)
# The listing is cut short on purpose; its broken pipe is not a failure.
top=$(set +o pipefail; tar -tf "$tarball" | head -n 1 | cut -d/ -f1)

# Only what the headers need: the include tree, the API description, its builder and the
# helper module the builder imports.
src="$cache/src"
rm -rf "$src" "$cache/include"
mkdir -p "$src"
tar -xf "$tarball" -C "$src" --strip-components=1 \
  "$top/modules/gdnative/include" "$top/modules/gdnative/gdnative_api.json" \
  "$top/modules/gdnative/gdnative_builders.py" "$top/platform_methods.py"

log "generating gdnative_api_struct.gen.h with the engine's gdnative_builders.py"
staging="$cache/include.tmp"
rm -rf "$staging"
cp -r "$src/modules/gdnative/include" "$staging"
(cd "$src" && PYTHONPATH=.:modules/gdnative python3 -c '
import sys, gdnative_builders
gdnative_builders.build_gdnative_api_struct(
    [sys.argv[1], sys.argv[2]], ["modules/gdnative/gdnative_api.json"], None)
' "$staging/gdnative_api_struct.gen.h" "$cache/gdnative_api_struct.gen.cpp")
cp "$src/modules/gdnative/gdnative_api.json" "$cache/"
mv "$staging" "$cache/include"
log "headers in $cache/include"
