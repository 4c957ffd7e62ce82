// SPDX-License-Identifier: MIT
// The pruned evaluation against the exhaustive one on recorded runs of the paper's four
// scenes (samples/scenes): each run is recorded with the exhaustive CPU evaluator (async
// off), then every plan is replayed through the pruned one on the same request and
// snapshot. The chosen track and the mean of the five cheapest totals must be identical
// in 100 % of the plans. Prints the rays saved per scene and how often the adaptive
// scales from the subsampled histograms (every k-th target ray of each step,
// EvaluationRequest::isHistogramRay) stay within 5 % of the exhaustive ones.
//
// Short runs at a reduced size (300 tracks x 50 steps x 20 samples) keep the test to
// seconds; the full-size reduction is measured by plan_benchmark (docs/BENCHMARKS.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sdk/adaptive/AdaptiveScale.h"
#include "sdk/evaluator/CpuTrackEvaluator.h"
#include "sdk/planner/Planner.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "tests/support/RecordingTrackEvaluator.h"

#if CINETRACK_HAS_EMBREE && defined(CINETRACK_SAMPLE_SCENES_DIR)
#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "tests/support/SampleSceneMirror.h"
#define CINETRACK_PRUNING_REPLAY 1
#endif

namespace cinetrack::test {
namespace {

#if CINETRACK_PRUNING_REPLAY

constexpr double kFrameSeconds = 1.0 / 30.0;
constexpr double kRunSeconds = 8.0;
constexpr double kScaleTolerance = 0.05;

PlannerConfig replayConfig() {
  PlannerConfig config;
  config.threads.async = false;
  config.tracks.count = 300;
  config.tracks.steps = 50;
  config.evaluation.mode = EvaluationMode::Exhaustive;  // the recorded reference
  return config;
}

// Records a tracker run through the scene; returns the plans or fails the test.
std::vector<RecordedPlan> recordRun(const std::string& file, const PlannerConfig& config) {
  std::string error;
  auto mirror =
      SampleSceneMirror::load(file, EmbreeRayBackend::create(2).value(), kFrameSeconds, error);
  EXPECT_TRUE(mirror) << file << ": " << error;
  if (!mirror) return {};
  auto recorder = std::make_shared<RecordingTrackEvaluator>(std::make_shared<CpuTrackEvaluator>());
  auto tracker = Tracker::create(mirror->scene(), config, recorder, sharedTbbWorkerPool(2));
  EXPECT_TRUE(tracker.isOk()) << tracker.status().message();
  if (!tracker.isOk()) return {};
  const Vec3* cameraStart =
      mirror->description().cameraPosition ? &*mirror->description().cameraPosition : nullptr;
  EXPECT_TRUE(tracker.value()->reset(mirror->target(), cameraStart).isOk());
  const int frames = static_cast<int>(kRunSeconds / kFrameSeconds);
  for (int f = 0; f < frames; ++f) {
    if (!mirror->advance(error)) {
      ADD_FAILURE() << file << ": " << error;
      break;
    }
    CameraPose pose;
    const Status s = tracker.value()->update(kFrameSeconds, mirror->target(), pose);
    EXPECT_TRUE(s.isOk()) << s.message();
  }
  return recorder->plans();
}

struct SceneReplay {
  size_t plans = 0;
  size_t identicalChoices = 0;
  size_t identicalMeans = 0;
  size_t scalesWithinTolerance = 0;
  double worstScaleDeviation = 0;
  uint64_t exhaustiveRays = 0;
  uint64_t prunedRays = 0;
};

SceneReplay replayPruned(const std::vector<RecordedPlan>& plans,
                         const AdaptiveScaleConfig& adaptive, int stride) {
  SceneReplay out;
  CpuTrackEvaluator pruned;
  for (const RecordedPlan& plan : plans) {
    EvaluationRequest request = plan.request;
    request.mode = EvaluationMode::Pruned;
    request.histogramStride = stride;
    Result<EvaluationResult> r = pruned.evaluate(*plan.snapshot, request);
    EXPECT_TRUE(r.isOk()) << r.status().message();
    if (!r.isOk()) continue;
    const EvaluationResult& reference = plan.result;
    const EvaluationResult& candidate = r.value();
    ++out.plans;
    out.identicalChoices += candidate.bestTrack == reference.bestTrack;
    out.identicalMeans += meanOfFiveCheapest(candidate) == meanOfFiveCheapest(reference);
    out.exhaustiveRays += reference.rayCount;
    out.prunedRays += candidate.rayCount;

    const HalfAxisScales& from = request.transform.scales();
    const HalfAxisScales a = AdaptiveScale::nextScales(from, reference.histograms, adaptive);
    const HalfAxisScales b = AdaptiveScale::nextScales(from, candidate.histograms, adaptive);
    double deviation = 0;
    for (int axis = 0; axis < 4; ++axis)
      deviation = std::max(deviation, std::abs(b.value[axis] / a.value[axis] - 1.0));
    out.worstScaleDeviation = std::max(out.worstScaleDeviation, deviation);
    out.scalesWithinTolerance += deviation <= kScaleTolerance;
  }
  return out;
}

class PruningReplay : public ::testing::TestWithParam<const char*> {};

TEST_P(PruningReplay, ChoosesTheExhaustiveTrackInEveryRecordedPlan) {
  const PlannerConfig config = replayConfig();
  const std::vector<RecordedPlan> plans = recordRun(GetParam(), config);
  ASSERT_GE(plans.size(), 20u) << "the run must make enough plans to judge";
  // Other strides, for the record (docs/BENCHMARKS.md): the rays saved against how often
  // the subsampled histograms move a scale.
  const int defaultStride = PlannerConfig{}.evaluation.prunedHistogramStride;
  for (int stride : {2, 4, 8, 16, 20, 32}) {
    if (stride == defaultStride) continue;
    const SceneReplay s = replayPruned(plans, config.adaptiveScale, stride);
    std::printf(
        "  stride %d: rays %.2fx fewer, scales within 5 %% in %zu of %zu plans, identical choice "
        "in %zu\n",
        stride, static_cast<double>(s.exhaustiveRays) / static_cast<double>(s.prunedRays),
        s.scalesWithinTolerance, s.plans, s.identicalChoices);
  }
  const SceneReplay r = replayPruned(plans, config.adaptiveScale, defaultStride);
  const double reduction =
      static_cast<double>(r.exhaustiveRays) / static_cast<double>(r.prunedRays);
  std::printf(
      "%s, stride %d (the default): %zu plans, identical choice in %zu, identical five-best "
      "mean in %zu; rays %.2fx fewer; scales within 5 %% in %zu plans (worst deviation %.3f)\n",
      GetParam(), defaultStride, r.plans, r.identicalChoices, r.identicalMeans, reduction,
      r.scalesWithinTolerance, r.worstScaleDeviation);
  RecordProperty("ray_reduction", std::to_string(reduction));
  RecordProperty("worst_scale_deviation", std::to_string(r.worstScaleDeviation));
  EXPECT_EQ(r.plans, plans.size());
  EXPECT_EQ(r.identicalChoices, r.plans);
  EXPECT_EQ(r.identicalMeans, r.plans);
  EXPECT_GT(reduction, 2.5);
  // Not asserted: the scale rule is a sign test on two median bins, so a subsample flips
  // its decision whenever the exhaustive medians sit on a boundary, and no stride above
  // 1 keeps every plan within 5 % (docs/BENCHMARKS.md gives the shares). Whole runs are
  // judged over ten seeds instead (docs/RESULTS.md, "Pruned plans by default").
}

INSTANTIATE_TEST_SUITE_P(FourScenes, PruningReplay,
                         ::testing::Values("toy_maze.json", "columns_gate.json", "spheres.json",
                                           "dynamic.json"),
                         [](const ::testing::TestParamInfo<const char*>& info) {
                           std::string name = info.param;
                           name = name.substr(0, name.find('.'));
                           name.erase(std::remove(name.begin(), name.end(), '_'), name.end());
                           return name;
                         });

#else
TEST(PruningReplay, NeedsEmbreeAndTheSampleScenes) {
  GTEST_SKIP() << "needs the Embree backend and the samples' scene loader "
                  "(CINETRACK_WITH_EMBREE, CINETRACK_BUILD_SAMPLES)";
}
#endif

}  // namespace
}  // namespace cinetrack::test
