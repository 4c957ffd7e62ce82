#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The whole evaluation of docs/DESIGN.md#evaluation: builds the runner, plays the comparison matrix
# and the sweeps the paper's figures need, draws the plots, renders a few frames and writes
# docs/RESULTS.md with its figures under docs/results/.
#
#   scripts/evaluate.sh                  everything (well over an hour on 2 cores; the
#                                        matrix alone takes about 8 minutes)
#   scripts/evaluate.sh --quick          a smoke run: 15 s per run, one seed, no sweeps
#                                        beyond one of each (minutes; never for RESULTS.md)
#   scripts/evaluate.sh --no-docs        leave docs/ alone; results only under --out
#   scripts/evaluate.sh --resume         skip every step whose output is already there
#   scripts/evaluate.sh --out DIR        results root (default results/evaluation)
#   scripts/evaluate.sh --build-dir DIR  build tree (default build/release, as test.sh)
#   scripts/evaluate.sh --godot          only the in-Godot step below (about 2 minutes)
#   scripts/evaluate.sh --hard-only      only the hard scenes' step (below) and its
#                                        sections of docs/RESULTS.md (about 25 minutes)
#   scripts/evaluate.sh --hard-baselines-only
#                                        only the hard scenes' baselines (minutes): what is
#                                        committed before anyone tunes cinetrack on them
#   scripts/evaluate.sh --realtime       only the real-time step (below) and its section of
#                                        docs/RESULTS.md (about 5 minutes; most of it plays
#                                        at the wall clock, so it takes that long anywhere)
#
# What runs (cinetrack's settings from docs/CONFIG.md; every sweep is cinetrack on the toy
# maze, the paper's scene for figures 8 to 12, at the scene's full 70 s, seeds 1,2,3
# unless said):
#   matrix                4 scenes x 4 systems x seeds 1,2,3, each scene's own duration
#   sweeps/adaptive_off   adaptive_scale.enabled=false (the paper's naive scale, fig 8)
#   sweeps/tracks<N>      tracks.count=100, 800, 1600 (2400, the default, is the matrix's; figs 10-12)
#   sweeps/penalty        evaluation.continuity=penalty (the paper's rule, against the default "blend")
#   sweeps/c1             evaluation.continuity=c1
#   sweeps/blend<T>       evaluation.continuity_blend_s=0.25 and 0.6 (default 0.4)
#   sweeps/paper_defaults evaluation.continuity=penalty, costs.weights.occlusion=0.4, costs.weights.collision=0.2,
#                         adaptive_scale.min=0.1 (the paper's defaults, which these four replace)
#   sweeps/occlusion0.4   costs.weights.occlusion=0.4 (default 0.8)
#   sweeps/collision0.2   costs.weights.collision=0.2 (default 1.0)
#   sweeps/scale_min0.1   adaptive_scale.min=0.1 (default 0.3)
#   sweeps/lambda<X>      costs.distance_change_lambda_m2=0.001 and 0.016 (default 0.004), seed 1 only
#   sweeps/seeds          seeds 4..10 on the three static scenes, with the matrix's 1..3
#                         ten track-sampling seeds (fig 9 shows the toy maze's)
#   sweeps/pruned         evaluation.mode=pruned (the same choices; scales from its histogram subsample)
#   sweeps/swept_off      evaluation.swept_collision=false (the paper's sampling only)
#   sweeps/occlusion_trigger_off  schedule.occluded_rays=0, on the dynamic scene (default 2)
#   sweeps/motion_prediction_off  prediction.instance_motion=false, on the dynamic scene,
#                         seeds 1..10 (default true)
#   sweeps/moving_margin0 prediction.moving_margin_m=0, on the dynamic scene, seeds 1..10 (default
#                         0.5: moving instances traced that much larger in the slices)
#   sweeps/view_guard_off view_guard.release_s=0, on the dynamic scene, seeds 1..10
#                         (default 0.5: the shown camera steps off its track while
#                         something the plan never saw blocks the view)
#   more_seeds            the dynamic scene x 4 systems x seeds 4..10: its seed picks the
#                         boxes' motion, and three motions say little about a few
#                         hundredths of a second of occlusion
#   track_draws/seed<K>   cinetrack on the dynamic scene's seeds 1,2,3 with its tracks drawn
#                         from seed K = 101..110 (the matrix draws them from the run's seed,
#                         the draw the settings were chosen on)
#   sweeps/penalty_smoothing1.0
#                         evaluation.continuity=penalty, playback.switch_smoothing_s=1.0 (an unscored fade into
#                         each new track, what blend replaced)
#   frames                rendered runs (toy maze: cinetrack and deoccluder; dynamic:
#                         cinetrack), every 30th frame at 640x360, and their videos
#   godot                 the three Godot levels x CinetrackCamera (defaults, and with
#                         two closer viewpoints), SpringArm and ClippedCamera, 60 s
#                         each, headless in godot3-server, the probe
#                         cross-check, and RESULTS.md's "In Godot" section
#   hard/baselines        the hard scenes (samples/scenes/hard) x deoccluder, spring_arm,
#                         local_sampler and follow: seed 1 on the static ones (the
#                         baselines do not depend on it), seeds 1..10 on the crowd (its
#                         seed draws the movers' starts)
#   hard/cinetrack        cinetrack on the hard scenes at its defaults: seeds 1,2,3 on
#                         the static ones (its track draws), 1..10 on the crowd; with
#                         the baselines, each scene's criteria table
#   hard/frames           the spring arm on each hard scene, every 120th frame at 480x270,
#                         for the frame strips
#   realtime/deterministic  cinetrack on the 4 scenes, seed 1, in simulated time (plans
#                         inside the update), on this build
#   realtime/realtime     the same with --realtime: frames paced at the wall clock (60 Hz),
#                         async plans; the host thread's update times, the plans' launch to
#                         use latency and the camera's figures against the deterministic
#                         runs (RESULTS.md's real-time section); realtime/load.txt has the
#                         machine's uptime before and after
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

