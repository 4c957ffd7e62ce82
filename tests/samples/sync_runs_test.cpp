// SPDX-License-Identifier: MIT
// Each shipped scene played once through the tracker from start to end in sync mode
// ("async": false, so plans run inside the update and the run is a function of the
// inputs alone) with every other key at its default, at the evaluation's 60 Hz, and
// three checks made on that one run (SyncRuns.*):
// - PoseHashReplay: every pose hashed against tests/samples/recordings/. The hashes are
//   the contract a refactoring of the tracker keeps: a change of one bit in any pose of
//   any frame fails the test and names the first frame that differs. A change that means
//   to alter the camera's path rewrites them with CINETRACK_WRITE_RECORDINGS=1.
// - RadiusKept: the camera's radius (evaluation.camera_radius_m, sdk/ray/CameraClearance.h).
//   Each frame's shown camera is measured against every static triangle of the scene by
//   brute force over the triangles (the SDK's point-triangle distance, unit-tested on its
//   own, independent of every ray the tracker casts) and must never come closer than the
//   radius. The closest approach to moving instances, which the plans only predict, is
//   printed for docs/CONFIG.md.
// - SaneRun: finite poses, the camera never inside a static instance (nor inside a moving
//   one in a static scene), the Bullet predictor, no failed plan, plans all along the run
//   and the target driver at the end of its path; the mean visibility of the target is
//   printed and recorded.
// With CINETRACK_SYNC_RUN_SECONDS set (the sanitizer tier), each run plays that many
// seconds of its scene and replays the prefix of its recording; the driver's arrival is
// then not checked.
// The config is fixed: the hashes are recorded for it. Experiments with other configs or
// frame rates belong to the evaluation runner (cinetrack_evaluate --config-json, --set).
// The same runs with the camera as a point (evaluation.camera_radius_m 0) replay their own
// hashes in recordings/point_camera/ (SyncRecordingsPointCamera.*, the hash check alone).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/PointInMesh.h"
#include "sdk/prediction/CapsuleTriangle.h"
#include "tests/samples/SyncRun.h"

namespace ctsamples {
namespace {

using test::classify;
using test::SyncFrame;
using test::SyncRunEnd;
using test::toVec3;

constexpr const char* kRecordedConfig = R"({"threads": {"async": false}})";
// The camera as a point (evaluation.camera_radius_m 0): no clearance ray is cast and the
// sweeps end at the camera points, so these runs keep the poses of the tracker without a
// camera radius, hashed in recordings/point_camera/.
constexpr const char* kPointCameraConfig =
    R"({"threads": {"async": false}, "evaluation": {"camera_radius_m": 0}})";

bool isFinitePose(const ct_camera_pose& pose) {
  const double* numbers[] = {pose.position, pose.orientation, pose.look_at};
  const int counts[] = {3, 4, 3};
  bool finite = std::isfinite(pose.visibility);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < counts[k]; ++i) finite = finite && std::isfinite(numbers[k][i]);
  return finite;
}

// ---- PoseHashReplay: every pose against the recorded hashes ------------------------------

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

// One hash per frame, in the order shown, against recordings/<scene>.txt for
// kRecordedConfig or recordings/point_camera/<scene>.txt for kPointCameraConfig; with
// CINETRACK_WRITE_RECORDINGS set, finish() writes the file instead. The dynamic scene's
// motion is its seed's.
class PoseHashReplay {
 public:
  PoseHashReplay(std::string name, const char* config)
      : name_(std::move(name)),
        config_(config),
        path_(std::string(CINETRACK_RECORDINGS_DIR) + "/" +
              (std::strcmp(config, kPointCameraConfig) == 0 ? "point_camera/" : "") + name_ +
              ".txt") {}

  void onFrame(const SyncFrame& frame) { hashes_.push_back(poseHash(frame.pose)); }

  // prefixOnly: the run was cut short by CINETRACK_SYNC_RUN_SECONDS, so it replays a
  // prefix of the recording and may not write one.
  void finish(bool prefixOnly) const {
    ASSERT_FALSE(hashes_.empty()) << name_ << ": no frame was hashed";
    if (std::getenv("CINETRACK_WRITE_RECORDINGS")) {
      ASSERT_FALSE(prefixOnly) << name_
                               << ": a recording is written from a whole run, without "
                                  "CINETRACK_SYNC_RUN_SECONDS";
      writeRecording(path_, name_, config_, hashes_);
      std::printf("%s: %zu hashes written to %s\n", name_.c_str(), hashes_.size(), path_.c_str());
      return;
    }
    const std::vector<uint64_t> recorded = readRecording(path_);
    const size_t common = std::min(hashes_.size(), recorded.size());
    for (size_t f = 0; f < common; ++f)
      if (hashes_[f] != recorded[f]) {
        ADD_FAILURE() << name_ << ": the pose of frame " << f << " differs from " << path_;
        return;
      }
    if (prefixOnly) {
      EXPECT_LE(hashes_.size(), recorded.size())
          << name_ << ": frames run against frames recorded in " << path_;
      std::printf("%s: the first %zu of %zu recorded frames replayed\n", name_.c_str(),
                  hashes_.size(), recorded.size());
      return;
    }
    EXPECT_EQ(hashes_.size(), recorded.size())
        << name_ << ": frames run against frames recorded in " << path_;
  }

