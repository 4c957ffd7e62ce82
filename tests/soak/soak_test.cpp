// SPDX-License-Identifier: MIT
// The soak: a long run in the dynamic scene, driven through the C ABI the way a host
// drives it, in simulated time (fixed 60 Hz steps, no sleeping, plans inline with
// "threads": {"async": false} so simulated time and plans stay in step).
//
// Every frame the scene's own simulation moves its boxes and its sliding wall, and the
// host adds one piece of debris (a mesh of its own and a dynamic instance of it), moves
// every piece alive and removes the oldest, so meshes and instances churn all run long.
// Now and then a box is dropped around the camera (its track is then inside geometry; the
// view guard shows the camera outside the box at once) and the target is teleported to
// another point of its path; the host then calls ct_tracker_reset, as
// docs/INTEGRATION.md asks.
//
// Checked: memory flat after warm-up (resident set from /proc/self/statm), every pose
// finite, a camera found inside geometry answered by a plan within one re-plan interval
// and out of the geometry within one plan's horizon, the camera back within the distance
// range within one plan after a teleport, never more than 100 m from the target, no
// failed plan.
//
// Soak.DynamicSceneRun takes its length from the environment (scripts/soak.sh sets the
// full form):
//   CINETRACK_SOAK_SECONDS   simulated seconds (default 150: the CI form)
//   CINETRACK_SOAK_TRACKS    tracks per plan (default 200: the CI form's reduced count)
//   CINETRACK_SOAK_REPORT    a file to write the figures to as JSON (default: none)
//   CINETRACK_SOAK_UNANNOUNCED_TELEPORTS=1   do not call ct_tracker_reset on a teleport
// Soak.UnannouncedTeleportsShortRun is a fixed short run in which the host never calls
// ct_tracker_reset (the tracker's schedule.teleport_distance_m must notice every jump), long
// enough for the timed jump at 53 s and the path's restart after it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/DynamicSimulation.h"
#include "samples/common/PointInMesh.h"
#include "samples/common/PrimitiveMeshes.h"
#include "samples/common/SampleRandom.h"
#include "samples/common/SceneLoader.h"
#include "samples/common/TargetDriver.h"

#if defined(__SANITIZE_ADDRESS__)
#define CINETRACK_SOAK_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define CINETRACK_SOAK_UNDER_ASAN 1
#endif
#endif

namespace {

using Eigen::Matrix4d;
using Eigen::Vector3d;

constexpr double kFrame = 1.0 / 60.0;
constexpr double kHorizonS = 5.0;          // the config's tracks.horizon_s (the default)
constexpr double kReplanIntervalS = 0.25;  // the config's schedule.interval_s (the default)
constexpr double kDistanceMin = 2.0, kDistanceMax = 8.0;
constexpr double kTeleportEveryS = 53.0;      // prime to the path's length: varied jump points
constexpr double kCameraTrapEveryS = 31.0;    // a box dropped around the camera
constexpr double kCameraTrapLifetimeS = 6.0;  // then removed
constexpr size_t kDebrisAlive = 16;
constexpr double kWarmUpShare = 0.25;  // of the run, at least kMinWarmUpS
constexpr double kMinWarmUpS = 30.0;
constexpr double kRunawayM = 100.0;  // the farthest the camera may be from the target
constexpr double kTeleportDistanceM =
    24.0;                                // the config's schedule.teleport_distance_m (the default)
constexpr double kCiGrowthLimit = 0.20;  // the CI form's bound; the goal is 5 %

double envNumber(const char* name, double fallback) {
  const char* text = std::getenv(name);
  if (!text || !*text) return fallback;
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  return (end && *end == '\0' && std::isfinite(value) && value > 0) ? value : fallback;
}

double residentMiB() {
  std::ifstream statm("/proc/self/statm");
  long pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) /
         (1024.0 * 1024.0);
}

#define CT_ASSERT_OK(call)                                                        \
  do {                                                                            \
    const ct_status status_ = (call);                                             \
    ASSERT_EQ(status_, CT_OK) << #call << ": " << ct_status_name(status_) << ": " \
                              << ct_last_error_message();                         \
  } while (0)

