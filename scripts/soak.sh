#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The soak's full form: a simulated two-hour run in the dynamic scene with the
# default 2400 tracks per plan (ctest runs the short CI form of the same program).
#
#   scripts/soak.sh                      full form, release build in build/release
#   scripts/soak.sh --seconds 600        a shorter run (simulated seconds)
#   scripts/soak.sh --tracks 800         fewer tracks per plan (faster, same checks)
#   scripts/soak.sh --build-dir DIR      build and run in DIR instead
#   scripts/soak.sh --report FILE        where the figures go as JSON
#                                        (default DIR/soak-report.json)
#
# Simulated time runs as fast as the machine plans: on 2 cores the full form takes hours.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

seconds=7200
tracks=2400
build_dir=build/release
report=
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=${2:?--seconds needs a value}; shift ;;
    --tracks) tracks=${2:?--tracks needs a value}; shift ;;
    --build-dir) build_dir=${2:?--build-dir needs a value}; shift ;;
    --report) report=${2:?--report needs a value}; shift ;;
    -h|--help) sed -n '3,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) echo "soak.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
report=${report:-$build_dir/soak-report.json}

bash scripts/setup-deps.sh
if [ ! -f "$build_dir/CMakeCache.txt" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCINETRACK_WERROR=ON >/dev/null
fi
cmake --build "$build_dir" -j "$(nproc 2>/dev/null || echo 2)" --target cinetrack_soak_tests

echo "soak: $seconds simulated seconds, $tracks tracks per plan; figures to $report"
CINETRACK_SOAK_SECONDS=$seconds CINETRACK_SOAK_TRACKS=$tracks CINETRACK_SOAK_REPORT=$report \
  "$build_dir/tests/soak/cinetrack_soak_tests"
