// SPDX-License-Identifier: MIT
// A target walks through a closed door into a room the camera cannot follow it into: the
// room's walls, ceiling and door are solid, so no track reaches inside. With cuts on
// (sdk/tracker/EditorCut.h) the tracker cuts to a viewpoint in the room once the target
// has been out of sight for cuts.unseen_s; with them off the camera waits outside until
// the safety net finds it lost. With async plans, the search for the cut's viewpoint (and
// every other ray query of an update) traces on the host's thread and never waits for the
// pool whose threads run the plans.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <thread>
#include <utility>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/tracker/EditorCut.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack::test {
namespace {

// The room: x in [-5, 5], z in [-12, -4], under a 2.4 m ceiling; the walls are 2 m thick
// (as thick as the track steps cannot cross between two samples) and the target's path
// crosses the front one (z = -4 to -2) at x = 0, where a door stands closed.
constexpr double kRoomFrontZ = -4;
void buildRoom(BoxWorld& world) {
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));  // ground
  world.addBox(Vec3(-7, 0, -4), Vec3(7, 4.4, -2));    // front wall with the closed door
  world.addBox(Vec3(-7, 0, -14), Vec3(7, 4.4, -12));
  world.addBox(Vec3(-7, 0, -12), Vec3(-5, 4.4, -4));
  world.addBox(Vec3(5, 0, -12), Vec3(7, 4.4, -4));
  world.addBox(Vec3(-5, 2.4, -12), Vec3(5, 4.4, -4));  // ceiling
  world.commit();
}

bool insideRoom(const Vec3& p) {
  return p.x() > -5 && p.x() < 5 && p.z() > -12 && p.z() < kRoomFrontZ && p.y() < 2.4;
}

struct DoorRun {
  std::vector<FrameRecord> frames;
  int unseenInRoomFrames = 0;  // frames with the target in the room and out of sight
};

// Counts the ray calls made on one thread (the host's), by how they were asked to trace:
// classify(), which may hand the batch to the backend's pool, or classifyOnCallingThread().
struct ThreadRayCalls {
  std::thread::id watched = std::this_thread::get_id();
  std::atomic<int> pooled{0};
  std::atomic<int> onCallingThread{0};
  void count(std::atomic<int>& calls) const {
    if (std::this_thread::get_id() == watched) ++calls;
  }
};

class WatchedSnapshot final : public RaySnapshot {
 public:
  WatchedSnapshot(RaySnapshotPtr traced, std::shared_ptr<ThreadRayCalls> calls)
      : traced_(std::move(traced)), calls_(std::move(calls)) {}
  void classify(const RayQuery* rays, size_t count, float epsilon,
                RayClass* classes) const override {
    calls_->count(calls_->pooled);
    traced_->classify(rays, count, epsilon, classes);
  }
  void classifyOnCallingThread(const RayQuery* rays, size_t count, float epsilon,
                               RayClass* classes) const override {
    calls_->count(calls_->onCallingThread);
    traced_->classifyOnCallingThread(rays, count, epsilon, classes);
  }
  const RaySnapshot& traced() const override { return traced_->traced(); }

 private:
  RaySnapshotPtr traced_;
  std::shared_ptr<ThreadRayCalls> calls_;
};

class WatchedBackend final : public RayBackend {
 public:
  explicit WatchedBackend(std::shared_ptr<ThreadRayCalls> calls)
      : traced_(EmbreeRayBackend::create(0).value()), calls_(std::move(calls)) {}
  const char* name() const override { return traced_->name(); }
  Status addMesh(MeshId id, MeshDataPtr mesh) override {
    return traced_->addMesh(id, std::move(mesh));
  }
  void removeMesh(MeshId id) override { traced_->removeMesh(id); }
  Status addInstance(InstanceId id, MeshId mesh, const Mat4& transform, uint32_t flags) override {
    return traced_->addInstance(id, mesh, transform, flags);
  }
  void setTransform(InstanceId id, const Mat4& transform) override {
    traced_->setTransform(id, transform);
  }
  void removeInstance(InstanceId id) override { traced_->removeInstance(id); }
  Result<RaySnapshotPtr> commit() override {
    auto rays = traced_->commit();
    if (!rays) return rays.status();
    return RaySnapshotPtr(std::make_shared<WatchedSnapshot>(std::move(rays).value(), calls_));
  }

 private:
  std::unique_ptr<RayBackend> traced_;
  std::shared_ptr<ThreadRayCalls> calls_;
};

