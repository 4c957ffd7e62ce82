// SPDX-License-Identifier: MIT
#include "tests/parity/VulkanEvaluatorFixtures.h"

#include "tests/support/TrackerHarness.h"

#if CINETRACK_VULKAN_PARITY_TESTS

#include <vector>

#include "backends/embree_cpu/EmbreeRayBackend.h"
#include "backends/vulkan_rt/VulkanRayBackend.h"
#include "samples/common/SceneLoader.h"
#include "tests/support/MirroredRayBackend.h"

namespace cinetrack::test {

Result<std::shared_ptr<VulkanContext>> newVulkanContext() {
  VulkanContextOptions options;
  options.acceptCpuDevice = true;
  return VulkanContext::create(options);
}

Result<MirroredScene> loadMirroredScene(const std::string& file,
                                        std::shared_ptr<VulkanContext> context) {
  auto description =
      ctsamples::readSceneFile(std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/" + file);
  if (!description) return invalidArgument(description.error());
  auto geometry = ctsamples::buildSceneGeometry(description.value());
  if (!geometry) return invalidArgument(geometry.error());

  auto embree = EmbreeRayBackend::create(0);
  if (!embree) return embree.status();
  auto vulkan = VulkanRayBackend::create(std::move(context));
  if (!vulkan) return vulkan.status();
  auto scene = std::make_unique<Scene>(
      std::make_unique<MirroredRayBackend>(std::move(embree).value(), std::move(vulkan).value()));

  BruteForceRayBackend reference;
  std::vector<MeshId> meshIds;
  for (const ctsamples::GeometryMesh& mesh : geometry.value().meshes) {
    auto data = std::make_shared<MeshData>();
    data->positions.reserve(mesh.data.vertices.size() * 3);
    for (const Eigen::Vector3d& v : mesh.data.vertices)
      for (int a = 0; a < 3; ++a) data->positions.push_back(static_cast<float>(v[a]));
    data->indices = mesh.data.indices;
    auto id = scene->addMesh(data->positions.data(), data->vertexCount(), data->indices.data(),
                             data->triangleCount());
    if (!id) return id.status();
    if (Status s = reference.addMesh(id.value(), data); !s) return s;
    meshIds.push_back(id.value());
  }
  const auto& instances = geometry.value().instances;
  for (size_t i = 0; i < instances.size(); ++i) {
    const Mat4& transform = instances[i].transform;
    const uint32_t flags = instances[i].dynamic() ? kInstanceDynamic : 0u;
    auto id = scene->addInstance(meshIds[instances[i].mesh], transform, flags);
    if (!id) return id.status();
    if (Status s = reference.addInstance(id.value(), meshIds[instances[i].mesh], transform, flags);
        !s)
      return s;
  }
  if (Status s = scene->commit(); !s) return s;
  MirroredScene out;
  out.scene = std::move(scene);
  out.reference = reference.commitReference();
  if (!out.reference) return Status(StatusCode::Internal, "brute-force reference: commit failed");
  for (const ctsamples::Waypoint& w : description.value().target.waypoints)
    out.waypoints.push_back(w.position);
  return out;
}

}  // namespace cinetrack::test

#endif

namespace cinetrack::test {

PlannerConfig replayRunConfig() {
  return exhaustiveReplayConfig(300, 10);
}

EvaluationRequest makeRequest(const PlannerConfig& config, const TrackSet& tracks,
                              const Vec3& qStart, const Vec3& qGoal, const Vec3& centre,
                              const Vec3& centreVelocity, const HalfAxisScales& scales) {
  EvaluationRequest r = EvaluationRequest::fromConfig(config);
  r.tracks = &tracks;
  r.halfAxisExtents = tracks.halfAxisExtents(config.tracks.steps);
  r.transform =
      AnimationTransform::build(qStart, qGoal, centreVelocity, config.tracks.minExtentM, scales);
  r.startTime = 3.0;
  for (int k = 0; k <= config.tracks.steps; ++k)
    r.sphereCentres.push_back(centre + centreVelocity * (k * r.dt));
  r.wantVisibilityTexture = true;
  return r;
}

}  // namespace cinetrack::test
