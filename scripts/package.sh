#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Builds the release tarball: dist/cinetrack-<version>-linux-x86_64.tar.gz and
# dist/SHA256SUMS. The tarball stands alone on any x86-64 Linux with glibc 2.34 and
# libstdc++ from GCC 12 or newer (docs/INTEGRATION.md, "What you ship"):
#
#   cinetrack-<version>-linux-x86_64/
#     lib/            libcinetrack.so.<version> and its links, every library it needs that
#                     is not glibc, the C++ runtime or the Vulkan loader (Embree, oneTBB,
#                     Bullet), each with RUNPATH $ORIGIN; cmake/cinetrack/ and
#                     pkgconfig/cinetrack.pc, both relocatable
#     include/        cinetrack/cinetrack.h and the header-only helpers
#     bindings/       python/cinetrack.py, csharp/Cinetrack.cs and CinetrackUnity.cs
#     unity/          com.cinetrack.camera, the Unity package with the library inside
#                     (engines/unity/, completed here)
#     licenses/       the license texts of the libraries in lib/
#     docs/           API.md, CONFIG.md, INTEGRATION.md
#     LICENSE, THIRD_PARTY_NOTICES.md, CHANGELOG.md, README.md
#
#   scripts/package.sh [build-dir (build/release)] [output-dir (dist)]
#
# The build folder must be a configured build; the library target is (re)built first.
# The tarball is reproducible: sorted names, owner 0, and every file's time set to the
# last commit's.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build/release}
out=${2:-$root/dist}
[ -f "$build/CMakeCache.txt" ] || { echo "package: $build is not a configured build folder" >&2; exit 1; }
build=$(cd "$build" && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)

version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
[ -n "$version" ] || { echo "package: no CMAKE_PROJECT_VERSION in $build/CMakeCache.txt" >&2; exit 1; }
name=cinetrack-$version-linux-x86_64
log() { printf 'package: %s\n' "$*" >&2; }

cmake --build "$build" --target cinetrack >/dev/null

stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
pkg=$stage/$name
cmake --install "$build" --prefix "$pkg" --component cinetrack >/dev/null
# GNUInstallDirs may have chosen lib64 or a multiarch folder: the tarball has lib/.
libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")
if [ -n "$libdir" ] && [ "$libdir" != lib ]; then
  log "CMAKE_INSTALL_LIBDIR is '$libdir': configure with -DCMAKE_INSTALL_LIBDIR=lib for the tarball"
  exit 1
fi
library=$(readlink -f "$pkg/lib/libcinetrack.so")
# The debug information describes the ABI for the ABI check; the tarball needs none of it.
strip --strip-debug "$library"

"$root/scripts/gather-libs.sh" --runpath "$pkg/lib" "$library" | sed 's/^/package: bundled /' >&2

