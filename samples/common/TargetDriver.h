/* SPDX-License-Identifier: MIT */
#pragma once
// Replays a scene's recorded target path as a player would drive it, one fixed step per
// frame, and gives the ct_target_state the tracker is fed.
//
// The path is a polyline of waypoints whose corners are rounded, in the horizontal plane,
// by arcs of the path's turn radius (clamped where segments are short): a walking
// character turns, it does not pivot on the spot. The player is a perfect one who steers
// along it at the path's speeds, so each frame:
//   desired_velocity  the walking speed along the path's direction there (towards the next
//                     waypoint on straight stretches), 0 while standing;
//   yaw_rate          the heading's rate of change: speed / radius through a rounded corner
//                     (positive = left), 0 on straight stretches;
//   velocity          equal to desired_velocity: the player walks where it steers;
//   position          the path evaluated at time n * step, so there is no error to
//                     accumulate: the same at 30 and 60 Hz at shared times (to rounding),
//                     identical from run to run, and independent of the camera system.
//   behavior          kBehaviorWalking while moving, kBehaviorStanding while it waits at a
//                     waypoint or after the end (a change makes the tracker re-plan).
// Vertical motion (ramps) follows the waypoints' heights linearly along each stretch.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/Result.h"
#include "samples/common/SceneDescription.h"

namespace ctsamples {

struct TargetSample {
  Vec3 position = Vec3::Zero();  // the feet
  Vec3 velocity = Vec3::Zero();
  double yawRate = 0;  // rad/s about +Y
  bool moving = false;
};

// The path as a function of time.
class TargetPathTimeline {
 public:
  // The path must have been validated by the loader (>= 2 waypoints, speeds > 0, every
  // segment moving horizontally); anything else is a failure.
  static Result<TargetPathTimeline> build(const TargetPath& path);

  // At or before 0: the start, already walking; at or after duration(): the last waypoint,
  // standing.
  TargetSample sample(double t) const;
  double duration() const { return duration_; }  // arrival at the last waypoint, s
  double length() const { return length_; }      // m, along the rounded path

 private:
  enum class PieceKind { Line, Arc, Wait };
  struct Piece {
    PieceKind kind = PieceKind::Line;
    double startTime = 0;
    double duration = 0;
    Vec3 from = Vec3::Zero();  // Line, Arc: start and end; Wait: where it stands
    Vec3 to = Vec3::Zero();
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // Arc: centre in (x, z)
    double sweep = 0;  // Arc: signed turn, rad, positive = left (counter-clockwise from above)
    Eigen::Vector2d entryDirection = Eigen::Vector2d::Zero();  // Arc: horizontal (x, z), unit
    double length = 0;
  };

  std::vector<Piece> pieces_;
  Vec3 end_ = Vec3::Zero();
  double duration_ = 0;
  double length_ = 0;
};

class TargetDriver {
 public:
  static constexpr int32_t kBehaviorWalking = 0;
  static constexpr int32_t kBehaviorStanding = 1;

  // stepSeconds > 0: the frame step (1/60 s for the evaluation runs).
  static Result<TargetDriver> create(const TargetPath& path, double stepSeconds);

  const ct_target_state& state() const { return state_; }  // at time()
  const ct_target_state& step();  // advances one step and returns the new state
  double time() const { return static_cast<double>(frame_) * stepSeconds_; }
  uint64_t frame() const { return frame_; }
  double stepSeconds() const { return stepSeconds_; }
  bool arrived() const { return time() >= timeline_.duration(); }
  const TargetPathTimeline& timeline() const { return timeline_; }

  static ct_target_state toTargetState(const TargetSample& sample);

 private:
  TargetDriver(TargetPathTimeline timeline, double stepSeconds);

  TargetPathTimeline timeline_;
  double stepSeconds_;
  uint64_t frame_ = 0;
  ct_target_state state_;
};

}  // namespace ctsamples
