// SPDX-License-Identifier: MIT
#pragma once
// One track's cost split by criterion. Each field is already multiplied by its weight
// w_k (and, except for the transition, integrated with the time weight), so the fields
// add up to total: what a debug overlay or a tuning plot wants to show side by side.

namespace cinetrack {

struct CostBreakdown {
  double occlusion = 0;
  double collision = 0;
  double distanceRange = 0;
  double viewAngle = 0;
  double distanceChange = 0;
  double transition = 0;
  double total = 0;

  // The weighted terms added in one fixed order, the same on every evaluator, so totals
  // compare bit for bit where the terms do.
  double sum() const {
    return occlusion + collision + distanceRange + viewAngle + distanceChange + transition;
  }
};

}  // namespace cinetrack