# Every library in lib/ must find the others there with no LD_LIBRARY_PATH, and nothing
# outside but glibc, the C++ runtime and the Vulkan loader.
for lib in "$pkg"/lib/*.so*; do
  [ -L "$lib" ] && continue
  if ! readelf -d "$lib" | grep -q 'RUNPATH.*\[\$ORIGIN\]'; then
    log "$lib has no RUNPATH \$ORIGIN"
    exit 1
  fi
  env -u LD_LIBRARY_PATH ldd "$lib" | awk -v lib="$pkg/lib/" '$2 == "=>" { print $1, $3 }' |
    while read -r soname path; do
      case "$soname" in
        libc.so.* | libm.so.* | libdl.so.* | libpthread.so.* | librt.so.* | libstdc++.so.* | libgcc_s.so.*) ;;
        *) case "$path" in "$pkg"/lib/*) ;; *) log "$lib loads $soname from $path, outside the package"; exit 1 ;; esac ;;
      esac
    done
done

# Licenses of what lib/ carries.
"$root/scripts/gather-licenses.sh" "$pkg/licenses" "$pkg/lib"

mkdir -p "$pkg/bindings/python" "$pkg/bindings/csharp"
cp "$root/capi/bindings/python/cinetrack.py" "$root/capi/bindings/python/README.md" "$pkg/bindings/python/"
cp "$root/capi/bindings/csharp/Cinetrack.cs" "$root/capi/bindings/csharp/CinetrackUnity.cs" \
  "$root/capi/bindings/csharp/README.md" "$pkg/bindings/csharp/"
cp "$root/LICENSE" "$root/THIRD_PARTY_NOTICES.md" "$root/CHANGELOG.md" "$pkg/"
mkdir -p "$pkg/docs"
cp "$root/docs/API.md" "$root/docs/CONFIG.md" "$root/docs/INTEGRATION.md" "$pkg/docs/"
cat >"$pkg/README.md" <<EOF
# cinetrack $version for Linux x86-64

The camera SDK's C ABI as one self-contained folder: \`lib/libcinetrack.so.0\` finds every
library it needs in \`lib/\` (RUNPATH \$ORIGIN), so copy \`lib/\` wherever your program or
engine loads native plugins from. Needs glibc 2.34 and libstdc++ of GCC 12 (GLIBCXX_3.4.30)
or newer; the Vulkan backend also needs the machine's Vulkan loader (libvulkan.so.1).

- C/C++: \`include/\`, and \`lib/cmake/cinetrack\` (find_package) or \`lib/pkgconfig\`.
- Python: \`bindings/python/cinetrack.py\`, with CINETRACK_LIBRARY=<here>/lib/libcinetrack.so.0.
- C#: \`bindings/csharp/\`; Unity: \`unity/com.cinetrack.camera\` (Package Manager, "Add
  package from disk").

The API is described in docs/API.md (every function), docs/CONFIG.md (the tracker's
settings) and docs/INTEGRATION.md (what to call each frame, Unity, Unreal); what changed
is in CHANGELOG.md.
EOF

# The Unity package (engines/unity/): the binding, the library and the texts copied in.
# Unity imports only files ending in .so as Linux plugins, so each library is renamed to
# <name>.so and every DT_NEEDED and SONAME naming it is changed to match; oneTBB's
# optional allocator, which libtbb opens by its versioned name, stays out.
unity_src=$root/engines/unity/com.cinetrack.camera
unity=$pkg/unity/com.cinetrack.camera
mkdir -p "$pkg/unity"
cp -R "$unity_src" "$unity"
cp "$root/capi/bindings/csharp/Cinetrack.cs" "$root/capi/bindings/csharp/CinetrackUnity.cs" "$unity/Runtime/"
cp "$root/LICENSE" "$unity/LICENSE.md"
cp "$root/CHANGELOG.md" "$unity/"
# The package travels alone, so its notices carry the license texts of licenses/ too.
{
  cat "$root/THIRD_PARTY_NOTICES.md"
  printf '\n## The license texts\n\nIn the release tarball these are the files of `licenses/`.\n'
  for text in "$pkg"/licenses/*; do
    printf '\n### %s\n\n```\n' "$(basename "$text")"
    cat "$text"
    printf '```\n'
  done
} >"$unity/THIRD_PARTY_NOTICES.md"
plugins=$unity/Plugins/x86_64
renames=()
for lib in "$pkg"/lib/*.so.*; do
  [ -L "$lib" ] && continue
  soname=$(readelf -d "$lib" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
  case "$soname" in libtbbmalloc.so.*) continue ;; esac
  renamed=${soname%%.so*}.so
  cp "$lib" "$plugins/$renamed"
  renames+=("$soname:$renamed")
done
for plugin in "$plugins"/*.so; do
  for pair in "${renames[@]}"; do
    old=${pair%%:*} new=${pair#*:}
    if [ "$(basename "$plugin")" = "$new" ]; then
      patchelf --set-soname "$new" "$plugin"
    elif readelf -d "$plugin" | grep -q "(NEEDED).*\[$old\]"; then
      patchelf --replace-needed "$old" "$new" "$plugin"
    fi
  done
done
for plugin in "$plugins"/*.so; do
  [ -f "$plugin.meta" ] || { log "$plugin has no .meta in $unity_src/Plugins/x86_64 (give it one with a new GUID)"; exit 1; }
  if readelf -d "$plugin" | grep '(NEEDED)' | grep -q '\.so\.[0-9]'; then
    case "$(readelf -d "$plugin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | grep '\.so\.[0-9]' | grep -v -E '^(libc|libm|libstdc\+\+|libgcc_s|ld-linux|libdl|libpthread|librt)[.-]')" in
      "") ;;
      *) log "$plugin still needs a versioned library the Unity package renamed"; exit 1 ;;
    esac
  fi
done

mtime=$(git -C "$root" log -1 --format=%ct 2>/dev/null || date +%s)
tarball=$out/$name.tar.gz
tar -C "$stage" --sort=name --owner=0 --group=0 --numeric-owner --mtime="@$mtime" -cf - "$name" |
  gzip -9 -n >"$tarball"
(cd "$out" && sha256sum "$name.tar.gz" >SHA256SUMS)
printf 'package: %s: %d files, %.1f MiB unpacked, %.1f MiB packed\n' "$tarball" \
  "$(find "$pkg" -type f | wc -l)" "$(du -sb "$pkg" | awk '{ print $1 / 1048576 }')" \
  "$(stat -c %s "$tarball" | awk '{ print $1 / 1048576 }')" >&2
echo "$tarball"
