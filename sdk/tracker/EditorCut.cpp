// SPDX-License-Identifier: MIT
#include "sdk/tracker/EditorCut.h"

#include <algorithm>
#include <cmath>

#include "sdk/math/FibonacciSphere.h"
#include "sdk/planner/Planner.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

// The horizontal part of v.
Vec3 flat(const Vec3& v) {
  return Vec3(v.x(), 0.0, v.z());
}

}  // namespace

int sideOfLineOfAction(const Vec3& offset, const Vec3& heading) {
  const Vec3 horizontal = flat(offset);
  const double length = horizontal.norm();
  if (length <= 1e-9) return 0;
  const Vec3 right = flat(heading).normalized().cross(kWorldUp);
  const double across = horizontal.dot(right) / length;  // sine of the angle off the line
  if (std::abs(across) < std::sin(kLineOfActionToleranceDeg * kDegToRad)) return 0;
  return across > 0 ? 1 : -1;
}

bool cutKeepsContinuity(const Vec3& camera, const Vec3& candidate, const Vec3& centre,
                        const Vec3& heading, double minAngleDeg) {
  const Vec3 before = centre - camera;
  const Vec3 after = centre - candidate;
  if (before.norm() <= 1e-9 || after.norm() <= 1e-9) return false;
  const double cosine = std::clamp(before.normalized().dot(after.normalized()), -1.0, 1.0);
  if (std::acos(cosine) < minAngleDeg * kDegToRad) return false;
  if (flat(heading).norm() <= 1e-9) return true;  // no line of action to keep to
  const int from = sideOfLineOfAction(camera - centre, heading);
  const int to = sideOfLineOfAction(candidate - centre, heading);
  return from == 0 || to == 0 || from == to;
}

EditorCut::EditorCut(const EditorCutSettings& settings)
    : settings_(settings), spherePoints_(fibonacciSphere(kSphereRays)) {}

void EditorCut::observe(const RaySnapshot& rays, const Vec3& camera, const Vec3& centre,
                        double dt) {
  if (!settings_.enabled) {
    unseenForS_ = 0;
    return;
  }
  queries_.resize(kSphereRays + 1);
  classes_.resize(queries_.size());
  for (int r = 0; r < kSphereRays; ++r)
    queries_[r] = RayQuery::between(camera, centre + settings_.targetRadius * spherePoints_[r]);
  queries_[kSphereRays] = RayQuery::between(camera, centre);
  rays.classifyOnCallingThread(queries_.data(), queries_.size(), settings_.rayEpsilon,
                               classes_.data());
  const bool seen =
      std::find(classes_.begin(), classes_.end(), RayClass::Visible) != classes_.end();
  unseenForS_ = seen ? 0.0 : unseenForS_ + dt;
}

bool EditorCut::due(const RaySnapshot& rays, double now, const PlanResult* played,
                    const PlanResult* waiting) {
  if (!settings_.enabled || unseenForS_ < settings_.unseenS) return false;
  if (now - lastCutS_ < settings_.minIntervalS || now - lastSearchS_ < kRetryS) return false;
  return !planShowsWayOut(rays, played, now) && !planShowsWayOut(rays, waiting, now);
}

bool EditorCut::planShowsWayOut(const RaySnapshot& rays, const PlanResult* plan, double now) {
  if (!plan || plan->chosenTrackBlocked.empty() || plan->horizon <= 0) return false;
  const int steps = static_cast<int>(plan->chosenTrackBlocked.size());
  const auto timeOf = [&](int k) { return plan->startTime + plan->horizon * k / steps; };
  const auto pointAt = [&](double t) {
    return plan->track.position(std::clamp((t - plan->startTime) / plan->horizon, 0.0, 1.0));
  };
  // The steps from now to the first one that sees enough of the target, and the segments
  // of the track that lead there.
  queries_.clear();
  Vec3 from = pointAt(now);
  bool seen = false;
  for (int k = 1; k <= steps && !seen; ++k) {
    const double t = timeOf(k);
    if (t < now) continue;
    const Vec3 to = pointAt(t);
    queries_.push_back(RayQuery::between(from, to));
    from = to;
    seen = plan->expectedVisibility(t) >= kWayOutVisibility;
  }
  if (!seen) return false;
  classes_.resize(queries_.size());
  rays.classifyOnCallingThread(queries_.data(), queries_.size(), settings_.rayEpsilon,
                               classes_.data());
  return std::all_of(classes_.begin(), classes_.end(),
                     [](RayClass c) { return c == RayClass::Visible; });
}

void EditorCut::gatherCandidates(const Vec3& camera, const Vec3& centre, const Vec3& heading,
                                 const std::vector<Viewpoint>& viewpoints) {
  const TargetFrame frame(centre, heading);
  candidates_.clear();
  auto consider = [&](const Viewpoint& v) {
    const Vec3 candidate = frame.cameraPosition(v);
    if (cutKeepsContinuity(camera, candidate, centre, heading, settings_.minAngleDeg))
      candidates_.push_back(candidate);
  };
  for (const Viewpoint& v : viewpoints) consider(v);
  for (const double distance : {settings_.nearDistanceM, settings_.farDistanceM})
    for (const double elevation : kAroundElevationsDeg)
      for (double azimuth = 0; azimuth < 360.0; azimuth += kAroundAzimuthStepDeg)
        consider(Viewpoint{distance, elevation, azimuth});
}

int EditorCut::firstClearCandidate(const RaySnapshot& rays, const Vec3& centre) {
  // The sphere rays, the inside probe, then the clearance rays, per candidate.
  const int clearanceRays = clearanceRayCount(settings_.cameraRadius);
  const int perCandidate = kSphereRays + 1 + clearanceRays;
  const float probeTopY = insideProbeTopY(rays);
  queries_.resize(candidates_.size() * perCandidate);
  classes_.resize(queries_.size());
  for (size_t c = 0; c < candidates_.size(); ++c) {
    RayQuery* q = &queries_[c * perCandidate];
    for (int r = 0; r < kSphereRays; ++r)
      q[r] = RayQuery::between(candidates_[c], centre + settings_.targetRadius * spherePoints_[r]);
    q[kSphereRays] = insideProbe(candidates_[c], probeTopY);
    float point[3];
    roundToFloat(candidates_[c], point);
    for (int i = 0; i < clearanceRays; ++i)
      q[kSphereRays + 1 + i] = clearanceRay(point, i, settings_.cameraRadius);
  }
  rays.classifyOnCallingThread(queries_.data(), queries_.size(), settings_.rayEpsilon,
                               classes_.data());
  for (size_t c = 0; c < candidates_.size(); ++c) {
    const RayClass* k = &classes_[c * perCandidate];
    const bool seesAll =
        std::all_of(k, k + kSphereRays, [](RayClass rc) { return rc == RayClass::Visible; });
    if (!seesAll || probeSaysInside(k[kSphereRays])) continue;
    if (std::any_of(k + kSphereRays + 1, k + perCandidate, clearanceSaysTouching)) continue;
    return static_cast<int>(c);
  }
  return -1;
}

bool EditorCut::choose(const RaySnapshot& rays, double now, const Vec3& camera, const Vec3& centre,
                       const Vec3& heading, const std::vector<Viewpoint>& viewpoints,
                       Vec3& chosen) {
  lastSearchS_ = now;
  gatherCandidates(camera, centre, heading, viewpoints);
  if (candidates_.empty()) return false;
  const int best = firstClearCandidate(rays, centre);
  if (best < 0) return false;
  chosen = candidates_[best];
  lastCutS_ = now;
  unseenForS_ = 0;
  return true;
}

}  // namespace cinetrack
