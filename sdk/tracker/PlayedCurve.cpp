// SPDX-License-Identifier: MIT
#include "sdk/tracker/PlayedCurve.h"

#include <algorithm>
#include <array>

namespace cinetrack {

namespace {

// Below this a fade is no smoother than the instant switch it replaces.
constexpr double kShortestSwitchSmoothingS = 0.1;

// The played track's parameter at time t, held at the track's end past its horizon: a
// polynomial extrapolated beyond the samples the planner scored would leave every
// checked place.
double trackParameter(const PlanResult& plan, double t) {
  return std::min((t - plan.startTime) / plan.horizon, 1.0);
}

// A time derivative of the played curve at t: the track's (zero once it is held at its
// end), plus the blend's.
Vec3 derivativeAt(const PlanResult* plan, const SwitchBlend& blend, double t,
                  Vec3 (WorldTrack::*ofTrack)(double) const, Vec3 SwitchBlend::State::*ofBlend) {
  if (!plan) return Vec3::Zero();
  const Vec3 track = trackParameter(*plan, t) < 1.0
                         ? (plan->track.*ofTrack)((t - plan->startTime) / plan->horizon)
                         : Vec3::Zero();
  return track + blend.at(t).*ofBlend;
}

// Whether the camera, played as plan's track plus blend, stays in the free space the
// planner checked: no segment from a planned point to its offset point crosses a surface.
// The planner scored the track alone, so an offset that reaches through a wall would put
// the camera where no ray ever looked.
bool blendStaysClear(const PlanResult& plan, const SwitchBlend& blend, const RaySnapshot& rays,
                     float epsilon) {
  constexpr int kChecks = 8;
  std::array<RayQuery, kChecks> queries;
  std::array<RayClass, kChecks> classes;
  int count = 0;
  for (int k = 1; k <= kChecks; ++k) {
    const double t = blend.start + blend.duration * k / (kChecks + 1);
    const Vec3 planned = plan.track.position((t - plan.startTime) / plan.horizon);
    const Vec3 offset = blend.at(t).position;
    if (offset.norm() < 1e-4) continue;
    queries[count++] = RayQuery::between(planned, planned + offset);
  }
  if (count == 0) return true;
  rays.classifyOnCallingThread(queries.data(), count, epsilon, classes.data());
  for (int i = 0; i < count; ++i)
    if (classes[i] != RayClass::Visible) return false;
  return true;
}

}  // namespace

void PlayedCurve::restart(const Vec3& camera) {
  restartCamera_ = camera;
  current_.reset();
  next_.reset();
  blend_ = SwitchBlend{};
}

Vec3 PlayedCurve::positionAt(double t) const {
  const PlanResult* plan = current_.get();
  if (!plan) return restartCamera_;
  return plan->track.position(trackParameter(*plan, t)) + blend_.at(t).position;
}

Vec3 PlayedCurve::velocityAt(double t) const {
  return derivativeAt(current_.get(), blend_, t, &WorldTrack::velocity,
                      &SwitchBlend::State::velocity);
}

Vec3 PlayedCurve::accelerationAt(double t) const {
  return derivativeAt(current_.get(), blend_, t, &WorldTrack::acceleration,
                      &SwitchBlend::State::acceleration);
}

bool PlayedCurve::accept(std::shared_ptr<const PlanResult> plan, double now,
                         const RaySnapshot& rays, const SwitchSettings& settings) {
  if (plan->startTime <= now) {
    next_.reset();
    return makeCurrent(std::move(plan), rays, settings);
  }
  next_ = std::move(plan);
  return true;
}

bool PlayedCurve::startNextIfDue(double now, const RaySnapshot& rays,
                                 const SwitchSettings& settings) {
  if (!next_ || now < next_->startTime) return true;
  std::shared_ptr<const PlanResult> plan = std::move(next_);
  next_.reset();
  return makeCurrent(std::move(plan), rays, settings);
}

bool PlayedCurve::makeCurrent(std::shared_ptr<const PlanResult> plan, const RaySnapshot& rays,
                              const SwitchSettings& settings) {
  const double t = plan->startTime;
  SwitchBlend next;
  bool smoothed = true;
  if (current_ && settings.smoothingS > 0) {
    next.start = t;
    next.position = positionAt(t) - plan->track.position(0.0);
    next.velocity = velocityAt(t) - plan->track.velocity(0.0);
    // Analytic on both sides: WorldTrack takes the transform's piece the curve is on,
    // and at the new track's start the one its tangent leaves into.
    next.acceleration = accelerationAt(t) - plan->track.acceleration(0.0);
    // A shorter fade keeps the offset closer to the track; where even the shortest would
    // leave the checked free space, the switch is made at once.
    next.duration = std::min(settings.smoothingS, plan->horizon);
    while (next.duration >= kShortestSwitchSmoothingS &&
           !blendStaysClear(*plan, next, rays, settings.rayEpsilon))
      next.duration *= 0.5;
    if (next.duration < kShortestSwitchSmoothingS) {
      next = SwitchBlend{};
      smoothed = false;
    }
  }
  blend_ = next;
  current_ = std::move(plan);
  return smoothed;
}

}  // namespace cinetrack
