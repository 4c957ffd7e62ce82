// SPDX-License-Identifier: MIT
// What debug drawing (ct_tracker_get_debug) costs: BestTracksPerPlan is the planner's
// share, once per plan on the thread that plans (the five cheapest of 2400 exact costs,
// each sampled at 101 points, as Planner::keepBestTracks does); TrackerDebugPerCall is
// Tracker::debug() after a plan, what a host's call reads before copying into its
// buffers. The update itself copies nothing for it (the accepted plan is held by
// pointer).
//
//   ./build/release/tests/benchmark/debug_draw_benchmark --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/evaluator/WorldTrack.h"
#include "sdk/planner/Planner.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "sdk/tracks/TrackSet.h"
#include "tests/support/TrackerHarness.h"

namespace cinetrack {
namespace {

void BestTracksPerPlan(benchmark::State& state) {
  const TrackSet tracks = TrackSet::sample(2400, 0.6, 1);
  EvaluationResult evaluation;
  evaluation.costs.resize(tracks.size());
  for (size_t j = 0; j < evaluation.costs.size(); ++j)
    evaluation.costs[j].total = std::fmod(static_cast<double>(j) * 0.618034, 1.0);
  const AnimationTransform m = AnimationTransform::build(Vec3(0, 2, 6), Vec3(3, 2, 2),
                                                         Vec3(0, 0, -1), 1.0, HalfAxisScales{});
  constexpr int kSteps = 100;
  for (auto _ : state) {
    const std::vector<size_t> order = cheapestTracks(evaluation, kRankedTracks);
    std::vector<RankedTrack> best(order.size());
    for (size_t r = 0; r < order.size(); ++r) {
      const WorldTrack track(tracks[order[r]], m, 1.0);
      best[r].points.resize(kSteps + 1);
      for (int k = 0; k <= kSteps; ++k)
        best[r].points[k] = track.position(static_cast<double>(k) / kSteps);
    }
    benchmark::DoNotOptimize(best.data());
  }
}
BENCHMARK(BestTracksPerPlan)->Unit(benchmark::kMicrosecond);

void TrackerDebugPerCall(benchmark::State& state) {
  test::BoxWorld world;
  world.addBox(Vec3(-40, -1, -40), Vec3(40, 0, 40));
  world.commit();
  PlannerConfig config = test::fastTestConfig();
  auto tracker =
      Tracker::create(world.scene(), config, std::make_shared<CpuTrackEvaluator>(),
                      sharedTbbWorkerPool(1))
          .value();
  TargetState target;
  target.velocity = Vec3(0, 0, -1.5);
  CameraPose pose;
  static_cast<void>(tracker->update(1.0 / 60, target, pose));
  for (auto _ : state) {
    const TrackerDebug debug = tracker->debug();
    benchmark::DoNotOptimize(debug.sightRays.data());
  }
}
BENCHMARK(TrackerDebugPerCall)->Unit(benchmark::kNanosecond);

}  // namespace
}  // namespace cinetrack

BENCHMARK_MAIN();
