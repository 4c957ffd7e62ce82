// SPDX-License-Identifier: MIT
#include "sdk/viewpoints/GoalSelector.h"

#include <cmath>
#include <string>
#include <utility>

#include "sdk/math/FibonacciSphere.h"
#include "sdk/ray/InsideProbe.h"

namespace cinetrack {
namespace {

void setPoint(float* out, const Vec3& p) {
  roundToFloat(p, out);
}

// The sight rays, viewpoint-major, then one inside probe per viewpoint. The targets are
// the same for every viewpoint; only the origins change.
void writeSightRays(const std::vector<Viewpoint>& viewpoints, const std::vector<Vec3>& offsets,
                    const TargetFrame& frame, float probeTopY, RayQuery* rays) {
  const size_t samples = offsets.size();
  const size_t sightRays = viewpoints.size() * samples;
  for (size_t v = 0; v < viewpoints.size(); ++v) {
    const Vec3 camera = frame.cameraPosition(viewpoints[v]);
    for (size_t s = 0; s < samples; ++s) {
      RayQuery& ray = rays[v * samples + s];
      setPoint(ray.origin, camera);
      setPoint(ray.target, frame.centre() + offsets[s]);
    }
    rays[sightRays + v] = insideProbe(camera, probeTopY);
  }
}

}  // namespace

GoalSelector::GoalSelector(std::vector<Vec3> sampleOffsets, float rayEpsilon,
                           double maxOccludedFraction)
    : sampleOffsets_(std::move(sampleOffsets)),
      rayEpsilon_(rayEpsilon),
      maxOccludedFraction_(maxOccludedFraction) {}

Result<GoalSelector> GoalSelector::create(std::vector<Vec3> sampleOffsets, float rayEpsilon,
                                          double maxOccludedFraction) {
  if (sampleOffsets.empty()) return invalidArgument("sample_offsets: empty (N must be at least 1)");
  for (size_t i = 0; i < sampleOffsets.size(); ++i)
    if (!sampleOffsets[i].allFinite())
      return invalidArgument("sample_offsets: point " + std::to_string(i) + " is NaN or infinite");
  if (!(rayEpsilon >= 0.0f) || !std::isfinite(rayEpsilon))
    return invalidArgument("evaluation.ray_epsilon_m: must be non-negative and finite");
  if (!(maxOccludedFraction >= 0.0 && maxOccludedFraction <= 1.0))
    return invalidArgument("goal.max_occluded: must be in [0, 1], got " +
                           std::to_string(maxOccludedFraction));
  return GoalSelector(std::move(sampleOffsets), rayEpsilon, maxOccludedFraction);
}

Result<GoalSelector> GoalSelector::fromConfig(const PlannerConfig& config) {
  if (config.target.samples < 1)
    return invalidArgument("target.samples: must be at least 1, got " +
                           std::to_string(config.target.samples));
  std::vector<Vec3> offsets = fibonacciSphere(config.target.samples);
  for (Vec3& offset : offsets) offset *= config.target.radiusM;
  return create(std::move(offsets), static_cast<float>(config.evaluation.rayEpsilonM),
                config.goal.maxOccluded);
}

Status GoalSelector::select(const std::vector<Viewpoint>& viewpoints, const RaySnapshot& rays,
                            const TargetFrame& frame, GoalSelection& out) {
  if (viewpoints.empty()) return invalidArgument("viewpoints: empty (at least one is needed)");
  const size_t samples = sampleOffsets_.size();
  const size_t sightRays = viewpoints.size() * samples;
  const size_t rayCount = sightRays + viewpoints.size();
  rayScratch_.resize(rayCount);
  classScratch_.resize(rayCount);
  writeSightRays(viewpoints, sampleOffsets_, frame, insideProbeTopY(rays), rayScratch_.data());
  if (onCallingThread_)
    rays.classifyOnCallingThread(rayScratch_.data(), rayCount, rayEpsilon_, classScratch_.data());
  else
    rays.classify(rayScratch_.data(), rayCount, rayEpsilon_, classScratch_.data());

  // Counts rather than fractions decide, so that 2 of 20 against a limit of 0.1 is not
  // at the mercy of rounding.
  const double maxOccludedCount = maxOccludedFraction_ * static_cast<double>(samples) + 1e-9;
  out.viewpoints.resize(viewpoints.size());
  out.index = -1;
  out.qualified = false;
  size_t leastBlocked = 0;
  size_t leastBlockedCount = samples + 2;
  for (size_t v = 0; v < viewpoints.size(); ++v) {
    size_t occluded = 0;
    size_t collided = 0;
    for (size_t s = 0; s < samples; ++s) {
      const RayClass c = classScratch_[v * samples + s];
      occluded += c == RayClass::Occluded;
      collided += c == RayClass::Collided;
    }
    ViewpointVisibility& visibility = out.viewpoints[v];
    visibility.position = frame.cameraPosition(viewpoints[v]);
    visibility.occludedFraction = static_cast<double>(occluded) / static_cast<double>(samples);
    visibility.collidedFraction = static_cast<double>(collided) / static_cast<double>(samples);
    visibility.inside = probeSaysInside(classScratch_[sightRays + v]);
    visibility.qualifies =
        !visibility.inside && collided == 0 && static_cast<double>(occluded) <= maxOccludedCount;
    if (visibility.qualifies && !out.qualified) {
      out.qualified = true;
      out.index = static_cast<int>(v);
    }
    // An inside viewpoint ranks after every viewpoint that is not, whatever its sight rays
    // read: a camera inside geometry is worse than one that sees nothing of the target.
    const size_t blocked = visibility.inside ? samples + 1 : occluded + collided;
    if (blocked < leastBlockedCount) {  // strict: ties stay with the earlier one
      leastBlockedCount = blocked;
      leastBlocked = v;
    }
  }
  if (!out.qualified) out.index = static_cast<int>(leastBlocked);
  out.position = frame.cameraPosition(viewpoints[static_cast<size_t>(out.index)]);
  return Status::ok();
}

}  // namespace cinetrack
