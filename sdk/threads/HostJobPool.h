/* SPDX-License-Identifier: MIT */
#pragma once
// A worker pool on the host's job system (ct_job_system in the C ABI): cinetrack's tasks
// and background jobs run on the host's threads, and the pool starts no thread.
//
// - parallelFor hands the tasks to runTasks and returns when it does.
// - submit hands the job to startJob; the job must run exactly once, on any thread.
// - runConfined runs on the calling thread alone, inside a TBB arena with no worker
//   slot: Embree's BVH builds, which parallelise through TBB, then run single-threaded on
//   the thread that commits the scene, and TBB starts no worker for them.
// - Exceptions never cross the host's functions: one thrown by a task is caught on the
//   host's thread and rethrown by parallelFor once runTasks has returned.

#include <atomic>
#include <condition_variable>
#include <mutex>

#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

struct HostJobSystem {
  using TaskFn = void (*)(void* taskData, uint32_t index);
  using JobFn = void (*)(void* jobData);
  // Runs task(taskData, i) for every i in [0, count) and returns when all have returned.
  void (*runTasks)(void* user, TaskFn task, void* taskData, uint32_t count) = nullptr;
  // Starts job(jobData) on a thread of the host's and returns at once.
  void (*startJob)(void* user, JobFn job, void* jobData) = nullptr;
  void* user = nullptr;
  // How many of the host's threads run tasks at once (how finely work is split), >= 1.
  int concurrency = 1;
};

class HostJobPool final : public WorkerPool {
 public:
  explicit HostJobPool(const HostJobSystem& jobs);
  ~HostJobPool() override;  // waits for every job handed to submit()
  HostJobPool(const HostJobPool&) = delete;
  HostJobPool& operator=(const HostJobPool&) = delete;

  int concurrency() const override { return jobs_.concurrency; }
  void parallelFor(uint32_t count, const std::function<void(uint32_t)>& task) override;
  void submit(std::function<void()> job, PlanThreadPriority priority) override;
  void runConfined(const std::function<void()>& work) override;

 private:
  static void runJob(void* jobData);
  void jobFinished();

  const HostJobSystem jobs_;
  std::mutex mutex_;
  std::condition_variable idle_;
  int jobsInFlight_ = 0;
};

}  // namespace cinetrack
