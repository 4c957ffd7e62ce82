// SPDX-License-Identifier: MIT
#include "sdk/tracker/SightProbe.h"

#include <algorithm>
#include <array>

#include "sdk/config/PlannerConfig.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"

namespace cinetrack {

namespace {

// Six points on the target sphere; four back-face exits out of six say "inside", so one
// ray grazing an edge, or the target itself touching a wall, does not.
constexpr int kInsideCollidedRays = 4;

}  // namespace

void SightProbe::restart() {
  insideArmed_ = true;
  occlusionArmed_ = true;
  lastRayCount_ = 0;
}

SightVerdict SightProbe::look(const RaySnapshot& rays, const Vec3& camera, const Vec3& centre,
                              bool sceneChangedSincePlan) {
  static const Vec3 kDirections[kTrackerSphereRays] = {
      Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0), Vec3(0, -1, 0), Vec3(0, 0, 1), Vec3(0, 0, -1)};
  // The sphere rays, the inside probe, then the clearance rays (none without a radius).
  constexpr int kClearanceFirst = kTrackerSphereRays + 1;
  std::array<RayQuery, kClearanceFirst + kClearanceRays> queries;
  std::array<RayClass, kClearanceFirst + kClearanceRays> classes;
  for (int r = 0; r < kTrackerSphereRays; ++r)
    queries[r] = RayQuery::between(camera, centre + settings_.targetRadius * kDirections[r]);
  queries[kTrackerSphereRays] = insideProbe(camera, insideProbeTopY(rays));
  const int clearanceRays = clearanceRayCount(settings_.cameraRadius);
  float point[3];
  roundToFloat(camera, point);
  for (int i = 0; i < clearanceRays; ++i)
    queries[kClearanceFirst + i] = clearanceRay(point, i, settings_.cameraRadius);
  rays.classifyOnCallingThread(queries.data(), static_cast<size_t>(kClearanceFirst + clearanceRays),
                               settings_.rayEpsilon, classes.data());
  const bool touching =
      std::any_of(classes.begin() + kClearanceFirst,
                  classes.begin() + kClearanceFirst + clearanceRays, clearanceSaysTouching);
  const auto sphereEnd = classes.begin() + kTrackerSphereRays;
  for (int r = 0; r < kTrackerSphereRays; ++r)
    lastRays_[r] = SightRay{camera, centre + settings_.targetRadius * kDirections[r], classes[r]};
  lastRayCount_ = kTrackerSphereRays;

  SightVerdict verdict;
  if (settings_.replanOccludedRays > 0) {
    const auto occluded = std::count(classes.begin(), sphereEnd, RayClass::Occluded);
    if (occluded < settings_.replanOccludedRays) {
      occlusionArmed_ = true;
    } else if (occlusionArmed_ && sceneChangedSincePlan) {
      verdict.occlusionOnset = true;
      occlusionArmed_ = false;
    }
  }

  const auto collided = std::count(classes.begin(), sphereEnd, RayClass::Collided);
  if (collided < kInsideCollidedRays && !probeSaysInside(classes[kTrackerSphereRays]) &&
      !touching) {
    insideArmed_ = true;
  } else if (insideArmed_) {
    verdict.cameraInside = true;
    insideArmed_ = false;
  }
  return verdict;
}

}  // namespace cinetrack
