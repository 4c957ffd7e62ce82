/* SPDX-License-Identifier: MIT */
#pragma once
// The quintic Hermite basis that fades an offset to nothing over s in [0, 1]: the three
// functions that start with value, slope or curvature 1 (the others 0) and end with value,
// slope and curvature 0. A fade built on them joins what follows it with C2 continuity
// and has the least integrated squared jerk of any such fade. SwitchBlend and the blend
// continuity rule both fade with it.

namespace cinetrack {

struct QuinticFade {
  // Index 0: starts with value 1; 1: with slope 1; 2: with curvature 1.
  double value[3];
  double slope[3];      // d/ds
  double curvature[3];  // d^2/ds^2

  static QuinticFade at(double s) {
    const double s2 = s * s, s3 = s2 * s, s4 = s3 * s, s5 = s4 * s;
    return QuinticFade{{1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5,
                        0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5},
                       {-30 * s2 + 60 * s3 - 30 * s4, 1 - 18 * s2 + 32 * s3 - 15 * s4,
                        s - 4.5 * s2 + 6 * s3 - 2.5 * s4},
                       {-60 * s + 180 * s2 - 120 * s3, -36 * s + 96 * s2 - 60 * s3,
                        1 - 9 * s + 18 * s2 - 10 * s3}};
  }
};

}  // namespace cinetrack
