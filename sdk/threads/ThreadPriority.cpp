// SPDX-License-Identifier: MIT
#include "sdk/threads/ThreadPriority.h"

#if defined(__linux__)
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace cinetrack {

#if defined(__linux__)
namespace {
// With a thread id, PRIO_PROCESS applies to that thread alone on Linux.
id_t currentThreadId() {
  return static_cast<id_t>(syscall(SYS_gettid));
}
}  // namespace
#endif

bool setCurrentThreadPriority(PlanThreadPriority priority) {
#if defined(__linux__)
  // Never raises a thread: Normal leaves it as created (threads inherit their creator's
  // nice value), and Low keeps a value that is already lower than its own.
  if (priority == PlanThreadPriority::Normal) return true;
  if (currentThreadNice() >= kLowPlanThreadNice) return true;
  return setpriority(PRIO_PROCESS, currentThreadId(), kLowPlanThreadNice) == 0;
#else
  (void)priority;
  return false;
#endif
}

int currentThreadNice() {
#if defined(__linux__)
  return getpriority(PRIO_PROCESS, currentThreadId());
#else
  return 0;
#endif
}

}  // namespace cinetrack