 private:
  std::string name_;
  const char* config_;
  std::string path_;
  std::vector<uint64_t> hashes_;
};

// ---- RadiusKept: the shown camera against every static triangle -------------------------

using Triangle = std::array<Eigen::Vector3d, 3>;

// Default camera radius, metres (PlannerConfig's evaluation.cameraRadiusM).
constexpr double kDefaultRadiusM = 0.2;
// What float rounding of the camera point and of the rays' ends may take off the radius.
constexpr double kRoundingM = 1e-4;

double distanceToBox(const Eigen::Vector3d& p, const Aabb& box) {
  return (p.cwiseMax(box.min).cwiseMin(box.max) - p).norm();
}

// The distance from p to the nearest triangle of the instances for which pick(instance)
// holds, skipping an instance whose bounds lie farther than the best found.
template <typename Pick>
double nearestSurface(const SceneGeometry& geometry, const Eigen::Vector3d& p, Pick pick) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < geometry.instances.size(); ++i) {
    if (!pick(geometry.instances[i]) || distanceToBox(p, geometry.worldBounds(i)) >= best) continue;
    for (const Triangle& t : geometry.worldTriangles(i))
      best = std::min(best, (cinetrack::closestOnTriangle(p, t[0], t[1], t[2]) - p).norm());
  }
  return best;
}

// The closest approach of the shown camera to static and to moving geometry over the run;
// finish() fails when the static one is closer than the default radius.
class RadiusKept {
 public:
  explicit RadiusKept(std::string name) : name_(std::move(name)) {}

  void onFrame(const SyncFrame& frame) {
    if (!isFinitePose(frame.pose)) return;  // SaneRun reports it
    const Eigen::Vector3d camera = toVec3(frame.pose.position);
    const double still = nearestSurface(frame.geometry, camera,
                                        [](const GeometryInstance& g) { return !g.dynamic(); });
    const double moving = nearestSurface(frame.geometry, camera,
                                         [](const GeometryInstance& g) { return g.dynamic(); });
    if (still < staticM_) {
      staticM_ = still;
      staticFrame_ = frame.index;
    }
    if (moving < movingM_) {
      movingM_ = moving;
      movingFrame_ = frame.index;
    }
  }

  void finish() const {
    std::printf("%s: closest to static geometry %.4f m (frame %d), to moving %.4f m (frame %d)\n",
                name_.c_str(), staticM_, staticFrame_, movingM_, movingFrame_);
    ASSERT_GE(staticFrame_, 0) << name_ << ": no frame was measured";
    EXPECT_GE(staticM_, kDefaultRadiusM - kRoundingM)
        << name_ << ": the shown camera came closer than its radius to a static surface at frame "
        << staticFrame_;
  }

 private:
  std::string name_;
  double staticM_ = std::numeric_limits<double>::infinity();
  int staticFrame_ = -1;
  double movingM_ = std::numeric_limits<double>::infinity();
  int movingFrame_ = -1;
};

// ---- SaneRun: finite, never inside static geometry, the plans and the driver -------------

// The fraction of 64 rays from the camera reaching the target sphere (0 when the camera
// is within 0.7 m of its centre), as the evaluation measures it.
double probeVisibility(ct_scene scene, const Vec3& camera, const Vec3& centre) {
  if ((camera - centre).norm() < 0.7) return 0.0;
  std::vector<std::pair<Vec3, Vec3>> rays;
  for (int i = 0; i < 64; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / 64.0;
    const double radius = std::sqrt(1.0 - y * y);
    const double phi = 2.399963229728653 * i;
    rays.emplace_back(camera,
                      centre + 0.4 * Vec3(radius * std::cos(phi), y, radius * std::sin(phi)));
  }
  const std::vector<uint8_t> classes = classify(scene, rays);
  return static_cast<double>(std::count(classes.begin(), classes.end(), uint8_t{CT_RAY_VISIBLE})) /
         64.0;
}

// Fails each frame whose pose is not finite or whose camera is inside a static instance
// (the first few named by their time), and at the end a run whose tracker did not plan
// with the Bullet predictor all along without failing, whose driver did not arrive, or,
// in a static scene, whose camera was ever inside anything.
class SaneRun {
 public:
  explicit SaneRun(std::string name) : name_(std::move(name)) {}

