// SPDX-License-Identifier: MIT
// The configuration keys of the evaluation mode and of the plan thread's priority, and
// the priority taking effect on the tracker's plan worker.

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "sdk/config/PlannerConfig.h"
#include "sdk/threads/TbbWorkerPool.h"
#include "sdk/threads/ThreadPriority.h"
#include "sdk/tracker/AsyncPlanWorker.h"

namespace cinetrack {
namespace {

TEST(EvaluationConfig, DefaultsArePrunedOneHistogramRayPerStepLowPriority) {
  const PlannerConfig c;
  EXPECT_EQ(c.evaluation.mode, EvaluationMode::Pruned);
  // The stride equal to the samples: one histogram ray from every step.
  EXPECT_EQ(c.evaluation.prunedHistogramStride, c.target.samples);
  EXPECT_EQ(c.evaluation.prunedHistogramStride, 20);
  EXPECT_EQ(c.threads.planPriority, PlanThreadPriority::Low);
}

TEST(EvaluationConfig, ParsesAndRoundTripsTheKeys) {
  auto c = parsePlannerConfig(
      R"({"evaluation": {"mode": "pruned", "pruned_histogram_stride": 16}, "threads": {"plan_priority": "normal"}})");
  ASSERT_TRUE(c.isOk()) << c.status().message();
  EXPECT_EQ(c.value().evaluation.mode, EvaluationMode::Pruned);
  EXPECT_EQ(c.value().evaluation.prunedHistogramStride, 16);
  EXPECT_EQ(c.value().threads.planPriority, PlanThreadPriority::Normal);

  const std::string text = plannerConfigToJson(c.value());
  EXPECT_NE(text.find("\"mode\": \"pruned\""), std::string::npos) << text;
  EXPECT_NE(text.find("\"pruned_histogram_stride\": 16"), std::string::npos) << text;
  EXPECT_NE(text.find("\"plan_priority\": \"normal\""), std::string::npos) << text;
  auto again = parsePlannerConfig(text.c_str());
  ASSERT_TRUE(again.isOk()) << again.status().message();
  EXPECT_EQ(again.value().evaluation.mode, EvaluationMode::Pruned);
  EXPECT_EQ(again.value().evaluation.prunedHistogramStride, 16);
  EXPECT_EQ(again.value().threads.planPriority, PlanThreadPriority::Normal);
}

void expectErrorNaming(const char* json, const std::string& key) {
  auto c = parsePlannerConfig(json);
  ASSERT_FALSE(c.isOk()) << json;
  EXPECT_NE(c.status().message().find(key), std::string::npos) << c.status().message();
}

TEST(EvaluationConfig, RefusesBadValuesNamingTheKey) {
  expectErrorNaming(R"({"evaluation": {"mode": "fast"}})", "evaluation");
  expectErrorNaming(R"({"evaluation": {"mode": true}})", "evaluation");
  expectErrorNaming(R"({"evaluation": {"pruned_histogram_stride": 0}})",
                    "evaluation.pruned_histogram_stride");
  expectErrorNaming(R"({"evaluation": {"pruned_histogram_stride": 1025}})",
                    "evaluation.pruned_histogram_stride");
  expectErrorNaming(R"({"evaluation": {"pruned_histogram_stride": 2.5}})",
                    "evaluation.pruned_histogram_stride");
  expectErrorNaming(R"({"threads": {"plan_priority": "high"}})", "threads.plan_priority");
}

// The job reports the nice value of the thread it runs on, through the track index.
int niceSeenByAJob(AsyncPlanWorker& worker) {
  EXPECT_TRUE(worker.submit(1, [] {
    auto r = std::make_shared<PlanResult>();
    r->trackIndex = static_cast<size_t>(currentThreadNice() + 100);
    return Result<std::shared_ptr<PlanResult>>(std::move(r));
  }));
  for (int i = 0; i < 5000; ++i) {
    if (auto finished = worker.poll()) {
      EXPECT_TRUE(finished->result.isOk());
      return static_cast<int>(finished->result.value()->trackIndex) - 100;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ADD_FAILURE() << "the job did not finish";
  return -1000;
}

TEST(PlanThreadPriority, LowLowersOnlyThePoolsPlanThread) {
  const int hostNice = currentThreadNice();
  AsyncPlanWorker low(std::make_shared<TbbWorkerPool>(2), PlanThreadPriority::Low);
#if defined(__linux__)
  // Lowering is capped at 19; a host already lower than nice 10 stays where it is.
  EXPECT_EQ(niceSeenByAJob(low), std::max(hostNice, kLowPlanThreadNice));
#else
  EXPECT_EQ(niceSeenByAJob(low), hostNice) << "a no-op outside Linux";
#endif
  EXPECT_EQ(currentThreadNice(), hostNice) << "the host thread keeps its priority";

  AsyncPlanWorker normal(std::make_shared<TbbWorkerPool>(2), PlanThreadPriority::Normal);
  EXPECT_EQ(niceSeenByAJob(normal), hostNice);
}

}  // namespace
}  // namespace cinetrack
