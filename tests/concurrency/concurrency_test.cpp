// SPDX-License-Identifier: MIT
// The C ABI's threading rules, exercised exactly as the header allows them, for the
// ThreadSanitizer build (scripts/test.sh --with-tsan) and every other build:
//   - different handles on different threads at once: eight trackers, each with its own
//     scene, each scene edited, committed and its tracker updated on its own thread;
//   - a scene shared by several trackers, edited and committed from the one thread that
//     updates them while their async plans are in flight (plans trace their snapshot);
//   - several threads classifying rays on one scene at once while nobody edits it;
//   - handles created on one thread, used and destroyed on another (one at a time);
//   - a context on the host's job system (ct_job_system): every plan, ray batch and BVH
//     build on the test's own threads, the choices bit-identical to cinetrack's own
//     threads, and no thread started by the library.
// Every result is checked too (finite poses, classes equal to a single-threaded run), so
// the test means something without a sanitizer as well.
//
// TBB and Embree are not built with ThreadSanitizer, so synchronisation inside them is
// invisible to it: work they hand to TBB's worker threads would be reported as racing
// with whatever set it up. Under ThreadSanitizer this host therefore allows TBB no worker
// threads (a host may configure TBB so; the context also asks for one worker), and their
// tasks stay on the thread that started them. The concurrency under test is the
// library's own: host threads, plan workers, snapshots shared between them.
#include <dirent.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "cinetrack/cinetrack.h"

#if defined(__SANITIZE_THREAD__)
#include <tbb/global_control.h>
#endif

namespace {

#if defined(__SANITIZE_THREAD__)
const tbb::global_control kNoTbbWorkers(tbb::global_control::max_allowed_parallelism, 1);
#endif

#define CT_EXPECT_OK(call)                                                        \
  do {                                                                            \
    const ct_status status_ = (call);                                             \
    EXPECT_EQ(status_, CT_OK) << #call << ": " << ct_status_name(status_) << ": " \
                              << ct_last_error_message();                         \
  } while (0)

const float kCube[24] = {-0.5f, -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, 0.5f, 0.5f,
                         -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, -0.5f, 0.5f, 0.5f,
                         -0.5f, 0.5f,  0.5f,  0.5f,  0.5f,  -0.5f, 0.5f, 0.5f};
// Counter-clockwise seen from outside.
const uint32_t kCubeTriangles[36] = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                     3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};

void boxTransform(double m[16], double cx, double cy, double cz, double sx, double sy, double sz) {
  std::memset(m, 0, 16 * sizeof(double));
  m[0] = sx;
  m[5] = sy;
  m[10] = sz;
  m[12] = cx;
  m[13] = cy;
  m[14] = cz;
  m[15] = 1;
}

// Small plans, so that many run (and run while the host commits) even under TSan.
// The default predictor (Bullet), so each plan also steps its own physics world.
constexpr const char* kConfig =
    R"({"threads": {"async": true}, "tracks": {"count": 48, "steps": 16}, "target": {"samples": 8}})";
constexpr double kFrame = 1.0 / 60.0;

struct TestScene {
  ct_scene scene = nullptr;
  std::vector<uint32_t> movers;  // dynamic instances moved every frame
};

TestScene makeScene(ct_context context, int variant) {
  TestScene s;
  uint32_t cube = 0, id = 0;
  double m[16];
  EXPECT_EQ(ct_scene_create(context, &s.scene), CT_OK);
  EXPECT_EQ(ct_scene_add_mesh(s.scene, kCube, 8, kCubeTriangles, 12, &cube), CT_OK);
  boxTransform(m, 0, -0.5, -20, 60, 1, 60);
  EXPECT_EQ(ct_scene_add_instance(s.scene, cube, m, 0, &id), CT_OK);
  for (int i = 0; i < 6; ++i) {
    boxTransform(m, (i % 2 ? 3.0 : -3.0) + 0.1 * variant, 1.5, -4.0 * i, 1, 3, 1);
    EXPECT_EQ(ct_scene_add_instance(s.scene, cube, m, 0, &id), CT_OK);
  }
  for (int i = 0; i < 3; ++i) {
    boxTransform(m, -1.0 + i, 2.5, -6.0 * i, 0.6, 0.6, 0.6);
    EXPECT_EQ(ct_scene_add_instance(s.scene, cube, m, CT_INSTANCE_DYNAMIC, &id), CT_OK);
    s.movers.push_back(id);
  }
  EXPECT_EQ(ct_scene_commit(s.scene), CT_OK);
  return s;
}

