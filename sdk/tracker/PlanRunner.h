// SPDX-License-Identifier: MIT
#pragma once
// The plan runner: runs one plan job, inline inside the update (sync mode, a function of
// its inputs alone) or on the worker thread (async). A job predicts the target from now
// to the end of the plan's horizon, reads the path at the plan's steps and plans. At
// most one job is in flight; the runner keeps no plan, only how to run one.

#include <tbb/task_arena.h>

#include <cstdint>
#include <memory>
#include <optional>

#include "sdk/planner/Planner.h"
#include "sdk/prediction/Predictor.h"
#include "sdk/scene/Scene.h"
#include "sdk/tracker/AsyncPlanWorker.h"

namespace cinetrack {

struct PlanJob {
  SceneSnapshotPtr scene;
  std::shared_ptr<Predictor> predictor;
  PredictionInput prediction;  // the target as it is now (t0 = now)
  PlanRequest plan;            // everything but the predicted path
};

struct PlanRunnerSettings {
  bool async = true;  // plans on the worker thread; false: inside the update
  PlanThreadPriority priority = PlanThreadPriority::Normal;  // of the worker thread
  uint32_t workerThreads = 0;  // threads a plan may use; 0: every core
};

class PlanRunner {
 public:
  PlanRunner(std::unique_ptr<Planner> planner, const PlanRunnerSettings& settings);
  ~PlanRunner();  // stops the worker (after its job) before the job slot goes

  bool async() const { return worker_ != nullptr; }
  // Whether an async job is running or its result waits to be collected.
  bool busy() const { return worker_ && worker_->busy(); }
  bool tracesMotionSlices() const { return planner_->tracesMotionSlices(); }
  // Hands the run-time keys of config to the planner; only between plans (!busy()).
  void applyRuntimeConfig(const PlannerConfig& config) { planner_->applyRuntimeConfig(config); }

  // The job to fill for the next launch. With async on it is the one slot the worker
  // reads while it runs, reused so that a launch allocates nothing once its vectors have
  // their size; inline it starts empty for every launch.
  PlanJob& jobToFill();
  // Inline: runs the job and returns its result. Async: hands it to the worker, tagged
  // with generation, and returns nothing; poll() later gives the result.
  std::optional<Result<std::shared_ptr<PlanResult>>> launch(uint64_t generation);
  std::optional<AsyncPlanWorker::Finished> poll() { return worker_->poll(); }
  // Blocks until the async job has finished; returns whether it had to wait.
  bool waitUntilFinished() { return worker_->waitUntilFinished(); }

 private:
  Result<PlanResult> run(const PlanJob& job);

  std::unique_ptr<Planner> planner_;
  std::unique_ptr<tbb::task_arena> arena_;  // plans run inside it when threads are limited
  PlanJob inlineJob_;
  std::unique_ptr<PlanJob> asyncJob_;        // the job slot the worker runs (async only)
  std::unique_ptr<AsyncPlanWorker> worker_;  // last: stopped before the slot goes
};

}  // namespace cinetrack