// A box the host owns outright: its own mesh and one dynamic instance of it.
struct Debris {
  uint32_t mesh = 0;
  uint32_t instance = 0;
  Matrix4d transform = Matrix4d::Identity();  // world from the unit cube
  Vector3d velocity = Vector3d::Zero();
  double removeAt = 1e300;  // camera traps only: simulated time of removal

  bool contains(const Vector3d& p) const {
    const Vector3d local = (transform.inverse() * p.homogeneous()).head<3>();
    return local.cwiseAbs().maxCoeff() < 0.5;
  }
};

Matrix4d boxTransform(const Vector3d& centre, const Vector3d& size, double yaw) {
  Matrix4d m = Matrix4d::Identity();
  m.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(yaw, Vector3d::UnitY()).toRotationMatrix() * size.asDiagonal();
  m.topRightCorner<3, 1>() = centre;
  return m;
}

struct Figures {
  double simulatedS = 0;
  uint64_t frames = 0;
  int tracks = 0;
  double wallS = 0;
  double rssWarmMiB = 0, rssMaxAfterWarmMiB = 0, rssEndMiB = 0, rssGrowth = 0;
  uint64_t plans = 0, failedPlans = 0, droppedPlans = 0;
  uint64_t debrisAdded = 0;
  int cameraTraps = 0;
  int insideEpisodes = 0;
  double worstInsideToPlanS = 0, worstInsideDurationS = 0;
  int teleports = 0;
  double longestJumpM = 0;
  uint64_t teleportCuts = 0;     // the tracker's own
  int jumpsOverCutDistance = 0;  // teleports longer than schedule.teleport_distance_m
  int cutsWithoutJump = 0;       // cuts with no jump awaiting recovery
  int teleportsOverOneHorizon = 0;
  double worstTeleportRecoveryS = 0;
  int violations = 0;
  int nonFinitePoses = 0;
  double farthestFromTargetM = 0;
};

void writeReport(const std::string& path, const Figures& f) {
  std::ofstream out(path);
  out << "{\n"
      << "  \"simulated_s\": " << f.simulatedS << ",\n  \"frames\": " << f.frames
      << ",\n  \"tracks\": " << f.tracks << ",\n  \"wall_s\": " << f.wallS
      << ",\n  \"rss_warm_mib\": " << f.rssWarmMiB
      << ",\n  \"rss_max_after_warm_mib\": " << f.rssMaxAfterWarmMiB
      << ",\n  \"rss_end_mib\": " << f.rssEndMiB << ",\n  \"rss_growth\": " << f.rssGrowth
      << ",\n  \"plans\": " << f.plans << ",\n  \"failed_plans\": " << f.failedPlans
      << ",\n  \"dropped_plans\": " << f.droppedPlans << ",\n  \"debris_added\": " << f.debrisAdded
      << ",\n  \"camera_traps\": " << f.cameraTraps
      << ",\n  \"inside_episodes\": " << f.insideEpisodes
      << ",\n  \"worst_inside_to_plan_s\": " << f.worstInsideToPlanS
      << ",\n  \"worst_inside_duration_s\": " << f.worstInsideDurationS
      << ",\n  \"teleports\": " << f.teleports << ",\n  \"longest_jump_m\": " << f.longestJumpM
      << ",\n  \"teleport_cuts\": " << f.teleportCuts
      << ",\n  \"jumps_over_cut_distance\": " << f.jumpsOverCutDistance
      << ",\n  \"cuts_without_jump\": " << f.cutsWithoutJump
      << ",\n  \"worst_teleport_recovery_s\": " << f.worstTeleportRecoveryS
      << ",\n  \"teleports_over_one_horizon\": " << f.teleportsOverOneHorizon
      << ",\n  \"violations\": " << f.violations
      << ",\n  \"non_finite_poses\": " << f.nonFinitePoses
      << ",\n  \"farthest_from_target_m\": " << f.farthestFromTargetM << "\n}\n";
}

struct SoakOptions {
  double runS = 150;
  int tracks = 200;
  bool unannouncedTeleports = false;
  std::string report;  // a file for the figures as JSON; empty: none
};

class Soak : public ::testing::Test {
 protected:
  void TearDown() override {
    ct_tracker_destroy(tracker_);
    ct_scene_destroy(scene_);
    ct_context_destroy(context_);
  }
  void run(const SoakOptions& options);

