// SPDX-License-Identifier: MIT
#include "samples/common/PathMover.h"

#include <cmath>

#include "samples/common/SampleRandom.h"

namespace ctsamples {
namespace {

constexpr uint64_t kPathTag = 0x70617468ull;  // "path": the start streams of movers

}  // namespace

Result<PathRoute> PathRoute::build(const PathMotion& motion) {
  if (motion.waypoints.size() < 2 || !(motion.speed > 0))
    return Result<PathRoute>::failure("a path needs 2 waypoints and a speed > 0");
  PathRoute route;
  double t = 0;
  auto wait = [&](const Vec3& at, double seconds) {
    if (seconds <= 0) return;
    route.phases_.push_back({at, at, t, seconds});
    t += seconds;
  };
  auto leg = [&](const Vec3& from, const Vec3& to, double speed) {
    const double seconds = (to - from).norm() / speed;
    route.phases_.push_back({from, to, t, seconds});
    t += seconds;
  };
  const std::vector<PathLeg>& w = motion.waypoints;
  const size_t n = w.size();
  // A waypoint's speed holds from it on until the next that gives one.
  std::vector<double> speeds(n, motion.speed);
  for (size_t i = 0; i < n; ++i)
    speeds[i] = w[i].speed ? *w[i].speed : (i > 0 ? speeds[i - 1] : motion.speed);
  for (size_t i = 0; i + 1 < n; ++i) {
    wait(w[i].offset, w[i].waitS);
    leg(w[i].offset, w[i + 1].offset, speeds[i]);
  }
  switch (motion.mode) {
    case PathMode::Once:
      route.repeats_ = false;
      break;
    case PathMode::Loop:
      wait(w[n - 1].offset, w[n - 1].waitS);
      leg(w[n - 1].offset, w[0].offset, speeds[n - 1]);
      break;
    case PathMode::PingPong:
      // Back along the same legs at their own speeds, waiting at each waypoint again.
      for (size_t i = n - 1; i > 0; --i) {
        wait(w[i].offset, w[i].waitS);
        leg(w[i].offset, w[i - 1].offset, speeds[i - 1]);
      }
      break;
  }
  route.cycleS_ = t;
  if (!(t > 0) || !std::isfinite(t))
    return Result<PathRoute>::failure("a path's route must take a positive, finite time");
  return route;
}

const PathRoute::Phase& PathRoute::phaseAt(double t, double& within) const {
  double local = t;
  if (repeats_) {
    local = std::fmod(t, cycleS_);
    if (local < 0) local += cycleS_;
  } else if (local >= cycleS_) {
    within = phases_.back().seconds;
    return phases_.back();
  }
  if (local < 0) local = 0;
  // Routes have a handful of phases: a linear scan is all it takes.
  for (const Phase& phase : phases_)
    if (local < phase.begin + phase.seconds) {
      within = local - phase.begin;
      return phase;
    }
  within = phases_.back().seconds;
  return phases_.back();
}

Vec3 PathRoute::offsetAt(double t) const {
  double within = 0;
  const Phase& phase = phaseAt(t, within);
  if (phase.seconds <= 0) return phase.to;
  return phase.from + (phase.to - phase.from) * (within / phase.seconds);
}

Vec3 PathRoute::velocityAt(double t) const {
  if (!repeats_ && t >= cycleS_) return Vec3::Zero();
  double within = 0;
  const Phase& phase = phaseAt(t, within);
  if (phase.seconds <= 0) return Vec3::Zero();
  return (phase.to - phase.from) / phase.seconds;
}

double pathStartSeconds(const PathMotion& motion, uint64_t seed, size_t objectIndex) {
  if (!(motion.startMaxS > motion.startMinS)) return motion.startMinS;
  SampleRandom random(seed, mixBits(kPathTag ^ static_cast<uint64_t>(objectIndex)));
  return random.uniform(motion.startMinS, motion.startMaxS);
}

}  // namespace ctsamples
