// SPDX-License-Identifier: MIT
#include "sdk/threads/HostJobPool.h"

#include <exception>
#include <memory>

namespace cinetrack {
namespace {

struct TaskCall {
  const std::function<void(uint32_t)>* task;
  std::mutex mutex;
  std::exception_ptr failure;  // the first exception a task threw
};

void runTask(void* taskData, uint32_t index) {
  auto* call = static_cast<TaskCall*>(taskData);
  try {
    (*call->task)(index);
  } catch (...) {
    std::lock_guard<std::mutex> lock(call->mutex);
    if (!call->failure) call->failure = std::current_exception();
  }
}

struct JobCall {
  HostJobPool* pool;
  std::function<void()> work;
};

}  // namespace

HostJobPool::HostJobPool(const HostJobSystem& jobs) : jobs_(jobs) {}

HostJobPool::~HostJobPool() {
  std::unique_lock<std::mutex> lock(mutex_);
  idle_.wait(lock, [this] { return jobsInFlight_ == 0; });
}

void HostJobPool::parallelFor(uint32_t count, const std::function<void(uint32_t)>& task) {
  if (count == 0) return;
  TaskCall call;
  call.task = &task;
  jobs_.runTasks(jobs_.user, &runTask, &call, count);
  if (call.failure) std::rethrow_exception(call.failure);
}

void HostJobPool::submit(std::function<void()> job, PlanThreadPriority) {
  auto call = std::make_unique<JobCall>(JobCall{this, std::move(job)});
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++jobsInFlight_;
  }
  jobs_.startJob(jobs_.user, &HostJobPool::runJob, call.release());
}

void HostJobPool::runJob(void* jobData) {
  std::unique_ptr<JobCall> call(static_cast<JobCall*>(jobData));
  HostJobPool* pool = call->pool;
  // The job reports its own errors (AsyncPlanWorker catches what a plan throws); nothing
  // may cross back into the host's function.
  try {
    call->work();
  } catch (...) {
  }
  call.reset();  // the job's captures go before its owner may be destroyed
  pool->jobFinished();
}

void HostJobPool::jobFinished() {
  std::lock_guard<std::mutex> lock(mutex_);
  --jobsInFlight_;
  idle_.notify_all();
}

void HostJobPool::runConfined(const std::function<void()>& work) {
  runOnCallingThreadAlone(work);
}

}  // namespace cinetrack
