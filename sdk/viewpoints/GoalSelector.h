/* SPDX-License-Identifier: MIT */
#pragma once
// Picks the goal viewpoint q_goal of a plan (paper section 4.2, docs/DESIGN.md#goal-viewpoints). Each
// viewpoint, in priority order, is placed in the target frame at the end of the
// horizon and tested with N rays from that camera position to the fixed samples on the
// target sphere, and with the inside probe (sdk/ray/InsideProbe.h), which tells a camera
// position inside a closed mesh even where the target stands inside it too. The first
// that is not inside, has no collided ray and an occluded fraction of at most
// maxOccludedFraction wins; when none qualifies, the one with the lowest
// (occluded + collided) fraction does, ties going to the earlier viewpoint, and an inside
// one only where every viewpoint is inside.
//
// All viewpoints are classified in one batch call (viewpoints x (N + 1) rays, 168 with
// the defaults): one round trip to the backend matters more on a GPU than the few rays a
// stop-at-the-first-clear loop would save, and every viewpoint's fractions are then
// available for debug drawing and stats. The result depends only on the inputs.

#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/core/Status.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {

struct ViewpointVisibility {
  Vec3 position = Vec3::Zero();   // the camera position tested, world
  double occludedFraction = 0.0;  // of the N rays from this viewpoint's camera position
  double collidedFraction = 0.0;
  bool inside = false;     // the inside probe read Collided: inside a closed mesh
  bool qualifies = false;  // not inside, no collided ray, occluded fraction within the limit
};

struct GoalSelection {
  int index = -1;                // into the viewpoints passed to select()
  Vec3 position = Vec3::Zero();  // q_goal, world
  bool qualified = false;        // false: no viewpoint qualified, index is the least blocked
  std::vector<ViewpointVisibility> viewpoints;  // one per viewpoint, in priority order
};

class GoalSelector {
 public:
  // sampleOffsets: the N points on the target sphere relative to its centre
  // (fibonacciSphere(N) * target.radius_m). rayEpsilon: as in RaySnapshot::classify.
  // Refuses (InvalidArgument) no samples, non-finite offsets, a negative or non-finite
  // epsilon and a fraction outside [0, 1].
  static Result<GoalSelector> create(std::vector<Vec3> sampleOffsets, float rayEpsilon,
                                     double maxOccludedFraction);
  // From target.samples, target.radius_m, evaluation.ray_epsilon_m and goal.max_occluded.
  static Result<GoalSelector> fromConfig(const PlannerConfig& config);

  // Fills out (its buffer reused). viewpoints must not be empty. Scratch buffers are
  // kept between calls, so one selector is used by one thread at a time.
  Status select(const std::vector<Viewpoint>& viewpoints, const RaySnapshot& rays,
                const TargetFrame& frame, GoalSelection& out);

  // Whether select() traces on the calling thread alone (RaySnapshot::
  // classifyOnCallingThread) rather than letting the backend share a large batch over its
  // pool. A selector on the host's thread (the tracker's resets and cuts) traces there: the
  // pool's threads may be busy with plans for tens of milliseconds.
  void setTraceOnCallingThread(bool onCallingThread) { onCallingThread_ = onCallingThread; }

  const std::vector<Vec3>& sampleOffsets() const { return sampleOffsets_; }
  float rayEpsilon() const { return rayEpsilon_; }
  double maxOccludedFraction() const { return maxOccludedFraction_; }

 private:
  GoalSelector(std::vector<Vec3> sampleOffsets, float rayEpsilon, double maxOccludedFraction);

  std::vector<Vec3> sampleOffsets_;
  float rayEpsilon_ = 1e-4f;
  double maxOccludedFraction_ = 0.1;
  bool onCallingThread_ = false;
  std::vector<RayQuery> rayScratch_;
  std::vector<RayClass> classScratch_;
};

}  // namespace cinetrack