out=results/evaluation
build=build/release
quick=0
hard_only=0
hard_cinetrack=1
realtime_only=0
docs=1
resume=0
godot_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --no-docs) docs=0 ;;
    --resume) resume=1 ;;
    --hard-only) hard_only=1 ;;
    --hard-baselines-only) hard_only=1; hard_cinetrack=0 ;;
    --out) out=${2:?--out needs a directory}; shift ;;
    --build-dir) build=${2:?--build-dir needs a directory}; shift ;;
    --godot) godot_only=1 ;;
    --realtime) realtime_only=1 ;;
    -h|--help) sed -n '3,/^set -euo/p' "$0" | sed '$d'; exit 0 ;;
    *) echo "evaluate.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done
if [ $quick = 1 ] && [ $docs = 1 ]; then
  echo "evaluate.sh: --quick runs are too short for docs/RESULTS.md; implying --no-docs" >&2
  docs=0
fi

jobs=$(nproc 2>/dev/null || echo 2)
python=/usr/bin/python3  # Debian's, which has python3-matplotlib and python3-numpy
plots=samples/evaluation/plots
step() { printf '\n==> %s\n' "$*"; }
started=$(date +%s)

step "dependencies"
bash scripts/setup-deps.sh

step "build ($build)"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCINETRACK_WERROR=ON >/dev/null

