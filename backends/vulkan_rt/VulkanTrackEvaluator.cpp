// SPDX-License-Identifier: MIT
#include "backends/vulkan_rt/VulkanTrackEvaluator.h"

#include <algorithm>
#include <array>
#include <exception>
#include <new>
#include <string>
#include <vector>

#include "backends/vulkan_rt/VulkanEvaluationDevice.h"
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "sdk/ray/InsideProbe.h"

static_assert(CT_MAX_RAY_COORDINATE == cinetrack::kMaxRayCoordinate,
              "the shaders' ray bound is the ray guard's");

namespace cinetrack {

// What one evaluation traces: the scene (set 0) and each motion slice (set s), the runs of
// consecutive steps that trace the same one (EvaluationRequest::motionSliceOfStep), and where the
// inside probes end.
struct VulkanEvaluationScenes {
  std::shared_ptr<VulkanContext> context;
  std::array<TracedScene, kMaxEvaluationSceneSets> traced{};
  std::vector<EvaluationRequest::SliceRun> runs;
  float probeTopY = 0;
};

namespace {

static_assert(CT_EVAL_PROBE_CLEARANCE == kInsideProbeClearanceM,
              "the shader's inside probes must end where the CPU evaluator's do");
static_assert(static_cast<float>(CT_EVAL_PROBE_LEAN_X) == kInsideProbeLeanX &&
                  static_cast<float>(CT_EVAL_PROBE_LEAN_Z) == kInsideProbeLeanZ,
              "the shader's probe leans as InsideProbe.h does");
static_assert(CT_EVAL_CLEARANCE_RAYS == kClearanceRays,
              "the shader casts as many clearance rays as CameraClearance.h");

Status errorIn(const Status& s, const char* what) {
  return Status(s.code(), std::string("vulkan track evaluator: ") + what + ": " + s.message());
}

Result<VulkanEvaluationScenes> tracedScenes(const RaySnapshot& scene,
                                            const EvaluationRequest& request) {
  const auto* snapshot = dynamic_cast<const VulkanRaySnapshot*>(&scene.traced());
  if (!snapshot)
    return invalidArgument(
        "vulkan track evaluator: the scene snapshot is not a VulkanRaySnapshot; the GPU "
        "evaluator traces only scenes on the Vulkan ray backend (use the CPU evaluator for "
        "any other)");
  VulkanEvaluationScenes out;
  out.context = snapshot->context();
  if (!out.context) return invalidArgument("vulkan track evaluator: the snapshot has no context");
  out.traced[0] = snapshot->tracedScene();
  for (size_t i = 0; i < request.motionSlices.size(); ++i) {
    const auto* slice = dynamic_cast<const VulkanRaySnapshot*>(&request.motionSlices[i]->traced());
    if (!slice || slice->context() != out.context)
      return invalidArgument("motionSlices: slice " + std::to_string(i + 1) +
                             " is not a VulkanRaySnapshot of the scene's device");
    out.traced[i + 1] = slice->tracedScene();
  }
  // One end for every probe of the plan, as the CPU evaluator takes it.
  out.probeTopY = insideProbeTopY(scene);
  for (const RaySnapshotPtr& slice : request.motionSlices)
    out.probeTopY = std::max(out.probeTopY, insideProbeTopY(*slice));
  out.runs = request.motionSliceRuns();
  return out;
}

}  // namespace

VulkanTrackEvaluator::VulkanTrackEvaluator() = default;
VulkanTrackEvaluator::~VulkanTrackEvaluator() = default;

uint64_t VulkanTrackEvaluator::preparationCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return preparationCount_;
}

Result<EvaluationResult> VulkanTrackEvaluator::evaluate(const RaySnapshot& scene,
                                                        const EvaluationRequest& request) {
  if (Status s = request.validate(); !s) return s;
  auto scenes = tracedScenes(scene, request);
  if (!scenes) return scenes.status();
  std::lock_guard<std::mutex> lock(mutex_);
  try {
    return evaluateOnDevice(scenes.value(), request);
  } catch (const std::bad_alloc&) {
    return Status(StatusCode::OutOfMemory, "vulkan track evaluator: out of memory");
  } catch (const std::exception& e) {
    return Status(StatusCode::Internal, std::string("vulkan track evaluator: ") + e.what());
  }
}

Result<EvaluationResult> VulkanTrackEvaluator::evaluateOnDevice(
    const VulkanEvaluationScenes& scenes, const EvaluationRequest& request) {
  const std::shared_ptr<VulkanContext>& context = scenes.context;
  if (context->isDeviceLost()) return context->deviceLostStatus("vulkan track evaluator");
  if (!device_ || device_->context != context) {
    // A scene on another device (or the first plan): pipelines for that one.
    device_.reset();
    auto state = std::make_unique<DeviceState>(context);
    if (Status s = state->createPipelines(); !s) return errorIn(s, "pipelines");
    device_ = std::move(state);
  }
  DeviceState& d = *device_;
  if (!d.matches(request)) {
    if (Status s = d.prepare(request); !s) return errorIn(s, "track set upload");
    ++preparationCount_;
  }
  if (Status s = d.uploadPlan(request, scenes.probeTopY); !s) return errorIn(s, "plan upload");
  for (size_t set = 0; set <= request.motionSlices.size(); ++set)
    d.writeDescriptors(d.descriptorSets[set], scenes.traced[set]);
  const uint32_t trackCount = static_cast<uint32_t>(request.tracks->size());
  const uint32_t samples = static_cast<uint32_t>(request.targetSamples());
  const uint32_t raysBeyondTargets =
      static_cast<uint32_t>(request.raysPerStep() - request.targetSamples());
  if (Status s = context->submitAndWait(
          [&](VkCommandBuffer cmd) {
            d.record(cmd, trackCount, samples, raysBeyondTargets, scenes.runs);
          },
          "track evaluation");
      !s)
    return errorIn(s, "evaluation");
  Result<EvaluationResult> result = d.collect(request);
  if (!result) return errorIn(result.status(), "read-back");
  return result;
}

}  // namespace cinetrack
