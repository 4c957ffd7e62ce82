#!/usr/bin/env bash
# Runs the whole test suite: installs what is missing, configures, builds and runs ctest.
#
#   scripts/test.sh                    release build, every test group
#   scripts/test.sh --with-sanitizers  also an ASan+UBSan build running every C/C++ test
#   scripts/test.sh --label unit       only one ctest label (unit, parity, client, ...)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

sanitizers=0
label=
while [ $# -gt 0 ]; do
  case "$1" in
    --with-sanitizers) sanitizers=1 ;;
    --label) label=${2:?--label needs a value}; shift ;;
    -h|--help) sed -n '2,7p' "$0"; exit 0 ;;
    *) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

jobs=$(nproc 2>/dev/null || echo 2)
ctest_args=(--output-on-failure -j "$jobs" --timeout 900)
[ -n "$label" ] && ctest_args+=(-L "$label")

step() { printf '\n==> %s\n' "$*"; }

step "dependencies"
bash scripts/setup-deps.sh

step "release build (build/release)"
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DCINETRACK_WERROR=ON >/dev/null
cmake --build build/release -j "$jobs"

step "release tests"
ctest --test-dir build/release "${ctest_args[@]}"

if [ $sanitizers = 1 ]; then
  step "ASan+UBSan build (build/asan)"
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCINETRACK_SANITIZE=ON \
    -DCINETRACK_BUILD_BENCHMARKS=OFF -DCINETRACK_WERROR=ON >/dev/null
  cmake --build build/asan -j "$jobs"
  step "ASan+UBSan tests"
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS=suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0
  # Every C and C++ test runs here, the C hosts of the ABI included. The Python and C#
  # hosts load the library into runtimes that do not mix with ASan, and the install test
  # builds an uninstrumented host against it: those run against the release build only.
  ctest --test-dir build/asan "${ctest_args[@]}" -E '^client\.(python|csharp|install)'
fi
