// SPDX-License-Identifier: MIT
// Fuzz target: the scene loader of samples/common (parseScene, buildSceneGeometry,
// uploadSceneGeometry into a real ct_scene) and a few physics steps of the dynamic scene.
// Any text must come back as a scene or as a failure whose message names the source;
// an accepted scene must build, and its upload either succeeds or leaves the ct_scene
// empty; nothing may crash, hang or leak.
//
// Scenes naming OBJ files are parsed but not built: a fuzzed path could name any file on
// the machine (a device that never ends, say), which is the loader's documented contract
// and not something to read here.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "cinetrack/cinetrack.h"
#include "samples/common/DynamicSimulation.h"
#include "samples/common/SceneLoader.h"

namespace {

constexpr const char* kSource = "fuzz.json";

[[noreturn]] void broken(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scene loader fuzz: %s\n%s\n", what, detail.c_str());
  std::abort();
}

// One context for the whole run: creating an Embree device per input would dominate.
ct_context sharedContext() {
  static ct_context context = [] {
    ct_context_desc desc{};
    desc.struct_size = sizeof desc;
    desc.backend = CT_BACKEND_EMBREE;
    desc.worker_threads = 1;
    ct_context created = nullptr;
    if (ct_context_create(&desc, &created) != CT_OK)
      broken("ct_context_create failed", ct_last_error_message());
    return created;
  }();
  return context;
}

bool namesFiles(const ctsamples::SceneDescription& scene) {
  for (const ctsamples::SceneObject& object : scene.objects)
    if (object.shape == ctsamples::ShapeKind::Mesh) return true;
  return false;
}

// Whether the committed scene holds anything: a ray through every instance's centre.
bool sceneIsEmpty(ct_scene scene, const ctsamples::SceneGeometry& geometry) {
  for (size_t i = 0; i < geometry.instances.size(); ++i) {
    const Eigen::Vector3d centre = geometry.instances[i].transform.topRightCorner<3, 1>();
    const float origin[3] = {static_cast<float>(centre.x()), static_cast<float>(centre.y()) + 1e4f,
                             static_cast<float>(centre.z())};
    const float target[3] = {static_cast<float>(centre.x()), static_cast<float>(centre.y()) - 1e4f,
                             static_cast<float>(centre.z())};
    uint8_t hit = 0;
    if (ct_scene_classify_rays(scene, origin, target, 1, &hit) != CT_OK) return false;
    if (hit != CT_RAY_VISIBLE) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ctsamples;
  const std::string text(reinterpret_cast<const char*>(data), size);
  Result<SceneDescription> description = parseScene(text, kSource, "");
  if (!description) {
    if (description.error().rfind(kSource, 0) != 0)
      broken("message does not name the source", description.error());
    return 0;
  }
  if (namesFiles(description.value())) return 0;

  Result<SceneGeometry> geometry = buildSceneGeometry(description.value());
  if (!geometry) broken("an accepted scene without files failed to build", geometry.error());

  ct_scene scene = nullptr;
  if (ct_scene_create(sharedContext(), &scene) != CT_OK)
    broken("ct_scene_create failed", ct_last_error_message());
  const Status uploaded = uploadSceneGeometry(geometry.value(), scene);
  if (!uploaded) {
    // Refusals (a transform beyond the ABI's coordinate bound) must leave nothing behind.
    if (ct_scene_commit(scene) != CT_OK)
      broken("commit after a failed upload", ct_last_error_message());
    if (!sceneIsEmpty(scene, geometry.value()))
      broken("a failed upload left geometry behind", uploaded.message());
    ct_scene_destroy(scene);
    return 0;
  }

  if (description->isDynamic()) {
    LoadedScene loaded{std::move(description).value(), std::move(geometry).value()};
    Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(loaded);
    if (!simulation) broken("an uploaded dynamic scene has no simulation", simulation.error());
    const double step = simulation.value()->physicsStepSeconds();
    for (int frame = 0; frame < 3; ++frame) {
      if (Status s = simulation.value()->advance(step); !s) broken("advance", s.message());
      if (Status s = simulation.value()->publish(loaded.geometry, scene); !s) {
        // Bullet may fling a box past the ABI's coordinate bound; refused, not crashed.
        if (s.message().find("CT_ERROR_INVALID_ARGUMENT") == std::string::npos)
          broken("publish", s.message());
        break;
      }
    }
  }
  ct_scene_destroy(scene);
  return 0;
}
