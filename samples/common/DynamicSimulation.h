#pragma once
// The dynamic scene's motion: a Bullet world of the sample's own (not the SDK's predictor)
// holding the static geometry, the falling boxes and the sliding objects, stepped at the
// scene's fixed physics rate. Every random choice comes from the scene's seed through
// SampleRandom, so every run, and so every camera system compared on the scene, sees
// exactly the same motion.
//
// The tracked target is not in this world: boxes fall through it rather than being
// pushed. Letting it push them would make the boxes' motion depend on the target's, which
// is the same in every run, but also on details of how the capsule is simulated; keeping
// it out makes the scene's motion a function of the seed alone.
//
// A sliding object is kinematic: it pushes boxes, nothing pushes it. Its collision shape
// is a box for boxes and the convex hull of its mesh otherwise.
//
// Single-threaded and stepped only by advance(), so two simulations of the same scene
// give bit-identical transforms after the same frames (and at any frame rate whose step
// is a whole number of physics steps, since the same physics steps are taken).

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/Result.h"
#include "samples/common/SceneLoader.h"

namespace ctsamples {

class DynamicSimulation {
 public:
  // A scene without moving parts gives a simulation with nothing to do.
  static Result<std::unique_ptr<DynamicSimulation>> create(const LoadedScene& scene);
  ~DynamicSimulation();
  DynamicSimulation(const DynamicSimulation&) = delete;
  DynamicSimulation& operator=(const DynamicSimulation&) = delete;

  // Advances by frameSeconds, which must be a whole number (>= 1) of physics steps
  // (1/60 s at the default 120 Hz is 2).
  Status advance(double frameSeconds);
  // Writes every moving instance's current transform into geometry and through
  // ct_scene_set_transform into ctScene, then commits it. Nothing to do for a static scene.
  Status publish(SceneGeometry& geometry, ct_scene ctScene) const;

  double time() const;  // seconds since the start
  uint64_t physicsSteps() const;
  double physicsStepSeconds() const;
  bool hasMotion() const;

  // The transform of every moving instance, in the order of geometry.instances.
  struct Pose {
    size_t instance;            // index in SceneGeometry::instances
    Eigen::Matrix4d transform;  // world from mesh
  };
  std::vector<Pose> poses() const;
  uint64_t throwCount() const;  // falling boxes thrown so far, the first throws included

 private:
  struct World;
  explicit DynamicSimulation(std::unique_ptr<World> world);
  std::unique_ptr<World> world_;
};

}  // namespace ctsamples
