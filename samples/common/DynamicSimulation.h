/* SPDX-License-Identifier: MIT */
#pragma once
// The dynamic scene's motion: a Bullet world of the sample's own (not the SDK's predictor)
// holding the static geometry, the falling boxes and the sliding objects, stepped at the
// scene's fixed physics rate. Every random choice comes from the scene's seed through
// SampleRandom, so every run, and so every camera system compared on the scene, sees
// exactly the same motion.
//
// The tracked target can be given a body (AvatarBody): a kinematic capsule that follows
// the replayed path, pushes boxes and is pushed by nothing, so boxes bounce off the
// avatar instead of passing through it. The motion is then a function of the seed and
// the path, both the same for every camera system. Without a body, boxes that land on the
// path sit around the target as it walks through them: part of the target sphere is
// inside a box, and no camera anywhere can see that part (in the evaluation's dynamic
// scene this made up most of every system's partial-occlusion time).
//
// A sliding object or a path mover is kinematic: it pushes boxes, nothing pushes it. Its
// collision shape is a box for boxes and the convex hull of its mesh otherwise.
//
// Single-threaded and stepped only by advance(), so two simulations of the same scene
// give bit-identical transforms after the same frames (and at any frame rate whose step
// is a whole number of physics steps, since the same physics steps are taken).

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/Result.h"
#include "samples/common/SceneLoader.h"

namespace ctsamples {

class DynamicSimulation {
 public:
  // The avatar's body: its top hemisphere is the target sphere (radius, centre
  // centreHeight above the feet), its bottom one stands on the feet.
  struct AvatarBody {
    double radius = 0.4;
    double centreHeight = 1.2;
    Eigen::Vector3d feet = Eigen::Vector3d::Zero();  // where it starts
  };

  // A scene without moving parts gives a simulation with nothing to do. Without an
  // avatar, nothing stands for the target in the world.
  static Result<std::unique_ptr<DynamicSimulation>> create(
      const LoadedScene& scene, const std::optional<AvatarBody>& avatar = std::nullopt);
  ~DynamicSimulation();
  DynamicSimulation(const DynamicSimulation&) = delete;
  DynamicSimulation& operator=(const DynamicSimulation&) = delete;

  // Advances by frameSeconds, which must be a whole number (>= 1) of physics steps
  // (1/60 s at the default 120 Hz is 2).
  // With an avatar, its feet move in a straight line from where they were to the last
  // moveAvatarTo() over the frame's physics steps.
  Status advance(double frameSeconds);
  // Where the avatar's feet are at the end of the next advance(). Nothing to do without
  // an avatar.
  void moveAvatarTo(const Eigen::Vector3d& feet);
  // Writes every moving instance's current transform into geometry and through
  // ct_scene_set_transform into ctScene, with its velocity through
  // ct_scene_set_instance_velocity (as an engine would hand over its rigid bodies'
  // velocities), then commits it. Nothing to do for a static scene.
  Status publish(SceneGeometry& geometry, ct_scene ctScene) const;

  double time() const;  // seconds since the start
  uint64_t physicsSteps() const;
  double physicsStepSeconds() const;
  bool hasMotion() const;

  // The transform of every moving instance, in the order of geometry.instances.
  struct Pose {
    size_t instance;            // index in SceneGeometry::instances
    Eigen::Matrix4d transform;  // world from mesh
    Eigen::Vector3d linearVelocity = Eigen::Vector3d::Zero();   // m/s
    Eigen::Vector3d angularVelocity = Eigen::Vector3d::Zero();  // rad/s, about the origin
  };
  std::vector<Pose> poses() const;
  uint64_t throwCount() const;  // falling boxes thrown so far, the first throws included

 private:
  struct World;
  explicit DynamicSimulation(std::unique_ptr<World> world);
  std::unique_ptr<World> world_;
};

}  // namespace ctsamples
