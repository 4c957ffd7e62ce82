#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs every benchmark of docs/BENCHMARKS.md in one go: builds what is missing, runs each
# Google Benchmark program with JSON output into docs/benchmarks/, draws the plots and
# prints the tables. About 6 to 10 minutes on 2 cores.
#
#   scripts/benchmark.sh                   build/release, results into docs/benchmarks/
#   scripts/benchmark.sh --build-dir DIR   use (and build) another build directory
#   scripts/benchmark.sh --out DIR         write the JSON, plots and tables elsewhere
#   scripts/benchmark.sh --report-only     redraw plots and tables from the JSON already there
#
# Speed figures are only comparable within one run: plan / floor ratios are timed side
# by side. The load average at the start and end is recorded in the output.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

build=build/release
out=docs/benchmarks
run=1
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=${2:?--build-dir needs a value}; shift ;;
    --out) out=${2:?--out needs a value}; shift ;;
    --report-only) run=0 ;;
    -h|--help) sed -n '3,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) echo "benchmark.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

step() { printf '\n==> %s\n' "$*"; }
mkdir -p "$out"

if [ "$run" = 1 ]; then
  if [ ! -f "$build/CMakeCache.txt" ]; then
    "$root/scripts/setup-deps.sh"
    step "configure $build"
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCINETRACK_WERROR=ON >/dev/null
  fi
  step "build the benchmarks ($build)"
  targets=(plan_benchmark ray_classification_benchmark bullet_prediction_benchmark)
  # The toy-maze benchmark needs the samples' scene loader (CINETRACK_BUILD_SAMPLES).
  if grep -q '^CINETRACK_BUILD_SAMPLES:BOOL=ON' "$build/CMakeCache.txt"; then
    targets+=(scene_plan_benchmark)
  fi
  cmake --build "$build" -j "$(nproc 2>/dev/null || echo 2)" --target "${targets[@]}"

  bench="$build/tests/benchmark"
  {
    echo "date_utc: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
    echo "cpu: $(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -1)"
    echo "cores: $(nproc)"
    echo "memory_gib: $(awk '/MemTotal/ {printf "%.0f", $2 / 1048576}' /proc/meminfo)"
    echo "load_at_start: $(cut -d' ' -f1-3 /proc/loadavg)"
  } >"$out/machine.txt"

  run_benchmark() {  # name, output file stem, extra arguments...
    local name=$1 stem=$2
    shift 2
    step "$name ${*:-}"
    "$bench/$name" --benchmark_out="$out/$stem.json" --benchmark_out_format=json "$@"
  }
  run_benchmark ray_classification_benchmark ray_classification
  run_benchmark plan_benchmark plan --benchmark_filter=-PeakMemory
  # Alone in its process: the peak resident set is the process's own.
  run_benchmark plan_benchmark peak_memory --benchmark_filter=PeakMemory
  if [ -x "$bench/scene_plan_benchmark" ]; then
    run_benchmark scene_plan_benchmark toy_maze
  fi
  run_benchmark bullet_prediction_benchmark bullet_prediction --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true
  echo "load_at_end: $(cut -d' ' -f1-3 /proc/loadavg)" >>"$out/machine.txt"
fi

# Debian's python3 has matplotlib (python3-matplotlib); a python3 earlier on PATH may not.
python=/usr/bin/python3
[ -x "$python" ] || python=python3
step "tables and plots ($out)"
"$python" "$root/tests/benchmark/report.py" "$out" | tee "$out/tables.md"
