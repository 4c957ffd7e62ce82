#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The framing pictures of docs/CONFIG.md "Framing": one scene and moment played by cinetrack
# with three framings (the centre, a shoulder camera, a rule of thirds) rendered side by side
# with the asked screen position marked, and the rule of thirds with and without a dead zone.
# The framing turns the camera only, so the camera's path is the same in every run.
#
#   scripts/framing-frames.sh [--build-dir DIR] [--out DIR] [--figures DIR]
#                             defaults: build/release, results/framing, docs/results
#
# Writes FIGURES/framing.png and FIGURES/framing_dead_zone.png; the runs stay under OUT.
# Needs cinetrack_evaluate built with the renderer (libpng); about a minute on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

build=build/release
out=results/framing
figures=docs/results
while [ $# -gt 0 ]; do
  case "$1" in
    --build-dir) build=${2:?--build-dir needs a directory}; shift ;;
    --out) out=${2:?--out needs a directory}; shift ;;
    --figures) figures=${2:?--figures needs a directory}; shift ;;
    -h|--help) sed -n '3,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) echo "framing-frames.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

evaluate="$build/samples/evaluation/cinetrack_evaluate"
[ -x "$evaluate" ] || { echo "framing-frames.sh: no $evaluate (build it first)" >&2; exit 1; }
python=/usr/bin/python3  # Debian's, which has python3-matplotlib and python3-numpy
plots=samples/evaluation/plots

scene=toy_maze
frame=120  # the moment shown: t = (frame + 1) / 60 s
duration=$(awk -v f=$frame 'BEGIN { printf "%.4f", (f + 1) / 60 }')
shown=$(awk -v f=$frame 'BEGIN { printf "%.2f", (f + 1) / 60 }')
declare -A framings=(
  [centre]='{}'
  [shoulder]='{"framing": {"screen_x": 0.3}}'
  [thirds]='{"framing": {"screen_x": -0.333, "screen_y": 0.333}}'
  [thirds_dead_zone]='{"framing": {"screen_x": -0.333, "screen_y": 0.333, "dead_zone_width": 0.3, "dead_zone_height": 0.3}}'
)

mkdir -p "$out" "$figures"
for name in centre shoulder thirds thirds_dead_zone; do
  rm -rf "${out:?}/$name"  # this script's own run of that name, nothing else under OUT
  echo "${framings[$name]}" > "$out/$name.json"
  "$evaluate" --scene "$scene" --system cinetrack --seed 1 --duration "$duration" \
    --config-json "$out/$name.json" --render-every "$frame" --render-size 640x360 \
    --out "$out/$name" > /dev/null
done

run() { echo "$out/$1/$scene/cinetrack/seed1"; }
"$python" "$plots/make_framing_strip.py" "$figures/framing.png" \
  "$(run centre)" "$(run shoulder)" "$(run thirds)" --frame "$frame" \
  --labels "centre (default),shoulder,rule of thirds" --dpi 100 \
  --title "$scene, cinetrack, t = $shown s: the target sphere (red) on the asked position (cross)"
"$python" "$plots/make_framing_strip.py" "$figures/framing_dead_zone.png" \
  "$(run thirds)" "$(run thirds_dead_zone)" --frame "$frame" \
  --labels "rule of thirds,with a dead zone" --dpi 100 \
  --title "$scene, cinetrack, t = $shown s: inside the dead zone (dashed) the camera does not turn"
