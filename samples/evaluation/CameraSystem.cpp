// SPDX-License-Identifier: MIT
#include "samples/evaluation/CameraSystem.h"

#include "samples/evaluation/CinetrackCamera.h"
#include "samples/evaluation/DeoccluderCamera.h"
#include "samples/evaluation/FollowCamera.h"
#include "samples/evaluation/LocalSamplerCamera.h"
#include "samples/evaluation/SpringArmCamera.h"

namespace ctsamples {

const char* const kCinetrackAsyncKey = "/async";
const char* const kCinetrackSeedKey = "/seed";

namespace {

// Writes every key of overrides into config, in place where config has it: an object into
// an object merges key by key, anything else replaces.
void mergeInto(nlohmann::ordered_json& config, const nlohmann::ordered_json& overrides) {
  for (const auto& item : overrides.items()) {
    const auto existing = config.find(item.key());
    if (existing != config.end() && existing->is_object() && item.value().is_object())
      mergeInto(*existing, item.value());
    else
      config[item.key()] = item.value();
  }
}

}  // namespace

Result<std::unique_ptr<CameraSystem>> makeCameraSystem(const std::string& name,
                                                       const nlohmann::ordered_json& parameters,
                                                       ct_scene ctScene, const Framing& framing,
                                                       const CinetrackRunSettings& cinetrack) {
  if (!parameters.is_null() && !parameters.is_object())
    return Result<std::unique_ptr<CameraSystem>>::failure(name +
                                                          ": parameters must be a JSON object");
  if (name == "cinetrack") {
    // The runner's settings first, so that the parameters override them in place (a
    // nested group merges, keeping the runner's key beside the caller's).
    using Json = nlohmann::ordered_json;
    Json config = Json::object();
    config[Json::json_pointer(kCinetrackAsyncKey)] = cinetrack.asyncPlans;
    config[Json::json_pointer(kCinetrackSeedKey)] = cinetrack.seed;
    if (parameters.is_object()) mergeInto(config, parameters);
    return CinetrackCamera::create(ctScene, config);
  }
  if (name == "deoccluder")
    return DeoccluderCamera::create<DeoccluderCamera>(parameters, ctScene, framing);
  if (name == "spring_arm")
    return SpringArmCamera::create<SpringArmCamera>(parameters, ctScene, framing);
  if (name == "local_sampler")
    return LocalSamplerCamera::create<LocalSamplerCamera>(parameters, ctScene, framing);
  if (name == "follow") return FollowCamera::create<FollowCamera>(parameters, ctScene, framing);
  return Result<std::unique_ptr<CameraSystem>>::failure(
      "unknown camera system \"" + name +
      "\" (known: cinetrack, deoccluder, spring_arm, local_sampler, follow)");
}

}  // namespace ctsamples
