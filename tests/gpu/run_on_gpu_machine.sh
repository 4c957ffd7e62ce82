#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs inside an unpacked bundle made by tests/gpu/pack_gpu_bundle.sh, on a machine with
# an NVIDIA GPU and its driver but none of our dependencies: the Vulkan unit and parity
# tests, the classification benchmark (Vulkan against Embree) and the plan benchmark,
# with LD_LIBRARY_PATH pointing into the bundle. Prints one short table; the full logs
# stay in ./cinetrack-gpu-logs/. Exits non-zero when a test failed.
#
#   tar xf cinetrack-gpu.tar.xz && cinetrack-gpu/run_on_gpu_machine.sh
set -uo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
logs=${CINETRACK_GPU_LOGS:-$PWD/cinetrack-gpu-logs}
mkdir -p "$logs"
export LD_LIBRARY_PATH="$here/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"

# The loader finds the driver through its manifest; containers sometimes mount the
# NVIDIA one outside the directories the loader searches.
if [ -z "${VK_ICD_FILENAMES:-}${VK_DRIVER_FILES:-}" ]; then
  for f in /usr/share/vulkan/icd.d/nvidia_icd.json /etc/vulkan/icd.d/nvidia_icd.json \
    /usr/local/share/vulkan/icd.d/nvidia_icd.json /usr/share/vulkan/icd.d/nvidia_icd.x86_64.json; do
    if [ -f "$f" ]; then export VK_ICD_FILENAMES=$f; break; fi
  done
fi
limit() { if command -v timeout >/dev/null; then timeout "$@"; else shift; "$@"; fi; }

# "passed N, failed N, skipped N" from a GoogleTest log.
gtest_summary() {
  awk '/^\[  PASSED  \]/ { p = $4 } /^\[  FAILED  \] [0-9]+ tests?,/ { f = $4 }
       /^\[  SKIPPED \] [0-9]+ tests?,/ { s = $4 }
       END { printf "passed %d, failed %d, skipped %d", p, f, s }' "$1"
}
# The value of one column of one benchmark row of a Google Benchmark CSV log.
bench_value() {
  awk -F, -v row="$2" -v column="$3" '
    /^name,/ { for (i = 1; i <= NF; i++) { gsub(/"/, "", $i); index_of[$i] = i }; next }
    index_of["name"] { name = $1; gsub(/"/, "", name)
      if (name == row) { printf "%.3g", $(index_of[column]); found = 1; exit } }
    END { if (!found) printf "n/a" }' "$1"
}

status=0
limit 600 "$here/bin/cinetrack_unit_tests" --gtest_filter='*Vulkan*' >"$logs/unit.log" 2>&1 || status=1
limit 900 "$here/bin/cinetrack_parity_tests" >"$logs/parity.log" 2>&1 || status=1
limit 600 "$here/bin/vulkan_classification_benchmark" --benchmark_format=csv \
  >"$logs/classification.csv" 2>"$logs/classification.err"
limit 900 "$here/bin/plan_benchmark" --benchmark_filter='FullPlanVsFloor' --benchmark_format=csv \
  >"$logs/plan.csv" 2>"$logs/plan.err"

device=$(grep -m1 'Vulkan device:' "$logs/parity.log" | sed 's/.*Vulkan device: //')
printf '\ncinetrack on %s (%s cores)\n' "${device:-no Vulkan ray-tracing device found}" "$(nproc)"
printf '%-40s %s\n' "check" "result"
printf '%-40s %s\n' "unit tests, *Vulkan*" "$(gtest_summary "$logs/unit.log")"
printf '%-40s %s\n' "parity tests (all)" "$(gtest_summary "$logs/parity.log")"
printf '%-40s %s\n' "classify 1M rays, Vulkan (Mrays/s)" \
  "$(bench_value "$logs/classification.csv" classify/vulkan/1048576/real_time Mrays/s)"
printf '%-40s %s\n' "classify 1M rays, Embree (Mrays/s)" \
  "$(bench_value "$logs/classification.csv" classify/embree/1048576/real_time Mrays/s)"
printf '%-40s %s\n' "commit moving 50 instances, Vulkan (ms)" \
  "$(bench_value "$logs/classification.csv" commitMovingEverything/vulkan/real_time real_time)"
printf '%-40s %s\n' "GPU evaluator, 2400x100x20 (ms)" \
  "$(bench_value "$logs/classification.csv" EvaluatorPlanTime/tracks:2400/steps:100/samples:20/iterations:3/real_time gpu_ms)"
printf '%-40s %s\n' "CPU evaluator, same request (ms)" \
  "$(bench_value "$logs/classification.csv" EvaluatorPlanTime/tracks:2400/steps:100/samples:20/iterations:3/real_time cpu_ms)"
printf '%-40s %s\n' "full plan on Embree (ms)" \
  "$(bench_value "$logs/plan.csv" FullPlanVsFloor real_time)"
grep -h '^\[  FAILED  \] [A-Z]' "$logs/unit.log" "$logs/parity.log" | sed 's/^/  /'
printf 'logs: %s\n' "$logs"
exit $status
