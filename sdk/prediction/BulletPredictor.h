/* SPDX-License-Identifier: MIT */
#pragma once
// The built-in physics predictor (docs/DESIGN.md#prediction, paper section 4.1): the target is a
// capsule rigid body in a Bullet world that mirrors the snapshot's geometry, steered by
// the player's input and stepped over the horizon, so B(t) slides along walls, climbs
// ramps and falls off ledges the way the character would.
//
// What a prediction depends on: only its input and the snapshot. The triangle BVHs are
// cached between predictions (building them is the expensive part), but the dynamics
// state (broadphase pairs, contact manifolds, solver caches, the body itself) is created
// afresh for every prediction, so identical inputs give bit-identical B on any call.
//
// The geometry: every instance except those flagged kInstanceNotOccluder (the target's
// own mesh) is static, dynamic ones frozen at their snapshot pose. Each mesh gets one
// btBvhTriangleMeshShape in its own coordinates, built once and shared by all its
// instances. Bullet transforms are rigid, so an instance's full affine transform (scale,
// shear, mirroring) is not given to Bullet: it is applied to each triangle, in double,
// when the capsule's contacts are computed. Moving or rescaling an instance therefore
// rebuilds no BVH, only a tree over the instances' bounds.
//
// Bullet steps the capsule (integration, contact solver, continuous collision); the scene
// is one static collision object (BulletLevel.h) whose contacts with the capsule come from
// an exact capsule-triangle test of ours (CapsuleTriangle.h): with a few hundred
// instances, Bullet's per-object bookkeeping and its GJK test for each triangle would cost
// most of a prediction.
//
// The simulation runs in a frame centred on the target's start position: Bullet is
// single precision, and a world kilometres wide would otherwise cost the contacts near the
// target their millimetres.
//
// A scene with no collidable geometry at all (null snapshot, or only the target) is taken
// for geometry the host has not shared, not for a void: the target then moves in its
// horizontal plane without gravity (see BulletPredictorConfig::groundWithoutGeometry).
// Where geometry exists, a missing floor is a pit and the target falls.
//
// Bullet headers stay out of this header; the Bullet libraries are private to the core.

#include <cstddef>
#include <cstdint>
#include <memory>

#include "sdk/prediction/Predictor.h"

namespace cinetrack {

struct BulletPredictorConfig {
  // The character's collision capsule. Its bottom sits at the target position (the feet).
  double capsuleRadius = 0.3;
  double capsuleHeight = 1.8;  // total, both caps included; at least 2 * radius
  // How fast the horizontal velocity may change towards the steered one, m/s^2: a
  // character does not reach full speed or stop in an instant.
  double maxAcceleration = 20.0;
  double gravity = 9.81;  // m/s^2, along -Y
  // Longest physics step, s. Each plan interval dt is split into equal substeps no longer
  // than this, so samples fall exactly on substep boundaries.
  double maxSubstep = 1.0 / 120.0;
  // Cost guard for long horizons: substeps are lengthened to fit this many per
  // prediction; when even one substep per sample does not fit, the rest of the horizon
  // is extrapolated at the last simulated velocity and the prediction reports a fallback.
  int maxSubstepsPerPrediction = 12000;
  // With no collidable geometry, move without gravity instead of falling forever.
  bool groundWithoutGeometry = true;
};

// Non-finite values, a radius <= 0, a height below 2 * radius, a non-positive
// acceleration, a negative gravity, a substep outside (0, 1] s and a substep budget < 1
// are InvalidArgument, the message naming the field.
Status validateBulletPredictorConfig(const BulletPredictorConfig& config);

class BulletPredictor final : public Predictor {
 public:
  // An invalid config is reported by configStatus() and by every prediction.
  explicit BulletPredictor(const BulletPredictorConfig& config = {});
  ~BulletPredictor() override;
  BulletPredictor(const BulletPredictor&) = delete;
  BulletPredictor& operator=(const BulletPredictor&) = delete;

  const char* name() const override { return "bullet"; }

  const BulletPredictorConfig& config() const { return config_; }
  const Status& configStatus() const { return configStatus_; }

  // Cache figures, for tests and stats: triangle BVHs currently held (one per mesh in
  // use), and BVHs built since construction (a plan whose meshes did not change builds
  // none).
  size_t cachedBvhCount() const;
  uint64_t bvhBuildCount() const;

 protected:
  // Steering, each substep: the horizontal velocity moves by at most maxAcceleration *
  // substep towards the steered velocity, which is the horizontal part of
  // desiredVelocity (or of velocity when the player gives no input), turned about +Y by
  // yawRate * t. Gravity and the contacts own the vertical velocity. input.behavior is
  // not used: the velocities already say how fast the target walks or runs.
  //
  // A snapshot Scene could not have produced (an instance naming a missing mesh, indices
  // out of range, NaN vertices, a non-finite or singular transform) is InvalidArgument.
  Status run(const PredictionInput& input, const SceneSnapshot* scene, Prediction& out) override;

 private:
  struct Physics;  // the Bullet objects and the shape cache

  BulletPredictorConfig config_;
  Status configStatus_;
  std::unique_ptr<Physics> physics_;
};

}  // namespace cinetrack
