// SPDX-License-Identifier: MIT
#include "sdk/tracker/ViewGuard.h"

#include <cmath>

#include "sdk/math/FibonacciSphere.h"
#include "sdk/ray/CameraClearance.h"
#include "sdk/ray/InsideProbe.h"

namespace cinetrack {

namespace {
// An offset shorter than this, moving slower than kNegligibleSpeedMS, is none: the camera
// is back on the track.
constexpr double kNegligibleOffsetM = 1e-3;
constexpr double kNegligibleSpeedMS = 1e-2;
// Within this of its spot and slower than kArrivedSpeedMS, the offset has arrived and
// starts its way back.
constexpr double kArrivedM = 0.01;
constexpr double kArrivedSpeedMS = 0.1;
// A sideways spot must leave this much free space beyond it along its path, so the camera
// does not stop against the face of a wall.
constexpr double kPathClearanceM = 0.1;
// The spring is integrated in steps of at most a quarter of its time constant.
constexpr int kMaxSteerSteps = 64;

Vec3 limitedTo(const Vec3& v, double limit) {
  const double n = v.norm();
  return n > limit ? Vec3(v * (limit / n)) : v;
}
}  // namespace

ViewGuard::ViewGuard(const ViewGuardSettings& settings)
    : settings_(settings), spherePoints_(fibonacciSphere(kSphereRays)) {}

void ViewGuard::reset() {
  offset_ = velocity_ = goal_ = Vec3::Zero();
  engaged_ = holding_ = false;
  shownValid_ = false;
}

ViewGuard::State ViewGuard::state() const {
  if (engaged_) return State::Engaging;
  if (holding_) return State::Holding;
  return offset_.isZero() && velocity_.isZero() ? State::Idle : State::Releasing;
}

void ViewGuard::classifySpots(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre,
                              const std::vector<Spot>& spots, std::vector<SpotVerdict>& verdicts) {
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
    const Vec3 way = camera - spots[s].pathFrom;
    const double length = way.norm();
    if (spots[s].needsClearPath && length > 0) {
      put(q[kPath], spots[s].pathFrom, camera + (kPathClearanceM / length) * way);
    } else {
      put(q[kPath], camera, camera);  // zero length: always Visible, never read
    }
    q[kProbe] = insideProbe(camera, probeTopY);
    float point[3];
    roundToFloat(camera, point);
    for (int i = 0; i < clearanceRays; ++i)
      q[kClearance + i] = clearanceRay(point, i, settings_.cameraRadius);
  }
  rays.classifyOnCallingThread(queries_.data(), queries_.size(), settings_.rayEpsilon,
                               classes_.data());
  verdicts.assign(spots.size(), SpotVerdict{});
  for (size_t s = 0; s < spots.size(); ++s) {
    const RayClass* c = &classes_[s * kPerSpot];
    SpotVerdict& v = verdicts[s];
    v.sees = true;
    for (int r = 0; r < kSphereRays; ++r)
      if (c[r] != RayClass::Visible) v.sees = false;
    v.path = !spots[s].needsClearPath || c[kPath] == RayClass::Visible;
    v.safe = !probeSaysInside(c[kProbe]);
    for (int i = 0; i < clearanceRays; ++i)
      if (clearanceSaysTouching(c[kClearance + i])) v.safe = false;
  }
}

