/* SPDX-License-Identifier: MIT */
#pragma once
// A tracker's plans when async is on: at most one job is in flight, run as a background
// job of the context's worker pool (sdk/threads/WorkerPool.h); the host thread hands one
// in and later picks the result up, waiting for it only when asked to
// (waitUntilFinished).

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>

#include "sdk/config/PlannerConfig.h"
#include "sdk/core/Status.h"
#include "sdk/planner/Planner.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

class AsyncPlanWorker {
 public:
  // The job makes its result shared on the worker thread, so that the host thread takes
  // it over without allocating.
  using Job = std::function<Result<std::shared_ptr<PlanResult>>()>;

  // Jobs run on pool's background thread with the given priority (ThreadPriority.h).
  AsyncPlanWorker(WorkerPoolPtr pool, PlanThreadPriority priority);
  ~AsyncPlanWorker();  // waits for the job in flight
  AsyncPlanWorker(const AsyncPlanWorker&) = delete;
  AsyncPlanWorker& operator=(const AsyncPlanWorker&) = delete;

  // Starts job unless one is still running or its result has not been taken yet.
  // Returns whether it was started. Never blocks on a running job.
  bool submit(uint64_t tag, Job job);

  // The finished job's result and its tag, or nothing while it runs (or if none was
  // submitted). Never blocks on a running job.
  struct Finished {
    uint64_t tag = 0;
    Result<std::shared_ptr<PlanResult>> result;
  };
  std::optional<Finished> poll();

  bool busy() const;
  // Blocks until the submitted job, if any, has finished; poll() then returns its result.
  // Returns whether it had to wait. The one call that blocks on a job: the tracker makes
  // it only when the host's clock has reached the start time of the plan in flight.
  bool waitUntilFinished();

 private:
  void runSubmitted();

  const WorkerPoolPtr pool_;
  const PlanThreadPriority priority_;
  mutable std::mutex mutex_;
  std::condition_variable finishedWake_;
  bool running_ = false;  // submitted and not finished (queued in the pool, or running)
  Job pending_;           // the submitted job until the pool runs it
  uint64_t pendingTag_ = 0;
  std::optional<Finished> finished_;
};

}  // namespace cinetrack
