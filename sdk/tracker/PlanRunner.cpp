// SPDX-License-Identifier: MIT
#include "sdk/tracker/PlanRunner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace cinetrack {

PlanRunner::PlanRunner(std::unique_ptr<Planner> planner, const PlanRunnerSettings& settings)
    : planner_(std::move(planner)) {
  if (settings.async) {
    asyncJob_ = std::make_unique<PlanJob>();
    worker_ = std::make_unique<AsyncPlanWorker>(settings.pool, settings.priority);
  }
}

PlanRunner::~PlanRunner() {
  worker_.reset();
}

PlanJob& PlanRunner::jobToFill() {
  if (worker_) return *asyncJob_;
  inlineJob_ = PlanJob{};
  return inlineJob_;
}

std::optional<Result<std::shared_ptr<PlanResult>>> PlanRunner::launch(uint64_t generation) {
  const auto now = std::chrono::steady_clock::now();
  if (worker_) {
    asyncJob_->launched = now;
    // Capturing only `this` keeps the std::function's target in its own small buffer.
    worker_->submit(generation, [this]() -> Result<std::shared_ptr<PlanResult>> {
      auto result = run(*asyncJob_);
      if (!result) return result.status();
      return std::make_shared<PlanResult>(std::move(result).value());
    });
    return std::nullopt;
  }
  inlineJob_.launched = now;
  auto result = run(inlineJob_);
  inlineJob_ = PlanJob{};  // the job's snapshot lives no longer than the plan
  if (!result) return Result<std::shared_ptr<PlanResult>>(result.status());
  return Result<std::shared_ptr<PlanResult>>(
      std::make_shared<PlanResult>(std::move(result).value()));
}

Result<PlanResult> PlanRunner::run(const PlanJob& job) {
  const PlannerConfig& config = planner_->config();
  const double dt = config.dt();
  const int steps = config.tracks.steps;
  // Predict from now to the end of the plan's horizon, then read B at the plan's steps.
  PredictionInput input = job.prediction;
  const int lead = static_cast<int>(std::ceil((job.plan.startTime - input.t0) / dt - 1e-9));
  input.steps = steps + std::max(lead, 0);
  Prediction prediction;
  if (Status s = job.predictor->predictInto(input, job.scene.get(), prediction); !s) return s;

  PlanRequest request = job.plan;
  request.scene = job.scene;
  request.predictedPath.resize(steps + 1);
  for (int k = 0; k <= steps; ++k)
    request.predictedPath[k] = prediction.at(request.startTime + k * dt);

  auto result = planner_->plan(request);
  if (!result) return result;
  result.value().predictorFallback = prediction.usedFallback;
  result.value().sceneVersion = job.scene->version;
  result.value().elapsedMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - job.launched)
          .count();
  return result;
}

}  // namespace cinetrack