void moveAndCommit(TestScene& s, int frame) {
  double m[16];
  for (size_t i = 0; i < s.movers.size(); ++i) {
    const double phase = 0.05 * frame + static_cast<double>(i);
    boxTransform(m, 2.0 * std::sin(phase), 2.5 + 0.5 * std::cos(phase),
                 -6.0 * static_cast<double>(i) - 0.02 * frame, 0.6, 0.6, 0.6);
    CT_EXPECT_OK(ct_scene_set_transform(s.scene, s.movers[i], m));
    // The velocity of that motion: the plans launched after this commit build and trace
    // motion slices on this thread while other plans trace older ones on the workers.
    const double velocity[3] = {0.05 * 2.0 * std::cos(phase) / kFrame,
                                -0.05 * 0.5 * std::sin(phase) / kFrame, -0.02 / kFrame};
    const double spin[3] = {0, 0.5, 0};
    CT_EXPECT_OK(ct_scene_set_instance_velocity(s.scene, s.movers[i], velocity, spin));
  }
  CT_EXPECT_OK(ct_scene_commit(s.scene));
}

ct_target_state targetAt(int frame) {
  ct_target_state t;
  std::memset(&t, 0, sizeof t);
  t.struct_size = sizeof t;
  const double speed = 1.5;
  t.position[2] = -speed * kFrame * frame;
  t.velocity[2] = -speed;
  t.desired_velocity[2] = -speed;
  return t;
}

bool poseIsFinite(const ct_camera_pose& p) {
  for (double v : p.position)
    if (!std::isfinite(v)) return false;
  for (double v : p.orientation)
    if (!std::isfinite(v)) return false;
  return std::isfinite(p.visibility);
}

class Concurrency : public ::testing::Test {
 protected:
  void SetUp() override {
    ct_context_desc desc{};
    desc.struct_size = sizeof desc;
    desc.backend = CT_BACKEND_EMBREE;
    desc.worker_threads = 1;
    ASSERT_EQ(ct_context_create(&desc, &context_), CT_OK) << ct_last_error_message();
  }
  void TearDown() override { ct_context_destroy(context_); }
  ct_context context_ = nullptr;
};

