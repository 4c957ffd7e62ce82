/* SPDX-License-Identifier: MIT */
#pragma once
// One of the shipped scenes (samples/scenes/*.json) inside an sdk Scene, for programs
// that drive a Tracker or an evaluator directly rather than through the C ABI: the
// benchmarks and the pruning replay test. The samples' own loader reads and builds the
// geometry and moves the dynamic scene; this copies it into the Scene and, every
// frame, copies the moved transforms and commits. Header-only, so that a benchmark or
// test group that links cinetrack_samples_common can use it without a library of its own.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "samples/common/DynamicSimulation.h"
#include "samples/common/SceneLoader.h"
#include "samples/common/TargetDriver.h"
#include "sdk/ray/RayBackend.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracker/Tracker.h"

namespace cinetrack::test {

class SampleSceneMirror {
 public:
  // file: a path, or a bare name looked up in the shipped scenes' folder. frameSeconds:
  // the step of advance() and of the target's driver. Null with `error` set on failure.
  static std::unique_ptr<SampleSceneMirror> load(const std::string& file,
                                                 std::unique_ptr<RayBackend> backend,
                                                 double frameSeconds, std::string& error) {
    const std::string path = file.find('/') == std::string::npos
                                 ? std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/" + file
                                 : file;
    auto description = ctsamples::readSceneFile(path);
    if (!description) return fail(error, description.error());
    auto geometry = ctsamples::buildSceneGeometry(description.value());
    if (!geometry) return fail(error, geometry.error());
    auto driver = ctsamples::TargetDriver::create(description.value().target, frameSeconds);
    if (!driver) return fail(error, driver.error());

    std::unique_ptr<SampleSceneMirror> mirror(new SampleSceneMirror(
        std::move(backend), {std::move(description).value(), std::move(geometry).value()},
        std::move(driver).value(), frameSeconds));
    if (!mirror->upload(error)) return nullptr;
    if (mirror->loaded_.description.isDynamic()) {
      auto simulation = ctsamples::DynamicSimulation::create(mirror->loaded_);
      if (!simulation) return fail(error, simulation.error());
      mirror->simulation_ = std::move(simulation).value();
    }
    return mirror;
  }

  Scene& scene() { return *scene_; }
  const ctsamples::SceneDescription& description() const { return loaded_.description; }
  size_t triangleCount() const { return loaded_.geometry.triangleCount(); }

  // The target now (before the first advance(): at the start of its path).
  TargetState target() const { return toTargetState(driver_.state()); }

  // One frame on: the target's driver and the scene's motion step, moved instances are
  // copied over and the scene committed. False with `error` set if the simulation fails.
  bool advance(std::string& error) {
    driver_.step();
    if (!simulation_) return true;
    if (auto s = simulation_->advance(frameSeconds_); !s) {
      error = s.message();
      return false;
    }
    for (const ctsamples::DynamicSimulation::Pose& pose : simulation_->poses())
      if (Status s = scene_->setTransform(instanceIds_[pose.instance], pose.transform); !s) {
        error = s.message();
        return false;
      }
    if (Status s = scene_->commit(); !s) {
      error = s.message();
      return false;
    }
    return true;
  }

  static TargetState toTargetState(const ct_target_state& in) {
    TargetState out;
    out.position = Vec3(in.position[0], in.position[1], in.position[2]);
    out.velocity = Vec3(in.velocity[0], in.velocity[1], in.velocity[2]);
    out.desiredVelocity =
        Vec3(in.desired_velocity[0], in.desired_velocity[1], in.desired_velocity[2]);
    out.yawRate = in.yaw_rate;
    out.behavior = in.behavior;
    return out;
  }

 private:
  SampleSceneMirror(std::unique_ptr<RayBackend> backend, ctsamples::LoadedScene loaded,
                    ctsamples::TargetDriver driver, double frameSeconds)
      : scene_(std::make_unique<Scene>(std::move(backend))),
        loaded_(std::move(loaded)),
        driver_(std::move(driver)),
        frameSeconds_(frameSeconds) {}

  static std::unique_ptr<SampleSceneMirror> fail(std::string& error, const std::string& message) {
    error = message;
    return nullptr;
  }

  bool upload(std::string& error) {
    std::vector<MeshId> meshIds;
    for (const ctsamples::GeometryMesh& mesh : loaded_.geometry.meshes) {
      std::vector<float> xyz;
      xyz.reserve(3 * mesh.data.vertices.size());
      for (const Eigen::Vector3d& v : mesh.data.vertices)
        for (int a = 0; a < 3; ++a) xyz.push_back(static_cast<float>(v[a]));
      auto id = scene_->addMesh(xyz.data(), mesh.data.vertices.size(), mesh.data.indices.data(),
                                mesh.data.triangleCount());
      if (!id) {
        error = id.status().message();
        return false;
      }
      meshIds.push_back(id.value());
    }
    for (const ctsamples::GeometryInstance& instance : loaded_.geometry.instances) {
      auto id = scene_->addInstance(meshIds[instance.mesh], instance.transform,
                                    instance.dynamic() ? kInstanceDynamic : 0u);
      if (!id) {
        error = id.status().message();
        return false;
      }
      instanceIds_.push_back(id.value());
    }
    if (Status s = scene_->commit(); !s) {
      error = s.message();
      return false;
    }
    return true;
  }

  std::unique_ptr<Scene> scene_;
  ctsamples::LoadedScene loaded_;
  ctsamples::TargetDriver driver_;
  double frameSeconds_;
  std::unique_ptr<ctsamples::DynamicSimulation> simulation_;
  std::vector<InstanceId> instanceIds_;
};

}  // namespace cinetrack::test
