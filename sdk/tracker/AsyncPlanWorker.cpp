// SPDX-License-Identifier: MIT
#include "sdk/tracker/AsyncPlanWorker.h"

#include <exception>
#include <new>

#include "sdk/tracker/ThreadPriority.h"

namespace cinetrack {

AsyncPlanWorker::AsyncPlanWorker(PlanThreadPriority priority)
    : thread_([this, priority] { run(priority); }) {}

bool AsyncPlanWorker::priorityApplied() const {
  std::unique_lock<std::mutex> lock(mutex_);
  startedWake_.wait(lock, [this] { return started_; });
  return priorityApplied_;
}

AsyncPlanWorker::~AsyncPlanWorker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool AsyncPlanWorker::submit(uint64_t tag, Job job) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (running_ || pending_ || finished_) return false;
    pending_ = std::move(job);
    pendingTag_ = tag;
  }
  wake_.notify_one();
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
  return running_ || pending_.has_value() || finished_.has_value();
}

bool AsyncPlanWorker::waitUntilFinished() {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto done = [this] { return !running_ && !pending_.has_value(); };
  if (done()) return false;
  finishedWake_.wait(lock, done);
  return true;
}

void AsyncPlanWorker::run(PlanThreadPriority priority) {
  const bool applied = priority == PlanThreadPriority::Normal || setCurrentThreadPriority(priority);
  std::unique_lock<std::mutex> lock(mutex_);
  started_ = true;
  priorityApplied_ = applied;
  startedWake_.notify_all();
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || pending_.has_value(); });
    if (stopping_) return;
    Job job = std::move(*pending_);
    pending_.reset();
    const uint64_t tag = pendingTag_;
    running_ = true;
    lock.unlock();

    // The job's own errors come back as a Status; anything thrown is a bug or memory
    // exhaustion, and must not end the thread (or the host process).
    std::optional<Result<std::shared_ptr<PlanResult>>> result;
    try {
      result.emplace(job());
    } catch (const std::bad_alloc&) {
      result.emplace(Status{StatusCode::OutOfMemory, "plan: out of memory"});
    } catch (const std::exception& e) {
      result.emplace(Status{StatusCode::Internal, std::string("plan: ") + e.what()});
    }

    lock.lock();
    running_ = false;
    finished_ = Finished{tag, std::move(*result)};
    finishedWake_.notify_all();
  }
}

}  // namespace cinetrack
