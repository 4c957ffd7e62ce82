/* SPDX-License-Identifier: MIT */
#pragma once
// The worker thread a tracker runs its plans on when async is on. At most one job is in
// flight; the host thread hands one in and later picks the result up, waiting for it only
// when asked to (waitUntilFinished).

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "sdk/config/PlannerConfig.h"
#include "sdk/core/Status.h"
#include "sdk/planner/Planner.h"

namespace cinetrack {

class AsyncPlanWorker {
 public:
  // The job makes its result shared on the worker thread, so that the host thread takes
  // it over without allocating.
  using Job = std::function<Result<std::shared_ptr<PlanResult>>()>;

  // The thread starts at once with the given priority (see ThreadPriority.h).
  explicit AsyncPlanWorker(PlanThreadPriority priority = PlanThreadPriority::Normal);
  ~AsyncPlanWorker();  // waits for the job in flight, then stops the thread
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
  // Whether the requested priority is in force on the worker thread (a Low that the
  // platform cannot apply reads false; Normal always reads true). Waits for the thread
  // to have started.
  bool priorityApplied() const;

 private:
  void run(PlanThreadPriority priority);

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable finishedWake_;
  bool stopping_ = false;
  std::optional<Job> pending_;
  uint64_t pendingTag_ = 0;
  bool running_ = false;
  std::optional<Finished> finished_;
  bool started_ = false;
  bool priorityApplied_ = false;
  mutable std::condition_variable startedWake_;
  std::thread thread_;
};

}  // namespace cinetrack
