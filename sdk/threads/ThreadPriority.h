/* SPDX-License-Identifier: MIT */
#pragma once
// The priority of the tracker's plan worker thread (docs/DESIGN.md#performance: the priority of
// plan threads is configurable). On Linux a thread has its own nice value: Low sets the worker's to
// kLowPlanThreadNice. TBB's worker threads that help a plan keep theirs: they are shared by the
// whole process, and an unprivileged process cannot raise a thread's priority back once lowered.
// Elsewhere setting a priority is a documented no-op.

#include "sdk/config/PlannerConfig.h"

namespace cinetrack {

constexpr int kLowPlanThreadNice = 10;

// Sets the calling thread's priority: Normal leaves it as it is, Low makes its nice value
// at least kLowPlanThreadNice. Returns whether that holds now (false on platforms
// without per-thread nice values, or when the system refused).
bool setCurrentThreadPriority(PlanThreadPriority priority);

// The calling thread's nice value on Linux, 0 elsewhere.
int currentThreadNice();

}  // namespace cinetrack
