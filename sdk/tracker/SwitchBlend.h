#pragma once
// Smooths the switch from the track the camera plays to the next one. Each plan's track
// starts where the camera is (C0), but with its own velocity and acceleration: played
// as is, every re-plan is a kink that a 60 Hz camera shows as a burst of jerk. At the
// switch the camera instead plays the new track plus an offset that starts at the
// difference in position, velocity and acceleration between the curve played so far and
// the new track, and fades to zero over `duration` along a quintic (the offset and its
// first two derivatives are zero at the end). The played curve is then C2 across every
// switch, and after `duration` it is exactly the planned track again.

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
    const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
    // Quintic Hermite basis with value, slope and curvature given at s = 0 and all three
    // zero at s = 1.
    const double h0 = 1 - 10 * s3 + 15 * s4 - 6 * s5;
    const double h1 = s - 6 * s3 + 8 * s4 - 3 * s5;
    const double h2 = 0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5;
    const double d0 = -30 * s2 + 60 * s3 - 30 * s4;
    const double d1 = 1 - 18 * s2 + 32 * s3 - 15 * s4;
    const double d2 = s - 4.5 * s2 + 6 * s3 - 2.5 * s4;
    const double a0 = -60 * s + 180 * s2 - 120 * s3;
    const double a1 = -36 * s + 96 * s2 - 60 * s3;
    const double a2 = 1 - 9 * s + 18 * s2 - 10 * s3;
    // In s, the slope is T * velocity and the curvature T^2 * acceleration.
    const Vec3 p = position, v = T * velocity, a = T * T * acceleration;
    out.position = h0 * p + h1 * v + h2 * a;
    out.velocity = (d0 * p + d1 * v + d2 * a) / T;
    out.acceleration = (a0 * p + a1 * v + a2 * a) / (T * T);
    return out;
  }
};

}  // namespace cinetrack
