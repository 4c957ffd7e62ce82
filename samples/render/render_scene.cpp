// SPDX-License-Identifier: MIT
// Renders one still of a scene file from a given camera: a quick look at a scene, and the
// renderer's check on the shipped scenes.
//
//   cinetrack_render_scene SCENE.json OUT.png [--camera x,y,z] [--look x,y,z]
//                          [--size WxH] [--fov DEG] [--time S]
//
// Without --camera it looks at the target's start from behind and above; --time advances
// a dynamic scene's simulation that long first.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "samples/common/DynamicSimulation.h"
#include "samples/common/SceneLoader.h"
#include "samples/render/SceneRenderer.h"

namespace {

bool parseVector(const char* text, Eigen::Vector3d& out) {
  double x, y, z;
  if (std::sscanf(text, "%lf,%lf,%lf", &x, &y, &z) != 3) return false;
  out = Eigen::Vector3d(x, y, z);
  return true;
}

int usage() {
  std::fprintf(stderr,
               "usage: cinetrack_render_scene SCENE.json OUT.png [--camera x,y,z] [--look x,y,z]\n"
               "                              [--size WxH] [--fov DEG] [--time S]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) return usage();
  const std::string scenePath = argv[1], outPath = argv[2];
  Eigen::Vector3d camera, look;
  bool haveCamera = false, haveLook = false;
  int width = 640, height = 360;
  double fov = 60, time = 0;
  for (int i = 3; i < argc; ++i) {
    const bool hasValue = i + 1 < argc;
    if (!std::strcmp(argv[i], "--camera") && hasValue) {
      haveCamera = parseVector(argv[++i], camera);
      if (!haveCamera) return usage();
    } else if (!std::strcmp(argv[i], "--look") && hasValue) {
      haveLook = parseVector(argv[++i], look);
      if (!haveLook) return usage();
    } else if (!std::strcmp(argv[i], "--size") && hasValue) {
      if (std::sscanf(argv[++i], "%dx%d", &width, &height) != 2) return usage();
    } else if (!std::strcmp(argv[i], "--fov") && hasValue) {
      fov = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--time") && hasValue) {
      time = std::atof(argv[++i]);
    } else {
      return usage();
    }
  }

  ctsamples::Result<ctsamples::SceneDescription> description = ctsamples::readSceneFile(scenePath);
  if (!description) {
    std::fprintf(stderr, "%s\n", description.error().c_str());
    return 1;
  }
  ctsamples::Result<ctsamples::SceneGeometry> geometry =
      ctsamples::buildSceneGeometry(description.value());
  if (!geometry) {
    std::fprintf(stderr, "%s\n", geometry.error().c_str());
    return 1;
  }
  ctsamples::LoadedScene loaded{description.value(), geometry.value()};
  if (time > 0) {
    auto simulation = ctsamples::DynamicSimulation::create(loaded);
    if (!simulation) {
      std::fprintf(stderr, "%s\n", simulation.error().c_str());
      return 1;
    }
    const double step = simulation.value()->physicsStepSeconds();
    for (double t = 0; t + 0.5 * step < time; t += step) simulation.value()->advance(step);
    for (const auto& pose : simulation.value()->poses())
      loaded.geometry.setTransform(pose.instance, pose.transform);
  }

  const Eigen::Vector3d feet = loaded.description.target.waypoints.front().position;
  const Eigen::Vector3d target = feet + Eigen::Vector3d(0, 1.2, 0);
  if (!haveLook) look = target;
  if (!haveCamera) {
    const Eigen::Vector3d next = loaded.description.target.waypoints[1].position;
    Eigen::Vector3d back = feet - next;
    back.y() = 0;
    back = back.norm() > 1e-9 ? back.normalized() : Eigen::Vector3d::UnitZ();
    camera = target + back * 4.0 + Eigen::Vector3d(0, 1.5, 0);
  }

  const ctsamples::SceneRenderer renderer(loaded.geometry);
  if (!renderer.ok()) {
    std::fprintf(stderr, "renderer: %s\n", renderer.error().c_str());
    return 1;
  }
  const ctsamples::Image image = renderer.render({camera, look, fov}, target, 0.4, width, height);
  if (!ctsamples::writePng(outPath, image)) {
    std::fprintf(stderr, "cannot write %s\n", outPath.c_str());
    return 1;
  }
  return 0;
}