TEST_F(Concurrency, EightTrackersOnEightThreadsOverSeparateScenes) {
  constexpr int kThreads = 8;
  constexpr int kFrames = 240;
  constexpr int kMaxFrames = 60000;
  std::vector<TestScene> scenes;
  std::vector<ct_tracker> trackers(kThreads, nullptr);
  for (int i = 0; i < kThreads; ++i) {
    scenes.push_back(makeScene(context_, i));
    ASSERT_EQ(ct_tracker_create(scenes[i].scene, kConfig, &trackers[i]), CT_OK)
        << ct_last_error_message();
  }
  std::atomic<int> nonFinite{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < kThreads; ++i) {
    // Each thread uses only its own scene and tracker: different handles, concurrently.
    threads.emplace_back([&, i] {
      ct_camera_pose pose{};
      pose.struct_size = sizeof pose;
      ct_tracker_stats stats{};
      stats.struct_size = sizeof stats;
      // The frames, then on until a plan has come back (a sanitizer may slow plans down a
      // lot); the bound only stops a hang.
      for (int frame = 1; frame <= kFrames || frame <= kMaxFrames; ++frame) {
        if (frame > kFrames) {
          CT_EXPECT_OK(ct_tracker_get_stats(trackers[i], &stats));
          if (stats.plans + stats.dropped_plans > 0) break;
        }
        moveAndCommit(scenes[i], frame);
        const ct_target_state target = targetAt(frame);
        CT_EXPECT_OK(ct_tracker_update(trackers[i], kFrame, &target, &pose));
        if (!poseIsFinite(pose)) ++nonFinite;
        std::this_thread::sleep_for(std::chrono::microseconds(500));  // lets some plans finish
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(nonFinite.load(), 0);
  for (int i = 0; i < kThreads; ++i) {
    ct_tracker_stats stats{};
    stats.struct_size = sizeof stats;
    ASSERT_EQ(ct_tracker_get_stats(trackers[i], &stats), CT_OK);
    EXPECT_GT(stats.plans + stats.dropped_plans, 0u) << "tracker " << i << " never finished a plan";
    EXPECT_EQ(stats.failed_plans, 0u);
    ct_tracker_destroy(trackers[i]);
    ct_scene_destroy(scenes[i].scene);
  }
}

// Several trackers share a scene that their one host thread moves and commits between
// their updates while their plans are in flight; two such hosts run at once.
TEST_F(Concurrency, TrackersSharingASceneCommittedWhilePlansRun) {
  constexpr int kHosts = 2;
  constexpr int kTrackersPerScene = 3;
  constexpr int kFrames = 300;
  constexpr int kMaxFrames = 60000;
  std::atomic<int> commitsDuringPlans{0};
  std::atomic<int> nonFinite{0};
  std::atomic<uint64_t> finishedPlans{0};
  std::vector<TestScene> scenes;
  for (int h = 0; h < kHosts; ++h) scenes.push_back(makeScene(context_, h));

  std::vector<std::thread> hosts;
  for (int h = 0; h < kHosts; ++h) {
    hosts.emplace_back([&, h] {
      // Made on this thread, used only here, destroyed here.
      ct_tracker trackers[kTrackersPerScene] = {};
      for (ct_tracker& t : trackers) CT_EXPECT_OK(ct_tracker_create(scenes[h].scene, kConfig, &t));
      ct_camera_pose pose{};
      pose.struct_size = sizeof pose;
      ct_tracker_stats stats{};
      stats.struct_size = sizeof stats;
      // The frames, then on until a commit has met a plan in flight and a plan has come
      // back (a sanitizer may slow plans down a lot); the bound only stops a hang.
      uint64_t finishedHere = 0;
      for (int frame = 1;
           frame <= kFrames ||
           ((commitsDuringPlans.load() == 0 || finishedHere == 0) && frame <= kMaxFrames);
           ++frame) {
        bool inFlight = false;
        finishedHere = 0;
        for (ct_tracker t : trackers) {
          CT_EXPECT_OK(ct_tracker_get_stats(t, &stats));
          inFlight = inFlight || stats.plan_in_flight != 0;
          finishedHere += stats.plans + stats.dropped_plans;
        }
        moveAndCommit(scenes[h], frame);
        if (inFlight) ++commitsDuringPlans;
        for (int k = 0; k < kTrackersPerScene; ++k) {
          ct_target_state target = targetAt(frame);
          target.position[0] = 0.5 * k;  // three targets side by side
          CT_EXPECT_OK(ct_tracker_update(trackers[k], kFrame, &target, &pose));
          if (!poseIsFinite(pose)) ++nonFinite;
        }
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
      for (ct_tracker t : trackers) {
        CT_EXPECT_OK(ct_tracker_get_stats(t, &stats));
        EXPECT_EQ(stats.failed_plans, 0u);
        finishedPlans += stats.plans + stats.dropped_plans;
        ct_tracker_destroy(t);  // waits for its plan in flight
      }
    });
  }
  for (std::thread& t : hosts) t.join();
  for (TestScene& s : scenes) ct_scene_destroy(s.scene);
  EXPECT_EQ(nonFinite.load(), 0);
  EXPECT_GT(finishedPlans.load(), 0u);
  EXPECT_GT(commitsDuringPlans.load(), 0) << "no commit ever happened while a plan was in flight";
}

TEST_F(Concurrency, ThreadsClassifyOneSceneAtOnce) {
  constexpr int kThreads = 4;
  constexpr uint32_t kRays = 512;
  TestScene s = makeScene(context_, 0);
  std::vector<float> origins(3 * kRays), targets(3 * kRays);
  for (uint32_t i = 0; i < kRays; ++i) {
    const double a = 0.0123 * i;
    origins[3 * i] = static_cast<float>(6 * std::cos(a));
    origins[3 * i + 1] = static_cast<float>(0.2 + (i % 7) * 0.5);
    origins[3 * i + 2] = static_cast<float>(-10 + 6 * std::sin(a));
    targets[3 * i] = static_cast<float>(-6 * std::cos(a));
    targets[3 * i + 1] = 1.5f;
    targets[3 * i + 2] = static_cast<float>(-10 - 6 * std::sin(a));
  }
  std::vector<uint8_t> reference(kRays);
  ASSERT_EQ(
      ct_scene_classify_rays(s.scene, origins.data(), targets.data(), kRays, reference.data()),
      CT_OK);
  int occluded = 0;
  for (uint8_t c : reference) occluded += c == CT_RAY_OCCLUDED;
  ASSERT_GT(occluded, 0) << "the rays must hit something for the comparison to mean anything";

  std::atomic<int> mismatches{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      std::vector<uint8_t> classes(kRays);
      for (int round = 0; round < 20; ++round) {
        CT_EXPECT_OK(
            ct_scene_classify_rays(s.scene, origins.data(), targets.data(), kRays, classes.data()));
        if (classes != reference) ++mismatches;
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(mismatches.load(), 0);
  ct_scene_destroy(s.scene);
}

// Handles may move between threads as long as one thread uses them at a time: made
// here, updated on a second thread, destroyed on a third, in an order that leaves the
// scene and context to be freed by the last tracker.
TEST_F(Concurrency, HandlesHandedBetweenThreads) {
  TestScene s = makeScene(context_, 3);
  ct_tracker tracker = nullptr;
  ASSERT_EQ(ct_tracker_create(s.scene, kConfig, &tracker), CT_OK);
  ct_scene_destroy(s.scene);  // the tracker keeps it alive
  std::thread user([&] {
    ct_camera_pose pose{};
    pose.struct_size = sizeof pose;
    for (int frame = 1; frame <= 120; ++frame) {
      const ct_target_state target = targetAt(frame);
      CT_EXPECT_OK(ct_tracker_update(tracker, kFrame, &target, &pose));
      EXPECT_TRUE(poseIsFinite(pose));
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  user.join();
  std::thread destroyer([&] { ct_tracker_destroy(tracker); });
  destroyer.join();
}

// ---- A host's job system ------------------------------------------------------------

// The threads of this process (Linux: the entries of /proc/self/task).
int processThreadCount() {
  DIR* dir = opendir("/proc/self/task");
  if (!dir) return -1;
  int count = 0;
  while (const dirent* entry = readdir(dir))
    if (entry->d_name[0] != '.') ++count;
  closedir(dir);
  return count;
}

// A minimal job system as an engine would give one: a fixed set of threads of the host's
// own taking work from one queue. run_tasks shares a batch between the calling thread
// and the queue's threads; start_job queues a job. It records which threads ran what.
class HostThreads {
 public:
  explicit HostThreads(int threads) {
    for (int i = 0; i < threads; ++i) threads_.emplace_back([this] { serve(); });
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::thread& t : threads_) own_.insert(t.get_id());
  }
  ~HostThreads() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  ct_job_system jobSystem() {
    ct_job_system jobs{};
    jobs.struct_size = sizeof jobs;
    jobs.concurrency = static_cast<uint32_t>(threads_.size()) + 1;
    jobs.run_tasks = &HostThreads::runTasks;
    jobs.start_job = &HostThreads::startJob;
    jobs.user_data = this;
    return jobs;
  }

  int tasksRun() const { return tasks_.load(); }
  int jobsRun() const { return jobs_.load(); }
  // Threads that ran a task or a job but are neither the queue's nor `caller`.
  int foreignThreads(std::thread::id caller) const {
    std::lock_guard<std::mutex> lock(mutex_);
    int foreign = 0;
    for (const std::thread::id& id : seen_) foreign += id != caller && !own_.count(id);
    return foreign;
  }

 private:
  struct Batch {
    ct_task_fn task;
    void* data;
    uint32_t count;
    std::atomic<uint32_t> next{0};
    std::atomic<uint32_t> done{0};
  };

  static void runTasks(void* user, ct_task_fn task, void* data, uint32_t count) {
    auto* self = static_cast<HostThreads*>(user);
    auto batch = std::make_shared<Batch>();
    batch->task = task;
    batch->data = data;
    batch->count = count;
    for (size_t i = 0; i < self->threads_.size(); ++i)
      self->push([self, batch] { self->work(*batch); });
    self->work(*batch);  // the caller works too, so a batch never waits for a free thread
    while (batch->done.load() < count) std::this_thread::yield();
  }
  static void startJob(void* user, ct_job_fn job, void* data) {
    auto* self = static_cast<HostThreads*>(user);
    self->push([self, job, data] {
      self->note();
      self->jobs_.fetch_add(1);
      job(data);
    });
  }

  void work(Batch& batch) {
    for (uint32_t i = batch.next.fetch_add(1); i < batch.count; i = batch.next.fetch_add(1)) {
      note();
      tasks_.fetch_add(1);
      batch.task(batch.data, i);
      batch.done.fetch_add(1);
    }
  }
  void note() {
    std::lock_guard<std::mutex> lock(mutex_);
    seen_.insert(std::this_thread::get_id());
  }
  void push(std::function<void()> item) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      queue_.push_back(std::move(item));
    }
    wake_.notify_one();
  }
  void serve() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;
      std::function<void()> item = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      item();
      lock.lock();
    }
  }

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
  std::set<std::thread::id> own_;
  std::set<std::thread::id> seen_;
  std::atomic<int> tasks_{0};
  std::atomic<int> jobs_{0};
};

ct_context contextOn(const ct_job_system* jobs, uint32_t workerThreads) {
  ct_context_desc desc{};
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  desc.worker_threads = workerThreads;
  desc.job_system = jobs;
  ct_context context = nullptr;
  EXPECT_EQ(ct_context_create(&desc, &context), CT_OK) << ct_last_error_message();
  return context;
}

// Sync plans (inside the updates, so every frame's inputs are the same in both runs) of
// the default size, over moving boxes: every pose of the run, bit for bit.
std::vector<ct_camera_pose> syncRun(ct_context context, int frames) {
  TestScene s = makeScene(context, 0);
  ct_tracker tracker = nullptr;
  EXPECT_EQ(ct_tracker_create(s.scene, R"({"threads": {"async": false}, "tracks": {"count": 600, "steps": 50}})", &tracker),
            CT_OK)
      << ct_last_error_message();
  std::vector<ct_camera_pose> poses;
  for (int frame = 1; frame <= frames && tracker; ++frame) {
    moveAndCommit(s, frame);
    const ct_target_state target = targetAt(frame);
    ct_camera_pose pose{};
    pose.struct_size = sizeof pose;
    CT_EXPECT_OK(ct_tracker_update(tracker, kFrame, &target, &pose));
    poses.push_back(pose);
  }
  ct_tracker_stats stats{};
  stats.struct_size = sizeof stats;
  CT_EXPECT_OK(ct_tracker_get_stats(tracker, &stats));
  EXPECT_GE(stats.plans, 5u) << "the comparison needs plans";
  ct_tracker_destroy(tracker);
  ct_scene_destroy(s.scene);
  return poses;
}

TEST(JobSystem, PlansOnTheHostsThreadsChooseWhatCinetracksOwnThreadsChoose) {
  constexpr int kFrames = 90;  // six plans at the default 4 Hz, and the reset's
  ct_context own = contextOn(nullptr, 2);
  const std::vector<ct_camera_pose> reference = syncRun(own, kFrames);
  ct_context_destroy(own);

  HostThreads host(3);
  const ct_job_system jobs = host.jobSystem();
  ct_context hosted = contextOn(&jobs, 0);
  const std::vector<ct_camera_pose> poses = syncRun(hosted, kFrames);
  ct_context_destroy(hosted);

  ASSERT_EQ(poses.size(), reference.size());
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(std::memcmp(poses[i].position, reference[i].position, sizeof poses[i].position), 0)
        << "frame " << i + 1;
    EXPECT_EQ(
        std::memcmp(poses[i].orientation, reference[i].orientation, sizeof poses[i].orientation), 0)
        << "frame " << i + 1;
  }
  EXPECT_GT(host.tasksRun(), 0) << "the plans' tracks were scored through run_tasks";
  EXPECT_EQ(host.foreignThreads(std::this_thread::get_id()), 0);
}

TEST(JobSystem, AsyncPlansRunAsHostJobsAndTheLibraryStartsNoThread) {
  HostThreads host(3);
  const int threadsBefore = processThreadCount();
  ASSERT_GT(threadsBefore, 0) << "needs /proc/self/task";
  const ct_job_system jobs = host.jobSystem();
  ct_context context = contextOn(&jobs, 0);
  TestScene s = makeScene(context, 1);
  ct_tracker tracker = nullptr;
  ASSERT_EQ(ct_tracker_create(s.scene, kConfig, &tracker), CT_OK) << ct_last_error_message();
  // A batch large enough that the backend splits it over the job system.
  constexpr uint32_t kRays = 1 << 15;
  std::vector<float> origins(3 * kRays), targets(3 * kRays);
  for (uint32_t i = 0; i < kRays; ++i) {
    origins[3 * i] = static_cast<float>(-5 + 10.0 * i / kRays);
    origins[3 * i + 1] = 1.0f;
    origins[3 * i + 2] = 5.0f;
    targets[3 * i] = 0.0f;
    targets[3 * i + 1] = 1.5f;
    targets[3 * i + 2] = -25.0f;
  }
  std::vector<uint8_t> classes(kRays);
  CT_EXPECT_OK(
      ct_scene_classify_rays(s.scene, origins.data(), targets.data(), kRays, classes.data()));

  ct_tracker_stats stats{};
  stats.struct_size = sizeof stats;
  int maxThreads = processThreadCount();
  for (int frame = 1; frame <= 60000; ++frame) {
    moveAndCommit(s, frame);
    const ct_target_state target = targetAt(frame);
    ct_camera_pose pose{};
    pose.struct_size = sizeof pose;
    CT_EXPECT_OK(ct_tracker_update(tracker, kFrame, &target, &pose));
    EXPECT_TRUE(poseIsFinite(pose));
    maxThreads = std::max(maxThreads, processThreadCount());
    CT_EXPECT_OK(ct_tracker_get_stats(tracker, &stats));
    if (frame >= 120 && stats.plans >= 3) break;
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  EXPECT_GE(stats.plans, 3u);
  EXPECT_EQ(stats.failed_plans, 0u);
  ct_tracker_destroy(tracker);
  ct_scene_destroy(s.scene);
  ct_context_destroy(context);
  EXPECT_GE(host.jobsRun(), 3) << "async plans run through start_job";
  EXPECT_GT(host.tasksRun(), 0);
  EXPECT_EQ(host.foreignThreads(std::this_thread::get_id()), 0);
  EXPECT_EQ(maxThreads, threadsBefore) << "the library started threads of its own";
}

TEST(JobSystem, AnIncompleteJobSystemIsRefusedAndNothingIsCreated) {
  HostThreads host(1);
  ct_job_system jobs = host.jobSystem();
  jobs.start_job = nullptr;
  ct_context_desc desc{};
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  desc.job_system = &jobs;
  ct_context context = nullptr;
  EXPECT_EQ(ct_context_create(&desc, &context), CT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(ct_last_error_message(), "job_system.start_job"), nullptr)
      << ct_last_error_message();
  EXPECT_EQ(context, nullptr);
  jobs = host.jobSystem();
  jobs.concurrency = 0;
  EXPECT_EQ(ct_context_create(&desc, &context), CT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(ct_last_error_message(), "job_system.concurrency"), nullptr);
  jobs = host.jobSystem();
  jobs.struct_size = 8;
  EXPECT_EQ(ct_context_create(&desc, &context), CT_ERROR_INVALID_ARGUMENT);
  EXPECT_NE(std::strstr(ct_last_error_message(), "job_system.struct_size"), nullptr);
  EXPECT_EQ(context, nullptr);
}

}  // namespace
