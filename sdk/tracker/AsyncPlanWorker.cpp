// SPDX-License-Identifier: MIT
#include "sdk/tracker/AsyncPlanWorker.h"

#include <exception>
#include <new>

namespace cinetrack {

AsyncPlanWorker::AsyncPlanWorker(WorkerPoolPtr pool, PlanThreadPriority priority)
    : pool_(std::move(pool)), priority_(priority) {}

AsyncPlanWorker::~AsyncPlanWorker() {
  std::unique_lock<std::mutex> lock(mutex_);
  finishedWake_.wait(lock, [this] { return !running_; });
}

bool AsyncPlanWorker::submit(uint64_t tag, Job job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (running_ || finished_) return false;
    running_ = true;
    pending_ = std::move(job);
    pendingTag_ = tag;
  }
  // Capturing only `this` keeps the std::function's target in its own small buffer.
  pool_->submit([this] { runSubmitted(); }, priority_);
  return true;
}

std::optional<AsyncPlanWorker::Finished> AsyncPlanWorker::poll() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<Finished> out = std::move(finished_);
  finished_.reset();
  return out;
}

bool AsyncPlanWorker::busy() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_ || finished_.has_value();
}

bool AsyncPlanWorker::waitUntilFinished() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!running_) return false;
  finishedWake_.wait(lock, [this] { return !running_; });
  return true;
}

void AsyncPlanWorker::runSubmitted() {
  Job job;
  uint64_t tag = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job = std::move(pending_);
    pending_ = nullptr;
    tag = pendingTag_;
  }
  // The job's own errors come back as a Status; anything thrown is a bug or memory
  // exhaustion, and must not reach the pool's thread (or the host's).
  std::optional<Result<std::shared_ptr<PlanResult>>> result;
  try {
    result.emplace(job());
  } catch (const std::bad_alloc&) {
    result.emplace(Status{StatusCode::OutOfMemory, "plan: out of memory"});
  } catch (const std::exception& e) {
    result.emplace(Status{StatusCode::Internal, std::string("plan: ") + e.what()});
  }
  job = nullptr;  // its captures go before the owner may be destroyed
  std::lock_guard<std::mutex> lock(mutex_);
  running_ = false;
  finished_ = Finished{tag, std::move(*result)};
  finishedWake_.notify_all();
}

}  // namespace cinetrack
