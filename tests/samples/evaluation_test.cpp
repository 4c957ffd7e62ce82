// SPDX-License-Identifier: MIT
// The evaluation runner (samples/evaluation): the ray queries the baselines are built on,
// the independent visibility probe, the metrics, each camera system on a wall it must
// react to, a few seconds of a real scene with every system (files, columns, numbers),
// and the command line (--set, --matrix, errors). Everything reaches cinetrack through
// its C ABI, as the runner does.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/PrimitiveMeshes.h"
#include "samples/common/SceneGeometry.h"
#include "samples/common/SceneLoader.h"
#include "samples/evaluation/CameraSystem.h"
#include "samples/evaluation/DeoccluderCamera.h"
#include "samples/evaluation/EvaluationRun.h"
#include "samples/evaluation/FollowCamera.h"
#include "samples/evaluation/RunMetrics.h"
#include "samples/evaluation/SceneQueries.h"
#include "samples/evaluation/SpringArmCamera.h"
#include "samples/evaluation/VisibilityProbe.h"
#include "tests/samples/CtWorld.h"

namespace ctsamples {
namespace {

using Json = nlohmann::ordered_json;
using Eigen::Vector3d;

using test::CtWorld;

// One box, centre and full size given, as the only instance of a SceneGeometry.
SceneGeometry oneBox(const std::string& name, const Vector3d& centre, const Vector3d& size) {
  SceneGeometry geometry;
  GeometryMesh mesh;
  mesh.key = "box";
  mesh.data = makeUnitBox();
  mesh.localBounds = mesh.data.bounds();
  geometry.meshes.push_back(mesh);
  GeometryInstance box;
  box.name = name;
  geometry.instances.push_back(box);
  geometry.setTransform(0, objectTransform(centre, Vector3d::Zero(), size));
  return geometry;
}

// A wall across the z axis: x and y in [-5, 5], z in [wallZ - 0.1, wallZ + 0.1].
void addWall(CtWorld& world, double wallZ, double halfWidth = 5.0) {
  SceneGeometry geometry = oneBox("wall", Vector3d(0, 0, wallZ), Vector3d(2 * halfWidth, 10, 0.2));
  const Status uploaded = uploadSceneGeometry(geometry, world.scene());
  ASSERT_TRUE(uploaded) << uploaded.message();
}

FrameInput frameAt(const Vector3d& centre, const Vector3d& heading, double time) {
  FrameInput input;
  std::memset(&input.target, 0, sizeof input.target);
  input.target.struct_size = sizeof input.target;
  const Vector3d feet = centre - Framing().targetOffset;
  for (int k = 0; k < 3; ++k) input.target.position[k] = feet[k];
  input.targetCentre = centre;
  input.heading = heading;
  input.time = time;
  input.dt = kEvaluationFrameSeconds;
  return input;
}

// ---- Ray queries and the probe ----------------------------------------------------------

TEST(SceneQueries, ClearFractionStopsJustShortOfTheWall) {
  CtWorld world;
  addWall(world, -3.0);  // front face at z = -2.9
  const SceneQueries queries(world.scene());
  std::vector<double> fractions;
  const Status s = queries.clearFractions({Vector3d(0, 0, 0), Vector3d(1, 1, 0)},
                                          {Vector3d(0, 0, -10), Vector3d(1, 1, -2)}, fractions);
  ASSERT_TRUE(s) << s.message();
  // 2.9 m of 10 m, found within 1/4096 of the length and never past the surface.
  EXPECT_LE(fractions[0], 0.29);
  EXPECT_GT(fractions[0], 0.29 - 2.0 / 4096);
  EXPECT_EQ(fractions[1], 1.0);  // ends before the wall
}

TEST(SceneQueries, SphereSweepKeepsItsRadiusFromTheWall) {
  CtWorld world;
  addWall(world, -3.0);
  const SceneQueries queries(world.scene());
  Result<double> travel = queries.sweepSphere(Vector3d(0, 0, 0), Vector3d(0, 0, -5), 0.5);
  ASSERT_TRUE(travel) << travel.error();
  // The centre stops 0.5 m before the face at 2.9 m.
  EXPECT_NEAR(travel.value() * 5.0, 2.4, 0.01);
  // Passing beside the wall's edge within the radius, only a ring ray touches it.
  CtWorld edge;
  addWall(edge, -3.0, 1.0);  // x in [-1, 1]
  const SceneQueries beside(edge.scene());
  travel = beside.sweepSphere(Vector3d(1.3, 0, 0), Vector3d(1.3, 0, -5), 0.5);
  ASSERT_TRUE(travel);
  EXPECT_LT(travel.value(), 1.0);
  travel = beside.sweepSphere(Vector3d(1.6, 0, 0), Vector3d(1.6, 0, -5), 0.5);
  ASSERT_TRUE(travel);
  EXPECT_EQ(travel.value(), 1.0);
}

TEST(VisibilityProbe, CountsRaysThatReachTheSphere) {
  CtWorld world;
  addWall(world, -3.0, 1.0);  // x in [-1, 1]
  const SceneQueries queries(world.scene());
  const VisibilityProbe probe(queries, 0.4);
  const Vector3d centre(0, 0, -6);
  Result<double> v = probe.measure(Vector3d(0, 0, 0), centre);
  ASSERT_TRUE(v) << v.error();
  EXPECT_EQ(v.value(), 0.0);  // behind the wall
  v = probe.measure(Vector3d(4, 0, 0), centre);
  ASSERT_TRUE(v);
  EXPECT_EQ(v.value(), 1.0);  // in the open beside it
  // Looking past the wall's edge at x = 1: part of the sphere shows.
  v = probe.measure(Vector3d(2, 0, 0), centre);
  ASSERT_TRUE(v);
  EXPECT_GT(v.value(), 0.0);
  EXPECT_LT(v.value(), 1.0);
  // Closer than radius + 0.3 m sees nothing by definition.
  v = probe.measure(centre + Vector3d(0.69, 0, 0), centre);
  ASSERT_TRUE(v);
  EXPECT_EQ(v.value(), 0.0);
}

// The 20-point measure: all or nothing where the 64-point one is, and a thin pole placed
// in the widest gap between the 20 rays' targets (seen from the camera, across the
// sphere) blocks some of the 64 rays and none of the 20: the frame the runner counts as
// missed at the planner's samples.
TEST(VisibilityProbe, TwentyRaysCanMissAPoleThatSixtyFourSee) {
  const Vector3d centre(0, 0, -6), camera(0, 0, 0);
  {
    CtWorld world;
    addWall(world, -3.0, 1.0);  // x in [-1, 1]
    const SceneQueries queries(world.scene());
    const VisibilityProbe probe(queries, 0.4);
    Result<double> v = probe.measureAtPlannerSamples(camera, centre);
    ASSERT_TRUE(v) << v.error();
    EXPECT_EQ(v.value(), 0.0);
    v = probe.measureAtPlannerSamples(Vector3d(4, 0, 0), centre);
    ASSERT_TRUE(v);
    EXPECT_EQ(v.value(), 1.0);
    EXPECT_TRUE(probe.tooClose(centre + Vector3d(0.69, 0, 0), centre));
    EXPECT_FALSE(probe.tooClose(centre + Vector3d(0.71, 0, 0), centre));
  }
  // Where the 20 rays cross the plane z = poleZ, just in front of the sphere (the camera
  // looks down -z from the origin).
  const double poleZ = centre.z() + 0.45;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  std::vector<double> xs;
  for (int i = 0; i < VisibilityProbe::kPlannerSampleRays; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / VisibilityProbe::kPlannerSampleRays;
    const double ring = std::sqrt(1.0 - y * y);
    const Vector3d point =
        centre + 0.4 * Vector3d(ring * std::cos(golden * i), y, ring * std::sin(golden * i));
    xs.push_back(point.x() * poleZ / point.z());
  }
  std::sort(xs.begin(), xs.end());
  size_t widest = 0;
  for (size_t i = 1; i + 1 < xs.size(); ++i)
    if (xs[i + 1] - xs[i] > xs[widest + 1] - xs[widest]) widest = i;
  const double gap = xs[widest + 1] - xs[widest];
  ASSERT_GT(gap, 0.03) << "the 20 rays leave a gap a thin pole fits in";
  // A pole 2 m tall and 2 mm deep, a third of the gap wide, in the gap's middle.
  CtWorld world;
  SceneGeometry pole = oneBox("pole", Vector3d(0.5 * (xs[widest] + xs[widest + 1]), 0, poleZ),
                              Vector3d(gap / 3.0, 2.0, 0.002));
  const Status uploaded = uploadSceneGeometry(pole, world.scene());
  ASSERT_TRUE(uploaded) << uploaded.message();
  const SceneQueries queries(world.scene());
  const VisibilityProbe probe(queries, 0.4);
  Result<double> at20 = probe.measureAtPlannerSamples(camera, centre);
  Result<double> at64 = probe.measure(camera, centre);
  ASSERT_TRUE(at20 && at64);
  EXPECT_EQ(at20.value(), 1.0);
  EXPECT_LT(at64.value(), 1.0);
}

// A box that the target sphere overlaps hides the part inside it from every camera; the
// probe counts that part so a run can tell such frames from a camera's own occlusions.
TEST(VisibilityProbe, CountsSpherePointsInsideGeometry) {
  CtWorld world;
  const SceneQueries queries(world.scene());
  const VisibilityProbe probe(queries, 0.4);
  // x in [0, 2], y and z in [-1, 1].
  const SceneGeometry geometry = oneBox("box", Vector3d(1, 0, 0), Vector3d(2, 2, 2));
  EXPECT_EQ(probe.pointsInside(geometry, Vector3d(-3, 0, 0)), 0);
  EXPECT_EQ(probe.pointsInside(geometry, Vector3d(1, 0, 0)), VisibilityProbe::kRays);
  // Centred on the face x = 0: the points with x > 0, about half of them.
  const int half = probe.pointsInside(geometry, Vector3d(0, 0, 0));
  EXPECT_GT(half, VisibilityProbe::kRays / 2 - 6);
  EXPECT_LT(half, VisibilityProbe::kRays / 2 + 6);
}

// ---- Metrics ------------------------------------------------------------------------------

TEST(RunMetrics, FiniteDifferencesAtTheFrameStep) {
  const double dt = kEvaluationFrameSeconds;
  RunMetrics metrics(dt);
  // x = t^3: speed 3t^2, acceleration 6t, jerk 6 (exactly, for third differences).
  for (int f = 0; f < 10; ++f) {
    FrameRecord r;
    const double t = f * dt;
    r.camera = Vector3d(t * t * t, 0, 0);
    r.visibility = 1;
    metrics.add(r);
  }
  EXPECT_TRUE(std::isnan(metrics.speed(0)));
  EXPECT_TRUE(std::isnan(metrics.accel(1)));
  EXPECT_TRUE(std::isnan(metrics.jerk(2)));
  EXPECT_NEAR(metrics.jerk(3), 6.0, 1e-6);
  EXPECT_NEAR(metrics.jerk(9), 6.0, 1e-6);
  const double t = 9 * dt;
  EXPECT_NEAR(metrics.speed(9), (std::pow(t, 3) - std::pow(t - dt, 3)) / dt, 1e-9);
  const Json summary = metrics.summary();
  EXPECT_NEAR(summary["jerk_max"].get<double>(), 6.0, 1e-6);
  EXPECT_EQ(summary["fully_visible_share"].get<double>(), 1.0);
  EXPECT_EQ(summary["occlusion_episodes"].get<int>(), 0);
  EXPECT_TRUE(summary["plan_ms_mean"].is_null());
}

TEST(RunMetrics, OcclusionEpisodesAndShares) {
  const double dt = kEvaluationFrameSeconds;
  RunMetrics metrics(dt);
  // Episodes: frames 1-3 (through a fully occluded frame) and frame 5; the run ends in one
  // of 2 frames.
  const double visibility[] = {1, 0.5, 0, 0.25, 1, 0.75, 1, 1, 0, 0};
  for (double v : visibility) {
    FrameRecord r;
    r.visibility = v;
    r.distance = 4;
    r.inRange = v > 0.5;
    r.targetPointsInside = v == 0 ? 3 : 0;
    metrics.add(r);
  }
  const Json m = metrics.summary();
  EXPECT_EQ(m["target_inside_geometry_frames"].get<int>(), 3);
  EXPECT_EQ(m["occlusion_episodes"].get<int>(), 3);
  EXPECT_NEAR(m["partial_occlusion_mean_s"].get<double>(), 2.0 * dt, 1e-12);
  EXPECT_NEAR(m["partial_occlusion_max_s"].get<double>(), 3.0 * dt, 1e-12);
  EXPECT_NEAR(m["partial_occlusion_total_s"].get<double>(), 6.0 * dt, 1e-12);
  EXPECT_NEAR(m["partial_occlusion_p95_s"].get<double>(), quantile({3 * dt, dt, 2 * dt}, 0.95),
              1e-12);
  EXPECT_NEAR(m["visibility_mean"].get<double>(), 5.5 / 10, 1e-12);
  EXPECT_NEAR(m["fully_visible_share"].get<double>(), 0.4, 1e-12);
  EXPECT_NEAR(m["fully_occluded_share"].get<double>(), 0.3, 1e-12);
  EXPECT_NEAR(m["in_range_share"].get<double>(), 0.5, 1e-12);
}

// The occluded frames split by cause: too close, clear at the 20 sample rays, seen by them.
TEST(RunMetrics, OccludedFramesByWhatTheTwentyRaysSaw) {
  RunMetrics metrics(kEvaluationFrameSeconds);
  struct Frame {
    double visibility, at20;
    bool tooClose;
  };
  const Frame frames[] = {{1, 1, false}, {0.95, 1, false}, {0.9, 0.95, false}, {0, 0, true},
                          {0, 0, false}, {0.97, 1, false}, {1, 0.95, false}};
  for (const Frame& frame : frames) {
    FrameRecord r;
    r.visibility = frame.visibility;
    r.visibilityAtPlannerSamples = frame.at20;
    r.tooClose = frame.tooClose;
    metrics.add(r);
  }
  const Json m = metrics.summary();
  EXPECT_EQ(m["occluded_frames_too_close"].get<int>(), 1);
  EXPECT_EQ(m["occluded_frames_clear_at_20_rays"].get<int>(), 2);
  EXPECT_EQ(m["occluded_frames_seen_at_20_rays"].get<int>(), 2);
}

// A plan in flight after frame 1 played at frame 4; the next launched in that same update
// dropped at frame 6; one launched at frame 7 failed at 8; one launched at 9 played at 11.
TEST(RunMetrics, AsyncPlanLatencyFromLaunchToAdoption) {
  struct Step {
    uint64_t plans, dropped, failed;
    bool inFlight;
  };
  const Step steps[] = {{0, 0, 0, false}, {0, 0, 0, true}, {0, 0, 0, true},  {0, 0, 0, true},
                        {1, 0, 0, true},  {1, 0, 0, true}, {1, 1, 0, false}, {1, 1, 0, true},
                        {1, 1, 1, false}, {1, 1, 1, true}, {1, 1, 1, true},  {2, 1, 1, false}};
  std::vector<FrameRecord> records;
  RunMetrics metrics(kEvaluationFrameSeconds, /*realtime=*/true);
  for (size_t f = 0; f < std::size(steps); ++f) {
    FrameRecord r;
    r.visibility = 1;
    r.wallMs = 10.0 * static_cast<double>(f);
    r.lateMs = f == 3 ? 40.0 : 1.0;  // one frame more than a frame period late
    PlannerStats p;
    p.plans = steps[f].plans;
    p.droppedPlans = steps[f].dropped;
    p.failedPlans = steps[f].failed;
    p.planInFlight = steps[f].inFlight;
    r.planner = p;
    records.push_back(r);
    metrics.add(r);
  }
  EXPECT_EQ(asyncPlanLatenciesMs(records), (std::vector<double>{30.0, 20.0}));
  const Json m = metrics.summary();
  EXPECT_EQ(m["async_plans_measured"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(m["plan_latency_ms_mean"].get<double>(), 25.0);
  EXPECT_DOUBLE_EQ(m["plan_latency_ms_max"].get<double>(), 30.0);
  EXPECT_EQ(m["dropped_plans"].get<int>(), 1);
  EXPECT_EQ(m["failed_plans"].get<int>(), 1);
  EXPECT_EQ(m["late_frames"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(m["late_ms_max"].get<double>(), 40.0);
  EXPECT_DOUBLE_EQ(m["wall_s"].get<double>(), 0.11);

  // Plans inside the update are never in flight: no latency, and no lateness off real time.
  RunMetrics inline_(kEvaluationFrameSeconds);
  for (FrameRecord r : records) {
    r.planner->planInFlight = false;
    inline_.add(r);
  }
  const Json n = inline_.summary();
  EXPECT_EQ(n["async_plans_measured"].get<int>(), 0);
  EXPECT_TRUE(n["plan_latency_ms_mean"].is_null());
  EXPECT_TRUE(n["late_frames"].is_null());
}

TEST(RunMetrics, QuantileInterpolatesLikeNumpy) {
  EXPECT_EQ(quantile({}, 0.5), 0.0);
  EXPECT_EQ(quantile({4, 1, 3, 2}, 0.5), 2.5);
  EXPECT_NEAR(quantile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.95), 9.55, 1e-12);
  EXPECT_EQ(quantile({7}, 0.99), 7.0);
}

// ---- The baselines on a wall ----------------------------------------------------------

// The target faces -Z at the origin's sphere centre; its preferred camera (4 m, 20 degrees
// up, 30 degrees right of behind) is at positive z, and a wall at z = 2 stands between.
TEST(Baselines, DeoccluderPullsTheCameraInFrontOfTheWall) {
  CtWorld world;
  addWall(world, 2.0);  // faces at z = 1.9 and 2.1
  const Framing framing;
  DeoccluderCamera camera(world.scene(), framing, DeoccluderParameters());
  const Vector3d centre(0, 1.2, 0), heading(0, 0, -1);
  ASSERT_TRUE(camera.reset(frameAt(centre, heading, 0), std::nullopt));
  Result<CameraPose> pose = camera.update(frameAt(centre, heading, 1.0 / 60));
  ASSERT_TRUE(pose) << pose.error();
  const Vector3d preferred = framing.preferredCamera(centre, heading);
  // On the line of sight, in front of the wall's near face by about the camera radius.
  const Vector3d onLine = (pose->position - centre).normalized();
  EXPECT_NEAR(onLine.dot((preferred - centre).normalized()), 1.0, 1e-6);
  EXPECT_LT(pose->position.z(), 1.9);
  EXPECT_GT(pose->position.z(), 1.9 - 0.25);
  EXPECT_EQ(pose->lookAt, centre);
  // Without the wall it stays at its preferred place.
  CtWorld open;
  DeoccluderCamera free(open.scene(), framing, DeoccluderParameters());
  ASSERT_TRUE(free.reset(frameAt(centre, heading, 0), std::nullopt));
  pose = free.update(frameAt(centre, heading, 1.0 / 60));
  ASSERT_TRUE(pose);
  EXPECT_LT((pose->position - preferred).norm(), 1e-9);
}

TEST(Baselines, DeoccluderWaitsForTheMinimumOcclusionTime) {
  CtWorld world;
  addWall(world, 2.0);
  DeoccluderParameters parameters;
  parameters.minimumOcclusionTimeS = 0.1;
  DeoccluderCamera camera(world.scene(), Framing(), parameters);
  const Vector3d centre(0, 1.2, 0), heading(0, 0, -1);
  ASSERT_TRUE(camera.reset(frameAt(centre, heading, 0), std::nullopt));
  int framesBehindWall = 0;
  for (int f = 1; f <= 12; ++f) {
    Result<CameraPose> pose = camera.update(frameAt(centre, heading, f / 60.0));
    ASSERT_TRUE(pose);
    framesBehindWall += pose->position.z() > 2.0;
  }
  EXPECT_EQ(framesBehindWall, 5);  // 0.1 s is reached on the sixth occluded frame
}

TEST(Baselines, SpringArmShortensAtOnceAndLagsItsPivot) {
  CtWorld world;
  addWall(world, 2.0);
  const Framing framing;
  SpringArmCamera arm(world.scene(), framing, SpringArmParameters());
  const Vector3d centre(0, 1.2, 0), heading(0, 0, -1);
  ASSERT_TRUE(arm.reset(frameAt(centre, heading, 0), std::nullopt));
  Result<CameraPose> pose = arm.update(frameAt(centre, heading, 1.0 / 60));
  ASSERT_TRUE(pose) << pose.error();
  // The 0.12 m probe keeps the camera off the face (by 0.12 m along the arm, whose z share
  // is cos 20 cos 30 = 0.81).
  EXPECT_LT(pose->position.z(), 1.9 - 0.09);
  EXPECT_GT(pose->position.z(), 1.9 - 0.3);

  // In the open, a pivot that jumps 1 m is followed by min(1, dt * 10) = 1/6 of the gap.
  CtWorld open;
  SpringArmCamera free(open.scene(), framing, SpringArmParameters());
  ASSERT_TRUE(free.reset(frameAt(centre, heading, 0), std::nullopt));
  const Vector3d moved = centre + Vector3d(1, 0, 0);
  pose = free.update(frameAt(moved, heading, 1.0 / 60));
  ASSERT_TRUE(pose);
  const Vector3d expected = framing.preferredCamera(centre + Vector3d(1.0 / 6, 0, 0), heading);
  EXPECT_LT((pose->position - expected).norm(), 1e-9);
}

TEST(Baselines, FollowHoldsTheOffsetWhateverTheGeometry) {
  CtWorld world;
  addWall(world, 2.0);  // right where the preferred camera would be behind the target
  const Framing framing;
  FollowCamera camera(world.scene(), framing, FollowParameters());
  const Vector3d centre(0, 1.2, 0), heading(0, 0, -1);
  ASSERT_TRUE(camera.reset(frameAt(centre, heading, 0), std::nullopt));
  Result<CameraPose> pose = camera.update(frameAt(centre, heading, 1.0 / 60));
  ASSERT_TRUE(pose) << pose.error();
  EXPECT_LT((pose->position - framing.preferredCamera(centre, heading)).norm(), 1e-12);
  EXPECT_EQ(pose->lookAt, centre);
  // Rigid by default: the camera turns with the heading in the same frame.
  const Vector3d east(1, 0, 0);
  pose = camera.update(frameAt(centre, east, 2.0 / 60));
  ASSERT_TRUE(pose);
  EXPECT_LT((pose->position - framing.preferredCamera(centre, east)).norm(), 1e-12);
  // With damping it closes only part of the gap in a frame.
  FollowParameters damped;
  damped.followDampingS = 1.0;
  FollowCamera lagging(world.scene(), framing, damped);
  ASSERT_TRUE(lagging.reset(frameAt(centre, heading, 0), std::nullopt));
  pose = lagging.update(frameAt(centre, east, 1.0 / 60));
  ASSERT_TRUE(pose);
  const double gap =
      (framing.preferredCamera(centre, east) - framing.preferredCamera(centre, heading)).norm();
  const double left = (pose->position - framing.preferredCamera(centre, east)).norm();
  EXPECT_NEAR(left / gap, std::exp(-std::log(100.0) / 60.0), 1e-9);
  EXPECT_EQ(camera.config()["follow_damping_s"], 0.0);
}

TEST(Baselines, UnknownParametersAreRefused) {
  CtWorld world;
  Result<std::unique_ptr<CameraSystem>> made =
      makeCameraSystem("spring_arm", Json{{"probe_sise", 0.2}}, world.scene(), Framing(), {});
  ASSERT_FALSE(made);
  EXPECT_NE(made.error().find("probe_sise: unknown parameter"), std::string::npos) << made.error();
  made = makeCameraSystem("deoccluder", Json{{"camera_radius", -1}}, world.scene(), Framing(), {});
  ASSERT_FALSE(made);
  EXPECT_NE(made.error().find("camera_radius"), std::string::npos) << made.error();
  made = makeCameraSystem("follow", Json{{"follow_damping", 1}}, world.scene(), Framing(), {});
  ASSERT_FALSE(made);
  EXPECT_NE(made.error().find("follow_damping: unknown parameter"), std::string::npos)
      << made.error();
  made = makeCameraSystem("dolly", Json::object(), world.scene(), Framing(), {});
  EXPECT_FALSE(made);
}

// ---- Whole runs ---------------------------------------------------------------------------

std::filesystem::path freshDirectory(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) /
      ("cinetrack_evaluation_" + name + "_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::stringstream stream(line);
  while (std::getline(stream, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

Json readJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return Json::parse(text.str(), nullptr, false);
}

const char* const kMetricKeys[] = {"visibility_mean",
                                   "fully_visible_share",
                                   "fully_occluded_share",
                                   "partial_occlusion_mean_s",
                                   "partial_occlusion_p95_s",
                                   "partial_occlusion_max_s",
                                   "partial_occlusion_total_s",
                                   "inside_geometry_frames",
                                   "target_inside_geometry_frames",
                                   "in_range_share",
                                   "speed_median",
                                   "speed_p95",
                                   "speed_max",
                                   "accel_median",
                                   "accel_p95",
                                   "accel_max",
                                   "jerk_median",
                                   "jerk_p95",
                                   "jerk_max",
                                   "update_us_p50",
                                   "update_us_p99",
                                   "update_us_max",
                                   "plan_ms_mean",
                                   "plan_ms_max",
                                   "dropped_plans",
                                   "failed_plans",
                                   "async_waits",
                                   "editor_cuts",
                                   "expected_latency_ms",
                                   "async_plans_measured",
                                   "plan_latency_ms_mean",
                                   "plan_latency_ms_p50",
                                   "plan_latency_ms_p95",
                                   "plan_latency_ms_max",
                                   "late_frames",
                                   "late_ms_max",
                                   "wall_s",
                                   "view_guard_moves",
                                   "view_guard_jumps",
                                   "view_guard_active_share",
                                   "jerk_p95_guard_share",
                                   "occluded_frames_too_close",
                                   "occluded_frames_clear_at_20_rays",
                                   "occluded_frames_seen_at_20_rays"};

// The planner's CSV columns (empty for a baseline), and the one only a real-time run fills.
bool isPlannerColumn(const std::string& name) {
  for (const char* column :
       {"plan_count", "scale_px", "scale_nx", "scale_py", "scale_ny", "fail_px", "fail_nx",
        "fail_py", "fail_ny", "best_cost", "mean5_cost", "plan_ms", "dropped_plans", "failed_plans",
        "async_waits", "plan_in_flight", "expected_latency_ms", "editor_cuts", "view_guard_state",
        "view_guard_moves", "view_guard_jumps"})
    if (name == column) return true;
  return false;
}
const char* const kRealtimeColumn = "late_ms";

// The columns_gate scene for 2 s with one system: every file of the contract, every
// number finite and in its range, and the summary agreeing with the time series.
void checkShortRun(const std::string& system) {
  SCOPED_TRACE(system);
  const std::filesystem::path out = freshDirectory(system);
  RunRequest request;
  request.scenePath = resolveScenePath("columns_gate");
  request.system = system;
  request.seed = 2;
  request.durationS = 2.0;
  request.outRoot = out.string();
  Result<Json> summary = runEvaluation(request);
  ASSERT_TRUE(summary) << summary.error();
  const std::filesystem::path runDir = out / "columns_gate" / system / "seed2";
  ASSERT_TRUE(std::filesystem::exists(runDir / "timeseries.csv"));
  ASSERT_TRUE(std::filesystem::exists(runDir / "summary.json"));

  const Json written = readJson(runDir / "summary.json");
  ASSERT_FALSE(written.is_discarded());
  EXPECT_EQ(written, summary.value());
  EXPECT_EQ(written["scene"], "columns_gate");
  EXPECT_EQ(written["system"], system);
  EXPECT_EQ(written["seed"], 2);
  EXPECT_EQ(written["realtime"], false);
  EXPECT_EQ(written["frames"], 120);
  EXPECT_NEAR(written["duration_s"].get<double>(), 2.0, 1e-9);
  EXPECT_TRUE(written["config"].is_object());
  EXPECT_FALSE(written["config"].empty());
  const Json& m = written["metrics"];
  for (const char* key : kMetricKeys) EXPECT_TRUE(m.contains(key)) << key;
  for (const char* share :
       {"visibility_mean", "fully_visible_share", "fully_occluded_share", "in_range_share"}) {
    EXPECT_GE(m[share].get<double>(), 0.0) << share;
    EXPECT_LE(m[share].get<double>(), 1.0) << share;
  }
  const bool planner = system == "cinetrack";
  EXPECT_EQ(m["plan_ms_mean"].is_null(), !planner);
  EXPECT_EQ(m["dropped_plans"].is_null(), !planner);
  EXPECT_EQ(m["view_guard_moves"].is_null(), !planner);
  EXPECT_EQ(m["view_guard_active_share"].is_null(), !planner);
  if (planner) {
    // A jump ends the way to a spot, and each way starts with a move.
    EXPECT_LE(m["view_guard_jumps"].get<int>(), m["view_guard_moves"].get<int>());
    EXPECT_GE(m["view_guard_active_share"].get<double>(), 0.0);
    EXPECT_LE(m["view_guard_active_share"].get<double>(), 1.0);
  }
  EXPECT_TRUE(m["late_frames"].is_null());  // frames in simulated time are never late
  EXPECT_EQ(m["async_plans_measured"].get<int>(), 0);
  if (planner) {
    EXPECT_EQ(written["config"][Json::json_pointer(kCinetrackAsyncKey)], false);
    EXPECT_EQ(written["config"][Json::json_pointer(kCinetrackSeedKey)], 2);
    EXPECT_GT(m["plan_ms_max"].get<double>(), 0.0);
    EXPECT_TRUE(m["plan_latency_ms_mean"].is_null());  // plans inside the update
  }

  std::ifstream csv(runDir / "timeseries.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  EXPECT_EQ(line, RunMetrics::csvHeader());
  const std::vector<std::string> header = splitCsvLine(line);
  ASSERT_EQ(header.size(), 44u);
  int rows = 0;
  double visibilitySum = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> fields = splitCsvLine(line);
    ASSERT_EQ(fields.size(), header.size()) << line;
    EXPECT_EQ(std::stoi(fields[0]), rows);
    for (size_t c = 0; c < fields.size(); ++c) {
      const std::string& name = header[c];
      const bool plannerColumn = isPlannerColumn(name);
      const bool historyColumn = name == "speed" || name == "accel" || name == "jerk";
      const int needsHistory = name == "speed" ? 1 : name == "accel" ? 2 : 3;
      if ((plannerColumn && !planner) || (historyColumn && rows < needsHistory) ||
          name == kRealtimeColumn) {
        EXPECT_TRUE(fields[c].empty()) << name << " at row " << rows;
        continue;
      }
      ASSERT_FALSE(fields[c].empty()) << name << " at row " << rows;
      const double value = std::stod(fields[c]);
      EXPECT_TRUE(std::isfinite(value)) << name << " at row " << rows;
      if (name == "visibility") {
        EXPECT_GE(value, 0.0);
        EXPECT_LE(value, 1.0);
        visibilitySum += value;
      }
      if (name == "visibility_20") {
        EXPECT_GE(value, 0.0);
        EXPECT_LE(value, 1.0);
      }
      if (name == "inside_geometry" || name == "in_range") {
        EXPECT_TRUE(value == 0.0 || value == 1.0) << name;
      }
      if (historyColumn || name == "distance" || name == "update_us") {
        EXPECT_GE(value, 0.0) << name;
      }
      if (name == "time") {
        EXPECT_NEAR(value, (rows + 1) / 60.0, 1e-9);
      }
    }
    ++rows;
  }
  EXPECT_EQ(rows, 120);
  EXPECT_NEAR(visibilitySum / rows, m["visibility_mean"].get<double>(), 1e-6);
  std::filesystem::remove_all(out);
}

TEST(EvaluationRun, Cinetrack) {
  checkShortRun("cinetrack");
}
TEST(EvaluationRun, Deoccluder) {
  checkShortRun("deoccluder");
}
TEST(EvaluationRun, SpringArm) {
  checkShortRun("spring_arm");
}
TEST(EvaluationRun, LocalSampler) {
  checkShortRun("local_sampler");
}

TEST(EvaluationRun, Follow) {
  checkShortRun("follow");
}

// ---- The hard scenes: every system through a short stretch --------------------------------

// Two seconds of a hard scene with each of the five systems (cinetrack with 200 tracks, to
// keep it to seconds): the run finishes and every camera position is finite.
void checkHardSceneRuns(const std::string& scene) {
  SCOPED_TRACE(scene);
  const std::filesystem::path out = freshDirectory("hard_" + scene);
  for (const char* system : kAllCameraSystemNames) {
    SCOPED_TRACE(system);
    RunRequest request;
    request.scenePath = resolveScenePath("hard/" + scene);
    request.system = system;
    request.durationS = 2.0;
    request.outRoot = out.string();
    if (std::string(system) == "cinetrack") request.parameters = Json{{"tracks", {{"count", 200}}}};
    Result<Json> summary = runEvaluation(request);
    ASSERT_TRUE(summary) << summary.error();
    EXPECT_EQ(summary.value()["frames"], 120);
    std::ifstream csv(out / scene / system / "seed1" / "timeseries.csv");
    std::string line;
    ASSERT_TRUE(std::getline(csv, line));
    const std::vector<std::string> header = splitCsvLine(line);
    int rows = 0;
    while (std::getline(csv, line)) {
      const std::vector<std::string> fields = splitCsvLine(line);
      ASSERT_EQ(fields.size(), header.size());
      for (size_t c = 0; c < header.size(); ++c)
        if (header[c].rfind("cam_", 0) == 0 || header[c].rfind("look_", 0) == 0) {
          ASSERT_FALSE(fields[c].empty()) << header[c] << " at row " << rows;
          EXPECT_TRUE(std::isfinite(std::stod(fields[c]))) << header[c] << " at row " << rows;
        }
      ++rows;
    }
    EXPECT_EQ(rows, 120);
  }
  std::filesystem::remove_all(out);
}

TEST(HardScenes, ForestEverySystemRuns) {
  checkHardSceneRuns("forest");
}
TEST(HardScenes, InteriorsEverySystemRuns) {
  checkHardSceneRuns("interiors");
}
TEST(HardScenes, CrowdEverySystemRuns) {
  checkHardSceneRuns("crowd");
}
TEST(HardScenes, ChaseEverySystemRuns) {
  checkHardSceneRuns("chase");
}
TEST(HardScenes, VerticalEverySystemRuns) {
  checkHardSceneRuns("vertical");
}

// The runner's settings go first in cinetrack's config, and the caller's parameters
// override them in place.
TEST(EvaluationRun, CinetrackConfigTakesTheRunnerSettingsUnlessTheParametersSetThem) {
  CtWorld world;
  addWall(world, -3.0);
  Result<std::unique_ptr<CameraSystem>> made =
      makeCameraSystem("cinetrack", Json::parse(R"({"tracks": {"count": 50}})"), world.scene(),
                       Framing(), CinetrackRunSettings{/*seed=*/3, /*asyncPlans=*/true});
  ASSERT_TRUE(made) << made.error();
  Json config = made.value()->config();
  EXPECT_EQ(config[Json::json_pointer(kCinetrackAsyncKey)], true);
  EXPECT_EQ(config[Json::json_pointer(kCinetrackSeedKey)], 3);
  EXPECT_EQ(config["tracks"]["count"], 50);  // beside the run's seed, in its group
  made = makeCameraSystem("cinetrack",
                          Json::parse(R"({"threads": {"async": false}, "tracks": {"seed": 9}})"),
                          world.scene(), Framing(), CinetrackRunSettings{3, true});
  ASSERT_TRUE(made) << made.error();
  config = made.value()->config();
  EXPECT_EQ(config[Json::json_pointer(kCinetrackAsyncKey)], false);
  EXPECT_EQ(config[Json::json_pointer(kCinetrackSeedKey)], 9);
  EXPECT_EQ(config.dump(), R"({"threads":{"async":false},"tracks":{"seed":9}})");
}

// Where point appears, in normalised device coordinates, from a camera at eye looking at
// faced with zero roll and the renderer's 60 degree vertical field of view
// (samples/render: right = forward x +Y, up = right x forward).
Eigen::Vector2d renderedScreenPosition(const Vector3d& eye, const Vector3d& faced,
                                       const Vector3d& point, double aspect) {
  const Vector3d forward = (faced - eye).normalized();
  const Vector3d right = forward.cross(Vector3d::UnitY()).normalized();
  const Vector3d up = right.cross(forward);
  const Vector3d toPoint = point - eye;
  const double tanHalfFov = std::tan(30.0 * 3.14159265358979323846 / 180.0);
  const double depth = toPoint.dot(forward);
  return Eigen::Vector2d(toPoint.dot(right) / (depth * tanHalfFov * aspect),
                         toPoint.dot(up) / (depth * tanHalfFov));
}

// cinetrack's framing turns the camera off the point it aims at; the pose's view direction
// is what the rendered frames look along, so the aimed point lands where the framing asks.
TEST(CinetrackCamera, ViewDirectionShowsTheAimedPointWhereTheFramingAsks) {
  CtWorld world;
  addWall(world, -6.0);
  const Vector3d centre(0, 1.2, 0), heading(0, 0, -1);
  const double aspect = 16.0 / 9.0;  // framing.aspect's default
  for (const Eigen::Vector2d& wanted :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.3, 0), Eigen::Vector2d(-0.333, 0.333)}) {
    Json parameters = Json{{"tracks", {{"count", 50}}}};
    parameters["framing"] = Json{{"screen_x", wanted.x()}, {"screen_y", wanted.y()}};
    Result<std::unique_ptr<CameraSystem>> made = makeCameraSystem(
        "cinetrack", parameters, world.scene(), Framing(), CinetrackRunSettings{1, false});
    ASSERT_TRUE(made) << made.error();
    CameraSystem& camera = *made.value();
    ASSERT_TRUE(camera.reset(frameAt(centre, heading, 0), std::nullopt));
    Result<CameraPose> pose = camera.update(frameAt(centre, heading, 1.0 / 60));
    ASSERT_TRUE(pose) << pose.error();
    ASSERT_TRUE(pose->viewDirection.has_value());
    EXPECT_NEAR(pose->viewDirection->norm(), 1.0, 1e-12);
    EXPECT_LT((pose->facedPoint() - pose->position - *pose->viewDirection).norm(), 1e-12);
    const Eigen::Vector2d seen =
        renderedScreenPosition(pose->position, pose->facedPoint(), pose->lookAt, aspect);
    EXPECT_NEAR(seen.x(), wanted.x(), 1e-6) << "asked " << wanted.transpose();
    EXPECT_NEAR(seen.y(), wanted.y(), 1e-6) << "asked " << wanted.transpose();
  }
  // A system without a view direction faces the point it aims at.
  CameraPose plain;
  plain.position = Vector3d(1, 2, 3);
  plain.lookAt = Vector3d(0, 1.2, 0);
  EXPECT_EQ(plain.facedPoint(), plain.lookAt);
}

TEST(EvaluationRun, RendersEveryNthFrame) {
  if (!renderingAvailable()) GTEST_SKIP() << "built without samples/render (needs libpng)";
  const std::filesystem::path out = freshDirectory("render");
  RunRequest request;
  request.scenePath = resolveScenePath("columns_gate");
  request.system = "spring_arm";
  request.durationS = 0.2;  // 12 frames
  request.outRoot = out.string();
  request.renderEvery = 5;
  request.renderWidth = 64;
  request.renderHeight = 36;
  Result<Json> summary = runEvaluation(request);
  ASSERT_TRUE(summary) << summary.error();
  const std::filesystem::path frames = out / "columns_gate" / "spring_arm" / "seed1" / "frames";
  for (const char* name : {"frame_00000.png", "frame_00005.png", "frame_00010.png"})
    EXPECT_GT(std::filesystem::file_size(frames / name), 0u) << name;
  EXPECT_FALSE(std::filesystem::exists(frames / "frame_00001.png"));
  std::filesystem::remove_all(out);
}

// cinetrack's debug data drawn over the frames: the same run with and without it gives
// other pixels (and the run without is unchanged by the option's existence).
TEST(EvaluationRun, RenderDebugDrawsOverTheFrames) {
  if (!renderingAvailable()) GTEST_SKIP() << "built without samples/render (needs libpng)";
  const std::filesystem::path out = freshDirectory("render_debug");
  RunRequest request;
  request.scenePath = resolveScenePath("columns_gate");
  request.system = "cinetrack";
  request.parameters = Json{{"tracks", {{"count", 200}, {"steps", 30}}}};
  request.durationS = 0.1;
  request.renderEvery = 5;
  request.renderWidth = 96;
  request.renderHeight = 54;
  request.outRoot = (out / "plain").string();
  ASSERT_TRUE(runEvaluation(request));
  request.renderDebug = true;
  request.outRoot = (out / "debug").string();
  ASSERT_TRUE(runEvaluation(request));
  const std::filesystem::path frame =
      std::filesystem::path("columns_gate") / "cinetrack" / "seed1" / "frames" / "frame_00005.png";
  auto bytes = [](const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string plain = bytes(out / "plain" / frame), debug = bytes(out / "debug" / frame);
  ASSERT_FALSE(plain.empty());
  ASSERT_FALSE(debug.empty());
  EXPECT_NE(plain, debug);
  std::filesystem::remove_all(out);
}

// ---- The command line -------------------------------------------------------------------

int runCli(const std::string& arguments, const std::filesystem::path& log) {
  const std::string command = std::string("\"") + CINETRACK_EVALUATE_PATH + "\" " + arguments +
                              " > \"" + log.string() + "\" 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(EvaluateCommand, HelpAndBadArguments) {
  const std::filesystem::path dir = freshDirectory("cli");
  EXPECT_EQ(runCli("--help", dir / "log"), 0);
  EXPECT_EQ(runCli("--scene toy_maze", dir / "log"), 2);  // no --out
  EXPECT_EQ(runCli("--scene toy_maze --out x --seed 0", dir / "log"), 2);
  EXPECT_EQ(runCli("--frobnicate", dir / "log"), 2);
  // An unknown cinetrack key reaches ct_tracker_create, which names it.
  EXPECT_EQ(runCli("--scene columns_gate --duration 0.1 --out \"" + dir.string() +
                       "\" --set tracks_count=5",
                   dir / "log"),
            1);
  std::ifstream log(dir / "log");
  std::stringstream text;
  text << log.rdbuf();
  EXPECT_NE(text.str().find("tracks_count"), std::string::npos) << text.str();
  std::filesystem::remove_all(dir);
}

// The orbit scenario (samples/evaluation/OrbitScenario.h) against the figures the player
// input must meet: in the open the first frame shows at least half the requested yaw and
// a 90-degree request is within 5 degrees after 0.5 s; between walls the camera stops
// short of them; with or without input no frame puts the camera inside a box or within
// the camera radius of one.
TEST(EvaluateCommand, OrbitScenarioMeetsTheResponseFigures) {
  const std::filesystem::path dir = freshDirectory("orbit");
  ASSERT_EQ(runCli("--orbit --out \"" + dir.string() + "\"", dir / "log"), 0);
  const Json rows = readJson(dir / "orbit" / "summary.json");
  ASSERT_TRUE(rows.is_array());
  ASSERT_EQ(rows.size(), 6u);
  for (const Json& r : rows) {
    const std::string name = r["case"].get<std::string>();
    SCOPED_TRACE(name);
    if (name.rfind("open_", 0) == 0) {
      EXPECT_GE(r["first_frame_share"].get<double>(), 0.5);
      EXPECT_LE(r["error_at_0_5_s_deg"].get<double>(), 5.0);
      EXPECT_EQ(r["blocked_frames"].get<int>(), 0);
    } else {
      EXPECT_GT(r["blocked_frames"].get<int>(), 0);
      EXPECT_LT(r["turn_reached_deg"].get<double>(), 60.0);
    }
    EXPECT_EQ(r["inside_frames_input"].get<int>(), 0);
    EXPECT_EQ(r["closer_than_radius_frames_input"].get<int>(), 0);
    EXPECT_GE(r["visibility_input"].get<double>(), r["visibility_no_input"].get<double>() - 0.01);
  }
  std::filesystem::remove_all(dir);
}

// The dynamic scene with and without the target's body: the same camera, another scene
// motion, and only the bodiless one has boxes standing inside the target sphere (the
// scene's own seed buries it from 10.4 s on).
TEST(EvaluateCommand, NoTargetBodyLetsBoxesBuryTheTarget) {
  const std::filesystem::path dir = freshDirectory("body");
  const std::string common = "--scene dynamic --system deoccluder --duration 12 --out \"";
  ASSERT_EQ(runCli(common + (dir / "with").string() + "\"", dir / "log"), 0);
  ASSERT_EQ(runCli(common + (dir / "without").string() + "\" --no-target-body", dir / "log"), 0);
  const Json with = readJson(dir / "with" / "dynamic" / "deoccluder" / "seed1" / "summary.json");
  const Json without =
      readJson(dir / "without" / "dynamic" / "deoccluder" / "seed1" / "summary.json");
  ASSERT_FALSE(with.is_discarded() || without.is_discarded());
  EXPECT_EQ(with["target_body"], true);
  EXPECT_EQ(without["target_body"], false);
  EXPECT_EQ(with["metrics"]["target_inside_geometry_frames"].get<int>(), 0);
  EXPECT_GT(without["metrics"]["target_inside_geometry_frames"].get<int>(), 10);
  std::filesystem::remove_all(dir);
}

// Two seconds of wall time as a game plays them: the frames paced at 60 Hz, cinetrack's
// plans launched on the plan thread and adopted later, and the real-time figures written.
// Async waits and late frames depend on the machine's load and are not asserted.
TEST(EvaluateCommand, RealtimePacesFramesAndPlansAsync) {
  const std::filesystem::path dir = freshDirectory("realtime");
  const auto began = std::chrono::steady_clock::now();
  ASSERT_EQ(runCli("--scene columns_gate --duration 2 --realtime --set tracks.count=200 --out \"" +
                       dir.string() + "\"",
                   dir / "log"),
            0);
  const double wallS =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  EXPECT_GE(wallS, 119.0 / 60.0);  // the last frame starts at 119/60 s
  const std::filesystem::path run = dir / "columns_gate" / "cinetrack" / "seed1";
  const Json summary = readJson(run / "summary.json");
  ASSERT_FALSE(summary.is_discarded());
  EXPECT_EQ(summary["realtime"], true);
  EXPECT_EQ(summary["config"][Json::json_pointer(kCinetrackAsyncKey)], true);
  EXPECT_EQ(summary["frames"], 120);
  const Json& m = summary["metrics"];
  for (const char* key : kMetricKeys) EXPECT_TRUE(m.contains(key)) << key;
  EXPECT_GE(m["wall_s"].get<double>(), 119.0 / 60.0 - 1e-3);
  EXPECT_GT(m["plans"].get<int>(), 0);
  EXPECT_GT(m["async_plans_measured"].get<int>(), 0);  // launched, in flight, then adopted
  EXPECT_GT(m["plan_latency_ms_mean"].get<double>(), 0.0);
  EXPECT_GE(m["plan_latency_ms_max"].get<double>(), m["plan_latency_ms_p50"].get<double>());
  EXPECT_GE(m["update_us_max"].get<double>(), m["update_us_p99"].get<double>());
  EXPECT_GE(m["update_us_p99"].get<double>(), m["update_us_p50"].get<double>());
  EXPECT_TRUE(m["async_waits"].is_number());
  EXPECT_TRUE(m["late_frames"].is_number());

  std::ifstream csv(run / "timeseries.csv");
  std::string line;
  ASSERT_TRUE(std::getline(csv, line));
  const std::vector<std::string> header = splitCsvLine(line);
  const auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const size_t wall = column("wall_ms"), late = column("late_ms");
  const size_t inFlight = column("plan_in_flight");
  ASSERT_LT(inFlight, header.size());
  int rows = 0, inFlightRows = 0;
  while (std::getline(csv, line)) {
    const std::vector<std::string> fields = splitCsvLine(line);
    ASSERT_EQ(fields.size(), header.size());
    EXPECT_GE(std::stod(fields[wall]), rows * 1000.0 / 60.0 - 1e-6) << "row " << rows;
    EXPECT_GE(std::stod(fields[late]), 0.0) << "row " << rows;
    inFlightRows += fields[inFlight] == "1";
    ++rows;
  }
  EXPECT_EQ(rows, 120);
  EXPECT_GT(inFlightRows, 0);
  std::filesystem::remove_all(dir);
}

TEST(EvaluateCommand, SetReachesTheConfigAndMatrixWritesEveryRun) {
  const std::filesystem::path dir = freshDirectory("matrix");
  ASSERT_EQ(runCli("--scene columns_gate --duration 0.5 --out \"" + dir.string() +
                       "\" --set tracks.count=200 --set costs.weights.occlusion=0.5 "
                       "--set evaluation.continuity=c1 --set costs.distance_range_m=[1.5,6]",
                   dir / "log"),
            0);
  const Json single = readJson(dir / "columns_gate" / "cinetrack" / "seed1" / "summary.json");
  ASSERT_FALSE(single.is_discarded());
  EXPECT_EQ(single["config"]["tracks"]["count"], 200);
  EXPECT_EQ(single["config"]["tracks"]["seed"], 1);  // the run's seed, merged with the set keys
  EXPECT_EQ(single["config"]["costs"]["weights"]["occlusion"], 0.5);
  EXPECT_EQ(single["config"]["evaluation"]["continuity"], "c1");
  EXPECT_EQ(single["config"]["costs"]["distance_range_m"], Json::array({1.5, 6}));

  ASSERT_EQ(runCli("--matrix --duration 0.5 --scenes columns_gate,dynamic --systems "
                   "deoccluder,spring_arm --seeds 1,2 --out \"" +
                       dir.string() + "\"",
                   dir / "log"),
            0);
  const Json matrix = readJson(dir / "matrix.json");
  ASSERT_FALSE(matrix.is_discarded());
  EXPECT_TRUE(matrix["commit"].is_string());
  EXPECT_TRUE(matrix["date"].is_string());
  EXPECT_TRUE(matrix["machine"]["cores"].is_number());
  ASSERT_EQ(matrix["runs"].size(), 8u);
  for (const Json& run : matrix["runs"])
    EXPECT_TRUE(std::filesystem::exists(
        dir / run["scene"].get<std::string>() / run["system"].get<std::string>() /
        ("seed" + std::to_string(run["seed"].get<int>())) / "timeseries.csv"));
  // The dynamic scene's seed follows the run's, and is the same for every system.
  EXPECT_EQ(matrix["runs"][4]["scene_seed"], matrix["runs"][6]["scene_seed"]);
  EXPECT_NE(matrix["runs"][4]["scene_seed"], matrix["runs"][5]["scene_seed"]);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ctsamples
