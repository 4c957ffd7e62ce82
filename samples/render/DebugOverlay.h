/* SPDX-License-Identifier: MIT */
#pragma once
// Debug lines drawn over a rendered frame, as an engine's Debug.DrawLine draws them: on
// top of everything, one pixel wide, in the same camera as SceneRenderer::render. A line
// behind the camera is clipped at a near plane; nothing in the scene hides one.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "samples/render/SceneRenderer.h"

namespace ctsamples {

using OverlayColour = std::array<uint8_t, 3>;

struct OverlayLine {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  Eigen::Vector3d to = Eigen::Vector3d::Zero();
  OverlayColour colour{255, 255, 255};
};

struct DebugOverlay {
  std::vector<OverlayLine> lines;

  void line(const Eigen::Vector3d& from, const Eigen::Vector3d& to, OverlayColour colour);
  // A polyline through points.
  void polyline(const std::vector<Eigen::Vector3d>& points, OverlayColour colour);
  // Three axis-aligned circles of radius about centre, of segments each.
  void sphere(const Eigen::Vector3d& centre, double radius, OverlayColour colour,
              int segments = 32);
  // Three axis-aligned strokes of half-length size through point.
  void cross(const Eigen::Vector3d& point, double size, OverlayColour colour);
};

// Draws overlay's lines into image as camera (the one image was rendered with) sees them.
void drawOverlay(Image& image, const RenderCamera& camera, const DebugOverlay& overlay);

}  // namespace ctsamples
