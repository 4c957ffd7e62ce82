// SPDX-License-Identifier: MIT
#pragma once
// The plan runner: runs one plan job, inline inside the update (sync mode, a function of
// its inputs alone) or on the worker thread (async). A job predicts the target from now
// to the end of the plan's horizon, reads the path at the plan's steps and plans. At
// most one job is in flight; the runner keeps no plan, only how to run one. The plan's
// parallel work runs on the context's worker pool (sdk/threads/WorkerPool.h), which the
// evaluator and the backend were given too.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>

#include "sdk/planner/Planner.h"
#include "sdk/prediction/Predictor.h"
#include "sdk/scene/Scene.h"
#include "sdk/threads/WorkerPool.h"
#include "sdk/tracker/AsyncPlanWorker.h"

namespace cinetrack {

struct PlanJob {
  SceneSnapshotPtr scene;
  std::shared_ptr<Predictor> predictor;
  PredictionInput prediction;  // the target as it is now (t0 = now)
  PlanRequest plan;            // everything but the predicted path
  // Set by launch(): the result's elapsedMs counts from here, so an async plan's wait
  // for the pool's plan thread (behind other trackers' plans) is part of its latency.
  std::chrono::steady_clock::time_point launched;
};

struct PlanRunnerSettings {
  bool async = true;  // plans as background jobs of the pool; false: inside the update
  PlanThreadPriority priority = PlanThreadPriority::Normal;  // of the pool's plan thread
  WorkerPoolPtr pool;  // where async plans run; must not be null when async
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
  PlanJob inlineJob_;
  std::unique_ptr<PlanJob> asyncJob_;        // the job slot the worker runs (async only)
  std::unique_ptr<AsyncPlanWorker> worker_;  // last: stopped before the slot goes
};

}  // namespace cinetrack
