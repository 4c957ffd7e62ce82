// SPDX-License-Identifier: MIT
#pragma once
// Framing (docs/DESIGN.md#orientation): where on the screen the target sphere's centre is
// shown. The camera keeps zero roll; its yaw and pitch are chosen so that the point the
// aim follows projects to the wanted screen position, given the host's vertical field of
// view and aspect. With a dead zone the camera turns only when the point leaves the zone
// around the wanted position, and then just enough to bring it back to the zone's edge.
//
// Screen positions are normalised device coordinates: x right, y up, each -1 to 1 from
// edge to edge, (0, 0) the centre. A camera looks along its local -Z with +Y up.

#include <optional>

#include "sdk/math/Types.h"

namespace cinetrack {

struct FramingSettings {
  double screenX = 0.0;         // where the point is shown, [-1, 1]
  double screenY = 0.0;         // [-1, 1]
  double verticalFovDeg = 60;   // the host camera's vertical field of view, degrees (0, 180)
  double aspect = 16.0 / 9.0;   // the host's width over height, > 0
  double deadZoneWidth = 0.0;   // extent of the zone around (screenX, screenY), [0, 2]
  double deadZoneHeight = 0.0;  // [0, 2]

  // Centred and without a dead zone: the plain look-at, which needs no field of view.
  bool isPlainLookAt() const {
    return screenX == 0 && screenY == 0 && deadZoneWidth == 0 && deadZoneHeight == 0;
  }
};

struct ScreenPoint {
  double x = 0;
  double y = 0;
};

class Framing {
 public:
  explicit Framing(const FramingSettings& settings) : settings_(settings) {}

  void setSettings(const FramingSettings& settings) { settings_ = settings; }
  const FramingSettings& settings() const { return settings_; }
  // The next orient() frames the point at the wanted position exactly.
  void restart() { framed_ = false; }

  // The orientation of a camera at eye that shows point where the settings ask (inside
  // the dead zone: where it already is). Where no zero-roll orientation can show it there
  // (the point straight above or below, or at the eye), the previous orientation, or
  // fallback before the first.
  const Quat& orient(const Vec3& eye, const Vec3& point, const Quat& fallback);

  // Where point appears from a camera at eye with orientation q; nothing when it is not
  // in front of the camera.
  static std::optional<ScreenPoint> project(const Vec3& eye, const Quat& q, const Vec3& point,
                                            double verticalFovDeg, double aspect);
  // The zero-roll orientation of a camera at eye that shows point at screen position s,
  // pitched less than 90 degrees; nothing where there is none.
  static std::optional<Quat> showing(const Vec3& eye, const Vec3& point, const ScreenPoint& s,
                                     double verticalFovDeg, double aspect);

 private:
  FramingSettings settings_;
  Quat orientation_ = Quat::Identity();
  bool framed_ = false;
};

}  // namespace cinetrack
