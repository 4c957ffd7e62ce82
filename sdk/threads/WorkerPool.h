/* SPDX-License-Identifier: MIT */
#pragma once
// The threads cinetrack's work runs on. One pool per context, shared by its scenes (ray
// tracing, BVH builds) and trackers (plans): the context's worker_threads is the budget of
// the whole pool, so trackers and scenes added later never add threads of their own.
//
// Two implementations: TbbWorkerPool, the default (one plan thread of the pool's own plus
// TBB workers, worker_threads in all), and HostJobPool, which runs everything on the
// host's job system and starts no thread.
//
// Contracts every implementation keeps, and every caller relies on:
// - parallelFor returns once every task has returned; tasks may run on any thread, the
//   calling one included, in any order and at once. Results must not depend on which.
// - Nothing calls parallelFor from inside one of its own tasks: a task that traces rays
//   traces them on its own thread (RaySnapshot::classifyOnCallingThread).
// - parallelFor may be called from a background job (a plan calls it from there) and from
//   a host thread (a sync plan, a large ct_scene_classify_rays batch).
// - A submitted background job runs exactly once, even while the pool is being
//   destroyed: destroying a pool waits for the jobs handed to it.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>

#include "sdk/threads/ThreadPriority.h"

namespace cinetrack {

class WorkerPool {
 public:
  virtual ~WorkerPool() = default;

  // How many tasks may run at once: callers split their work into a few times this many
  // tasks. At least 1.
  virtual int concurrency() const = 0;

  // Runs task(i) for every i in [0, count) and returns when all have returned.
  virtual void parallelFor(uint32_t count, const std::function<void(uint32_t)>& task) = 0;

  // Starts job in the background and returns at once. The job runs with the priority
  // asked for where the pool owns the thread (TbbWorkerPool); a host job system decides
  // its own priorities.
  virtual void submit(std::function<void()> job, PlanThreadPriority priority) = 0;

  // Runs work on the calling thread such that a library that parallelises internally
  // with TBB (Embree's BVH builds) stays inside the pool's budget: with TBB workers of
  // the pool's own, or on the calling thread alone when the pool has none to lend.
  virtual void runConfined(const std::function<void()>& work) = 0;
};

using WorkerPoolPtr = std::shared_ptr<WorkerPool>;

// Runs work on the calling thread inside a TBB arena of one slot and no worker: a library
// that parallelises with TBB inside it (Embree) then runs on this thread alone, and TBB
// starts no worker for it.
void runOnCallingThreadAlone(const std::function<void()>& work);

// Splits count items into about four tasks per unit of concurrency (at least one item a
// task), so that a task that ends early leaves the pool's threads other work to take.
uint32_t tasksFor(const WorkerPool& pool, size_t count);

// The items [first, last) of task `task` out of `tasks` over count items.
struct TaskItems {
  size_t first = 0;
  size_t last = 0;
};
TaskItems itemsOfTask(uint32_t task, uint32_t tasks, size_t count);

}  // namespace cinetrack
