#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs the whole test suite: installs what is missing, configures, builds and runs ctest.
#
#   scripts/test.sh                    release build, every test group
#   scripts/test.sh --with-sanitizers  also the clang, ASan+UBSan, fuzz and ThreadSanitizer tiers
#   scripts/test.sh --with-asan        also an ASan+UBSan build running every C/C++ test
#   scripts/test.sh --with-fuzz        also a clang build of the libFuzzer targets, each run
#                                      CINETRACK_FUZZ_SECONDS (default 20) from its corpus
#   scripts/test.sh --with-tsan        also a ThreadSanitizer build of the concurrency test
#   scripts/test.sh --with-clang       also a clang build (-Werror, no benchmarks or samples)
#                                      running the unit and client labels, and the size
#                                      limits of scripts/check-sizes.sh on it
#   scripts/test.sh --with-gpu-bundle  also pack the GPU test bundle from the release build
#                                      (tests/gpu/README.md; always done with CI=true)
#   scripts/test.sh --skip-release     leave out the release tier (run the chosen ones alone)
#   scripts/test.sh --label unit       only one ctest label (unit, parity, client, ...)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

sanitizers=0
fuzz=0
tsan=0
clang=0
release=1
gpu_bundle=0
[ "${CI:-}" = true ] && gpu_bundle=1
label=
while [ $# -gt 0 ]; do
  case "$1" in
    --with-sanitizers) sanitizers=1; fuzz=1; tsan=1; clang=1 ;;
    --with-asan) sanitizers=1 ;;
    --with-fuzz) fuzz=1 ;;
    --with-tsan) tsan=1 ;;
    --with-clang) clang=1 ;;
    --with-gpu-bundle) gpu_bundle=1 ;;
    --skip-release) release=0 ;;
    --label) label=${2:?--label needs a value}; shift ;;
    -h|--help) sed -n '3,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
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

if [ $release = 1 ]; then
  step "release build (build/release)"
  cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DCINETRACK_WERROR=ON >/dev/null
  cmake --build build/release -j "$jobs"

  step "release tests"
  ctest --test-dir build/release "${ctest_args[@]}"

  if [ $gpu_bundle = 1 ]; then
    # Ready for a session that is lent a GPU machine: the Vulkan parity tests and
    # benchmarks with every library they load, checked against the size limit.
    step "GPU test bundle (build/release/cinetrack-gpu.tar.xz)"
    tests/gpu/pack_gpu_bundle.sh build/release build/release/cinetrack-gpu.tar.xz
  fi
fi

if [ $clang = 1 ]; then
  # The second compiler: its warnings and its order of evaluation differ from GCC's, and
  # -Werror holds for both. About 3.5 minutes on 2 cores (build and tests, no ccache).
  clang_dir=${CINETRACK_CLANG_BUILD_DIR:-build/clang}
  step "clang build ($clang_dir)"
  CC=clang CXX=clang++ cmake -S . -B "$clang_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCINETRACK_WERROR=ON \
    -DCINETRACK_BUILD_BENCHMARKS=OFF -DCINETRACK_BUILD_SAMPLES=OFF -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
  cmake --build "$clang_dir" -j "$jobs"
  step "clang tests (unit, client)"
  ctest --test-dir "$clang_dir" "${ctest_args[@]}" -L '^(unit|client)$'
  step "size limits (scripts/check-sizes.sh $clang_dir)"
  bash scripts/check-sizes.sh "$clang_dir"
fi