  ct_context context_ = nullptr;
  ct_scene scene_ = nullptr;
  ct_tracker tracker_ = nullptr;
};

TEST_F(Soak, DynamicSceneRun) {
  SoakOptions options;
  options.runS = envNumber("CINETRACK_SOAK_SECONDS", options.runS);
  options.tracks = static_cast<int>(envNumber("CINETRACK_SOAK_TRACKS", options.tracks));
  options.unannouncedTeleports = envNumber("CINETRACK_SOAK_UNANNOUNCED_TELEPORTS", 0.0) > 0;
  if (const char* report = std::getenv("CINETRACK_SOAK_REPORT")) options.report = report;
  run(options);
}

TEST_F(Soak, UnannouncedTeleportsShortRun) {
  SoakOptions options;
  options.runS = 75;     // the jump at 53 s and the path's restart (46 m) after it
  options.tracks = 100;  // fewer tracks made the camera run away before the detector
  options.unannouncedTeleports = true;
  run(options);
}

void Soak::run(const SoakOptions& options) {
  using namespace ctsamples;
  const double runS = options.runS;
  const bool unannouncedTeleports = options.unannouncedTeleports;
  const int tracks = options.tracks;
  const auto wallStart = std::chrono::steady_clock::now();

  ct_context_desc desc{};
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  CT_ASSERT_OK(ct_context_create(&desc, &context_));
  CT_ASSERT_OK(ct_scene_create(context_, &scene_));
  Result<LoadedScene> loaded =
      loadSceneFile(std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/dynamic.json", scene_);
  ASSERT_TRUE(loaded) << loaded.error();
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(loaded.value());
  ASSERT_TRUE(simulation) << simulation.error();
  const TargetPath& path = loaded->description.target;
  Result<TargetDriver> driver = TargetDriver::create(path, kFrame);
  ASSERT_TRUE(driver) << driver.error();
  const double pathS = driver->timeline().duration();

  const std::string config =
      "{\"threads\": {\"async\": false}, \"tracks\": {\"count\": " + std::to_string(tracks) + "}}";
  CT_ASSERT_OK(ct_tracker_create(scene_, config.c_str(), &tracker_));

  const MeshData cube = makeUnitBox();
  std::vector<float> cubeXyz;
  for (const Vector3d& v : cube.vertices)
    cubeXyz.insert(cubeXyz.end(), {static_cast<float>(v.x()), static_cast<float>(v.y()),
                                   static_cast<float>(v.z())});
  auto addDebris = [&](Debris& d) -> ct_status {
    if (ct_status s = ct_scene_add_mesh(
            scene_, cubeXyz.data(), static_cast<uint32_t>(cube.vertices.size()),
            cube.indices.data(), static_cast<uint32_t>(cube.triangleCount()), &d.mesh);
        s != CT_OK)
      return s;
    return ct_scene_add_instance(scene_, d.mesh, d.transform.data(), CT_INSTANCE_DYNAMIC,
                                 &d.instance);
  };
  auto removeDebris = [&](const Debris& d) -> ct_status {
    if (ct_status s = ct_scene_remove_instance(scene_, d.instance); s != CT_OK) return s;
    return ct_scene_remove_mesh(scene_, d.mesh);
  };

  SampleRandom random(20260913, 1);
  std::deque<Debris> debris;
  std::vector<Debris> traps;
  Figures figures;
  // Failures inside the loop are counted, not fatal, so a long run still reports its figures.
  auto violation = [&](const char* what, double since) {
    if (figures.violations++ < 10) ADD_FAILURE() << what << " (since t = " << since << " s)";
  };
  figures.tracks = tracks;

  // The target: the recorded path, looped, plus jumps along it at each teleport.
  double pathTime = 0;
  Vector3d previousTargetPosition = Vector3d::Zero();
  double nextTeleport = kTeleportEveryS;
  double nextTrap = kCameraTrapEveryS * 0.5;
  double teleportAt = -1;   // awaiting recovery since then
  double insideSince = -1;  // the camera is inside geometry since then
  uint64_t plansAtInside = 0;
  double planAfterInside = -1;
  const double warmUpS = std::max(kMinWarmUpS, kWarmUpShare * runS);
  bool warm = false;

  ct_camera_pose pose{};
  pose.struct_size = sizeof pose;
  ct_tracker_stats stats{};
  stats.struct_size = sizeof stats;
  uint64_t plansBefore = 0, failedBefore = 0, droppedBefore = 0;  // counted before resets
  uint64_t cutsBefore = 0;

  const uint64_t frames = static_cast<uint64_t>(std::llround(runS / kFrame));
  for (uint64_t frame = 1; frame <= frames; ++frame) {
    const double now = static_cast<double>(frame) * kFrame;

    // The target.
    bool teleported = false;
    pathTime += kFrame;
    if (now >= nextTeleport) {
      pathTime = std::fmod(pathTime + 0.37 * pathS, pathS);
      nextTeleport += kTeleportEveryS;
      teleported = true;
    } else if (pathTime > pathS + 2.0) {
      pathTime = 0;  // back to the start of the path: a teleport too
      teleported = true;
    }
    const ct_target_state target = TargetDriver::toTargetState(driver->timeline().sample(pathTime));
    const Vector3d targetPosition(target.position[0], target.position[1], target.position[2]);
    if (teleported) {
      ++figures.teleports;
      teleportAt = now;
      const double jump = (targetPosition - previousTargetPosition).norm();
      figures.longestJumpM = std::max(figures.longestJumpM, jump);
      if (jump > kTeleportDistanceM) ++figures.jumpsOverCutDistance;
      // What docs/INTEGRATION.md asks of a host on a teleport; with
      // CINETRACK_SOAK_UNANNOUNCED_TELEPORTS=1 the tracker is left to notice by itself.
      if (!unannouncedTeleports) {
        // A reset starts the tracker's counters over: keep what they held.
        CT_ASSERT_OK(ct_tracker_get_stats(tracker_, &stats));
        plansBefore += stats.plans;
        failedBefore += stats.failed_plans;
        droppedBefore += stats.dropped_plans;
        cutsBefore += stats.teleport_cuts;
        CT_ASSERT_OK(ct_tracker_reset(tracker_, &target, nullptr));
      }
    }

    // The scene's own motion, then the host's debris.
    ASSERT_TRUE(simulation.value()->advance(kFrame).ok());
    ASSERT_TRUE(simulation.value()->publish(loaded->geometry, scene_).ok());
    previousTargetPosition = targetPosition;
    {
      Debris d;
      const double angle = random.uniform(0, 2 * M_PI);
      const double radius = random.uniform(3.0, 14.0);
      const Vector3d centre =
          targetPosition +
          Vector3d(radius * std::cos(angle), random.uniform(0.3, 4.0), radius * std::sin(angle));
      const Vector3d size(random.uniform(0.2, 0.9), random.uniform(0.2, 0.9),
                          random.uniform(0.2, 0.9));
      d.transform = boxTransform(centre, size, random.uniform(0, M_PI));
      d.velocity =
          Vector3d(random.uniform(-1, 1), random.uniform(-0.5, 0.5), random.uniform(-1, 1));
      CT_ASSERT_OK(addDebris(d));
      debris.push_back(d);
      ++figures.debrisAdded;
    }
    for (Debris& d : debris) {
      d.transform.topRightCorner<3, 1>() += d.velocity * kFrame;
      CT_ASSERT_OK(ct_scene_set_transform(scene_, d.instance, d.transform.data()));
    }
    while (debris.size() > kDebrisAlive) {
      CT_ASSERT_OK(removeDebris(debris.front()));
      debris.pop_front();
    }
    const Vector3d camera(pose.position[0], pose.position[1], pose.position[2]);
    if (frame > 1 && now >= nextTrap) {
      Debris trap;
      trap.transform = boxTransform(camera, Vector3d(1.6, 1.6, 1.6), random.uniform(0, M_PI));
      trap.removeAt = now + kCameraTrapLifetimeS;
      CT_ASSERT_OK(addDebris(trap));
      traps.push_back(trap);
      ++figures.cameraTraps;
      nextTrap += kCameraTrapEveryS;
    }
    for (size_t i = 0; i < traps.size();) {
      if (now >= traps[i].removeAt) {
        CT_ASSERT_OK(removeDebris(traps[i]));
        traps.erase(traps.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    CT_ASSERT_OK(ct_scene_commit(scene_));

    // The camera.
    CT_ASSERT_OK(ct_tracker_update(tracker_, kFrame, &target, &pose));
    CT_ASSERT_OK(ct_tracker_get_stats(tracker_, &stats));
    if (cutsBefore + stats.teleport_cuts > figures.teleportCuts) {
      figures.teleportCuts = cutsBefore + stats.teleport_cuts;
      if (teleportAt < 0) {  // no jump, or the camera had already recovered from it
        ++figures.cutsWithoutJump;
        ADD_FAILURE() << "the tracker cut at t = " << now << " s, where the target did not jump";
      }
    }
    const Vector3d position(pose.position[0], pose.position[1], pose.position[2]);
    const bool finite = position.allFinite() && std::isfinite(pose.orientation[0]) &&
                        std::isfinite(pose.orientation[1]) && std::isfinite(pose.orientation[2]) &&
                        std::isfinite(pose.orientation[3]) && std::isfinite(pose.visibility);
    if (!finite) {
      ++figures.nonFinitePoses;
      ADD_FAILURE() << "non-finite pose at t = " << now << " s";
      break;
    }
    // Finite is not enough: a camera that runs away from its target is as broken.
    const double away = (position - targetPosition).norm();
    figures.farthestFromTargetM = std::max(figures.farthestFromTargetM, away);
    if (away > kRunawayM) {
      ct_plan_info plan{};
      plan.struct_size = sizeof plan;
      ct_tracker_get_plan(tracker_, &plan, nullptr, 0);
      ADD_FAILURE() << "the camera is " << away << " m from the target at t = " << now
                    << " s (plan from t = " << plan.start_time << " s, goal " << plan.goal[0]
                    << ", " << plan.goal[1] << ", " << plan.goal[2] << ", cost " << plan.cost
                    << ")";
      ++figures.violations;
      break;
    }

    // Inside geometry: the scene's instances by the independent point-in-mesh test, the
    // host's boxes exactly.
    bool inside = findInstanceContaining(loaded->geometry, position) >= 0;
    for (const Debris& d : debris) inside = inside || d.contains(position);
    for (const Debris& d : traps) inside = inside || d.contains(position);
    if (inside && insideSince < 0) {
      insideSince = now;
      plansAtInside = plansBefore + stats.plans;
      planAfterInside = -1;
      ++figures.insideEpisodes;
    }
    if (insideSince >= 0) {
      if (planAfterInside < 0 && plansBefore + stats.plans > plansAtInside) {
        planAfterInside = now;
        figures.worstInsideToPlanS = std::max(figures.worstInsideToPlanS, now - insideSince);
      }
      if (!inside) {
        figures.worstInsideDurationS = std::max(figures.worstInsideDurationS, now - insideSince);
        insideSince = -1;
      } else if (now - insideSince > kHorizonS + kReplanIntervalS) {
        violation("the camera has stayed inside geometry for a whole plan", insideSince);
        insideSince = -1;  // counted once
      } else if (planAfterInside < 0 && now - insideSince > kReplanIntervalS + 2 * kFrame) {
        violation("no plan answered the camera inside geometry", insideSince);
        planAfterInside = now;  // counted once
      }
    }

    // Teleports: back within the distance range of the target's sphere within one plan
    // after the jump, whether the host reset the tracker or the tracker noticed.
    if (teleportAt >= 0) {
      const Vector3d centre = targetPosition + Vector3d(0, 1.2, 0);
      const double distance = (position - centre).norm();
      if (distance >= kDistanceMin && distance <= kDistanceMax && !inside) {
        figures.worstTeleportRecoveryS = std::max(figures.worstTeleportRecoveryS, now - teleportAt);
        if (now - teleportAt > kHorizonS + kReplanIntervalS) ++figures.teleportsOverOneHorizon;
        teleportAt = -1;
      } else if (now - teleportAt > kHorizonS + kReplanIntervalS) {
        violation("the camera has not recovered from a teleport", teleportAt);
        teleportAt = -1;
      }
    }

    // Memory.
    if (!warm && now >= warmUpS) {
      warm = true;
      figures.rssWarmMiB = residentMiB();
    }
    if (warm && frame % 600 == 0)
      figures.rssMaxAfterWarmMiB = std::max(figures.rssMaxAfterWarmMiB, residentMiB());
    if (frame % 36000 == 0) {  // every ten simulated minutes, for long runs
      std::printf("soak: t = %.0f s: resident %.1f MiB, %llu plans\n", now, residentMiB(),
                  static_cast<unsigned long long>(plansBefore + stats.plans));
      std::fflush(stdout);
    }
    figures.frames = frame;
  }

  figures.simulatedS = static_cast<double>(figures.frames) * kFrame;
  figures.rssEndMiB = residentMiB();
  figures.rssMaxAfterWarmMiB = std::max(figures.rssMaxAfterWarmMiB, figures.rssEndMiB);
  figures.rssGrowth =
      figures.rssWarmMiB > 0 ? figures.rssMaxAfterWarmMiB / figures.rssWarmMiB - 1.0 : 0.0;
  figures.plans = plansBefore + stats.plans;
  figures.failedPlans = failedBefore + stats.failed_plans;
  figures.droppedPlans = droppedBefore + stats.dropped_plans;
  figures.wallS =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();

  std::printf("soak: %.0f s simulated (%llu frames, %d tracks) in %.1f s\n", figures.simulatedS,
              static_cast<unsigned long long>(figures.frames), tracks, figures.wallS);
  std::printf(
      "soak: resident %.1f MiB after warm-up, at most %.1f MiB later (%+.2f %%), %.1f MiB at the "
      "end\n",
      figures.rssWarmMiB, figures.rssMaxAfterWarmMiB, 100 * figures.rssGrowth, figures.rssEndMiB);
  std::printf("soak: the camera was at most %.1f m from the target\n", figures.farthestFromTargetM);
  std::printf("soak: %llu plans, %llu failed; %llu debris boxes added and removed\n",
              static_cast<unsigned long long>(figures.plans),
              static_cast<unsigned long long>(figures.failedPlans),
              static_cast<unsigned long long>(figures.debrisAdded));
  std::printf(
      "soak: %d boxes dropped round the camera; %d inside-geometry episodes: plan after at most "
      "%.3f s, out after at most %.3f s\n",
      figures.cameraTraps, figures.insideEpisodes, figures.worstInsideToPlanS,
      figures.worstInsideDurationS);
  std::printf(
      "soak: %d teleports (%s; the longest %.1f m), back in the distance range after at most "
      "%.3f s (%d after more than one horizon); %llu cut by the tracker itself\n",
      figures.teleports, unannouncedTeleports ? "unannounced" : "each with a reset",
      figures.longestJumpM, figures.worstTeleportRecoveryS, figures.teleportsOverOneHorizon,
      static_cast<unsigned long long>(figures.teleportCuts));
  if (!options.report.empty()) writeReport(options.report, figures);

  EXPECT_EQ(figures.nonFinitePoses, 0);
  EXPECT_EQ(figures.violations, 0);
  EXPECT_EQ(figures.failedPlans, 0u);
  // With the view guard (on by default) the shown camera steps out of a box dropped round
  // it in the same frame, so the episodes may be none; the traps must still have come.
  EXPECT_GT(figures.cameraTraps, 0) << "the run never dropped a box round the camera";
  EXPECT_GT(figures.teleports, 0);
  if (unannouncedTeleports) {
    EXPECT_GT(figures.jumpsOverCutDistance, 0) << "no jump long enough to need a cut";
    EXPECT_GE(figures.teleportCuts, static_cast<uint64_t>(figures.jumpsOverCutDistance));
  } else {
    EXPECT_EQ(figures.teleportCuts, 0u) << "the host reset on every jump: nothing was left to cut";
  }
#if defined(CINETRACK_SOAK_UNDER_ASAN)
  // ASan keeps freed blocks in quarantine (up to 256 MiB), so the resident set grows by
  // design; LeakSanitizer checks for leaks there instead.
  std::printf("soak: under AddressSanitizer: memory growth reported, not checked\n");
#else
  EXPECT_LE(figures.rssGrowth, kCiGrowthLimit) << "resident memory grew after warm-up";
#endif
}

}  // namespace
