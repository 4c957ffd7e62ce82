// SPDX-License-Identifier: MIT
// Whole tracker runs where the target stands inside a closed mesh: the shown camera must
// stay out of it. Rays to the target cannot tell a camera inside the same mesh (they
// cross no face), so without the inside probe (sdk/ray/InsideProbe.h) the inside of the
// mesh is the one place the target looks visible from, and the planner and the view
// guard take the camera there.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack::test {
namespace {

constexpr double kDt = 1.0 / 60.0;

// Whether point lies inside the box that the unit box mesh (half extents 0.5) becomes
// under transform.
bool insideBox(const Mat4& transform, const Vec3& point) {
  const Vec3 local = transform.inverse().topLeftCorner<3, 4>() * point.homogeneous();
  return local.cwiseAbs().maxCoeff() < 0.5;
}

Mat4 axisAlignedBox(const Vec3& min, const Vec3& max) {
  Mat4 t = Mat4::Identity();
  t.topLeftCorner<3, 3>() = (max - min).asDiagonal();
  t.topRightCorner<3, 1>() = 0.5 * (min + max);
  return t;
}

std::unique_ptr<Tracker> makeTracker(BoxWorld& world, const PlannerConfig& config) {
  auto created = Tracker::create(world.scene(), config, std::make_shared<CpuTrackEvaluator>(),
                                 sharedTbbWorkerPool(2));
  EXPECT_TRUE(created.isOk()) << created.status().message();
  if (!created.isOk()) return nullptr;
  return std::move(created).value();
}

// A static 3 m box on a floor; the target walks into it along -Z, stands at its centre
// for 3 s and walks out the other side. Every frame the camera is shown inside the box
// is counted.
TEST(TrackerInside, TheCameraStaysOutOfAStaticBoxTheTargetStandsIn) {
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
  const Mat4 box = axisAlignedBox(Vec3(-1.5, 0, -9.5), Vec3(1.5, 3, -6.5));
  world.addBox(Vec3(-1.5, 0, -9.5), Vec3(1.5, 3, -6.5));
  world.commit();
  const PlannerConfig config = fastTestConfig();
  std::unique_ptr<Tracker> tracker = makeTracker(world, config);
  ASSERT_TRUE(tracker);

  // 1.5 m/s from z = 0 to the box's centre at z = -8 (5.3 s), 3 s standing there, then
  // on to z = -16 (5.3 s).
  const double speed = 1.5, walkIn = 8.0 / speed, stand = 3.0, walkOut = 8.0 / speed;
  auto targetAt = [&](double t) {
    TargetState s;
    double along = 0;
    bool moving = true;
    if (t < walkIn) {
      along = speed * t;
    } else if (t < walkIn + stand) {
      along = 8.0;
      moving = false;
    } else {
      along = std::min(16.0, 8.0 + speed * (t - walkIn - stand));
      moving = along < 16.0;
    }
    s.position = Vec3(0, 0, -along);
    s.velocity = moving ? Vec3(0, 0, -speed) : Vec3::Zero();
    s.desiredVelocity = s.velocity;
    return s;
  };
  ASSERT_TRUE(tracker->reset(targetAt(0), nullptr).isOk());
  int inside = 0, insideWhileTargetInside = 0, targetInside = 0;
  const int frames = static_cast<int>((walkIn + stand + walkOut) / kDt);
  for (int f = 1; f <= frames; ++f) {
    const TargetState target = targetAt(f * kDt);
    CameraPose pose;
    ASSERT_TRUE(tracker->update(kDt, target, pose).isOk());
    const bool targetIn = insideBox(box, target.position + config.target.offsetM);
    targetInside += targetIn;
    if (insideBox(box, pose.position)) {
      ++inside;
      insideWhileTargetInside += targetIn;
    }
  }
  std::printf(
      "frames: %d, target inside the box: %d, camera inside the box: %d (%d of them "
      "with the target inside)\n",
      frames, targetInside, inside, insideWhileTargetInside);
  RecordProperty("camera_inside_frames", std::to_string(inside));
  EXPECT_GE(targetInside, static_cast<int>(stand / kDt)) << "the scene must put the target inside";
  EXPECT_EQ(inside, 0);
}

// A 4 x 3 x 2 m box, DYNAMIC, with its velocity given to the scene, drives at 3 m/s
// across a target that stands still, square to the line from the target to the camera:
// for about a second the target is inside it. The box never reaches where the camera
// stands; only a camera that moves in (the planner or the view guard taking the one spot
// that sees the target) is inside it.
TEST(TrackerInside, TheCameraDoesNotEnterABoxDrivingOverTheTarget) {
  BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // floor
  world.commit();
  const PlannerConfig config = fastTestConfig();
  std::unique_ptr<Tracker> tracker = makeTracker(world, config);
  ASSERT_TRUE(tracker);
  TargetState target;  // stands at the origin
  ASSERT_TRUE(tracker->reset(target, nullptr).isOk());
  CameraPose pose;
  for (int f = 0; f < 60; ++f) ASSERT_TRUE(tracker->update(kDt, target, pose).isOk());

  // The box's axes: along its drive (square to the view, horizontal), up, and towards
  // the camera; 4 m long, 3 m tall, 2 m deep, centred on the target's line.
  Vec3 towardsCamera = pose.position - target.position;
  towardsCamera.y() = 0;
  ASSERT_GT(towardsCamera.norm(), 2.5) << "the camera must stand clear of the box's path";
  towardsCamera.normalize();
  const Vec3 drive = Vec3(0, 1, 0).cross(towardsCamera);
  const double speed = 3.0, startAlong = -10.0, endAlong = 10.0;
  auto boxAt = [&](double along) {
    Mat4 t = Mat4::Identity();
    t.block<3, 1>(0, 0) = 4.0 * drive;
    t.block<3, 1>(0, 1) = Vec3(0, 3.0, 0);
    t.block<3, 1>(0, 2) = 2.0 * towardsCamera;
    t.topRightCorner<3, 1>() = target.position + along * drive + Vec3(0, 1.52, 0);
    return t;
  };
  auto added = world.scene().addInstance(world.boxMesh(), boxAt(startAlong), kInstanceDynamic);
  ASSERT_TRUE(added.isOk()) << added.status().message();
  const InstanceId bus = added.value();

  int inside = 0, targetInside = 0, cameraInPath = 0;
  const int frames = static_cast<int>((endAlong - startAlong) / speed / kDt);
  for (int f = 0; f <= frames; ++f) {
    const Mat4 transform = boxAt(startAlong + speed * f * kDt);
    ASSERT_TRUE(world.scene().setTransform(bus, transform).isOk());
    ASSERT_TRUE(world.scene().setVelocity(bus, speed * drive, Vec3::Zero()).isOk());
    world.commit();
    ASSERT_TRUE(tracker->update(kDt, target, pose).isOk());
    targetInside += insideBox(transform, target.position + config.target.offsetM);
    inside += insideBox(transform, pose.position);
    // Where the camera stands relative to the box's path, to tell a box that ran the
    // camera over from a camera that moved in.
    const double depth = std::abs((pose.position - target.position).dot(towardsCamera));
    cameraInPath += depth < 1.0;
  }
  std::printf(
      "frames: %d, target inside the box: %d, camera inside the box: %d, camera within "
      "the box's path: %d\n",
      frames + 1, targetInside, inside, cameraInPath);
  RecordProperty("camera_inside_frames", std::to_string(inside));
  EXPECT_GE(targetInside, 30) << "the box must drive over the target";
  EXPECT_EQ(inside, 0);
}

}  // namespace
}  // namespace cinetrack::test
