/* SPDX-License-Identifier: MIT */
#pragma once
// The player's orbit input (docs/DESIGN.md#orbit-input): a stick or a mouse turning the
// camera about the target sphere's centre. A plan takes 0.1 to 0.4 s to arrive, far too
// slow for a stick, so the shown camera answers in the same frame: the stage keeps the
// shown camera's direction and distance about the centre (an orbit) apart from the played
// track's, applies the player's turn to it at once, and hands the plans the shown orbit
// as their top-priority goal viewpoint. As plans bring the track round, the offset between
// the two shrinks by itself. After orbit.recenter_idle_s without input, the offset fades
// out over orbit.recenter_time_s and the plans' goals return to the configured viewpoints.
//
// The shown camera never enters geometry for the player: each frame the orbit wanted is
// checked with rays (not inside a closed mesh, sdk/ray/InsideProbe.h; the camera's radius
// clear of every surface, sdk/ray/CameraClearance.h; a clear arm from the centre; a clear
// path from where it was shown last). When it is blocked, the camera takes what it can of
// this frame's step, else holds where it was shown, else stops at the nearest clear orbit
// on the arc from the track's orbit to the one wanted, else shows the track itself.
//
// Angles: azimuth about world +Y, 0 with the camera on the centre's +Z side and growing
// towards +X; elevation above the centre's horizontal plane. A positive yaw input turns
// the view right (the camera moves to its own left round the target), a positive pitch
// input raises the camera (the view looks further down), a positive zoom moves it out.

#include <cstdint>
#include <optional>
#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

enum class LookMode {
  Rate,   // a stick: yaw and pitch in rad/s, zoom in 1/s, held until the next input
  Delta,  // a mouse: yaw and pitch in rad, zoom as a natural log, spent by the next update
};

struct LookInput {
  LookMode mode = LookMode::Rate;
  double yaw = 0;    // positive turns the view right
  double pitch = 0;  // positive raises the camera
  // The natural log of the factor on the camera's distance (per second for a rate):
  // positive moves out. The distance stays within costs.distance_range_m.
  double zoom = 0;
};

// The largest |yaw|, |pitch| and |zoom| a look input takes (rad/s, rad, or their log).
constexpr double kMaxLookInput = 100.0;

struct OrbitSettings {
  double pitchMinRad = -0.35;  // elevation limits of the player's request
  double pitchMaxRad = 1.2;
  double recenterIdleS = 2.0;  // seconds without input before the recentering begins
  double recenterTimeS = 1.0;  // seconds the offset takes to fade out
  double distanceMinM = 2.0;   // costs.distance_range_m
  double distanceMaxM = 6.0;
  float rayEpsilon = 1e-4f;
  float cameraRadius = 0;
};

// A camera position about the centre: what the stage turns.
struct Orbit {
  double azimuth = 0;  // rad
  double elevation = 0;
  double distance = 0;  // m
};

class OrbitInput {
 public:
  enum class State : uint8_t {
    Off,          // the shown camera is the track's (no input since the last recentering)
    Steering,     // input, or less than recenter_idle_s since the last
    Recentering,  // the offset fades out; the plans aim at the configured viewpoints again
  };

  explicit OrbitInput(const OrbitSettings& settings) : settings_(settings) {}

  void setSettings(const OrbitSettings& settings) { settings_ = settings; }
  const OrbitSettings& settings() const { return settings_; }
  // Rates replace the held ones (a zero rate releases the stick); deltas add up until the
  // next apply() spends them. The values must be finite (the C ABI checks them).
  void setInput(const LookInput& input);
  // After a reset or a cut: no offset, no input held, no recentering.
  void restart();

  // Where to show the camera this frame. played: the played track's position; centre:
  // the target sphere's centre. Off and without input, returns played and casts no ray.
  Vec3 apply(const RaySnapshot& rays, const Vec3& played, const Vec3& centre, double dt);

  // The goal viewpoint the player asks for, in the frame of a target heading this way
  // (horizontal), while steering; nothing otherwise.
  std::optional<Viewpoint> goalViewpoint(const Vec3& heading) const;
  // Whether the goal changed (the steering began or ended) since the last call: a plan
  // is wanted soon. Clears the flag.
  bool takeGoalChange();

  State state() const { return state_; }
  // The angle between the shown and the played directions from the centre, degrees, at
  // the last apply().
  double offsetDeg() const { return offsetDeg_; }
  // Whether the last apply() stopped short of the orbit wanted at a surface.
  bool blocked() const { return blocked_; }

  static Orbit orbitOf(const Vec3& fromCentre);
  static Vec3 positionOf(const Orbit& orbit, const Vec3& centre);

 private:
  struct Step {
    double yaw = 0, pitch = 0, zoom = 0;
    bool any() const { return yaw != 0 || pitch != 0 || zoom != 0; }
  };
  // The input of this frame of dt seconds; spends the deltas.
  Step takeStep(double dt);
  // The orbit the player asks for this frame, before the ray checks; nothing once the
  // recentering has ended.
  std::optional<Orbit> wanted(const Orbit& track, const Step& step, double dt);
  // The nearest clear orbit to wanted (see the file comment); the track itself (returns
  // played) when none is.
  Vec3 nearestClear(const RaySnapshot& rays, const Vec3& played, const Vec3& centre,
                    const Orbit& track, const Orbit& wanted);
  // Whether each candidate position is clear (see the file comment).
  void classify(const RaySnapshot& rays, const Vec3& centre, const std::vector<Vec3>& spots);
  void setState(State state);

  OrbitSettings settings_;
  State state_ = State::Off;
  bool goalChanged_ = false;
  LookInput held_;  // the rates held
  Step deltas_;     // the deltas not yet spent
  Orbit shown_;     // the orbit shown at the last apply()
  Vec3 lastShown_ = Vec3::Zero();
  Orbit frozenOffset_;  // shown minus track when the recentering began
  double idleS_ = 0;    // seconds since the last frame with input
  double offsetDeg_ = 0;
  bool blocked_ = false;
  // Scratch, kept to spare the per-frame allocations.
  std::vector<Orbit> candidates_;
  std::vector<Vec3> spots_;
  std::vector<RayQuery> queries_;
  std::vector<RayClass> classes_;
  std::vector<char> clear_;
};

}  // namespace cinetrack
