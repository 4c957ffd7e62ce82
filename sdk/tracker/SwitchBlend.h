/* SPDX-License-Identifier: MIT */
#pragma once
// Smooths the switch from the track the camera plays to the next one. Each plan's track
// starts where the camera is (C0), but with its own velocity and acceleration: played
// as is, every re-plan is a kink that a 60 Hz camera shows as a burst of jerk. At the
// switch the camera instead plays the new track plus an offset that starts at the
// difference in position, velocity and acceleration between the curve played so far and
// the new track, and fades to zero over `duration` along a quintic (the offset and its
// first two derivatives are zero at the end). The played curve is then C2 across every
// switch, and after `duration` it is exactly the planned track again.

#include "sdk/math/QuinticFade.h"
#include "sdk/math/Types.h"

namespace cinetrack {

struct SwitchBlend {
  double start = 0;                  // seconds: where the new track took over
  double duration = 0;               // 0: no blend
  Vec3 position = Vec3::Zero();      // offset at start: played - new
  Vec3 velocity = Vec3::Zero();      // its rate, m/s
  Vec3 acceleration = Vec3::Zero();  // m/s^2

  // The offset and its time derivatives at time t; zero outside [start, start + duration).
  struct State {
    Vec3 position = Vec3::Zero();
    Vec3 velocity = Vec3::Zero();
    Vec3 acceleration = Vec3::Zero();
  };

  State at(double t) const {
    State out;
    if (duration <= 0 || t < start || t >= start + duration) return out;
    const double T = duration;
    const double s = (t - start) / T;
    const QuinticFade f = QuinticFade::at(s);
    // In s, the slope is T * velocity and the curvature T^2 * acceleration.
    const Vec3 p = position, v = T * velocity, a = T * T * acceleration;
    out.position = f.value[0] * p + f.value[1] * v + f.value[2] * a;
    out.velocity = (f.slope[0] * p + f.slope[1] * v + f.slope[2] * a) / T;
    out.acceleration = (f.curvature[0] * p + f.curvature[1] * v + f.curvature[2] * a) / (T * T);
    return out;
  }
};

}  // namespace cinetrack
