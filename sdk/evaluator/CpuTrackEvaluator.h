/* SPDX-License-Identifier: MIT */
#pragma once
// The track evaluator on the CPU, over any ray backend: the reference that a GPU
// evaluator is checked against, and the fallback when there is none.
//
// Work is split by track into tasks on the worker pool (sdk/threads/WorkerPool.h); each track's
// steps * N rays, with swept collision its steps sweep rays (camera point k - 1 to k, after each
// step's target rays), and its steps inside probes (after those), go to the snapshot in one
// classify call, so a packet backend can fill whole packets from several camera points. What
// depends only on the track set (canonical positions at every step and their histogram bins) is
// prepared once per set and reused while the set's content, steps, resolution and extents stay the
// same. Results do not depend on thread scheduling: every track is scored alone in a fixed order of
// operations, and the histograms and ray counts are integer sums.

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "sdk/evaluator/TrackEvaluator.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

namespace detail {
// Defined in CpuEvaluation.h, which only the evaluator's own files include.
struct CpuPreparedTracks;
struct CpuWorkspace;
struct PlanContext;
struct Tally;
}  // namespace detail

class CpuTrackEvaluator final : public TrackEvaluator {
 public:
  // pool: where the tracks are scored; null: the process-wide pool of every core.
  explicit CpuTrackEvaluator(WorkerPoolPtr pool = nullptr);
  ~CpuTrackEvaluator() override;
  CpuTrackEvaluator(const CpuTrackEvaluator&) = delete;
  CpuTrackEvaluator& operator=(const CpuTrackEvaluator&) = delete;

  const char* name() const override { return "cpu"; }

  Result<EvaluationResult> evaluate(const RaySnapshot& scene,
                                    const EvaluationRequest& request) override;
  // Each run of steps that share a slice is one classify call per track; a pruned
  // request with slices is answered exhaustively.
  bool tracesMotionSlices() const override { return true; }

  // How many times the per-set preparation ran (tests check that it is reused).
  uint64_t preparationCount() const;

 private:
  std::shared_ptr<const detail::CpuPreparedTracks> prepare(const EvaluationRequest& request);
  template <typename Work>
  void forEachTrack(const detail::PlanContext& plan, std::vector<detail::Tally>& tallies,
                    const Work& work);
  void evaluateExhaustive(const detail::PlanContext& plan, std::vector<detail::Tally>& tallies);
  void evaluatePruned(const detail::PlanContext& plan, std::vector<detail::Tally>& tallies);

  const WorkerPoolPtr pool_;

  mutable std::mutex prepareMutex_;
  std::shared_ptr<const detail::CpuPreparedTracks> prepared_;
  uint64_t preparationCount_ = 0;
  std::atomic<uint64_t> nextPlanSerial_{0};  // tells scratch buffers whose targets they hold
  std::unique_ptr<detail::CpuWorkspace> workspace_;  // per-thread scratch, reused across plans
};

}  // namespace cinetrack