# --- Godot: the in-Godot step, alone with --godot or last in the whole evaluation ---
godot_step() {
  local gdir=$out/godot project=$build/engines/godot/project seconds=60
  [ $quick = 1 ] && seconds=15
  step "godot: 3 levels x 4 cameras, $seconds s each ($gdir)"
  cmake --build "$build" -j "$jobs" --target cinetrack_godot cinetrack_godot_project \
    cinetrack_godot_addon cinetrack_godot_probe_crosscheck
  rm -rf "$gdir"
  mkdir -p "$gdir"
  gdir=$(cd "$gdir" && pwd)  # the engine runs in the project's folder
  local level camera extra
  for level in corridor pillars bridge; do
    for camera in cinetrack cinetrack_close spring_arm clipped; do
      extra=()
      [ "$level.$camera" = corridor.cinetrack ] && extra=(--triangles "$gdir/corridor.triangles.txt")
      CI=true bash engines/godot/tests/run_godot.sh "$project" run.gd --level $level --camera $camera \
        --seconds $seconds --csv "$gdir/$level.$camera.csv" "${extra[@]}" 2>&1 | grep '^run.gd'
    done
  done
  "$build/engines/godot/cinetrack_godot_probe_crosscheck" --triangles "$gdir/corridor.triangles.txt" \
    --csv "$gdir/corridor.cinetrack.csv" | tee "$gdir/crosscheck.txt"
  godot_render "$gdir" "$project"
  local md=()
  [ $docs = 1 ] && md=(--markdown docs/RESULTS.md --strips docs/results)
  "$python" engines/godot/tests/summarize.py --results "$gdir" "${md[@]}" --crosscheck "$gdir/crosscheck.txt" \
    --commit "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" --seconds $seconds
}
# Rendered frames: godot3 (not the server) under Xvfb on Mesa's software GL, 20 s of the
# corridor and the pillars per camera, every 30th frame, then an MP4 and a strip each.
# godot3 and xvfb are installed here, for the evaluation only (the tests need neither).
godot_render() {
  local gdir=$1 project=$2 level camera dir
  if ! command -v godot3 >/dev/null 2>&1 || ! command -v xvfb-run >/dev/null 2>&1; then
    step "godot: installing godot3 and xvfb for the rendered frames"
    if [ "$(id -u)" = 0 ]; then apt-get install -y -q --no-install-recommends godot3 xvfb >/dev/null
    else sudo apt-get install -y -q --no-install-recommends godot3 xvfb >/dev/null; fi
  fi
  for level in corridor pillars; do
    for camera in cinetrack spring_arm clipped; do
      step "godot frames: $level, $camera"
      dir=$gdir/frames/$level/$camera
      mkdir -p "$dir/frames"
      CI=true CINETRACK_GODOT=godot3 CINETRACK_GODOT_ARGS="--resolution 640x360" \
        xvfb-run -a -s "-screen 0 1280x720x24" bash engines/godot/tests/run_godot.sh "$project" run.gd \
        --level $level --camera $camera --seconds 20 --csv "$dir/run.csv" --frames "$dir/frames" \
        --every 30 2>&1 | grep '^run.gd'
      "$python" "$plots/make_video.py" "$dir" --video "$gdir/video_godot_${level}_${camera}.mp4" \
        --strip "$gdir/strip_godot_${level}_${camera}.png" --strip-frames 6 --dpi 80 \
        --title "Godot: $level, $camera"
      [ $docs = 1 ] && mkdir -p docs/results && cp "$gdir/strip_godot_${level}_${camera}.png" docs/results/
    done
  done
}
if [ $godot_only = 1 ]; then
  godot_step
  exit 0
fi
# --- end Godot ---
cmake --build "$build" -j "$jobs" --target cinetrack_evaluate
evaluate=$build/samples/evaluation/cinetrack_evaluate

if [ $quick = 1 ]; then
  seeds=1
  duration=(--duration 15)
  sweep_seeds=1
  more_seeds=2
  track_draws=101
else
  seeds=1,2,3
  duration=()
  sweep_seeds=1,2,3
  more_seeds=4,5,6,7,8,9,10
  track_draws="101 102 103 104 105 106 107 108 109 110"
fi

# One --matrix call into $out/<name>, unless --resume finds it done.
matrix() {
  local name=$1; shift
  if [ $resume = 1 ] && [ -f "$out/$name/matrix.json" ]; then
    echo "($name: done before, kept)"
    return
  fi
  step "$name"
  rm -rf "${out:?}/$name"
  "$evaluate" --matrix --out "$out/$name" "${duration[@]}" "$@"
}
sweep() {
  local name=$1; shift
  matrix "sweeps/$name" --scenes toy_maze --systems cinetrack "$@"
}

# The hard scenes: where today's cameras fail (samples/scenes/hard/README.md). Their
# sections of docs/RESULTS.md are written by make_hard_results.py alone, so this step runs
# without the rest (--hard-only).
hard_static=hard/forest,hard/interiors,hard/chase,hard/vertical
if [ $quick = 1 ]; then hard_seeds=1; hard_crowd_seeds=1; hard_track_seeds=1; else
  hard_seeds=1; hard_crowd_seeds=1,2,3,4,5,6,7,8,9,10; hard_track_seeds=1,2,3
