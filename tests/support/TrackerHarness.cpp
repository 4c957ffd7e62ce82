// SPDX-License-Identifier: MIT
#include "tests/support/TrackerHarness.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/math/FibonacciSphere.h"
#include "tests/support/Shapes.h"

namespace cinetrack::test {

BoxWorld::BoxWorld() : BoxWorld(nullptr) {}

BoxWorld::BoxWorld(std::unique_ptr<RayBackend> backend) {
  if (!backend) {
    auto embree = EmbreeRayBackend::create(0);
    if (!embree) throw std::runtime_error(embree.status().message());
    backend = std::move(embree).value();
  }
  scene_ = std::make_unique<Scene>(std::move(backend));
  const MeshData box = makeBox(Vec3(0.5, 0.5, 0.5));
  auto id = scene_->addMesh(box.positions.data(), box.vertexCount(), box.indices.data(),
                            box.triangleCount());
  if (!id) throw std::runtime_error(id.status().message());
  box_ = id.value();
}

InstanceId BoxWorld::addBox(const Vec3& min, const Vec3& max, bool dynamic) {
  Mat4 t = Mat4::Identity();
  const Vec3 size = max - min;
  t.topLeftCorner<3, 3>() = size.asDiagonal();
  t.topRightCorner<3, 1>() = 0.5 * (min + max);
  auto id = scene_->addInstance(box_, t, dynamic ? kInstanceDynamic : 0u);
  if (!id) throw std::runtime_error(id.status().message());
  return id.value();
}

void BoxWorld::commit() {
  if (Status s = scene_->commit(); !s) throw std::runtime_error(s.message());
}

double probeVisibility(const RaySnapshot& rays, const Vec3& camera, const Vec3& centre,
                       double radius) {
  if ((camera - centre).norm() < radius + 0.3) return 0.0;
  static const std::vector<Vec3> points = fibonacciSphere(64);
  RayQuery queries[64];
  RayClass classes[64];
  for (int i = 0; i < 64; ++i) {
    const Vec3 target = centre + radius * points[i];
    for (int a = 0; a < 3; ++a) {
      queries[i].origin[a] = static_cast<float>(camera[a]);
      queries[i].target[a] = static_cast<float>(target[a]);
    }
  }
  // On the calling thread, as the tracker's own queries of an update are.
  rays.classifyOnCallingThread(queries, 64, 1e-4f, classes);
  int visible = 0;
  for (RayClass c : classes) visible += c == RayClass::Visible;
  return visible / 64.0;
}

ScriptedTarget::ScriptedTarget(std::vector<Vec3> waypoints, double speed)
    : waypoints_(std::move(waypoints)), speed_(speed) {
  arrival_.push_back(0);
  for (size_t i = 1; i < waypoints_.size(); ++i)
    arrival_.push_back(arrival_.back() + (waypoints_[i] - waypoints_[i - 1]).norm() / speed_);
  duration_ = arrival_.back();
}

TargetState ScriptedTarget::stateAt(double t) const {
  TargetState s;
  size_t i = 0;
  while (i + 2 < waypoints_.size() && t > arrival_[i + 1]) ++i;
  const Vec3 segment = waypoints_[i + 1] - waypoints_[i];
  const double length = segment.norm();
  const double along = std::clamp((t - arrival_[i]) * speed_, 0.0, length);
  s.position = waypoints_[i] + segment * (length > 0 ? along / length : 0.0);
  const bool moving = t < duration_;
  s.velocity = moving && length > 0 ? Vec3(segment / length * speed_) : Vec3::Zero();
  s.desiredVelocity = s.velocity;
  return s;
}

PlannerConfig fastTestConfig() {
  PlannerConfig c;
  c.tracks.count = 600;
  c.tracks.steps = 50;
  c.prediction.predictor = PredictorKind::ConstantVelocity;
  c.threads.async = false;
  return c;
}

PlannerConfig exhaustiveReplayConfig(int tracks, int steps) {
  PlannerConfig config = fastTestConfig();
  config.tracks.count = tracks;
  config.tracks.steps = steps;
  config.target.samples = 8;
  config.evaluation.mode = EvaluationMode::Exhaustive;
  return config;
}

std::vector<FrameRecord> runTracker(BoxWorld& world, const PlannerConfig& config,
                                    const ScriptedTarget& target, double frameDt, bool realTime) {
  return runTracker(world.scene(), config, target, frameDt, realTime, nullptr);
}

std::vector<FrameRecord> runTracker(const Scene& scene, const PlannerConfig& config,
                                    const ScriptedTarget& target, double frameDt, bool realTime,
                                    std::shared_ptr<TrackEvaluator> evaluator) {
  if (!evaluator) evaluator = std::make_shared<CpuTrackEvaluator>();
  auto tracker = Tracker::create(scene, config, std::move(evaluator));
  if (!tracker) throw std::runtime_error(tracker.status().message());
  Tracker& t = *tracker.value();
  std::vector<FrameRecord> frames;
  if (Status s = t.reset(target.stateAt(0), nullptr); !s) throw std::runtime_error(s.message());
  const int count = static_cast<int>(target.duration() / frameDt);
  frames.reserve(count);
  for (int f = 1; f <= count; ++f) {
    const double time = f * frameDt;
    FrameRecord r;
    r.time = time;
    r.target = target.stateAt(time);
    if (Status s = t.update(frameDt, r.target, r.pose); !s) throw std::runtime_error(s.message());
    r.visibility =
        probeVisibility(*scene.snapshot()->rays, r.pose.position,
                        r.target.position + config.target.offsetM, config.target.radiusM);
    r.plan = t.currentPlan();
    r.stats = t.stats();
    frames.push_back(std::move(r));
    if (realTime) std::this_thread::sleep_for(std::chrono::duration<double>(frameDt));
  }
  return frames;
}

}  // namespace cinetrack::test
