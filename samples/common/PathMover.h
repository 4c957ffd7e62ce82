// SPDX-License-Identifier: MIT
#pragma once
// Where an object with a "path" motion (samples/scenes/README.md) is at a time: its route
// unrolled into a cycle of straight legs and waits, evaluated as a pure function of time.
// No state is carried from frame to frame, so the motion does not depend on the frame
// rate and two runs agree exactly; the loader places a mover at its start with it and
// DynamicSimulation moves it with it.

#include <cstdint>
#include <vector>

#include "samples/common/Result.h"
#include "samples/common/SceneDescription.h"

namespace ctsamples {

class PathRoute {
 public:
  // The motion must be valid as the loader reads it (>= 2 waypoints, legs >= 1 mm).
  static Result<PathRoute> build(const PathMotion& motion);

  // The offset from the object's position at route time t (seconds of its own motion,
  // the start included), and its velocity there (zero while it waits or has stopped).
  Vec3 offsetAt(double t) const;
  Vec3 velocityAt(double t) const;
  // Seconds of one cycle (Loop, PingPong) or of the whole route (Once).
  double cycleSeconds() const { return cycleS_; }

 private:
  struct Phase {
    Vec3 from;
    Vec3 to;       // equals from for a wait
    double begin;  // route time at which the phase starts, s
    double seconds;
  };
  // The phase at route time t, and t within it.
  const Phase& phaseAt(double t, double& within) const;

  std::vector<Phase> phases_;
  double cycleS_ = 0;
  bool repeats_ = true;
};

// Route time at time 0 of object objectIndex: the motion's start, or a draw in its start
// interval from the scene's seed (a stream of its own per object).
double pathStartSeconds(const PathMotion& motion, uint64_t seed, size_t objectIndex);

}  // namespace ctsamples
