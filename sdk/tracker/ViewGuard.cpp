// SPDX-License-Identifier: MIT
#include "sdk/tracker/ViewGuard.h"

#include <cmath>

#include "sdk/math/FibonacciSphere.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"

namespace cinetrack {

namespace {
// An offset shorter than this is none: the fade has brought the camera back onto the track.
constexpr double kNegligibleOffsetM = 1e-3;
// A sideways spot must leave this much free space beyond it along its path, so the camera
// does not stop against the face of a wall.
constexpr double kPathClearanceM = 0.1;
}  // namespace

ViewGuard::ViewGuard(const ViewGuardSettings& settings)
    : settings_(settings), spherePoints_(fibonacciSphere(kSphereRays)) {}

void ViewGuard::classifySpots(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre,
                              const std::vector<Spot>& spots, std::vector<char>& clear) {
  // The sphere points, then the path, then the inside probe, then the clearance rays: a
  // spot inside a closed mesh that the target stands in too sees the whole sphere, and
  // only the probe tells.
  const int clearanceRays = clearanceRayCount(settings_.cameraRadius);
  const int kPerSpot = kSphereRays + 2 + clearanceRays;
  constexpr int kPath = kSphereRays;
  constexpr int kProbe = kSphereRays + 1;
  constexpr int kClearance = kSphereRays + 2;
  const float probeTopY = insideProbeTopY(rays);
  queries_.resize(spots.size() * kPerSpot);
  classes_.resize(queries_.size());
  auto put = [](RayQuery& q, const Vec3& from, const Vec3& to) { q = RayQuery::between(from, to); };
  for (size_t s = 0; s < spots.size(); ++s) {
    const Vec3 camera = planned + spots[s].offset;
    RayQuery* q = &queries_[s * kPerSpot];
    for (int r = 0; r < kSphereRays; ++r)
      put(q[r], camera, centre + settings_.targetRadius * spherePoints_[r]);
    const double length = spots[s].offset.norm();
    if (spots[s].needsClearPath && length > 0) {
      put(q[kPath], planned, camera + (kPathClearanceM / length) * spots[s].offset);
    } else {
      put(q[kPath], camera, camera);  // zero length: always Visible, never read
    }
    q[kProbe] = insideProbe(camera, probeTopY);
    float point[3];
    roundToFloat(camera, point);
    for (int i = 0; i < clearanceRays; ++i)
      q[kClearance + i] = clearanceRay(point, i, settings_.cameraRadius);
  }
  rays.classify(queries_.data(), queries_.size(), settings_.rayEpsilon, classes_.data());
  clear.assign(spots.size(), 1);
  for (size_t s = 0; s < spots.size(); ++s) {
    const RayClass* c = &classes_[s * kPerSpot];
    for (int r = 0; r < kSphereRays; ++r)
      if (c[r] != RayClass::Visible) clear[s] = 0;
    if (spots[s].needsClearPath && c[kPath] != RayClass::Visible) clear[s] = 0;
    if (probeSaysInside(c[kProbe])) clear[s] = 0;
    for (int i = 0; i < clearanceRays; ++i)
      if (clearanceSaysTouching(c[kClearance + i])) clear[s] = 0;
  }
}

Vec3 ViewGuard::apply(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre, double dt,
                      bool sceneChanged) {
  if (settings_.releaseS <= 0) {
    offset_ = Vec3::Zero();
    return planned;
  }
  Vec3 start = dt > 0 ? Vec3(offset_ * std::exp(-dt / settings_.releaseS)) : offset_;
  if (start.norm() < kNegligibleOffsetM) start = Vec3::Zero();
  if (!sceneChanged && start.isZero() &&
      !cameraTouchesSurface(rays, planned, settings_.cameraRadius, settings_.rayEpsilon)) {
    offset_ = start;
    return planned;
  }
  if ((planned + start - centre).norm() < settings_.minDistanceM) start = Vec3::Zero();

  // Most frames the view from where the camera would be shown is clear: one spot.
  spots_.assign(1, Spot{start, false});
  classifySpots(rays, planned, centre, spots_, clear_);
  if (clear_[0]) {
    offset_ = start;
    return planned + offset_;
  }

  ++moves_;
  const Vec3 toCentre = centre - planned;
  const double length = toCentre.norm();
  spots_.assign(1, Spot{Vec3::Zero(), false});
  // Along the line of sight the camera jumps across whatever blocks it, as a deoccluder
  // does. A spot there that sees the target may still be inside a closed mesh the target
  // stands in; its probe rules it out.
  if (length > settings_.minDistanceM) {
    const double maxFraction = 1.0 - settings_.minDistanceM / length;
    for (int k = 1; k <= kPullSpots; ++k)
      spots_.push_back(Spot{(maxFraction * k / kPullSpots) * toCentre, false});
  }
  const Vec3 up(0, 1, 0);
  Vec3 side = toCentre.cross(up);
  side = side.norm() > 1e-9 ? Vec3(side.normalized()) : Vec3(1, 0, 0);
  const Vec3 directions[] = {up, side, -side, (up + side).normalized(), (up - side).normalized()};
  for (int k = 1; k <= kSideSteps; ++k)
    for (const Vec3& d : directions) spots_.push_back(Spot{(k * kSideStepM) * d, true});
  classifySpots(rays, planned, centre, spots_, clear_);

  // The nearest clear spot to where the camera would have been shown: the smallest jump.
  double bestJump = INFINITY;
  for (size_t s = 0; s < spots_.size(); ++s) {
    if (!clear_[s]) continue;
    if ((planned + spots_[s].offset - centre).norm() < settings_.minDistanceM) continue;
    const double jump = (spots_[s].offset - start).norm();
    if (jump < bestJump) {
      bestJump = jump;
      offset_ = spots_[s].offset;
    }
  }
  // No spot sees the target: stay on the fade, the plans will find a way.
  if (!std::isfinite(bestJump)) offset_ = start;
  return planned + offset_;
}

}  // namespace cinetrack
