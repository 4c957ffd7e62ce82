// SPDX-License-Identifier: MIT
#include "sdk/threads/TbbWorkerPool.h"

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <map>

namespace cinetrack {

TbbWorkerPool::TbbWorkerPool(int threads)
    : threads_(std::max(1, threads)),
      // One slot for callers (the plan thread, or a host thread), the rest for workers.
      arena_(std::make_unique<tbb::task_arena>(threads_, 1)) {
  arena_->initialize();
}

TbbWorkerPool::~TbbWorkerPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (planThread_.joinable()) planThread_.join();
}

void TbbWorkerPool::parallelFor(uint32_t count, const std::function<void(uint32_t)>& task) {
  if (count == 0) return;
  if (count == 1 || threads_ == 1) {
    // Nothing to share: run here, in the arena so that nothing inside asks for workers.
    arena_->execute([&] {
      for (uint32_t i = 0; i < count; ++i) task(i);
    });
    return;
  }
  arena_->execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<uint32_t>(0, count, 1),
        [&](const tbb::blocked_range<uint32_t>& range) {
          // Isolated: a thread waiting inside a task never picks up another task of the
          // same loop (its scratch is in use).
          tbb::this_task_arena::isolate([&] {
            for (uint32_t i = range.begin(); i != range.end(); ++i) task(i);
          });
        },
        tbb::simple_partitioner());
  });
}

void TbbWorkerPool::runConfined(const std::function<void()>& work) {
  arena_->execute([&] { work(); });
}

void TbbWorkerPool::submit(std::function<void()> job, PlanThreadPriority priority) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    jobs_.push_back(Job{std::move(job), priority});
    if (!planThread_.joinable()) planThread_ = std::thread([this] { runPlanThread(); });
  }
  wake_.notify_one();
}

bool TbbWorkerPool::planThreadStarted() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return planThread_.joinable();
}

void TbbWorkerPool::runPlanThread() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
    // Jobs handed in before the pool began to stop still run: their owners wait for them.
    if (jobs_.empty()) return;
    Job job = std::move(jobs_.front());
    jobs_.pop_front();
    lock.unlock();
    // An unprivileged process cannot raise a thread back once lowered, so a Low job
    // leaves the plan thread low for the jobs after it (ThreadPriority.h).
    setCurrentThreadPriority(job.priority);
    arena_->execute([&] { job.work(); });
    lock.lock();
  }
}

WorkerPoolPtr sharedTbbWorkerPool(int threads) {
  static std::mutex mutex;
  // Leaked on purpose (see the header): pools are never destroyed.
  static auto* pools = new std::map<int, WorkerPoolPtr>();
  const int budget = threads > 0 ? threads : std::max(1, tbb::info::default_concurrency());
  std::lock_guard<std::mutex> lock(mutex);
  WorkerPoolPtr& pool = (*pools)[budget];
  if (!pool) pool = std::make_shared<TbbWorkerPool>(budget);
  return pool;
}

}  // namespace cinetrack