  void onFrame(const SyncFrame& frame) {
    if (!isFinitePose(frame.pose)) {
      if (++nonFinite_ <= 3)
        ADD_FAILURE() << name_ << ", frame " << frame.index << " (t = " << frame.timeS
                      << " s): the camera pose is not finite";
      return;
    }
    const Vec3 camera = toVec3(frame.pose.position);
    if (const int inside =
            findInstanceContaining(frame.geometry, camera, InstanceFilter::StaticOnly);
        inside >= 0) {
      if (++insideStatic_ <= 5)
        ADD_FAILURE() << name_ << ", frame " << frame.index << " (t = " << frame.timeS
                      << " s): the camera at (" << camera.transpose() << ") is inside "
                      << frame.geometry.instances[static_cast<size_t>(inside)].name;
    } else if (findInstanceContaining(frame.geometry, camera) >= 0) {
      ++insideMoving_;  // a box fell on the camera, or the wall swept over it: a failure in a
                        // static scene alone
    }
    visibilitySum_ +=
        probeVisibility(frame.scene, camera, toVec3(frame.target.position) + Vec3(0, 1.2, 0));
  }

  void finish(const SyncRunEnd& end) const {
    ASSERT_TRUE(end.completed) << name_ << ": the run stopped early";
    ASSERT_GT(end.frames, 0) << name_ << ": no frame was run";
    EXPECT_EQ(end.stats.predictor, CT_PREDICTOR_BULLET) << name_;
    EXPECT_EQ(end.stats.failed_plans, 0u) << name_;
    EXPECT_GT(end.stats.plans, static_cast<uint64_t>(end.durationS * 3)) << name_;
    if (!end.prefixOnly) {
      EXPECT_TRUE(end.driverArrived) << name_;
    }
    EXPECT_EQ(nonFinite_, 0) << name_ << ": frames with a pose not finite";
    EXPECT_EQ(insideStatic_, 0) << name_ << ": frames with the camera inside static geometry";
    if (!end.dynamicScene) {
      EXPECT_EQ(insideMoving_, 0) << name_ << ": frames with the camera inside geometry";
    }
    const double meanVisibility = visibilitySum_ / end.frames;
    ::testing::Test::RecordProperty("mean_visibility", std::to_string(meanVisibility));
    std::printf(
        "%s: %d frames at 60 Hz, %llu plans (last %.1f ms), mean visibility %.3f, camera inside "
        "moving objects in %d frames\n",
        name_.c_str(), end.frames, static_cast<unsigned long long>(end.stats.plans),
        end.stats.last_plan_ms, meanVisibility, insideMoving_);
  }

 private:
  std::string name_;
  int nonFinite_ = 0;
  int insideStatic_ = 0;
  int insideMoving_ = 0;
  double visibilitySum_ = 0;
};

// ---- The runs ----------------------------------------------------------------------------

// The one run of a scene with the recorded config: replay hashes, radius kept, sane run.
void playScene(const std::string& name) {
  PoseHashReplay hashes(name, kRecordedConfig);
  RadiusKept radius(name);
  SaneRun sane(name);
  const SyncRunEnd end = test::runSyncScene(name, kRecordedConfig, [&](const SyncFrame& frame) {
    hashes.onFrame(frame);
    radius.onFrame(frame);
    sane.onFrame(frame);
  });
  hashes.finish(end.prefixOnly);
  radius.finish();
  sane.finish(end);
}

void replayPointCamera(const std::string& name) {
  PoseHashReplay hashes(name, kPointCameraConfig);
  const SyncRunEnd end = test::runSyncScene(name, kPointCameraConfig,
                                            [&](const SyncFrame& frame) { hashes.onFrame(frame); });
  hashes.finish(end.prefixOnly);
}

TEST(SyncRuns, ToyMaze) {
  playScene("toy_maze");
}
TEST(SyncRuns, ColumnsGate) {
  playScene("columns_gate");
}
TEST(SyncRuns, Spheres) {
  playScene("spheres");
}
TEST(SyncRuns, Dynamic) {
  playScene("dynamic");
}

TEST(SyncRecordingsPointCamera, ToyMaze) {
  replayPointCamera("toy_maze");
}
TEST(SyncRecordingsPointCamera, ColumnsGate) {
  replayPointCamera("columns_gate");
}
TEST(SyncRecordingsPointCamera, Spheres) {
  replayPointCamera("spheres");
}
TEST(SyncRecordingsPointCamera, Dynamic) {
  replayPointCamera("dynamic");
}

}  // namespace
}  // namespace ctsamples
