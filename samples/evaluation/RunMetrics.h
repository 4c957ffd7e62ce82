/* SPDX-License-Identifier: MIT */
#pragma once
// The per-frame record of a run and the per-run metrics of docs/DESIGN.md#evaluation, computed from
// what the runner measured itself: the visibility probe, the point-in-mesh test, the
// camera's positions (finite differences at the fixed frame step) and wall times.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "samples/common/Result.h"
#include "samples/evaluation/CameraSystem.h"

namespace ctsamples {

struct FrameRecord {
  double time = 0;
  Eigen::Vector3d targetCentre = Eigen::Vector3d::Zero();
  Eigen::Vector3d camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d lookAt = Eigen::Vector3d::Zero();
  double visibility = 0;
  // The probe's 20-point measure (VisibilityProbe::measureAtPlannerSamples), and whether
  // the camera was too close to see the target (both measures then read 0).
  double visibilityAtPlannerSamples = 0;
  bool tooClose = false;
  bool insideGeometry = false;  // any instance
  bool insideStatic = false;    // a static instance
  int targetPointsInside = 0;   // probe points on the target sphere inside geometry
  double distance = 0;
  bool inRange = false;
  double updateUs = 0;
  double wallMs = 0;  // wall time from the first frame's update call to this frame's
  double lateMs = 0;  // real-time runs: how long after its due time the frame started
  std::optional<PlannerStats> planner;
};

class RunMetrics {
 public:
  // realtime: the frames were paced at the wall clock (their lateness is measured).
  explicit RunMetrics(double frameSeconds, bool realtime = false)
      : dt_(frameSeconds), realtime_(realtime) {}

  void add(const FrameRecord& record);
  size_t frames() const { return records_.size(); }
  const std::vector<FrameRecord>& records() const { return records_; }

  // Backward finite differences of the camera position; NaN where the history is too short
  // (speed from frame 1, acceleration from 2, jerk from 3).
  double speed(size_t frame) const { return speed_[frame]; }
  double accel(size_t frame) const { return accel_[frame]; }
  double jerk(size_t frame) const { return jerk_[frame]; }

  // The "metrics" object of summary.json.
  nlohmann::ordered_json summary() const;
  // timeseries.csv, columns as samples/evaluation/README.md lists them.
  Status writeCsv(const std::string& path) const;

  static const char* csvHeader();

 private:
  // view_guard_moves, view_guard_jumps, view_guard_active_share (frames with the camera
  // held off the track) and jerk_p95_guard_share (of the frames above the p95 jerk, those
  // the guard shared in); null for a baseline.
  void addViewGuardMetrics(nlohmann::ordered_json& m) const;

  double dt_;
  bool realtime_;
  std::vector<FrameRecord> records_;
  std::vector<Eigen::Vector3d> velocity_, acceleration_, jerkVector_;
  std::vector<double> speed_, accel_, jerk_;
};

// Wall time from each async plan's launch to its adoption, ms: from the update after which
// the tracker reported a plan in flight to the update that counted it played, to the
// frame (a plan dropped or failed is not counted).
std::vector<double> asyncPlanLatenciesMs(const std::vector<FrameRecord>& records);

// The p-quantile (p in [0, 1]) of values, interpolating linearly between order statistics
// (numpy's default); 0 for no values.
double quantile(std::vector<double> values, double p);

}  // namespace ctsamples
