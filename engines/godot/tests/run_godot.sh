#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Runs a script of the staged Godot project in the headless engine, for the engine tests
# and the evaluation. The engine steps at a fixed 60 frames per second of simulated time,
# as fast as it can, with its own HOME and a locale it knows (Godot 3.2 takes the language
# from LANG and calls "C" invalid, whatever the encoding).
#
#   run_godot.sh PROJECT SCRIPT [ARGS...]    SCRIPT relative to PROJECT/tests
#
# $CINETRACK_GODOT names another engine binary (godot3 for rendered frames, under a
# display), $CINETRACK_GODOT_ARGS adds options (--resolution 640x360).
# Without godot3-server (or $CINETRACK_GODOT) it exits 77, which the engine tests report
# as skipped; with CI=true a missing engine is a failure (exit 1) instead.
set -euo pipefail
project=${1:?project folder}
script=${2:?script}
shift 2
godot=${CINETRACK_GODOT:-godot3-server}
if ! command -v "$godot" >/dev/null 2>&1; then
  if [ "${CI:-}" = true ]; then
    echo "run_godot: $godot is not installed and CI=true: failing (scripts/setup-deps.sh installs it)" >&2
    exit 1
  fi
  echo "run_godot: $godot is not installed (scripts/setup-deps.sh installs it); skipping" >&2
  exit 77
fi
home=$(mktemp -d)
trap 'rm -rf "$home"' EXIT
# shellcheck disable=SC2086 # the extra options are words
HOME=$home LANG=en_US.UTF-8 "$godot" --fixed-fps 60 ${CINETRACK_GODOT_ARGS:-} --path "$project" -s "res://tests/$script" -- "$@"