bool ViewGuard::findSpot(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre,
                         const Vec3& from, Vec3& spot, std::optional<Vec3>& safeSpot) {
  const Vec3 toCentre = centre - planned;
  const double length = toCentre.norm();
  spots_.assign(1, Spot{});
  // Along the line of sight the camera jumps across whatever blocks it, as a deoccluder
  // does. A spot there that sees the target may still be inside a closed mesh the target
  // stands in; its probe rules it out.
  if (length > settings_.minDistanceM) {
    const double maxFraction = 1.0 - settings_.minDistanceM / length;
    for (int k = 1; k <= kPullSpots; ++k)
      spots_.push_back(Spot{(maxFraction * k / kPullSpots) * toCentre});
  }
  const Vec3 up(0, 1, 0);
  Vec3 side = toCentre.cross(up);
  side = side.norm() > 1e-9 ? Vec3(side.normalized()) : Vec3(1, 0, 0);
  const Vec3 directions[] = {up, side, -side, (up + side).normalized(), (up - side).normalized()};
  for (int k = 1; k <= kSideSteps; ++k)
    for (const Vec3& d : directions) spots_.push_back(Spot{(k * kSideStepM) * d, true, planned});
  classifySpots(rays, planned, centre, spots_, verdicts_);

  // The nearest clear spot to where the camera would have been shown: the smallest move.
  double bestMove = INFINITY, bestSafeMove = INFINITY;
  safeSpot.reset();
  for (size_t s = 0; s < spots_.size(); ++s) {
    const SpotVerdict& v = verdicts_[s];
    if (!v.safe || !v.path) continue;
    if ((planned + spots_[s].offset - centre).norm() < settings_.minDistanceM) continue;
    const double move = (spots_[s].offset - from).norm();
    if (v.sees && move < bestMove) {
      bestMove = move;
      spot = spots_[s].offset;
    }
    if (move < bestSafeMove) {
      bestSafeMove = move;
      safeSpot = spots_[s].offset;
    }
  }
  return std::isfinite(bestMove);
}

void ViewGuard::steer(const Vec3& to, double timeConstantS, double dt, Vec3& offset,
                      Vec3& velocity) const {
  if (!(dt > 0)) return;
  const int steps = timeConstantS > 0 ? static_cast<int>(std::ceil(dt / (0.25 * timeConstantS)))
                                      : kMaxSteerSteps + 1;
  if (steps > kMaxSteerSteps) {  // a frame many time constants long: the way is over
    offset = to;
    velocity = Vec3::Zero();
    return;
  }
  const double h = dt / steps;
  const double w = 1.0 / timeConstantS;
  const double decay = std::exp(-w * h);
  for (int i = 0; i < steps; ++i) {
    const Vec3 error = offset - to;
    const Vec3 accel = -w * w * error - 2.0 * w * velocity;
    if (accel.norm() <= settings_.maxAccelMS2) {
      // The spring's own solution over h: from a start within the limit its acceleration
      // only falls.
      const Vec3 c = velocity + w * error;
      offset = to + (error + h * c) * decay;
      velocity = (velocity - (w * h) * c) * decay;
    } else {
      velocity += h * limitedTo(accel, settings_.maxAccelMS2);
      offset += h * limitedTo(velocity, settings_.maxSpeedMS);
    }
    velocity = limitedTo(velocity, settings_.maxSpeedMS);
  }
}

Vec3 ViewGuard::show(const Vec3& planned, const Vec3& offset, const Vec3& velocity) {
  if (engaged_ && (offset - goal_).norm() < kArrivedM && velocity.norm() < kArrivedSpeedMS)
    engaged_ = false, holding_ = true;  // arrived
  offset_ = offset;
  velocity_ = velocity;
  lastShown_ = planned + offset;
  shownValid_ = true;
  return lastShown_;
}

Vec3 ViewGuard::jumpTo(const Vec3& planned, const Vec3& spot) {
  ++jumps_;
  engaged_ = false;
  holding_ = true;
  return show(planned, spot, Vec3::Zero());
}

bool ViewGuard::keepHolding(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre) {
  // The way back starts once the track's own view is clear; until then the spot is kept
  // while it sees the target. A spot blocked too is left, to be looked for again.
  spots_.assign({Spot{offset_}, Spot{}});
  classifySpots(rays, planned, centre, spots_, verdicts_);
  holding_ = !(verdicts_[1].sees && verdicts_[1].safe) && verdicts_[0].clear() &&
             (planned + offset_ - centre).norm() >= settings_.minDistanceM;
  return holding_;
}

