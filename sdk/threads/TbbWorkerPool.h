/* SPDX-License-Identifier: MIT */
#pragma once
// The default worker pool: a budget of `threads` threads, one of them a plan thread the
// pool owns (started on the first background job, so a context that plans only inside
// its updates never starts it) and the rest TBB workers of one task arena.
//
// - Background jobs (async plans) queue on the plan thread and run one at a time, inside
//   the arena, so each plan spreads over the whole budget and trackers that share a
//   context never plan at the same moment.
// - parallelFor and runConfined from any thread run inside the same arena. A host thread
//   that calls them takes the arena's one slot for callers when it is free; while the
//   plan thread holds it, the call runs on the arena's threads and the host thread waits
//   for it (a static rebuild or a large batch of host rays waits for free threads rather
//   than adding any).
// - TBB's own limit still holds: a process gets at most one TBB worker fewer than the
//   machine has hardware threads, whatever the arena asks for.

#include <tbb/task_arena.h>

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <thread>

#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

class TbbWorkerPool final : public WorkerPool {
 public:
  // threads >= 1: the budget, the plan thread included.
  explicit TbbWorkerPool(int threads);
  ~TbbWorkerPool() override;  // waits for every job handed to submit()
  TbbWorkerPool(const TbbWorkerPool&) = delete;
  TbbWorkerPool& operator=(const TbbWorkerPool&) = delete;

  int concurrency() const override { return threads_; }
  void parallelFor(uint32_t count, const std::function<void(uint32_t)>& task) override;
  void submit(std::function<void()> job, PlanThreadPriority priority) override;
  void runConfined(const std::function<void()>& work) override;

  // Whether the plan thread has been started (tests: a sync-only context starts none).
  bool planThreadStarted() const;

 private:
  struct Job {
    std::function<void()> work;
    PlanThreadPriority priority;
  };
  void runPlanThread();

  const int threads_;
  std::unique_ptr<tbb::task_arena> arena_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;
  bool stopping_ = false;
  std::thread planThread_;
};

// The process-wide pool of the given budget for code that has no context: tests,
// benchmarks and tools that build evaluators or backends directly. 0 = every hardware
// thread. Never destroyed, so no static destructor races a TBB worker at exit.
WorkerPoolPtr sharedTbbWorkerPool(int threads = 0);

}  // namespace cinetrack