DoorRun walkThroughTheDoor(bool cuts, bool async = false,
                           std::shared_ptr<ThreadRayCalls> watch = nullptr) {
  PlannerConfig config = fastTestConfig();
  config.cuts.enabled = cuts;
  config.threads.async = async;
  // Collisions cost five times the default, so that no plan takes the camera through the
  // walls after the target: the camera stays outside, as it would outside a real building.
  config.costs.weights.collision = 5;
  BoxWorld world(watch ? std::make_unique<WatchedBackend>(watch) : nullptr);
  buildRoom(world);
  // In through the door, then across the room to its left; 15.6 m at 1.5 m/s.
  const ScriptedTarget target({Vec3(0, 0, 4), Vec3(0, 0, -7), Vec3(-3, 0, -9), Vec3(-3, 0, -9.5)},
                              1.5);
  DoorRun run;
  run.frames = runTracker(world, config, target);
  for (const FrameRecord& f : run.frames)
    if (f.target.position.z() < kRoomFrontZ - 0.4 && f.visibility == 0) ++run.unseenInRoomFrames;
  return run;
}

TEST(TrackerEditorCut, TheCameraCutsIntoTheRoomTheTargetEntered) {
  const DoorRun run = walkThroughTheDoor(true);
  ASSERT_FALSE(run.frames.empty());
  const PlannerConfig config = fastTestConfig();
  int cutFrame = -1;
  for (size_t i = 0; i < run.frames.size(); ++i) {
    const FrameRecord& f = run.frames[i];
    if (f.pose.cut != CutReason::None) {
      EXPECT_EQ(f.pose.cut, CutReason::Editor) << "frame " << i;
      if (cutFrame < 0) cutFrame = static_cast<int>(i);
    }
  }
  ASSERT_GT(cutFrame, 0) << "no editor cut";
  const FrameRecord& before = run.frames[cutFrame - 1];
  const FrameRecord& at = run.frames[cutFrame];
  EXPECT_EQ(at.stats.editorCuts, before.stats.editorCuts + 1);
  EXPECT_EQ(at.stats.teleportCuts, 0u);
  EXPECT_LT(at.target.position.z(), kRoomFrontZ) << "a cut before the target was in the room";
  EXPECT_TRUE(insideRoom(at.pose.position));
  EXPECT_EQ(at.visibility, 1.0);
  const Vec3 centre = at.target.position + config.target.offsetM;
  EXPECT_TRUE(cutKeepsContinuity(before.pose.position, at.pose.position, centre, at.target.velocity,
                                 config.cuts.minAngleDeg));
  // At most one cut per cuts.min_interval_s over the 10.4 s run.
  EXPECT_EQ(run.frames.back().stats.editorCuts, 1u);
  std::printf("editor cut at %.2f s (frame %d)\n", at.time, cutFrame);
}

TEST(TrackerEditorCut, CutsShortenTheTimeTheTargetIsUnseen) {
  const DoorRun with = walkThroughTheDoor(true);
  const DoorRun without = walkThroughTheDoor(false);
  ASSERT_FALSE(without.frames.empty());
  EXPECT_EQ(without.frames.back().stats.editorCuts, 0u);
  // Without editor cuts the camera outside is cut back only by the safety net once it has
  // drifted off past twice its reach (a lost-camera cut).
  for (const FrameRecord& f : without.frames) EXPECT_NE(f.pose.cut, CutReason::Editor);
  std::printf("unseen frames in the room: %d with cuts, %d without\n", with.unseenInRoomFrames,
              without.unseenInRoomFrames);
  EXPECT_LT(with.unseenInRoomFrames, without.unseenInRoomFrames);
}

// The pool's threads may be busy with plans for tens of milliseconds; an update that
// handed a batch to the pool would wait for them (a frame of 20 ms with four cameras on
// two cores, docs/BENCHMARKS.md "Many cameras on one context").
TEST(TrackerEditorCut, TheHostThreadsRaysNeverGoToThePlanPool) {
  auto calls = std::make_shared<ThreadRayCalls>();
  const DoorRun run = walkThroughTheDoor(true, /*async=*/true, calls);
  ASSERT_FALSE(run.frames.empty());
  // The reset's goal selection, every update's sight probe and guard, and the cut's search
  // where the plans' timing lets a cut happen (not asserted: async plans arrive when the
  // machine lets them, slower in a sanitizer build).
  EXPECT_GT(run.frames.back().stats.plans, 10u);
  EXPECT_EQ(calls->pooled.load(), 0) << "ray calls from the host's thread that may use the pool";
  // The harness's own probe makes one call a frame, on this thread too.
  EXPECT_GT(calls->onCallingThread.load(), static_cast<int>(run.frames.size()))
      << "every update traces its sight probe";
}

}  // namespace
}  // namespace cinetrack::test
