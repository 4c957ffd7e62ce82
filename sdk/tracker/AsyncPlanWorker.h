#pragma once
// The worker thread a tracker runs its plans on when async is on. At most one job is in
// flight; the host thread hands one in and later picks the result up without ever
// waiting for it (SPEC decision 8).

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "sdk/core/Status.h"
#include "sdk/planner/Planner.h"

namespace cinetrack {

class AsyncPlanWorker {
 public:
  using Job = std::function<Result<PlanResult>()>;

  AsyncPlanWorker();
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
    Result<PlanResult> result;
  };
  std::optional<Finished> poll();

  bool busy() const;

 private:
  void run();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::optional<Job> pending_;
  uint64_t pendingTag_ = 0;
  bool running_ = false;
  std::optional<Finished> finished_;
  std::thread thread_;
};

}  // namespace cinetrack
