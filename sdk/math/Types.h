/* SPDX-License-Identifier: MIT */
#pragma once
// Numeric conventions of the core: right-handed, +Y up, metres and seconds; positions and
// times in double (worlds can be large), 4x4 column-major transforms (Eigen's default).
// Ray batches handed to backends are float, as the acceleration structures are.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace cinetrack {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Quat = Eigen::Quaterniond;

inline const Vec3 kWorldUp{0.0, 1.0, 0.0};

// The largest coordinate (and transform element) accepted anywhere, in metres: rays and
// acceleration structures are float, whose step at 1e7 is already a metre, and values
// beyond float's range would turn into infinities.
constexpr double kMaxCoordinateMagnitude = 1e7;

// The farthest a ray may reach: past the coordinate bound by what the camera adds to the
// target (offsets, viewpoints, the tracks' reach). Float keeps an 8 m step there, which
// every backend traces; a ray beyond it is not traced (sdk/ray/GuardedRaySnapshot.h).
constexpr double kMaxRayCoordinate = 10 * kMaxCoordinateMagnitude;

// The largest length that places the camera relative to the target (viewpoint distances,
// the target offset and radius, the distance range, the tangent radius, the teleport and
// view-guard distances), in metres. A camera placed from such lengths stays five orders of
// magnitude inside the coordinate bound, so its rays keep float precision.
constexpr double kMaxCameraDistance = 1e3;
// The longest plan horizon and host-prediction step, in seconds.
constexpr double kMaxHorizonS = 60.0;
// The largest target yaw rate, in rad/s (about 16 turns a second).
constexpr double kMaxYawRate = 100.0;
// The shortest column of an instance transform's 3x3 part: its inverse then magnifies by
// at most 1e6, so a ray within the coordinate bound maps into the instance's own space as
// finite floats.
constexpr double kMinAxisScale = 1e-6;

inline bool withinWorldBounds(double v) { return std::abs(v) <= kMaxCoordinateMagnitude; }
inline bool withinWorldBounds(const Eigen::Vector3d& v) { return v.cwiseAbs().maxCoeff() <= kMaxCoordinateMagnitude; }

// Builds a column-major 4x4 matrix from 16 numbers in column-major order, the layout of
// the C ABI and of OpenGL.
inline Mat4 mat4FromColumnMajor(const double* m16) {
  Mat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m(r, c) = m16[c * 4 + r];
  return m;
}

inline Vec3 transformPoint(const Mat4& m, const Vec3& p) {
  return m.topLeftCorner<3, 3>() * p + m.topRightCorner<3, 1>();
}

}  // namespace cinetrack
