// SPDX-License-Identifier: MIT
#include "sdk/tracker/Framing.h"

#include <algorithm>
#include <cmath>

namespace cinetrack {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Pitches this close to straight up or down leave the yaw undefined.
constexpr double kMaxPitchRad = 0.5 * kPi - 1e-6;

double tanHalfFov(double verticalFovDeg) {
  return std::tan(0.5 * verticalFovDeg * kPi / 180.0);
}

// Heading of a vector in the horizontal plane: 0 along +Z, growing towards +X.
double heading(const Vec3& v) {
  return std::atan2(v.x(), v.z());
}

}  // namespace

std::optional<ScreenPoint> Framing::project(const Vec3& eye, const Quat& q, const Vec3& point,
                                            double verticalFovDeg, double aspect) {
  const Vec3 local = q.conjugate() * (point - eye);
  if (!(local.z() < 0)) return std::nullopt;
  const double tanY = tanHalfFov(verticalFovDeg);
  return ScreenPoint{local.x() / (-local.z() * tanY * aspect), local.y() / (-local.z() * tanY)};
}

std::optional<Quat> Framing::showing(const Vec3& eye, const Vec3& point, const ScreenPoint& s,
                                     double verticalFovDeg, double aspect) {
  const Vec3 toPoint = point - eye;
  if (toPoint.norm() < 1e-9) return std::nullopt;
  const Vec3 w = toPoint.normalized();
  const double tanY = tanHalfFov(verticalFovDeg);
  // The point's direction in camera space, and the pitch about +X that gives it the
  // world's elevation: dy cos(p) - dz sin(p) = w.y, with dz < 0.
  const Vec3 d = Vec3(s.x * tanY * aspect, s.y * tanY, -1.0).normalized();
  const double a = d.y(), b = -d.z();
  const double r = std::hypot(a, b);
  const double phi = std::atan2(b, a);
  if (std::abs(w.y()) > r) return std::nullopt;
  const double pitch = phi - std::acos(w.y() / r);
  if (!(std::abs(pitch) < kMaxPitchRad)) return std::nullopt;
  const Quat pitched(Eigen::AngleAxisd(pitch, Vec3::UnitX()));
  const Vec3 v = pitched * d;
  if (std::hypot(v.x(), v.z()) < 1e-9 || std::hypot(w.x(), w.z()) < 1e-9) return std::nullopt;
  const double yaw = heading(w) - heading(v);
  Quat q = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitY())) * pitched;
  q.normalize();
  return q;
}

const Quat& Framing::orient(const Vec3& eye, const Vec3& point, const Quat& fallback) {
  const FramingSettings& f = settings_;
  ScreenPoint wanted{f.screenX, f.screenY};
  if (framed_) {
    // Inside the dead zone the orientation stays as it is; outside, the point is brought
    // back to the zone's nearest edge.
    if (auto seen = project(eye, orientation_, point, f.verticalFovDeg, f.aspect)) {
      const double halfWidth = 0.5 * f.deadZoneWidth, halfHeight = 0.5 * f.deadZoneHeight;
      wanted.x = std::clamp(seen->x, f.screenX - halfWidth, f.screenX + halfWidth);
      wanted.y = std::clamp(seen->y, f.screenY - halfHeight, f.screenY + halfHeight);
      if (wanted.x == seen->x && wanted.y == seen->y && (halfWidth > 0 || halfHeight > 0))
        return orientation_;
    }
  }
  if (auto q = showing(eye, point, wanted, f.verticalFovDeg, f.aspect)) {
    orientation_ = *q;
    framed_ = true;
  } else if (!framed_) {
    orientation_ = fallback;
  }
  return orientation_;
}

}  // namespace cinetrack
