// SPDX-License-Identifier: MIT
#pragma once
// The sight probe: each frame the tracker looks from the played camera at the target
// sphere with kTrackerSphereRays rays and casts the inside probe (sdk/ray/InsideProbe.h)
// with them. It answers two questions as a verdict for the re-plan schedule:
// - inside: the probe reads Collided, most sphere rays leave through a back face, or a
//   clearance ray (sdk/ray/CameraClearance.h) finds a surface within the camera's radius. The
//   camera is inside a closed mesh (a wall moved onto it, a thin wall crossed between the
//   planner's samples, the mesh the target stands in) and the next plan is due at once.
// - occlusion onset: at least replanOccludedRays sphere rays start to hit front faces
//   while the scene has been committed since the played plan traced it. Something the
//   plan never saw has come into the view, and a plan is due as soon as the rate limit
//   allows. A static wall blocking part of the view was scored by the plan; re-planning
//   at its edge would only trade one way past it for another.
// Each is reported once per onset: the probe re-arms when the condition ends.

#include <array>
#include <cstddef>

#include "sdk/config/PlannerConfig.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

struct SightVerdict {
  bool cameraInside = false;    // a new onset of the camera inside geometry
  bool occlusionOnset = false;  // a new onset of blocked sight after a commit

  // Both verdicts held until a plan is launched: a later frame's verdict adds to it.
  void merge(const SightVerdict& later) {
    cameraInside = cameraInside || later.cameraInside;
    occlusionOnset = occlusionOnset || later.occlusionOnset;
  }
};

// One ray of the probe's last look, for debug drawing: from the camera to a point on the
// target sphere, with what it met.
struct SightRay {
  Vec3 from = Vec3::Zero();
  Vec3 to = Vec3::Zero();
  RayClass rayClass = RayClass::Visible;
};

struct SightProbeSettings {
  double targetRadius = 0.4;   // m, the sphere the rays aim at
  float rayEpsilon = 1e-4f;    // m, as for every other ray
  int replanOccludedRays = 2;  // blocked sphere rays, 0..kTrackerSphereRays; 0 never
  float cameraRadius = 0;      // m: closer to a surface counts as inside (CameraClearance.h)
};

class SightProbe {
 public:
  explicit SightProbe(const SightProbeSettings& settings) : settings_(settings) {}

  // Re-arms both onsets (after a reset or a cut).
  void restart();
  void setSettings(const SightProbeSettings& settings) { settings_ = settings; }

  // Looks from camera at the sphere around centre against rays; sceneChangedSincePlan:
  // whether the scene was committed since the played plan traced it.
  SightVerdict look(const RaySnapshot& rays, const Vec3& camera, const Vec3& centre,
                    bool sceneChangedSincePlan);

  const SightProbeSettings& settings() const { return settings_; }
  // The sphere rays of the last look since the last restart: the first lastRayCount()
  // entries of lastRays() (0 before the first look).
  const std::array<SightRay, kTrackerSphereRays>& lastRays() const { return lastRays_; }
  size_t lastRayCount() const { return lastRayCount_; }

 private:
  SightProbeSettings settings_;
  bool insideArmed_ = true;
  bool occlusionArmed_ = true;
  std::array<SightRay, kTrackerSphereRays> lastRays_{};
  size_t lastRayCount_ = 0;
};

}  // namespace cinetrack
