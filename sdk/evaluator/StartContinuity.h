/* SPDX-License-Identifier: MIT */
#pragma once
// How a candidate's world curve continues the curve the camera plays (config
// `evaluation.continuity`), in one place for WorldTrack, the CPU evaluator and the Vulkan shaders.
//
// Every rule adds to the sampled curve M(p(u)) a correction that depends on the track
// only through two vectors and on the time only through two weights:
//
//   q(u) = M(p(u)) + w_v(u) * c_v + w_a(u) * c_a,
//   c_v = h * v_played - T,   c_a = h^2 * a_played - A,
//
// with T = dM(p)/du and A = d^2 M(p)/du^2 at u = 0 (the track as sampled) and h the
// horizon. Each weight w is zero at u = 0; w_v has slope 1 and curvature 0 there, w_a
// slope 0 and curvature 1, so q starts at q_start with exactly the played velocity
// (and, where w_a is used, acceleration).
//
// - penalty (the paper): both weights 0; the transition cost scores the kink instead.
// - c1: w_v = h10(u), w_a = 0. Hermite curves are linear in their tangents, so this is
//   the same track with its start tangent swapped for the played velocity, over the
//   whole horizon.
// - blend (T_b = evaluation.continuity_blend_s): over T_b the velocity difference fades out along
//   1 - smootherstep (so the position offset it built up, T_b / 2 per m/s, stays), and
//   that held offset returns to 0 along a smootherstep over the whole horizon; the
//   acceleration difference fades out within T_b along the quintic fade of
//   QuinticFade.h. The candidate thus starts with the played position, velocity and
//   acceleration and ends at the goal with its own end tangent; in between it runs
//   parallel to its sampled course. The curve the camera plays is C2 across re-plans,
//   and the fade is part of the candidate, so it is what the rays score.
//   Why not return the position within T_b too (the quintic for w_v): such a fade must
//   overshoot by 44 % of the velocity difference (the quintic slope function's minimum,
//   -0.4375), re-plans every 0.25 s inherit the overshoot, and at speed the loop swings
//   the camera out of range (it failed TrackerTeleport.FastContinuousTargetNeverCuts);
//   its jerk is also 36 / T_b^2 per m/s against 5.8 / T_b^2 here.

#include "sdk/config/PlannerConfig.h"
#include "sdk/math/QuinticFade.h"
#include "sdk/math/Types.h"
#include "sdk/tracks/AnimationTransform.h"
#include "sdk/tracks/TrackSet.h"

namespace cinetrack {

struct StartContinuityWeights {
  double velocity = 0, acceleration = 0;                    // w_v(u), w_a(u)
  double velocityRate = 0, accelerationRate = 0;            // their derivatives d/du
  double velocityCurvature = 0, accelerationCurvature = 0;  // d^2/du^2
};

struct StartContinuity {
  Continuity rule = Continuity::Penalty;
  double horizon = 5.0;                      // h, seconds
  double blendS = kDefaultContinuityBlendS;  // T_b, seconds (blend only)

  // Whether candidates carry a correction at all (not on a first plan: nothing played).
  bool corrects() const { return rule != Continuity::Penalty; }
  // Whether the acceleration is matched too (c_a is used).
  bool matchesAcceleration() const { return rule == Continuity::Blend; }

  StartContinuityWeights weights(double u) const {
    StartContinuityWeights w;
    if (rule == Continuity::C1) {
      const HermiteBasis b = HermiteBasis::at(u);
      w.velocity = b.h10;
      w.velocityRate = b.d10;
      w.velocityCurvature = 6 * u - 4;
    } else if (rule == Continuity::Blend) {
      // In seconds, t = u h: the velocity offset fades along 1 - smootherstep(t / T_b),
      // which leaves the position offset at T_b / 2 (per m/s); that offset returns to 0
      // along a smootherstep over the whole horizon, slowly enough that the velocity
      // hardly overshoots. (A fade that also returns the position within T_b must
      // overshoot by 44 % of the velocity difference, and re-plans every 0.25 s feed
      // that back: at 30 m/s the camera swung out of range.) The acceleration offset
      // fades, position and velocity with it, along the quintic within T_b.
      const double t = u * horizon, s = t / blendS;
      const double x = u;  // t / h
      const double ramp = x * x * x * (10 - 15 * x + 6 * x * x);
      const double rampRate = 30 * x * x * (1 - x) * (1 - x);
      const double rampCurvature = 60 * x * (1 - x) * (1 - 2 * x);
      const double held = 0.5 * blendS;  // integral of 1 - smootherstep over [0, T_b]
      double fadeValue = held, fadeRate = 0, fadeCurvature = 0;  // in t, per m/s
      if (s < 1.0) {
        const double s2 = s * s, s3 = s2 * s;
        fadeValue = blendS * (s - s3 * s * (2.5 - 3 * s + s2));
        fadeRate = 1 - s3 * (10 - 15 * s + 6 * s2);
        fadeCurvature = -30 * s2 * (1 - s) * (1 - s) / blendS;
        const QuinticFade f = QuinticFade::at(s);
        const double ratio = horizon / blendS;  // ds/du
        w.acceleration = f.value[2] / (ratio * ratio);
        w.accelerationRate = f.slope[2] / ratio;
        w.accelerationCurvature = f.curvature[2];
      }
      // c_v is h times the velocity difference, so w_v carries 1 / h, its rate (d/du)
      // none and its curvature a factor h.
      w.velocity = (fadeValue - held * ramp) / horizon;
      w.velocityRate = fadeRate - held * rampRate / horizon;
      w.velocityCurvature = horizon * fadeCurvature - held * rampCurvature / horizon;
    }
    return w;
  }

  // c_v and c_a of one track under M, for a camera playing velocity v (m/s) and
  // acceleration a (m/s^2) at the start.
  struct Corrections {
    Vec3 velocity = Vec3::Zero();
    Vec3 acceleration = Vec3::Zero();
  };
  // The candidate's point from the sampled one: the one expression WorldTrack and every
  // evaluator use, so their camera points agree bit for bit.
  static Vec3 corrected(const Vec3& sampled, const StartContinuityWeights& w,
                        const Corrections& c) {
    return sampled + w.velocity * c.velocity + w.acceleration * c.acceleration;
  }

  Corrections corrections(const CanonicalTrack& track, const AnimationTransform& transform,
                          const Vec3& playedVelocity, const Vec3& playedAcceleration) const {
    Corrections c;
    if (!corrects()) return c;
    c.velocity =
        horizon * playedVelocity - transform.tangentToWorld(Vec3::Zero(), track.startTangent);
    if (matchesAcceleration())
      c.acceleration =
          horizon * horizon * playedAcceleration -
          transform.curvatureToWorld(Vec3::Zero(), track.startTangent, track.curvature(0.0));
    return c;
  }
};

}  // namespace cinetrack
