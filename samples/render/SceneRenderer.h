/* SPDX-License-Identifier: MIT */
#pragma once
// A small CPU renderer of what a camera sees in a sample scene, for the evaluation's
// frames and the demo: Embree primary rays over the scene's meshes (each mesh once, its
// instances placed by their transforms, so a moving scene costs a transform update rather
// than a rebuild), lambert shading with the instance colour, a sky and ground gradient
// where nothing is hit, and the tracked target drawn as an analytic red sphere. Where the
// scene hides the target its silhouette still shows, as a red tint and outline, so a
// frame says at a glance how occluded the target was.
//
// Independent of cinetrack's own ray backend: this is the sample's view of the world,
// built from the same SceneGeometry the evaluation judges the camera with.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "samples/common/SceneGeometry.h"

namespace ctsamples {

struct RenderCamera {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d lookAt = -Eigen::Vector3d::UnitZ();
  double verticalFovDeg = 60;
};

// 8-bit sRGB, rows from the top, three bytes per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

// render() may be called from several threads at once (it draws with several itself);
// updateTransforms() must not run while a render does.
class SceneRenderer {
 public:
  explicit SceneRenderer(const SceneGeometry& geometry);
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Takes the instances' current transforms (the dynamic simulation moves them). A
  // geometry whose meshes or instances differ from the one given at construction is
  // taken in full.
  void updateTransforms(const SceneGeometry& geometry);

  // The camera looks from position towards lookAt with +Y up and no roll (cinetrack's
  // pose convention). width and height are clamped to [1, 16384]; the target is the
  // sphere of targetRadius at targetCentre (nothing drawn for a radius <= 0).
  Image render(const RenderCamera& camera, const Eigen::Vector3d& targetCentre, double targetRadius,
               int width, int height) const;

  // False when Embree could not be set up; render() then draws the sky, the ground
  // gradient and the target only, and error() says why.
  bool ok() const;
  const std::string& error() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Writes image as an 8-bit RGB PNG. False (with nothing or a partial file left) when the
// image is empty or inconsistent or the file cannot be written.
bool writePng(const std::string& path, const Image& image);

}  // namespace ctsamples
