#!/usr/bin/env bash
# The main job: installs what is missing, builds the release configuration and runs the
# demo, which classifies rays in a small scene through the C ABI and prints what it found.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
jobs=$(nproc 2>/dev/null || echo 2)
bash scripts/setup-deps.sh
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/release -j "$jobs" --target cinetrack_ray_demo
./build/release/samples/cinetrack_ray_demo "$@"
