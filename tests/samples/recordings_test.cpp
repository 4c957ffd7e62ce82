// SPDX-License-Identifier: MIT
// The tracker's output pinned down frame by frame: each shipped scene run in sync mode
// ("async": false, so plans run inside the update and the run is a function of the
// inputs alone) and every pose hashed. The hashes in tests/samples/recordings/ are the
// contract a refactoring of the tracker keeps: a change of one bit in any pose of any
// frame fails the test and names the first frame that differs. A change that means to
// alter the camera's path rewrites them with CINETRACK_WRITE_RECORDINGS=1. The same runs
// with the camera as a point (evaluation.camera_radius_m 0) keep their own hashes in
// recordings/point_camera/.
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
#include "tests/samples/SyncRun.h"

namespace ctsamples {
namespace {

constexpr const char* kRecordedConfig = R"({"threads": {"async": false}})";
// The camera as a point (evaluation.camera_radius_m 0): no clearance ray is cast and the
// sweeps end at the camera points, so these runs keep the poses of the tracker before
// the camera had a radius, hashed in recordings/point_camera/.
constexpr const char* kPointCameraConfig =
    R"({"threads": {"async": false}, "evaluation": {"camera_radius_m": 0}})";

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
std::vector<uint64_t> recordRun(const std::string& name, const char* config) {
  std::vector<uint64_t> hashes;
  test::runSyncScene(name, config, [&](int, const ct_camera_pose& pose, const SceneGeometry&) {
    hashes.push_back(poseHash(pose));
  });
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

void writeRecording(const std::string& path, const std::string& name, const char* config,
                    const std::vector<uint64_t>& hashes) {
  std::ofstream out(path);
  out << "# " << name << ", " << config << ", 60 Hz: FNV-1a of each frame's pose\n";
  char buffer[32];
  for (uint64_t h : hashes) {
    std::snprintf(buffer, sizeof buffer, "%016llx\n", static_cast<unsigned long long>(h));
    out << buffer;
  }
}

// config: kRecordedConfig, whose hashes are recordings/<scene>.txt, or
// kPointCameraConfig, recordings/point_camera/<scene>.txt.
void replay(const std::string& name, const char* config = kRecordedConfig) {
  const std::vector<uint64_t> run = recordRun(name, config);
  ASSERT_FALSE(run.empty());
  const bool pointCamera = std::strcmp(config, kPointCameraConfig) == 0;
  const std::string path = recordingPath(pointCamera ? "point_camera/" + name : name);
  if (std::getenv("CINETRACK_WRITE_RECORDINGS")) {
    writeRecording(path, name, config, run);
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

TEST(SyncRecordingsPointCamera, ToyMaze) {
  replay("toy_maze", kPointCameraConfig);
}
TEST(SyncRecordingsPointCamera, ColumnsGate) {
  replay("columns_gate", kPointCameraConfig);
}
TEST(SyncRecordingsPointCamera, Spheres) {
  replay("spheres", kPointCameraConfig);
}
TEST(SyncRecordingsPointCamera, Dynamic) {
  replay("dynamic", kPointCameraConfig);
}

}  // namespace
}  // namespace ctsamples
