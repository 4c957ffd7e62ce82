/* SPDX-License-Identifier: MIT */
#pragma once
// The time weight of the cost integral (paper equation 7, docs/DESIGN.md#costs): a Gaussian
// centred on the plan's start that decays towards a floor instead of zero, so the part
// of a track the camera will actually play dominates while its far end still counts.
//   weight(t) = floor + (1 - floor) * exp(-(t - t_i)^2 / (2 sigma^2))

#include <cmath>

namespace cinetrack {

class TimeWeight {
 public:
  TimeWeight(double startTime, double sigma, double floor)
      : startTime_(startTime), inverseTwoSigmaSquared_(1.0 / (2.0 * sigma * sigma)),
        floor_(floor) {}

  double operator()(double t) const {
    const double s = t - startTime_;
    return floor_ + (1.0 - floor_) * std::exp(-s * s * inverseTwoSigmaSquared_);
  }

 private:
  double startTime_;
  double inverseTwoSigmaSquared_;
  double floor_;
};

}  // namespace cinetrack
