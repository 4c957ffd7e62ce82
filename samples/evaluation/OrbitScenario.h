/* SPDX-License-Identifier: MIT */
#pragma once
// The orbit scenario (cinetrack_evaluate --orbit): scripted stick and mouse input through
// ct_tracker_set_look_input, in the open and between two walls, each run against the same run
// without input. It measures how the shown camera answers the player (the first frame's
// share of the requested yaw rate, the error after a 90-degree request), and what the
// input costs the view (the probe's visibility, frames inside geometry or closer than the
// camera radius to it). Writes DIR/orbit/results.md (a table), DIR/orbit/summary.json and
// DIR/orbit/yaw.csv (requested and shown yaw over time, for plots/plot_orbit.py).

#include <string>

namespace ctsamples {

// Returns the process exit code: 0 when every run completed, 1 on an error (printed).
int runOrbitScenario(const std::string& outDir);

}  // namespace ctsamples
