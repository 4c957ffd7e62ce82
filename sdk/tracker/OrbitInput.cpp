// SPDX-License-Identifier: MIT
#include "sdk/tracker/OrbitInput.h"

#include <algorithm>
#include <cmath>

#include "sdk/costs/CostTerms.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"
#include "sdk/viewpoints/TargetFrame.h"

namespace cinetrack {

namespace {

constexpr double kDegreesPerRadian = 180.0 / M_PI;
// Orbits tried on the arc from the track's to the one wanted when that one is blocked and
// so is the orbit shown: at 1/kArcSteps, 2/kArcSteps, ... of the way (about 11 degrees
// apart on a 90-degree arc).
constexpr int kArcSteps = 8;
// A goal viewpoint's elevation stays inside the open range Viewpoint takes.
constexpr double kMaxGoalElevationDeg = 89.0;
// Below this distance from the centre a position has no direction: the orbit is 0, 0.
constexpr double kNoDirectionM = 1e-9;

double wrapAngle(double a) {
  return std::remainder(a, 2.0 * M_PI);
}

// value moved by step towards the range [lo, hi] and no further into it than the step
// takes it: a value already beyond a limit is never pulled onto it, only kept from going
// further.
double stepWithin(double value, double step, double lo, double hi) {
  const double moved = value + step;
  if (step > 0) return std::max(value, std::min(moved, hi));
  if (step < 0) return std::min(value, std::max(moved, lo));
  return value;
}

double smoothstep(double u) {
  const double x = std::clamp(u, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

// a + f (b - a), the azimuth the short way round.
Orbit between(const Orbit& a, const Orbit& b, double f) {
  return Orbit{wrapAngle(a.azimuth + f * wrapAngle(b.azimuth - a.azimuth)),
               a.elevation + f * (b.elevation - a.elevation),
               a.distance + f * (b.distance - a.distance)};
}

}  // namespace

Orbit OrbitInput::orbitOf(const Vec3& fromCentre) {
  const double distance = fromCentre.norm();
  if (distance < kNoDirectionM) return Orbit{0, 0, distance};
  return Orbit{std::atan2(fromCentre.x(), fromCentre.z()),
               std::asin(std::clamp(fromCentre.y() / distance, -1.0, 1.0)), distance};
}

Vec3 OrbitInput::positionOf(const Orbit& orbit, const Vec3& centre) {
  const double horizontal = std::cos(orbit.elevation);
  return centre + orbit.distance * Vec3(horizontal * std::sin(orbit.azimuth),
                                        std::sin(orbit.elevation),
                                        horizontal * std::cos(orbit.azimuth));
}

void OrbitInput::setInput(const LookInput& input) {
  if (input.mode == LookMode::Rate) {
    held_ = input;
    return;
  }
  deltas_.yaw += input.yaw;
  deltas_.pitch += input.pitch;
  deltas_.zoom += input.zoom;
}

void OrbitInput::restart() {
  held_ = LookInput{};
  deltas_ = Step{};
  state_ = State::Off;
  goalChanged_ = false;
  idleS_ = 0;
  offsetDeg_ = 0;
  blocked_ = false;
}

void OrbitInput::setState(State state) {
  const bool wasSteering = state_ == State::Steering;
  state_ = state;
  if (wasSteering != (state == State::Steering)) goalChanged_ = true;
}

bool OrbitInput::takeGoalChange() {
  const bool changed = goalChanged_;
  goalChanged_ = false;
  return changed;
}

OrbitInput::Step OrbitInput::takeStep(double dt) {
  Step step = deltas_;
  deltas_ = Step{};
  step.yaw += held_.yaw * dt;
  step.pitch += held_.pitch * dt;
  step.zoom += held_.zoom * dt;
  return step;
}

std::optional<Orbit> OrbitInput::wanted(const Orbit& track, const Step& step, double dt) {
  if (step.any()) {
    idleS_ = 0;
    if (state_ == State::Off) shown_ = track;
    setState(State::Steering);
    const double farther = shown_.distance * std::exp(step.zoom);
    return Orbit{
        wrapAngle(shown_.azimuth - step.yaw),
        stepWithin(shown_.elevation, step.pitch, settings_.pitchMinRad, settings_.pitchMaxRad),
        stepWithin(shown_.distance, farther - shown_.distance, settings_.distanceMinM,
                   settings_.distanceMaxM)};
  }
  idleS_ += dt;
  if (state_ == State::Steering) {
    if (idleS_ < settings_.recenterIdleS) return shown_;
    frozenOffset_ = Orbit{wrapAngle(shown_.azimuth - track.azimuth),
                          shown_.elevation - track.elevation, shown_.distance - track.distance};
    setState(State::Recentering);
  }
  const double elapsed = idleS_ - settings_.recenterIdleS;
  const double u = settings_.recenterTimeS > 0 ? elapsed / settings_.recenterTimeS : 1.0;
  if (u >= 1.0) {
    setState(State::Off);
    return std::nullopt;
  }
  const double weight = 1.0 - smoothstep(u);
  return Orbit{wrapAngle(track.azimuth + weight * frozenOffset_.azimuth),
               track.elevation + weight * frozenOffset_.elevation,
               track.distance + weight * frozenOffset_.distance};
}

void OrbitInput::classify(const RaySnapshot& rays, const Vec3& centre,
                          const std::vector<Vec3>& spots) {
  // Per spot: the arm from the centre, the path from the last shown position (both
  // carried on by the radius, as the plans' sweep rays are), the inside probe, then the
  // clearance rays.
  const int clearanceRays = clearanceRayCount(settings_.cameraRadius);
  const int perSpot = 3 + clearanceRays;
  const float probeTopY = insideProbeTopY(rays);
  queries_.resize(spots.size() * perSpot);
  classes_.resize(queries_.size());
  float centrePoint[3], lastPoint[3];
  roundToFloat(centre, centrePoint);
  roundToFloat(lastShown_, lastPoint);
  auto sweep = [&](RayQuery& q, const float from[3], const float to[3]) {
    for (int a = 0; a < 3; ++a) {
      q.origin[a] = from[a];
      q.target[a] = to[a];
    }
    sweptEndWithRadius(q.origin, q.target, settings_.cameraRadius);
  };
  for (size_t s = 0; s < spots.size(); ++s) {
    RayQuery* q = &queries_[s * perSpot];
    float point[3];
    roundToFloat(spots[s], point);
    sweep(q[0], centrePoint, point);
    sweep(q[1], lastPoint, point);
    q[2] = insideProbe(point, probeTopY);
    for (int i = 0; i < clearanceRays; ++i)
      q[3 + i] = clearanceRay(point, i, settings_.cameraRadius);
  }
  rays.classifyOnCallingThread(queries_.data(), queries_.size(), settings_.rayEpsilon,
                               classes_.data());
  clear_.assign(spots.size(), 1);
  for (size_t s = 0; s < spots.size(); ++s) {
    const RayClass* c = &classes_[s * perSpot];
    if (c[0] != RayClass::Visible || c[1] != RayClass::Visible || probeSaysInside(c[2]))
      clear_[s] = 0;
    for (int i = 0; i < clearanceRays; ++i)
      if (clearanceSaysTouching(c[3 + i])) clear_[s] = 0;
  }
}

Vec3 OrbitInput::nearestClear(const RaySnapshot& rays, const Vec3& played, const Vec3& centre,
                              const Orbit& track, const Orbit& wanted) {
  spots_.assign(1, positionOf(wanted, centre));
  classify(rays, centre, spots_);
  blocked_ = !clear_[0];
  if (clear_[0]) {
    shown_ = wanted;
    return spots_[0];
  }
  // Blocked. First a half, a quarter, ... of this frame's step, then no step at all, so
  // that a stick held against a wall keeps the camera still at it rather than stepping it
  // back and forth; then the arc back towards the track, nearest to the orbit wanted first.
  candidates_.clear();
  for (const double f : {0.5, 0.25, 0.125, 0.0625, 0.0})
    candidates_.push_back(between(shown_, wanted, f));
  for (int k = kArcSteps - 1; k >= 1; --k)
    candidates_.push_back(between(track, wanted, double(k) / kArcSteps));
  spots_.clear();
  for (const Orbit& o : candidates_) spots_.push_back(positionOf(o, centre));
  classify(rays, centre, spots_);
  for (size_t i = 0; i < candidates_.size(); ++i)
    if (clear_[i]) {
      shown_ = candidates_[i];
      return spots_[i];
    }
  // Nothing near is clear: the track, which the plans keep out of geometry.
  shown_ = track;
  return played;
}

Vec3 OrbitInput::apply(const RaySnapshot& rays, const Vec3& played, const Vec3& centre, double dt) {
  const Step step = takeStep(dt);
  blocked_ = false;
  if (state_ == State::Off && !step.any()) {
    offsetDeg_ = 0;
    return played;
  }
  const Orbit track = orbitOf(played - centre);
  if (state_ == State::Off) lastShown_ = played;
  const std::optional<Orbit> orbit = wanted(track, step, dt);
  if (!orbit) {
    offsetDeg_ = 0;
    return played;
  }
  const Vec3 shown = nearestClear(rays, played, centre, track, *orbit);
  offsetDeg_ = angleBetween(shown - centre, played - centre) * kDegreesPerRadian;
  lastShown_ = shown;
  return shown;
}

std::optional<Viewpoint> OrbitInput::goalViewpoint(const Vec3& heading) const {
  if (state_ != State::Steering) return std::nullopt;
  const TargetFrame frame(Vec3::Zero(), heading);
  const Vec3 horizontal(std::sin(shown_.azimuth), 0.0, std::cos(shown_.azimuth));
  Viewpoint v;
  v.distance = std::clamp(shown_.distance, 1e-3, kMaxCameraDistance);
  v.elevationDeg =
      std::clamp(shown_.elevation * kDegreesPerRadian, -kMaxGoalElevationDeg, kMaxGoalElevationDeg);
  v.azimuthDeg =
      std::atan2(horizontal.dot(frame.right()), horizontal.dot(frame.behind())) * kDegreesPerRadian;
  return v;
}

}  // namespace cinetrack
