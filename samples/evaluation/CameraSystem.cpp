// SPDX-License-Identifier: MIT
#include "samples/evaluation/CameraSystem.h"

#include "samples/evaluation/CinetrackCamera.h"
#include "samples/evaluation/DeoccluderCamera.h"
#include "samples/evaluation/FollowCamera.h"
#include "samples/evaluation/LocalSamplerCamera.h"
#include "samples/evaluation/SpringArmCamera.h"

namespace ctsamples {

const char* const kCinetrackAsyncKey = "/threads/async";
const char* const kCinetrackSeedKey = "/tracks/seed";

namespace {

// Merges from into onto: an object into an object member by member, any other value
// (null included, which the parser then refuses) in place of what was there.
void mergeGroups(nlohmann::ordered_json& onto, const nlohmann::ordered_json& from) {
  for (const auto& item : from.items()) {
    nlohmann::ordered_json& slot = onto[item.key()];
    if (slot.is_object() && item.value().is_object())
      mergeGroups(slot, item.value());
    else
      slot = item.value();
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
    // The runner's settings first, so that the parameters override them in place; the
    // caller's keys merge group by group, so that {"tracks": {"count": 800}} keeps the
    // run's seed.
    using Json = nlohmann::ordered_json;
    Json config = Json::object();
    config[Json::json_pointer(kCinetrackAsyncKey)] = cinetrack.asyncPlans;
    config[Json::json_pointer(kCinetrackSeedKey)] = cinetrack.seed;
    if (parameters.is_object()) mergeGroups(config, parameters);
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
