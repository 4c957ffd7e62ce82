/* SPDX-License-Identifier: MIT */
#pragma once
// A shipped scene played through the tracker in sync mode at 60 Hz, as a host would: the
// scene loaded into a CtWorld, its simulation and target driver stepped each frame, and
// the pose of each frame handed to onFrame with the scene's geometry as it then stands.
// What the recordings test and the camera-radius test share.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>

#include "cinetrack/cinetrack.h"
#include "samples/common/DynamicSimulation.h"
#include "samples/common/SceneLoader.h"
#include "samples/common/TargetDriver.h"
#include "tests/samples/CtWorld.h"

namespace ctsamples::test {

constexpr double kSyncFrameSeconds = 1.0 / 60.0;

// Runs samples/scenes/<name>.json from start to end with the tracker config given (a JSON
// object); onFrame(frame, pose, geometry) after each update. Failures are test failures.
template <typename OnFrame>
void runSyncScene(const std::string& name, const char* config, OnFrame onFrame) {
  CtWorld world;
  Result<LoadedScene> loaded =
      loadSceneFile(std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/" + name + ".json", world.scene());
  if (!loaded) {
    ADD_FAILURE() << loaded.error();
    return;
  }
  LoadedScene scene = std::move(loaded).value();
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene);
  if (!simulation) {
    ADD_FAILURE() << simulation.error();
    return;
  }
  DynamicSimulation& sim = *simulation.value();
  Result<TargetDriver> driverResult =
      TargetDriver::create(scene.description.target, kSyncFrameSeconds);
  if (!driverResult) {
    ADD_FAILURE() << driverResult.error();
    return;
  }
  TargetDriver& driver = driverResult.value();

  ct_tracker tracker = nullptr;
  if (ct_tracker_create(world.scene(), config, &tracker) != CT_OK) {
    ADD_FAILURE() << ct_last_error_message();
    return;
  }
  const double* start =
      scene.description.cameraPosition ? scene.description.cameraPosition->data() : nullptr;
  EXPECT_EQ(ct_tracker_reset(tracker, &driver.state(), start), CT_OK) << ct_last_error_message();
  const int frames =
      static_cast<int>(std::ceil(scene.description.durationS / kSyncFrameSeconds - 1e-9));
  for (int f = 0; f < frames; ++f) {
    const ct_target_state& target = driver.step();
    if (!sim.advance(kSyncFrameSeconds) || !sim.publish(scene.geometry, world.scene())) {
      ADD_FAILURE() << "frame " << f << ": the scene's simulation failed";
      break;
    }
    ct_camera_pose pose;
    std::memset(&pose, 0, sizeof pose);
    pose.struct_size = sizeof pose;
    if (ct_tracker_update(tracker, kSyncFrameSeconds, &target, &pose) != CT_OK) {
      ADD_FAILURE() << "frame " << f << ": " << ct_last_error_message();
      break;
    }
    onFrame(f, pose, static_cast<const SceneGeometry&>(scene.geometry));
  }
  ct_tracker_destroy(tracker);
}

}  // namespace ctsamples::test
