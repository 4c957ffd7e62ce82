#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Copies the shared libraries that some ELF programs or libraries load, and that the
# machine running them cannot be expected to have, into one folder, each under its soname
# (symlinks followed). Used by scripts/package.sh (the release tarball) and by
# tests/gpu/pack_gpu_bundle.sh (the GPU test bundle), so both ship the same set.
#
#   scripts/gather-libs.sh [--with-cxx-runtime] [--runpath] DEST FILE...
#
# Never copied: glibc's own libraries (libc, libm, libdl, libpthread, librt, libresolv,
# the dynamic loader) and the Vulkan loader, which must match the machine and its driver.
# The GNU C++ runtime (libstdc++, libgcc_s) is copied only with --with-cxx-runtime.
# Beside what ldd lists, the libraries these open themselves at run time come along:
# oneTBB's libtbb.so.12 opens libtbbmalloc.so.2 from its own folder when it is there.
#
# --runpath sets RUNPATH $ORIGIN on every copied library (patchelf), so each one finds
# the others beside it without LD_LIBRARY_PATH: RUNPATH applies to a library's own
# DT_NEEDED entries only, so every library in the folder needs it, not just the first.
# Prints one line per copied library: "soname <- path".
set -euo pipefail
cxx_runtime=0
runpath=0
while [ $# -gt 0 ]; do
  case "$1" in
    --with-cxx-runtime) cxx_runtime=1 ;;
    --runpath) runpath=1 ;;
    --) shift; break ;;
    -*) echo "gather-libs: unknown option '$1'" >&2; exit 2 ;;
    *) break ;;
  esac
  shift
done
[ $# -ge 2 ] || { echo "usage: gather-libs.sh [--with-cxx-runtime] [--runpath] DEST FILE..." >&2; exit 2; }
dest=$1
shift
mkdir -p "$dest"
if [ $runpath = 1 ] && ! command -v patchelf >/dev/null; then
  echo "gather-libs: --runpath needs patchelf (scripts/setup-deps.sh installs it)" >&2
  exit 1
fi

stays_on_the_machine() {
  case "$1" in
    libc.so.* | libm.so.* | libdl.so.* | libpthread.so.* | librt.so.* | libresolv.so.* | \
      ld-linux* | linux-vdso* | libvulkan.so.*) return 0 ;;
    libstdc++.so.* | libgcc_s.so.*) [ $cxx_runtime = 0 ] ;;
    *) return 1 ;;
  esac
}

# soname and resolved path of everything the files load, directly or indirectly.
resolved=$(for f in "$@"; do
  [ -e "$f" ] || { echo "gather-libs: $f does not exist" >&2; exit 1; }
  ldd "$f" | awk '$2 == "=>" && $3 ~ /^\// { print $1, $3 }'
  if ldd "$f" | grep -q 'not found'; then
    echo "gather-libs: $f needs a library this machine lacks:" >&2
    ldd "$f" | grep 'not found' >&2
    exit 1
  fi
done | sort -u)

copy() { # soname path
  stays_on_the_machine "$1" && return 0
  [ -e "$dest/$1" ] && return 0
  cp -L "$2" "$dest/$1"
  chmod u+w "$dest/$1"
  echo "$1 <- $2"
}
while read -r soname path; do
  [ -n "$soname" ] || continue
  copy "$soname" "$path"
  if [ "$soname" = libtbb.so.12 ] && [ -e "$(dirname "$path")/libtbbmalloc.so.2" ]; then
    copy libtbbmalloc.so.2 "$(dirname "$path")/libtbbmalloc.so.2"
  fi
done <<<"$resolved"

if [ $runpath = 1 ]; then
  for lib in "$dest"/*.so*; do
    [ -f "$lib" ] && [ ! -L "$lib" ] || continue
    patchelf --set-rpath '$ORIGIN' "$lib"
  done
fi
