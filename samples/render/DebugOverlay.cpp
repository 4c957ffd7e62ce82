// SPDX-License-Identifier: MIT
#include "samples/render/DebugOverlay.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace ctsamples {

namespace {

// Lines are cut where they pass this close in front of the camera.
constexpr double kNearPlaneM = 0.05;

// SceneRenderer's camera as a projection: the same roll-free basis and field of view.
struct Projection {
  Eigen::Vector3d origin, forward, right, up;
  double tanHalfFov = 1, aspect = 1;
  int width = 1, height = 1;

  explicit Projection(const RenderCamera& camera, int w, int h) : width(w), height(h) {
    origin = camera.position;
    forward = camera.lookAt - camera.position;
    if (forward.squaredNorm() < 1e-18) forward = -Eigen::Vector3d::UnitZ();
    forward.normalize();
    right = forward.cross(Eigen::Vector3d::UnitY());
    if (right.squaredNorm() < 1e-12) right = Eigen::Vector3d::UnitX();
    right.normalize();
    up = right.cross(forward).normalized();
    const double fov = std::min(std::max(camera.verticalFovDeg, 1.0), 179.0);
    tanHalfFov = std::tan(fov * 3.14159265358979323846 / 360.0);
    aspect = static_cast<double>(w) / static_cast<double>(h);
  }
  double depth(const Eigen::Vector3d& p) const { return (p - origin).dot(forward); }
  // Pixel coordinates of a point in front of the camera (depth > 0).
  Eigen::Vector2d pixel(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = p - origin;
    const double z = d.dot(forward);
    const double ndcX = d.dot(right) / (z * tanHalfFov * aspect);
    const double ndcY = d.dot(up) / (z * tanHalfFov);
    return {(ndcX + 1.0) * 0.5 * width - 0.5, (1.0 - ndcY) * 0.5 * height - 0.5};
  }
};

void plot(Image& image, int x, int y, const OverlayColour& colour) {
  if (x < 0 || y < 0 || x >= image.width || y >= image.height) return;
  uint8_t* p = &image.rgb[(static_cast<size_t>(y) * image.width + x) * 3];
  p[0] = colour[0];
  p[1] = colour[1];
  p[2] = colour[2];
}

// Cuts the segment a-b to the image's rectangle (Liang-Barsky); false when nothing of it
// is inside. Keeps a point just past the near plane, far off the image, from costing
// millions of steps.
bool clipToImage(const Image& image, Eigen::Vector2d& a, Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() + 1.0, image.width - a.x(), a.y() + 1.0, image.height - a.y()};
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  const Eigen::Vector2d start = a;
  a = start + t0 * d;
  b = start + t1 * d;
  return true;
}

// A 2D segment, stepped one pixel at a time along its longer axis.
void drawSegment(Image& image, Eigen::Vector2d a, Eigen::Vector2d b, const OverlayColour& colour) {
  if (!a.allFinite() || !b.allFinite() || !clipToImage(image, a, b)) return;
  const int steps =
      static_cast<int>(std::ceil(std::max(std::abs(b.x() - a.x()), std::abs(b.y() - a.y()))));
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Vector2d p =
        steps ? Eigen::Vector2d(a + (b - a) * (static_cast<double>(i) / steps)) : a;
    plot(image, static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())), colour);
  }
}

}  // namespace

void DebugOverlay::line(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                        OverlayColour colour) {
  lines.push_back(OverlayLine{from, to, colour});
}

void DebugOverlay::polyline(const std::vector<Eigen::Vector3d>& points, OverlayColour colour) {
  for (size_t i = 1; i < points.size(); ++i) line(points[i - 1], points[i], colour);
}

void DebugOverlay::sphere(const Eigen::Vector3d& centre, double radius, OverlayColour colour,
                          int segments) {
  const double step = 2.0 * 3.14159265358979323846 / std::max(segments, 3);
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d u = Eigen::Vector3d::Unit((axis + 1) % 3);
    const Eigen::Vector3d v = Eigen::Vector3d::Unit((axis + 2) % 3);
    for (int s = 0; s < segments; ++s) {
      const double a = s * step, b = (s + 1) * step;
      line(centre + radius * (std::cos(a) * u + std::sin(a) * v),
           centre + radius * (std::cos(b) * u + std::sin(b) * v), colour);
    }
  }
}

void DebugOverlay::cross(const Eigen::Vector3d& point, double size, OverlayColour colour) {
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Vector3d d = size * Eigen::Vector3d::Unit(axis);
    line(point - d, point + d, colour);
  }
}

void drawOverlay(Image& image, const RenderCamera& camera, const DebugOverlay& overlay) {
  if (image.width <= 0 || image.height <= 0) return;
  const Projection projection(camera, image.width, image.height);
  for (const OverlayLine& l : overlay.lines) {
    Eigen::Vector3d a = l.from, b = l.to;
    const double da = projection.depth(a), db = projection.depth(b);
    if (da < kNearPlaneM && db < kNearPlaneM) continue;
    // Cut the part behind the near plane.
    if (da < kNearPlaneM) a = a + (b - a) * ((kNearPlaneM - da) / (db - da));
    if (db < kNearPlaneM) b = b + (a - b) * ((kNearPlaneM - db) / (da - db));
    drawSegment(image, projection.pixel(a), projection.pixel(b), l.colour);
  }
}

}  // namespace ctsamples
