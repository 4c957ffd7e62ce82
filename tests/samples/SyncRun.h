/* SPDX-License-Identifier: MIT */
#pragma once
// A shipped scene played through the tracker in sync mode at 60 Hz, as a host would: the
// scene loaded into a CtWorld, its simulation and target driver stepped each frame, and
// each frame's pose handed to onFrame with the target, the scene's geometry as it then
// stands and the ct_scene to query; what the run ends with (the tracker's statistics,
// whether the driver arrived) is returned for the checks made at the end. The sync-run
// tests (sync_runs_test.cpp) play each scene once through it and check every frame.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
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

// One updated frame, valid during the onFrame call.
struct SyncFrame {
  int index;                      // 0 for the first update
  double timeS;                   // the target driver's time after this frame's step
  const ct_target_state& target;  // what this frame's update was given
  const ct_camera_pose& pose;     // what it returned
  const SceneGeometry& geometry;  // moving instances where this frame's simulation put them
  ct_scene scene;                 // the scene the tracker plans in, for ray queries
};

// How a run ended. completed is false when it stopped early (a test failure is added).
struct SyncRunEnd {
  bool completed = false;
  bool prefixOnly = false;  // CINETRACK_SYNC_RUN_SECONDS cut the run short of the scene's end
  int frames = 0;           // frames updated
  double durationS = 0;     // seconds played
  bool dynamicScene = false;
  bool driverArrived = false;
  ct_tracker_stats stats{};  // the tracker's, after the last frame
};

// The seconds of each scene to play: the environment's CINETRACK_SYNC_RUN_SECONDS when it
// is a positive number below the scene's duration (the sanitizer tier plays a prefix of
// every scene, as a whole run there takes minutes), else the whole scene.
inline double syncRunSeconds(double sceneDurationS) {
  const char* text = std::getenv("CINETRACK_SYNC_RUN_SECONDS");
  if (text == nullptr || *text == '\0') return sceneDurationS;
  char* end = nullptr;
  const double seconds = std::strtod(text, &end);
  if (*end != '\0' || !(seconds > 0)) {
    ADD_FAILURE() << "CINETRACK_SYNC_RUN_SECONDS is '" << text << "', not a positive number";
    return sceneDurationS;
  }
  return std::min(seconds, sceneDurationS);
}

// Runs samples/scenes/<name>.json from its start with the tracker config given (a JSON
// object), to its end or for syncRunSeconds(); onFrame(const SyncFrame&) after each
// update. Failures are test failures.
template <typename OnFrame>
SyncRunEnd runSyncScene(const std::string& name, const char* config, OnFrame onFrame) {
  SyncRunEnd end;
  CtWorld world;
  Result<LoadedScene> loaded =
      loadSceneFile(std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/" + name + ".json", world.scene());
  if (!loaded) {
    ADD_FAILURE() << loaded.error();
    return end;
  }
  LoadedScene scene = std::move(loaded).value();
  end.durationS = syncRunSeconds(scene.description.durationS);
  end.prefixOnly = end.durationS < scene.description.durationS;
  end.dynamicScene = scene.description.isDynamic();
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene);
  if (!simulation) {
    ADD_FAILURE() << simulation.error();
    return end;
  }
  DynamicSimulation& sim = *simulation.value();
  Result<TargetDriver> driverResult =
      TargetDriver::create(scene.description.target, kSyncFrameSeconds);
  if (!driverResult) {
    ADD_FAILURE() << driverResult.error();
    return end;
  }
  TargetDriver& driver = driverResult.value();

  ct_tracker tracker = nullptr;
  if (ct_tracker_create(world.scene(), config, &tracker) != CT_OK) {
    ADD_FAILURE() << ct_last_error_message();
    return end;
  }
  const double* start =
      scene.description.cameraPosition ? scene.description.cameraPosition->data() : nullptr;
  EXPECT_EQ(ct_tracker_reset(tracker, &driver.state(), start), CT_OK) << ct_last_error_message();
  const int frames = static_cast<int>(std::ceil(end.durationS / kSyncFrameSeconds - 1e-9));
  end.completed = true;
  for (int f = 0; f < frames; ++f) {
    const ct_target_state& target = driver.step();
    if (!sim.advance(kSyncFrameSeconds) || !sim.publish(scene.geometry, world.scene())) {
      ADD_FAILURE() << name << ", frame " << f << ": the scene's simulation failed";
      end.completed = false;
      break;
    }
    ct_camera_pose pose;
    std::memset(&pose, 0, sizeof pose);
    pose.struct_size = sizeof pose;
    if (ct_tracker_update(tracker, kSyncFrameSeconds, &target, &pose) != CT_OK) {
      ADD_FAILURE() << name << ", frame " << f << ": " << ct_last_error_message();
      end.completed = false;
      break;
    }
    ++end.frames;
    onFrame(SyncFrame{f, driver.time(), target, pose,
                      static_cast<const SceneGeometry&>(scene.geometry), world.scene()});
  }
  end.driverArrived = driver.arrived();
  std::memset(&end.stats, 0, sizeof end.stats);
  end.stats.struct_size = sizeof end.stats;
  EXPECT_EQ(ct_tracker_get_stats(tracker, &end.stats), CT_OK) << ct_last_error_message();
  ct_tracker_destroy(tracker);
  return end;
}

}  // namespace ctsamples::test
