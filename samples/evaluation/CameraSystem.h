/* SPDX-License-Identifier: MIT */
#pragma once
// The one interface every compared camera system implements: the runner hands it the
// target of the new frame, it answers with where the camera is and what it looks at.
// cinetrack and the baselines sit behind it alike, so the runner measures them all the
// same way and none of them sees the runner's probes.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/Result.h"
#include "samples/evaluation/Framing.h"

namespace ctsamples {

struct FrameInput {
  double time = 0;  // seconds since the start of the run, after this frame's step
  double dt = 0;    // this frame's step
  ct_target_state target{};
  Eigen::Vector3d targetCentre = Eigen::Vector3d::Zero();  // the target sphere's centre
  // Horizontal unit heading: the target's velocity, else its desired velocity, else the
  // last heading (a standing target keeps facing where it went).
  Eigen::Vector3d heading = Eigen::Vector3d(0, 0, -1);
};

struct CameraPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  // The point the system aims at (the CSV's look_* columns).
  Eigen::Vector3d lookAt = Eigen::Vector3d::Zero();
  // The unit direction the camera faces, where it may differ from the way to lookAt: a
  // framing shows the aimed point off the screen's centre (cinetrack's orientation,
  // docs/CONFIG.md "Framing"). Empty: the camera faces lookAt.
  std::optional<Eigen::Vector3d> viewDirection;

  // A point straight ahead of the camera, for a renderer that looks from position at it.
  Eigen::Vector3d facedPoint() const {
    return viewDirection ? Eigen::Vector3d(position + *viewDirection) : lookAt;
  }
};

// What a planner reports about itself each frame (cinetrack's ct_tracker_stats); the
// baselines have none.
struct PlannerStats {
  uint64_t plans = 0;
  double scales[4] = {0, 0, 0, 0};     // +x, -x, +y, -y
  double failRatio[4] = {0, 0, 0, 0};  // same order
  double bestCost = 0;
  double meanCostOfFiveBest = 0;
  double lastPlanMs = 0;
  uint64_t droppedPlans = 0;
  uint64_t failedPlans = 0;
  uint64_t asyncWaits = 0;
  uint64_t editorCuts = 0;    // cuts to a view of the target lost from sight (cuts.*)
  bool planInFlight = false;  // an async plan was running after the update
  double expectedLatencyMs = 0;
  uint32_t viewGuardState = 0;  // ct_tracker_stats.view_guard_state after the update
  uint64_t viewGuardMoves = 0;
  uint64_t viewGuardJumps = 0;
};

// What a planner keeps for debug drawing (cinetrack's ct_tracker_get_debug), world
// coordinates; the baselines have none.
struct PlannerDebug {
  struct SightRay {
    Eigen::Vector3d from = Eigen::Vector3d::Zero();
    Eigen::Vector3d to = Eigen::Vector3d::Zero();
    int rayClass = CT_RAY_VISIBLE;  // a ct_ray_class
  };
  std::vector<Eigen::Vector3d> viewpoints;           // the last plan's candidates
  int goalViewpoint = -1;                            // among them; -1 without a plan
  std::vector<std::vector<Eigen::Vector3d>> tracks;  // the cheapest first
  Eigen::Vector3d targetCentre = Eigen::Vector3d::Zero();
  double targetRadius = 0;
  double distanceMin = 0, distanceMax = 0;
  std::vector<SightRay> sightRays;
  Eigen::Vector3d viewGuardOffset = Eigen::Vector3d::Zero();
  bool viewGuardActive = false;
};

class CameraSystem {
 public:
  virtual ~CameraSystem() = default;

  // The system's name in the output ("cinetrack", "deoccluder", ...).
  virtual std::string name() const = 0;
  // Every parameter the system runs with, for summary.json.
  virtual nlohmann::ordered_json config() const = 0;
  // Places the camera for the run's first frame: at cameraStart when the scene gives
  // one, else wherever the system itself would start.
  virtual Status reset(const FrameInput& start,
                       const std::optional<Eigen::Vector3d>& cameraStart) = 0;
  virtual Result<CameraPose> update(const FrameInput& frame) = 0;
  virtual std::optional<PlannerStats> plannerStats() const { return std::nullopt; }
  // Read only for the frames drawn with --render-debug.
  virtual std::optional<PlannerDebug> plannerDebug() const { return std::nullopt; }
};

// The systems the matrix runs by default, in its order: the paper's comparison.
const char* const kCameraSystemNames[] = {"cinetrack", "deoccluder", "spring_arm", "local_sampler"};
// Every system the runner knows: the paper's comparison and the geometry-blind follow
// camera, the floor of the hard scenes (named with --systems).
const char* const kAllCameraSystemNames[] = {"cinetrack", "deoccluder", "spring_arm",
                                             "local_sampler", "follow"};

// The cinetrack config keys the runner sets itself (docs/CONFIG.md), as JSON pointers into
// the config object. The runner and its tests name cinetrack's keys through these alone.
extern const char* const kCinetrackAsyncKey;  // plans on the plan thread (true) or inline
extern const char* const kCinetrackSeedKey;   // the track-sampling seed

// How the runner plays cinetrack unless the parameters say otherwise.
struct CinetrackRunSettings {
  uint64_t seed = 1;        // the track seed
  bool asyncPlans = false;  // false: plans inside the update call, deterministic
};

// Makes a system on ctScene. parameters: cinetrack's config overrides (docs/CONFIG.md),
// or a baseline's own parameters (unknown keys are errors); cinetrack takes the seed and
// async setting of `cinetrack` for the keys the parameters do not set.
Result<std::unique_ptr<CameraSystem>> makeCameraSystem(const std::string& name,
                                                       const nlohmann::ordered_json& parameters,
                                                       ct_scene ctScene, const Framing& framing,
                                                       const CinetrackRunSettings& cinetrack);

}  // namespace ctsamples
