#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# One host of the release tarball on one backend, as a user would run it: unpacks the
# tarball into a fresh temporary folder, builds or loads the host against that folder
# alone and runs it with no LD_LIBRARY_PATH. Then proves, from the dynamic loader's own
# log (LD_DEBUG=libs), that libcinetrack, Embree, oneTBB and Bullet were loaded from the
# tarball's lib/ and from nowhere else.
#
#   run_package_test.sh c|cmake|python|csharp|unity embree|vulkan_rt|auto TARBALL SOURCE_ROOT [TOOL...]
#
# TOOL: c: the C compiler; cmake: cmake, the C compiler and ninja (the host project of
# tests/client/install, through the tarball's find_package files, which runs on AUTO:
# give it backend auto); python: the interpreter; csharp, unity: mcs and mono. unity is
# the C# host built from the Unity package's Runtime/ and loading its Plugins/x86_64/
# (where the libraries are renamed to end in .so), as Unity's editor would on Linux. The Vulkan runs
# ask for lavapipe explicitly (VK_ICD_FILENAMES); without its manifest the test exits 77
# (skipped) and says so.
set -euo pipefail
host=$1
backend=$2
tarball=$3
source=$4
shift 4

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
tar -xzf "$tarball" -C "$work"
pkg=$(cd "$work"/cinetrack-*-linux-x86_64 && pwd)
version=${pkg##*/cinetrack-}
version=${version%-linux-x86_64}
unset LD_LIBRARY_PATH LD_PRELOAD CINETRACK_LIBRARY PYTHONPATH

if [ "$backend" = vulkan_rt ]; then
  manifest=
  for f in /usr/share/vulkan/icd.d/lvp_icd.json /usr/share/vulkan/icd.d/lvp_icd.x86_64.json \
    /etc/vulkan/icd.d/lvp_icd.json; do
    if [ -f "$f" ]; then manifest=$f; break; fi
  done
  if [ -z "$manifest" ]; then
    echo "SKIPPED: no lavapipe manifest (lvp_icd.json; mesa-vulkan-drivers) for the Vulkan run"
    exit 77
  fi
  export VK_ICD_FILENAMES=$manifest VK_DRIVER_FILES=$manifest
fi

mkdir -p "$work/host" "$work/ld"
libdir=$pkg/lib
libs=(libcinetrack.so.0 libembree3.so.3 libtbb.so.12 libBulletDynamics.so.3.24 libBulletCollision.so.3.24
  libLinearMath.so.3.24)
run=()
case "$host" in
  c)
    cc=${1:-cc}
    src=$source/tests/client/c_tracker_host.c
    [ "$backend" = vulkan_rt ] && src=$source/tests/client/c_vulkan_backend_host.c
    # The flags come from the tarball's own, relocated, pkg-config file.
    flags=$(PKG_CONFIG_PATH=$pkg/lib/pkgconfig PKG_CONFIG_LIBDIR=$pkg/lib/pkgconfig pkg-config --cflags --libs cinetrack)
    # shellcheck disable=SC2086
    "$cc" -std=c99 -Wall -Wextra -pedantic -Werror -I "$source/tests/client" "$src" $flags \
      "-Wl,-rpath,$pkg/lib" -lm -o "$work/host/c_host"
    run=("$work/host/c_host")
    ;;
  cmake)
    cmake=${1:-cmake}
    cc=${2:-cc}
    ninja=${3:-ninja}
    "$cmake" -S "$source/tests/client/install" -B "$work/host/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      "-DCMAKE_C_COMPILER=$cc" "-DCMAKE_MAKE_PROGRAM=$ninja" "-DCMAKE_PREFIX_PATH=$pkg" \
      -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF -DCMAKE_FIND_USE_SYSTEM_PACKAGE_REGISTRY=OFF >"$work/host/configure.log"
    found=$(sed -n 's/^cinetrack_DIR:PATH=//p' "$work/host/build/CMakeCache.txt")
    if [ "$(cd "$found" && pwd -P)" != "$(cd "$pkg/lib/cmake/cinetrack" && pwd -P)" ]; then
      echo "package: find_package(cinetrack) found $found, not the tarball's" >&2
      exit 1
    fi
    "$cmake" --build "$work/host/build" >/dev/null
    run=("$work/host/build/app")
    ;;
  python)
    python=${1:-python3}
    export PYTHONPATH=$pkg/bindings/python CINETRACK_LIBRARY=$pkg/lib/libcinetrack.so.0
    run=("$python" -B "$source/tests/client/package/package_host.py" "$backend" "$version")
    ;;
  csharp | unity)
    mcs=${1:-mcs}
    mono=${2:-mono}
    binding=$pkg/bindings/csharp/Cinetrack.cs
    library=$pkg/lib/libcinetrack.so.0
    if [ "$host" = unity ]; then
      binding=$pkg/unity/com.cinetrack.camera/Runtime/Cinetrack.cs
      libdir=$pkg/unity/com.cinetrack.camera/Plugins/x86_64
      library=$libdir/libcinetrack.so
      libs=(libcinetrack.so libembree3.so libtbb.so libBulletDynamics.so libBulletCollision.so libLinearMath.so)
    fi
    "$mcs" -nologo -warnaserror+ -out:"$work/host/PackageHost.exe" "$binding" \
      "$source/tests/client/package/PackageHost.cs"
    # Unity resolves [DllImport("cinetrack")] to its plugin; a plain Mono host names the
    # file in the assembly's config.
    printf '<configuration>\n  <dllmap dll="cinetrack" target="%s"/>\n</configuration>\n' \
      "$library" >"$work/host/PackageHost.exe.config"
    run=("$mono" --debug "$work/host/PackageHost.exe" "$backend" "$version")
    ;;
  *)
    echo "run_package_test.sh: unknown host '$host'" >&2
    exit 2
    ;;
esac

status=0
LD_DEBUG=libs LD_DEBUG_OUTPUT=$work/ld/log "${run[@]}" || status=$?
if [ $status != 0 ]; then
  echo "package: the $host host on $backend failed (exit $status)" >&2
  exit 1
fi

# "calling init: /path/lib.so" is written once for every object the loader initialises,
# whether linked or opened with dlopen, in every process of the host.
cat "$work"/ld/log.* | sed -n 's/.*calling init: //p' | sort -u >"$work/loaded"
libdir=$(cd "$libdir" && pwd -P)
failures=0
for lib in "${libs[@]}"; do
  paths=$(grep "/$lib\$" "$work/loaded" || true)
  if [ -z "$paths" ]; then
    echo "package: $lib was never loaded by the $host host" >&2
    failures=$((failures + 1))
    continue
  fi
  while read -r path; do
    dir=$(cd "$(dirname "$path")" && pwd -P)
    if [ "$dir" = "$libdir" ]; then
      echo "package: $lib from the tarball ($path)"
    else
      echo "package: $lib loaded from $path, not from the tarball's $libdir" >&2
      failures=$((failures + 1))
    fi
  done <<<"$paths"
done
if [ "$backend" = vulkan_rt ]; then
  grep -q '/libvulkan\.so\.1$' "$work/loaded" ||
    { echo "package: the Vulkan run never loaded libvulkan.so.1" >&2; failures=$((failures + 1)); }
fi
[ $failures = 0 ] || exit 1
echo "package: the $host host ran $version on $backend from $pkg with no LD_LIBRARY_PATH"
