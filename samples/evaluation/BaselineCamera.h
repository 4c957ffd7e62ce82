/* SPDX-License-Identifier: MIT */
#pragma once
// What the three baseline cameras (deoccluder, spring arm, local sampler) share: their
// parameters, read strictly from JSON and reported back with the shared framing; the
// framing itself; and the scene queries they steer with. Each baseline adds only its
// own state and its reset and update. Their parameters have nothing in common but this
// shape: each struct keeps its own defaults, documented in its header (docs/DESIGN.md#evaluation).
//
// Parameters needs: a default constructor giving the defaults,
//   static Result<Parameters> fromJson(const nlohmann::ordered_json& overrides);
//   nlohmann::ordered_json toJson() const;

#include <memory>

#include "samples/evaluation/CameraSystem.h"
#include "samples/evaluation/SceneQueries.h"

namespace ctsamples {

template <typename Parameters>
class BaselineCamera : public CameraSystem {
 public:
  // The parameters, then any derived value the camera reports, then the framing.
  nlohmann::ordered_json config() const override {
    nlohmann::ordered_json config = parameters_.toJson();
    addDerivedConfig(config);
    config["framing"] = framing_.toJson();
    return config;
  }

  // A Camera (a BaselineCamera<Parameters>) made from overrides of its parameters;
  // unknown keys and values out of range are errors.
  template <typename Camera>
  static Result<std::unique_ptr<CameraSystem>> create(const nlohmann::ordered_json& overrides,
                                                      ct_scene scene, const Framing& framing) {
    Result<Parameters> parameters = Parameters::fromJson(overrides);
    if (!parameters) return parameters.status();
    return std::unique_ptr<CameraSystem>(new Camera(scene, framing, parameters.value()));
  }

 protected:
  BaselineCamera(ct_scene scene, const Framing& framing, const Parameters& parameters)
      : queries_(scene), framing_(framing), parameters_(parameters) {}

  // Values a camera derives from its parameters and the framing, for summary.json.
  virtual void addDerivedConfig(nlohmann::ordered_json& /*config*/) const {}

  SceneQueries queries_;
  Framing framing_;
  Parameters parameters_;
};

}  // namespace ctsamples
