// SPDX-License-Identifier: MIT
#pragma once
// The played curve: the camera's course as the tracker plays it. Before the first plan
// it holds the restart position; then it is the current plan's track (held at its end
// past its horizon) plus the switch blend fading in from the curve played before. A plan
// accepted ahead of its start waits as the next one until the clock reaches it.

#include <memory>

#include "sdk/math/Types.h"
#include "sdk/planner/Planner.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/tracker/SwitchBlend.h"

namespace cinetrack {

struct SwitchSettings {
  // The fade from the curve played into a new track, s (0: switch at once). Halved
  // while its offset would leave the free space the rays checked around the track.
  double smoothingS = 0.0;
  float rayEpsilon = 1e-4f;  // m, for the rays that check the fade
};

class PlayedCurve {
 public:
  // Forgets every plan; the camera waits at camera until the first one.
  void restart(const Vec3& camera);

  Vec3 positionAt(double t) const;
  Vec3 velocityAt(double t) const;
  Vec3 accelerationAt(double t) const;

  const std::shared_ptr<const PlanResult>& current() const { return current_; }
  const std::shared_ptr<const PlanResult>& next() const { return next_; }
  bool playing() const { return current_ || next_; }

  // Takes an accepted plan: played from now when its start time is at or before now,
  // else kept as the next one. Returns false when the switch could not be smoothed.
  bool accept(std::shared_ptr<const PlanResult> plan, double now, const RaySnapshot& rays,
              const SwitchSettings& settings);
  // Switches to the waiting plan once now has reached its start. Returns false when the
  // switch could not be smoothed.
  bool startNextIfDue(double now, const RaySnapshot& rays, const SwitchSettings& settings);

 private:
  // Makes plan the played one from its start time on, fading in from the curve played
  // until then. Returns false when every fade left the checked free space.
  bool makeCurrent(std::shared_ptr<const PlanResult> plan, const RaySnapshot& rays,
                   const SwitchSettings& settings);

  Vec3 restartCamera_ = Vec3::Zero();
  std::shared_ptr<const PlanResult> current_;
  std::shared_ptr<const PlanResult> next_;
  SwitchBlend blend_;
};

}  // namespace cinetrack
