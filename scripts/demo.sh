#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The main command: installs what is missing, builds the release configuration, plays the
# toy maze (the paper's first scene) with cinetrack and with a Cinemachine-style
# deoccluder camera, and writes results/:
#
#   results/runs/toy_maze/<system>/seed1/   each run's timeseries.csv, summary.json and
#                                           rendered frames (every 30th, 640x360)
#   results/plots/*.png                     visibility, motion, distributions, top-down map
#   results/video_toy_maze_<system>.mp4     what each camera saw (when ffmpeg is present)
#   results/plots/frames_toy_maze_*.png     a strip of a few frames of each run
#
# and prints a summary table. Then runs the C ray demo (rays classified through the C ABI).
#
#   scripts/demo.sh [--duration SECONDS] [--out DIR] [--build-dir DIR]
#                   defaults: the scene's 70 s, results/, build/release
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

out=results
build=build/release
duration=()
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration=(--duration "${2:?--duration needs seconds}"); shift ;;
    --out) out=${2:?--out needs a directory}; shift ;;
    --build-dir) build=${2:?--build-dir needs a directory}; shift ;;
    -h|--help) sed -n '3,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) echo "demo.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

jobs=$(nproc 2>/dev/null || echo 2)
python=/usr/bin/python3  # Debian's, which has python3-matplotlib and python3-numpy
plots=samples/evaluation/plots
step() { printf '\n==> %s\n' "$*"; }

step "dependencies"
bash scripts/setup-deps.sh

step "build ($build)"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs" --target cinetrack_evaluate cinetrack_ray_demo

rm -rf "${out:?}/runs" "$out/plots" "$out"/video_toy_maze_*.mp4
for system in cinetrack deoccluder; do
  step "toy maze with $system"
  "$build/samples/evaluation/cinetrack_evaluate" --scene toy_maze --system "$system" --seed 1 \
    --out "$out/runs" "${duration[@]}" --render-every 30 --render-size 640x360
done

step "plots and video ($out)"
"$python" "$plots/make_plots.py" "$out/runs" "$out/plots" --dpi 90
for system in cinetrack deoccluder; do
  "$python" "$plots/make_video.py" "$out/runs/toy_maze/$system/seed1" \
    --video "$out/video_toy_maze_$system.mp4" --strip "$out/plots/frames_toy_maze_$system.png" \
    --title "toy_maze, $system, seed 1" || true
done

step "summary (means; see samples/evaluation/README.md for each metric)"
"$python" "$plots/print_table.py" "$out/runs"

step "ray demo (C ABI)"
"$build/samples/cinetrack_ray_demo"