Vec3 ViewGuard::apply(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre, double dt,
                      bool sceneChanged) {
  if (settings_.releaseS <= 0) {
    reset();
    return planned;
  }
  if (state() == State::Idle && !sceneChanged &&
      !cameraTouchesSurface(rays, planned, settings_.cameraRadius, settings_.rayEpsilon))
    return show(planned, Vec3::Zero(), Vec3::Zero());

  if (holding_ && keepHolding(rays, planned, centre)) return show(planned, offset_, Vec3::Zero());
  Vec3 offset = offset_;
  Vec3 velocity = velocity_;
  steer(engaged_ ? goal_ : Vec3::Zero(), engaged_ ? settings_.engageS : settings_.releaseS, dt,
        offset, velocity);
  if (!engaged_ && offset.norm() < kNegligibleOffsetM && velocity.norm() < kNegligibleSpeedMS)
    offset = velocity = Vec3::Zero();
  if ((planned + offset - centre).norm() < settings_.minDistanceM) {
    offset = velocity = Vec3::Zero();
    engaged_ = false;
  }
  const bool goalHolds = engaged_ && (planned + goal_ - centre).norm() >= settings_.minDistanceM;

  // Most frames one spot: where the damped step takes the camera; engaged, its goal too.
  // The way is judged from where the camera was shown, on the track before the first frame.
  // On the track both frames, the way is the track's own, which the plan swept.
  const Vec3 from = shownValid_ ? lastShown_ : planned;
  const bool offTrack = !offset.isZero() || !offset_.isZero();
  spots_.assign(1, Spot{offset, offTrack, from});
  if (goalHolds) spots_.push_back(Spot{goal_, true, from});
  classifySpots(rays, planned, centre, spots_, verdicts_);
  const SpotVerdict step = verdicts_[0];
  if (step.clear()) return show(planned, offset, velocity);
  if (goalHolds && verdicts_[1].sees && verdicts_[1].safe)  // on the way, the view not yet clear
    return moveTowards(planned, offset, velocity, step, verdicts_[1]);

  ++moves_;
  Vec3 spot;
  std::optional<Vec3> safeSpot;
  if (!findSpot(rays, planned, centre, offset, spot, safeSpot)) {
    // No spot sees the target: stay on the way where it is safe, the plans will find one.
    engaged_ = false;
    if (step.safe && step.path) return show(planned, offset, velocity);
    return showOutOfGeometry(rays, planned, centre, safeSpot);
  }
  goal_ = spot;
  engaged_ = true;
  offset = offset_;
  velocity = velocity_;
  steer(goal_, settings_.engageS, dt, offset, velocity);
  spots_.assign({Spot{offset, true, from}, Spot{goal_, true, from}});
  classifySpots(rays, planned, centre, spots_, verdicts_);
  return moveTowards(planned, offset, velocity, verdicts_[0], verdicts_[1]);
}

Vec3 ViewGuard::showOutOfGeometry(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre,
                                  const std::optional<Vec3>& safeSpot) {
  if (shownValid_) {
    const Vec3 wait = lastShown_ - planned;
    spots_.assign({Spot{wait}});
    classifySpots(rays, planned, centre, spots_, verdicts_);
    if (verdicts_[0].safe) return show(planned, wait, Vec3::Zero());
  }
  if (safeSpot) {
    goal_ = *safeSpot;
    return jumpTo(planned, *safeSpot);
  }
  return show(planned, Vec3::Zero(), Vec3::Zero());
}

Vec3 ViewGuard::moveTowards(const Vec3& planned, const Vec3& offset, const Vec3& velocity,
                            const SpotVerdict& step, const SpotVerdict& goal) {
  // A goal beyond a surface from where the camera is shown (along the line of sight,
  // across the occluder) is reached at once: the damped way would pass through it.
  if (goal.path && step.safe && step.path) return show(planned, offset, velocity);
  return jumpTo(planned, goal_);
}

}  // namespace cinetrack
