// SPDX-License-Identifier: MIT
#include "sdk/threads/WorkerPool.h"

#include <tbb/task_arena.h>

#include <algorithm>

namespace cinetrack {

void runOnCallingThreadAlone(const std::function<void()>& work) {
  // One per thread: a thread that is inside it already (a nested call) runs work directly.
  static thread_local tbb::task_arena callerOnly(1, 1);
  callerOnly.execute([&] { work(); });
}

uint32_t tasksFor(const WorkerPool& pool, size_t count) {
  const size_t wanted = 4 * static_cast<size_t>(std::max(1, pool.concurrency()));
  return static_cast<uint32_t>(std::min(count, wanted));
}

TaskItems itemsOfTask(uint32_t task, uint32_t tasks, size_t count) {
  return {count * task / tasks, count * (task + 1) / tasks};
}

}  // namespace cinetrack