if [ $sanitizers = 1 ]; then
  step "ASan+UBSan build (build/asan)"
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCINETRACK_SANITIZE=ON \
    -DCINETRACK_BUILD_BENCHMARKS=OFF -DCINETRACK_WERROR=ON >/dev/null
  cmake --build build/asan -j "$jobs"
  step "ASan+UBSan tests"
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  export LSAN_OPTIONS=suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0
  export CINETRACK_SYNC_RUN_SECONDS=${CINETRACK_SYNC_RUN_SECONDS:-15}
  # Every C and C++ test runs here, the C hosts of the ABI included. The Python and C#
  # hosts load the library into runtimes that do not mix with ASan, and the install and
  # package tests build uninstrumented hosts against it; the engine tests (label engine)
  # load the glue into Godot, which is not built with ASan: those run against the release
  # build only. SyncRuns plays the first CINETRACK_SYNC_RUN_SECONDS of each shipped scene
  # in sync mode here, its poses against the prefix of the recording; the point-camera
  # replay plays them again through the same code with another config. Under ASan a whole
  # run takes minutes, so the whole runs and that replay are the release tier's.
  # The two async reliability cases check how many plans an async tracker completes while
  # the host runs ahead of the wall clock, a rate of the release build's plan time: an
  # instrumented plan runs several times slower and falls under it with nothing wrong, so
  # they too run in the release tier alone (the C host's other cases run here).
  ctest --test-dir build/asan "${ctest_args[@]}" \
    -E '^(client\.(python|csharp|install|package|unity)\.|SyncRecordingsPointCamera\.|client\.reliability\.async_(faster_than_real_time|as_fast_as_the_host_runs)$)' \
    -LE engine
fi

if [ $fuzz = 1 ]; then
  # Only the libFuzzer programs are built: every target of this configuration carries the
  # fuzzer's instrumentation. Inputs found are written to a scratch folder, never into
  # the committed corpus; a crash stops the tier with the input saved under artifacts/.
  fuzz_dir=${CINETRACK_FUZZ_BUILD_DIR:-build/fuzz}
  fuzz_seconds=${CINETRACK_FUZZ_SECONDS:-20}
  fuzz_targets=(config scene_loader call_sequence)
  step "fuzz build ($fuzz_dir, clang)"
  CC=clang CXX=clang++ cmake -S . -B "$fuzz_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCINETRACK_FUZZ=ON -DCINETRACK_WITH_VULKAN=OFF -DCINETRACK_BUILD_BENCHMARKS=OFF -DCINETRACK_WERROR=ON >/dev/null
  cmake --build "$fuzz_dir" -j "$jobs" --target "${fuzz_targets[@]/#/cinetrack_fuzz_}"
  step "fuzz runs (${fuzz_seconds} s per target)"
  for t in "${fuzz_targets[@]}"; do
    rm -rf "$fuzz_dir/fuzz-work/$t"
    mkdir -p "$fuzz_dir/fuzz-work/$t" "$fuzz_dir/artifacts/$t"
    echo "fuzz: $t"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      LSAN_OPTIONS=suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0 \
      "$fuzz_dir/tests/fuzz/cinetrack_fuzz_$t" -max_total_time="$fuzz_seconds" -timeout=30 -rss_limit_mb=4096 \
      -print_final_stats=1 -artifact_prefix="$fuzz_dir/artifacts/$t/" \
      "$fuzz_dir/fuzz-work/$t" "tests/fuzz/corpus/$t" "tests/fuzz/regressions/$t" 2>&1 |
      grep -v -E '^(#[0-9]+|"|###### )' ||
      { echo "fuzz: $t found a crash: fix it, then keep the input from $fuzz_dir/artifacts/$t/ in tests/fuzz/regressions/$t/" >&2; exit 1; }
  done
fi

if [ $tsan = 1 ]; then
  # Only the concurrency test and the libraries it links are built with ThreadSanitizer.
  tsan_dir=${CINETRACK_TSAN_BUILD_DIR:-build/tsan}
  step "ThreadSanitizer build ($tsan_dir)"
  cmake -S . -B "$tsan_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCINETRACK_TSAN=ON \
    -DCINETRACK_WITH_VULKAN=OFF -DCINETRACK_BUILD_BENCHMARKS=OFF -DCINETRACK_WERROR=ON >/dev/null
  cmake --build "$tsan_dir" -j "$jobs" --target cinetrack_concurrency_tests
  step "ThreadSanitizer tests"
  TSAN_OPTIONS="suppressions=$root/tests/sanitizers/tsan.supp:halt_on_error=1:second_deadlock_stack=1" \
    "$tsan_dir/tests/concurrency/cinetrack_concurrency_tests"
fi
