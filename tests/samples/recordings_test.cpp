// SPDX-License-Identifier: MIT
// The tracker's output pinned down frame by frame: each shipped scene run in sync mode
// ("async": false, so plans run inside the update and the run is a function of the
// inputs alone) and every pose hashed. The hashes in tests/samples/recordings/ are the
// contract a refactoring of the tracker keeps: a change of one bit in any pose of any
// frame fails the test and names the first frame that differs. A change that means to
// alter the camera's path rewrites them with CINETRACK_WRITE_RECORDINGS=1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/DynamicSimulation.h"
#include "samples/common/SceneLoader.h"
#include "samples/common/TargetDriver.h"
#include "tests/samples/CtWorld.h"

namespace ctsamples {
namespace {

using test::CtWorld;

constexpr double kFrameSeconds = 1.0 / 60.0;
constexpr const char* kRecordedConfig = R"({"threads": {"async": false}})";

// FNV-1a over the bytes of every double of the pose: equal hashes mean equal bits.
uint64_t poseHash(const ct_camera_pose& pose) {
  uint64_t hash = 1469598103934665603ull;
  auto mix = [&hash](const double* values, int count) {
    for (int i = 0; i < count; ++i) {
      unsigned char bytes[sizeof(double)];
      std::memcpy(bytes, &values[i], sizeof bytes);
      for (unsigned char b : bytes) hash = (hash ^ b) * 1099511628211ull;
    }
  };
  mix(pose.position, 3);
  mix(pose.orientation, 4);
  mix(pose.look_at, 3);
  mix(&pose.visibility, 1);
  return hash;
}

std::string recordingPath(const std::string& scene) {
  return std::string(CINETRACK_RECORDINGS_DIR) + "/" + scene + ".txt";
}

// One hash per frame, in the order shown. The dynamic scene's motion is its seed's.
std::vector<uint64_t> recordRun(const std::string& name) {
  std::vector<uint64_t> hashes;
  CtWorld world;
  Result<LoadedScene> loaded =
      loadSceneFile(std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/" + name + ".json", world.scene());
  if (!loaded) {
    ADD_FAILURE() << loaded.error();
    return hashes;
  }
  LoadedScene scene = std::move(loaded).value();
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene);
  if (!simulation) {
    ADD_FAILURE() << simulation.error();
    return hashes;
  }
  DynamicSimulation& sim = *simulation.value();
  Result<TargetDriver> driverResult = TargetDriver::create(scene.description.target, kFrameSeconds);
  if (!driverResult) {
    ADD_FAILURE() << driverResult.error();
    return hashes;
  }
  TargetDriver& driver = driverResult.value();

  ct_tracker tracker = nullptr;
  if (ct_tracker_create(world.scene(), kRecordedConfig, &tracker) != CT_OK) {
    ADD_FAILURE() << ct_last_error_message();
    return hashes;
  }
  const double* start =
      scene.description.cameraPosition ? scene.description.cameraPosition->data() : nullptr;
  EXPECT_EQ(ct_tracker_reset(tracker, &driver.state(), start), CT_OK) << ct_last_error_message();
  const int frames =
      static_cast<int>(std::ceil(scene.description.durationS / kFrameSeconds - 1e-9));
  for (int f = 0; f < frames; ++f) {
    const ct_target_state& target = driver.step();
    if (!sim.advance(kFrameSeconds) || !sim.publish(scene.geometry, world.scene())) {
      ADD_FAILURE() << "frame " << f << ": the scene's simulation failed";
      break;
    }
    ct_camera_pose pose;
    std::memset(&pose, 0, sizeof pose);
    pose.struct_size = sizeof pose;
    if (ct_tracker_update(tracker, kFrameSeconds, &target, &pose) != CT_OK) {
      ADD_FAILURE() << "frame " << f << ": " << ct_last_error_message();
      break;
    }
    hashes.push_back(poseHash(pose));
  }
  ct_tracker_destroy(tracker);
  return hashes;
}

std::vector<uint64_t> readRecording(const std::string& path) {
  std::vector<uint64_t> hashes;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') hashes.push_back(std::stoull(line, nullptr, 16));
  return hashes;
}

void writeRecording(const std::string& path, const std::string& name,
                    const std::vector<uint64_t>& hashes) {
  std::ofstream out(path);
  out << "# " << name << ", " << kRecordedConfig << ", 60 Hz: FNV-1a of each frame's pose\n";
  char buffer[32];
  for (uint64_t h : hashes) {
    std::snprintf(buffer, sizeof buffer, "%016llx\n", static_cast<unsigned long long>(h));
    out << buffer;
  }
}

void replay(const std::string& name) {
  const std::vector<uint64_t> run = recordRun(name);
  ASSERT_FALSE(run.empty());
  const std::string path = recordingPath(name);
  if (std::getenv("CINETRACK_WRITE_RECORDINGS")) {
    writeRecording(path, name, run);
    return;
  }
  const std::vector<uint64_t> recorded = readRecording(path);
  ASSERT_EQ(run.size(), recorded.size()) << path;
  for (size_t f = 0; f < run.size(); ++f)
    ASSERT_EQ(run[f], recorded[f]) << name << ": the pose of frame " << f << " differs";
}

TEST(SyncRecordings, ToyMaze) {
  replay("toy_maze");
}
TEST(SyncRecordings, ColumnsGate) {
  replay("columns_gate");
}
TEST(SyncRecordings, Spheres) {
  replay("spheres");
}
TEST(SyncRecordings, Dynamic) {
  replay("dynamic");
}

}  // namespace
}  // namespace ctsamples
