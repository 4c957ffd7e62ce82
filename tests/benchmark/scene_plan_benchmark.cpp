// SPDX-License-Identifier: MIT
// Plans on the paper's toy maze (samples/scenes/toy_maze.json) at full size (2400 tracks x
// 100 steps x 20 samples): the exhaustive and the pruned evaluation against the floor,
// the fastest Embree call on exactly the rays the exhaustive evaluation casts, all timed
// in the same run on recorded plans.
//
// Once per process, a tracker runs the first kRecordSeconds of the scene (every default,
// async off, exhaustive) through a RecordingTrackEvaluator. Every recorded plan is then
// replayed through the pruned evaluation: the counters say in how many plans it chose
// the same track and how many fewer rays it cast. The timed benchmark evaluates every
// kTimedStride-th recorded plan per iteration.
//
//   ./scripts/benchmark.sh runs it and writes docs/benchmarks/.

#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "sdk/adaptive/AdaptiveScale.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/planner/Planner.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/benchmark/ExhaustiveRays.h"
#include "tests/support/RecordingTrackEvaluator.h"
#include "tests/support/SampleSceneMirror.h"

namespace cinetrack::test {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kFrameSeconds = 1.0 / 30.0;
constexpr double kRecordSeconds = 16.0;
constexpr size_t kTimedStride = 8;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct RecordedRun {
  std::unique_ptr<SampleSceneMirror> mirror;  // owns the scene the snapshots came from
  std::vector<RecordedPlan> plans;
  size_t triangles = 0;
  std::string error;
};

const RecordedRun& toyMazeRun() {
  static const RecordedRun run = [] {
    RecordedRun r;
    r.mirror = SampleSceneMirror::load("toy_maze.json", EmbreeRayBackend::create(0).value(),
                                       kFrameSeconds, r.error);
    if (!r.mirror) return r;
    r.triangles = r.mirror->triangleCount();
    PlannerConfig config;
    config.threads.async = false;
    config.evaluation.mode = EvaluationMode::Exhaustive;
    auto recorder =
        std::make_shared<RecordingTrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
    auto tracker = Tracker::create(r.mirror->scene(), config, recorder);
    if (!tracker) {
      r.error = tracker.status().message();
      return r;
    }
    const auto& camera = r.mirror->description().cameraPosition;
    (void)tracker.value()->reset(r.mirror->target(), camera ? &*camera : nullptr);
    for (int f = 0; f < static_cast<int>(kRecordSeconds / kFrameSeconds); ++f) {
      if (!r.mirror->advance(r.error)) return r;
      CameraPose pose;
      (void)tracker.value()->update(kFrameSeconds, r.mirror->target(), pose);
    }
    r.plans = recorder->plans();
    return r;
  }();
  return run;
}

using bench::exhaustiveRays;

// Args: pruned (0/1), threads.
void ToyMazeEvaluationVsFloor(benchmark::State& state) {
  const RecordedRun& run = toyMazeRun();
  if (run.plans.empty()) {
    state.SkipWithError(("could not record the toy maze run: " + run.error).c_str());
    return;
  }
  const bool pruned = state.range(0) != 0;
  const int threads = static_cast<int>(state.range(1));
  tbb::task_arena arena(threads);
  CpuTrackEvaluator evaluator(sharedTbbWorkerPool(threads));

  // Every recorded plan through the evaluation under test: identical choices and rays.
  uint64_t exhaustiveRayCount = 0, castRayCount = 0;
  size_t identical = 0, scalesWithin = 0;
  const AdaptiveScaleConfig adaptive;  // the run's, the defaults
  for (const RecordedPlan& plan : run.plans) {
    EvaluationRequest request = plan.request;
    request.mode = pruned ? EvaluationMode::Pruned : EvaluationMode::Exhaustive;
    auto r = arena.execute([&] { return evaluator.evaluate(*plan.snapshot, request); });
    if (!r) {
      state.SkipWithError(r.status().message().c_str());
      return;
    }
    identical += r.value().bestTrack == plan.result.bestTrack;
    // The adaptive scales the two evaluations' histograms lead to, from the same scales.
    const HalfAxisScales& from = plan.request.transform.scales();
    const HalfAxisScales a = AdaptiveScale::nextScales(from, plan.result.histograms, adaptive);
    const HalfAxisScales b = AdaptiveScale::nextScales(from, r.value().histograms, adaptive);
    double deviation = 0;
    for (int axis = 0; axis < 4; ++axis)
      deviation = std::max(deviation, std::abs(b.value[axis] / a.value[axis] - 1.0));
    scalesWithin += deviation <= 0.05;
    exhaustiveRayCount += plan.result.rayCount;
    castRayCount += r.value().rayCount;
  }

  std::vector<const RecordedPlan*> timed;
  std::vector<EvaluationRequest> requests;
  std::vector<std::vector<RayQuery>> rays;
  for (size_t i = 0; i < run.plans.size(); i += kTimedStride) {
    timed.push_back(&run.plans[i]);
    requests.push_back(run.plans[i].request);
    requests.back().mode = pruned ? EvaluationMode::Pruned : EvaluationMode::Exhaustive;
    rays.push_back(exhaustiveRays(run.plans[i].request, *run.plans[i].snapshot));
  }
  std::vector<RayClass> classes(rays.front().size());
  double bestEvaluation = 1e300, bestFloor = 1e300;
  for (auto _ : state) {
    double evaluation = 0, floor = 0;
    for (size_t i = 0; i < timed.size(); ++i) {
      const RaySnapshot& snapshot = *timed[i]->snapshot;
      auto started = Clock::now();
      auto r = arena.execute([&] { return evaluator.evaluate(snapshot, requests[i]); });
      evaluation += msSince(started);
      benchmark::DoNotOptimize(r);
      classes.resize(rays[i].size());
      started = Clock::now();
      arena.execute([&] {
        snapshot.classify(rays[i].data(), rays[i].size(), requests[i].rayEpsilon, classes.data());
      });
      floor += msSince(started);
      benchmark::DoNotOptimize(classes.data());
    }
    bestEvaluation = std::min(bestEvaluation, evaluation / timed.size());
    bestFloor = std::min(bestFloor, floor / timed.size());
  }
  const double raysPerPlan = static_cast<double>(rays.front().size());
  state.counters["pruned"] = pruned;
  state.counters["threads"] = threads;
  state.counters["triangles"] = static_cast<double>(run.triangles);
  state.counters["recorded_plans"] = static_cast<double>(run.plans.size());
  state.counters["timed_plans"] = static_cast<double>(timed.size());
  state.counters["identical_choices"] = static_cast<double>(identical);
  state.counters["scales_within_5pct"] = static_cast<double>(scalesWithin);
  state.counters["ray_reduction"] =
      static_cast<double>(exhaustiveRayCount) / static_cast<double>(castRayCount);
  state.counters["evaluation_ms"] = bestEvaluation;
  state.counters["floor_ms"] = bestFloor;
  state.counters["evaluation_over_floor"] = bestEvaluation / bestFloor;
  state.counters["Mrays_per_s_exhaustive_equivalent"] = raysPerPlan / (bestEvaluation * 1e3);
}
BENCHMARK(ToyMazeEvaluationVsFloor)
    // 2 threads only: the recorded snapshots come from a backend on every core, so a
    // 1-thread arena would still classify the floor's single batch on two.
    ->ArgsProduct({{0, 1}, {2}})
    ->ArgNames({"pruned", "threads"})
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace cinetrack::test

BENCHMARK_MAIN();
