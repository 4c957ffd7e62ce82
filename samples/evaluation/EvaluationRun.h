/* SPDX-License-Identifier: MIT */
#pragma once
// One evaluation run: a scene played at a fixed 60 Hz step with one camera system, measured
// every frame, written as <out>/<scene>/<system>/seed<S>/timeseries.csv and summary.json
// (the format is in samples/evaluation/README.md). Frames follow one another at once
// (simulated time, deterministic), or in real time as a game plays them.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "samples/common/Result.h"

namespace ctsamples {

constexpr double kEvaluationFrameSeconds = 1.0 / 60.0;

struct RunRequest {
  std::string scenePath;  // a scene file
  std::string system = "cinetrack";
  uint64_t seed = 1;
  std::optional<double> durationS;  // else the scene's duration_s
  nlohmann::ordered_json parameters = nlohmann::ordered_json::object();  // the system's
  std::string outRoot;
  int renderEvery = 0;  // 0 = no frames
  int renderWidth = 640;
  int renderHeight = 360;
  // Draws the system's debug data (CameraSystem::plannerDebug) over the rendered frames.
  bool renderDebug = false;
  uint32_t workerThreads = 0;  // cinetrack's context budget; 0 = CT_DEFAULT_WORKER_THREADS
  // The target's body in the dynamic simulation (DynamicSimulation::AvatarBody); off
  // reproduces the runs from before it had one.
  bool targetBody = true;
  // As a game plays: frame f starts no earlier than f / 60 s of wall time after the first
  // (the same fixed step and target motion, a late frame followed by the next at once),
  // and cinetrack plans on its plan thread (async) unless the parameters set it. Off,
  // cinetrack plans inside its update and the run is deterministic.
  bool realtime = false;
};

// A scene argument: a file path as it is, or the stem of a shipped scene.
std::string resolveScenePath(const std::string& sceneArgument);
// The scene's name in the output: its file's stem.
std::string sceneNameOf(const std::string& scenePath);
// The frames a run of this scene will play (for progress totals).
Result<int> plannedFrames(const std::string& scenePath, std::optional<double> durationS);
// Whether this build can write rendered frames.
bool renderingAvailable();

// Called after each frame with the frames done and the total.
using FrameProgress = std::function<void(int done, int total)>;

// Runs it, writes the files, and returns the summary (what summary.json holds).
Result<nlohmann::ordered_json> runEvaluation(const RunRequest& request,
                                             const FrameProgress& progress = {});

}  // namespace ctsamples
