/* SPDX-License-Identifier: MIT */
#pragma once
// Whole tracker runs for the tests: a scene of boxes on Embree, a scripted target, and
// an independent visibility probe (64 fixed rays to the target sphere through the ray
// backend, never the planner's own numbers).

#include <functional>
#include <memory>
#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracker/Tracker.h"

namespace cinetrack::test {

// A scene on the Embree backend (or the given one) holding one shared unit box mesh.
class BoxWorld {
 public:
  BoxWorld();
  explicit BoxWorld(std::unique_ptr<RayBackend> backend);
  // An axis-aligned box from min to max, static unless dynamic.
  InstanceId addBox(const Vec3& min, const Vec3& max, bool dynamic = false);
  void commit();
  Scene& scene() { return *scene_; }
  // The shared unit box mesh (half extents 0.5 about the origin) the boxes instance.
  MeshId boxMesh() const { return box_; }

 private:
  std::unique_ptr<Scene> scene_;
  MeshId box_ = kInvalidId;
};

// The fraction of 64 rays from the camera that reach the target sphere; 0 when the
// camera is closer than radius + 0.3 m to its centre (a collapsed arm sees nothing).
double probeVisibility(const RaySnapshot& rays, const Vec3& camera, const Vec3& sphereCentre,
                       double radius);

// A target walking a polyline of waypoints at a constant speed, as a player would:
// desired velocity towards the next waypoint.
class ScriptedTarget {
 public:
  ScriptedTarget(std::vector<Vec3> waypoints, double speed);
  TargetState stateAt(double t) const;
  double duration() const { return duration_; }

 private:
  std::vector<Vec3> waypoints_;
  std::vector<double> arrival_;  // time at each waypoint
  double speed_;
  double duration_ = 0;
};

struct FrameRecord {
  double time = 0;
  CameraPose pose;
  TargetState target;
  double visibility = 0;                   // by the probe
  std::shared_ptr<const PlanResult> plan;  // played at this frame
  TrackerStats stats;
};

// Runs a tracker (async per config) over the target's script at a fixed step, from
// reset to the end, and records every frame. onFrame, when set, runs before each update
// (e.g. to move scene instances).
std::vector<FrameRecord> runTracker(BoxWorld& world, const PlannerConfig& config,
                                    const ScriptedTarget& target, double frameDt = 1.0 / 60.0,
                                    bool realTime = false);
// The same over any committed scene, with the tracker's evaluator injected (null: a
// CpuTrackEvaluator), e.g. a RecordingTrackEvaluator.
std::vector<FrameRecord> runTracker(const Scene& scene, const PlannerConfig& config,
                                    const ScriptedTarget& target, double frameDt, bool realTime,
                                    std::shared_ptr<TrackEvaluator> evaluator);

// Defaults scaled down so whole runs stay quick in sanitizer builds.
PlannerConfig fastTestConfig();

// fastTestConfig with tracks x steps tracks, 8 target samples and the exhaustive
// evaluation: the recorded runs the replay tests compare evaluators on.
PlannerConfig exhaustiveReplayConfig(int tracks, int steps);

}  // namespace cinetrack::test