fi
hard_step() {
  local baselines=deoccluder,spring_arm,local_sampler,follow
  matrix hard/baselines/static --scenes "$hard_static" --systems "$baselines" --seeds "$hard_seeds"
  matrix hard/baselines/dynamic --scenes hard/crowd --systems "$baselines" \
    --seeds "$hard_crowd_seeds"
  if [ $hard_cinetrack = 1 ]; then
    matrix hard/cinetrack/static --scenes "$hard_static" --systems cinetrack \
      --seeds "$hard_track_seeds"
    matrix hard/cinetrack/dynamic --scenes hard/crowd --systems cinetrack \
      --seeds "$hard_crowd_seeds"
  fi
  local scene dir
  for scene in forest interiors crowd chase vertical; do
    dir=$out/hard/frames/$scene/spring_arm/seed1
    if [ $resume = 1 ] && [ -f "$dir/summary.json" ]; then continue; fi
    step "hard/frames: $scene, spring_arm"
    rm -rf "$dir"
    "$evaluate" --scene "hard/$scene" --system spring_arm --seed 1 --out "$out/hard/frames" \
      "${duration[@]}" --render-every 120 --render-size 480x270
  done
  rm -rf "$out/hard/plots"
  mkdir -p "$out/hard/plots"
  for dir in "$out"/hard/frames/*/spring_arm/seed1; do
    [ -d "$dir/frames" ] || continue
    scene=$(basename "$(dirname "$(dirname "$dir")")")
    "$python" "$plots/make_video.py" "$dir" --strip "$out/hard/plots/frames_hard_${scene}.png" \
      --strip-frames 6 --dpi 80 --title "$scene, spring_arm, seed 1" || true
  done
  if [ $docs = 1 ]; then
    step "docs/RESULTS.md: the hard scenes"
    mkdir -p docs/results
    "$python" "$plots/make_hard_results.py" "$out/hard" "$out/hard/plots" docs/RESULTS.md
    cp "$out"/hard/plots/*.png docs/results/
  else
    "$python" "$plots/make_hard_results.py" "$out/hard" "$out/hard/plots" "$out/hard/RESULTS.md"
  fi
}
if [ $hard_only = 1 ]; then
  hard_step
  printf '\nevaluate.sh: hard scenes done in %d min; results under %s/hard\n' \
    $((($(date +%s) - started) / 60)) "$out"
  exit 0
fi

# The real-time step: cinetrack as a game plays it. Its section of docs/RESULTS.md is
# written by make_realtime_results.py alone, so the step runs without the rest (--realtime).
realtime_step() {
  local rdir=$out/realtime
  if [ $resume = 1 ] && [ -f "$rdir/realtime/matrix.json" ]; then
    echo "(realtime: done before, kept)"
  else
    rm -rf "${rdir:?}"
    mkdir -p "$rdir"
    step "realtime/deterministic: cinetrack, 4 scenes, seed 1, simulated time"
    "$evaluate" --matrix --systems cinetrack --seeds 1 --out "$rdir/deterministic" "${duration[@]}"
    step "realtime/realtime: the same paced at the wall clock, async plans"
    echo "before: $(uptime)" >"$rdir/load.txt"
    "$evaluate" --matrix --realtime --systems cinetrack --seeds 1 --out "$rdir/realtime" \
      "${duration[@]}"
    echo "after: $(uptime)" >>"$rdir/load.txt"
  fi
  local md=$rdir/RESULTS.md
  [ $docs = 1 ] && md=docs/RESULTS.md
  "$python" "$plots/make_realtime_results.py" "$rdir" "$md" --command "scripts/evaluate.sh --realtime"
}
if [ $realtime_only = 1 ]; then
  realtime_step
  printf '\nevaluate.sh: real-time step done in %d min; results under %s/realtime\n' \
    $((($(date +%s) - started) / 60)) "$out"
  exit 0
fi

matrix matrix --seeds "$seeds"
sweep adaptive_off --seeds "$sweep_seeds" --set adaptive_scale.enabled=false
for tracks in 100 800 1600; do
  sweep "tracks$tracks" --seeds "$sweep_seeds" --set tracks.count=$tracks
done
sweep penalty --seeds "$sweep_seeds" --set evaluation.continuity=penalty
sweep c1 --seeds "$sweep_seeds" --set evaluation.continuity=c1
for blend in 0.25 0.6; do
  sweep "blend$blend" --seeds "$sweep_seeds" --set evaluation.continuity_blend_s=$blend
done
sweep paper_defaults --seeds "$sweep_seeds" --set evaluation.continuity=penalty --set costs.weights.occlusion=0.4 \
  --set costs.weights.collision=0.2 --set adaptive_scale.min=0.1
sweep occlusion0.4 --seeds "$sweep_seeds" --set costs.weights.occlusion=0.4
sweep collision0.2 --seeds "$sweep_seeds" --set costs.weights.collision=0.2
sweep scale_min0.1 --seeds "$sweep_seeds" --set adaptive_scale.min=0.1
# One seed each: the lambda moves distance and jerk far more than the seeds do, and the
# evaluation stays within about 30 minutes on 2 cores.
for lambda in 0.001 0.016; do
  sweep "lambda$lambda" --seeds 1 --set costs.distance_change_lambda_m2=$lambda
done
matrix sweeps/seeds --scenes toy_maze,columns_gate,spheres --systems cinetrack \
  --seeds "$more_seeds"
# What the defaults beyond the paper change: the pruned evaluation's histogram
# subsample (same choices, other scales), swept collision off, and the unscored switch
# smoothing that came before blend continuity.
sweep pruned --seeds "$sweep_seeds" --set evaluation.mode=pruned
sweep swept_off --seeds "$sweep_seeds" --set evaluation.swept_collision=false
sweep penalty_smoothing1.0 --seeds "$sweep_seeds" --set evaluation.continuity=penalty \
  --set playback.switch_smoothing_s=1.0
# The re-plan at the onset of an occlusion is for moving occluders: off, in the dynamic
# scene.
matrix sweeps/occlusion_trigger_off --scenes dynamic --systems cinetrack --seeds "$sweep_seeds" \
  --set schedule.occluded_rays=0
matrix more_seeds --scenes dynamic --seeds "$more_seeds"
# Moving instances traced where their velocities carry them: off, on all ten motions.
matrix sweeps/motion_prediction_off --scenes dynamic --systems cinetrack \
  --seeds "$sweep_seeds,$more_seeds" --set prediction.instance_motion=false
# The margin round them: none, on all ten motions.
matrix sweeps/moving_margin0 --scenes dynamic --systems cinetrack \
  --seeds "$sweep_seeds,$more_seeds" --set prediction.moving_margin_m=0
# The view guard: off, on all ten motions.
matrix sweeps/view_guard_off --scenes dynamic --systems cinetrack \
  --seeds "$sweep_seeds,$more_seeds" --set view_guard.release_s=0
# The matrix's dynamic runs with other draws of cinetrack's tracks: how much of its
# criteria is the one draw the settings were chosen on.
for draw in $track_draws; do
  matrix "track_draws/seed$draw" --scenes dynamic --systems cinetrack --seeds "$sweep_seeds" \
    --set tracks.seed="$draw"
done

# Rendered runs: the same runs as the matrix's seed 1 (deterministic), with frames.
render() {
  local scene=$1 system=$2
  local dir=$out/frames/$scene/$system/seed1
  if [ $resume = 1 ] && [ -f "$dir/summary.json" ]; then
    return
  fi
  step "frames: $scene, $system"
  rm -rf "$dir"
  "$evaluate" --scene "$scene" --system "$system" --seed 1 --out "$out/frames" "${duration[@]}" \
    --render-every 30 --render-size 640x360
}
render toy_maze cinetrack
render toy_maze deoccluder
render dynamic cinetrack

step "plots ($out/plots)"
rm -rf "$out/plots"
"$python" "$plots/make_plots.py" "$out" "$out/plots" --dpi 80
for dir in "$out"/frames/*/*/seed1; do
  [ -d "$dir/frames" ] || continue
  system=$(basename "$(dirname "$dir")")
  scene=$(basename "$(dirname "$(dirname "$dir")")")
  "$python" "$plots/make_video.py" "$dir" --video "$out/video_${scene}_${system}.mp4" \
    --strip "$out/plots/frames_${scene}_${system}.png" --strip-frames 6 --dpi 80 \
    --title "$scene, $system, seed 1" || true
done

if [ $docs = 1 ]; then
  step "docs/RESULTS.md and docs/results/"
  mkdir -p docs/results
  rm -f docs/results/*.png
  cp "$out"/plots/*.png docs/results/
  "$python" "$plots/make_results.py" "$out" docs/results docs/RESULTS.md
fi
hard_step
realtime_step

godot_step  # after make_results.py, which writes RESULTS.md anew

step "summary"
"$python" "$plots/print_table.py" "$out/matrix"
printf '\nevaluate.sh: done in %d min; results under %s%s\n' $((($(date +%s) - started) / 60)) "$out" \
  "$([ $docs = 1 ] && echo ', docs/RESULTS.md written')"
