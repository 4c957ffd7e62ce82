// SPDX-License-Identifier: MIT
// The ct_scene_* entry points: validation lives in cinetrack::Scene, shared by every
// backend; here only what the C types add (NULL pointers, handle checks).
#include <cstring>
#include <vector>

#include "capi/src/ApiBoundary.h"
#include "capi/src/BackendFactory.h"
#include "capi/src/Handles.h"
#include "sdk/math/Types.h"

using namespace cinetrack;
using namespace cinetrack::capi;

namespace {

ct_status readTransform(const double* transform16, Mat4& out) {
  if (ct_status s = requireNotNull(transform16, "transform16"); s != CT_OK) return s;
  out = mat4FromColumnMajor(transform16);
  return CT_OK;
}

// The context's scene_memory_limit_bytes: checked before anything is added, so a refused
// add leaves the scene as it was.
ct_status requireRoomFor(const ct_scene_t& scene, uint64_t bytes, const char* what) {
  const uint64_t limit = scene.context->sceneMemoryLimitBytes;
  if (limit == 0 || (bytes <= limit && scene.countedBytes <= limit - bytes)) return CT_OK;
  return fail(CT_ERROR_OUT_OF_MEMORY, std::string(what) + ": " + std::to_string(bytes) +
                                          " more bytes would take the scene's geometry from " +
                                          std::to_string(scene.countedBytes) +
                                          " past the context's scene_memory_limit_bytes " + std::to_string(limit));
}

}  // namespace

extern "C" {

ct_status ct_scene_create(ct_context context, ct_scene* out_scene) {
  return guarded("ct_scene_create", [&]() -> ct_status {
    if (ct_status s = requireNotNull(context, "context"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(out_scene, "out_scene"); s != CT_OK) return s;
    auto backend = createRayBackend(context->backend, context->workerPool);
    if (!backend) return fromStatus(backend.status());
    auto handle = std::make_unique<ct_scene_t>();
    handle->scene = std::make_unique<Scene>(std::move(backend).value());
    handle->context = context;
    context->retain();
    context->liveScenes.fetch_add(1);
    *out_scene = handle.release();
    return CT_OK;
  });
}

ct_status ct_scene_add_mesh(ct_scene scene, const float* xyz, uint32_t vertex_count,
                            const uint32_t* indices, uint32_t triangle_count, uint32_t* out_mesh_id) {
  return guarded("ct_scene_add_mesh", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(out_mesh_id, "out_mesh_id"); s != CT_OK) return s;
    const uint64_t bytes = kCountedBytesPerVertex * vertex_count + kCountedBytesPerTriangle * triangle_count;
    // Counts above their maxima are refused as mistakes first (INVALID_ARGUMENT), not as
    // a lack of memory.
    if (vertex_count <= CT_MAX_MESH_VERTICES && triangle_count <= CT_MAX_MESH_TRIANGLES)
      if (ct_status s = requireRoomFor(*scene, bytes, "ct_scene_add_mesh"); s != CT_OK) return s;
    scene->meshBytes.reserve(scene->meshBytes.size() + 1);  // no rehash after the mesh is in
    auto id = scene->scene->addMesh(xyz, vertex_count, indices, triangle_count);
    if (!id) return fromStatus(id.status());
    scene->meshBytes.emplace(id.value(), bytes);
    scene->countedBytes += bytes;
    *out_mesh_id = id.value();
    return CT_OK;
  });
}

ct_status ct_scene_remove_mesh(ct_scene scene, uint32_t mesh_id) {
  return guarded("ct_scene_remove_mesh", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    if (ct_status s = fromStatus(scene->scene->removeMesh(mesh_id)); s != CT_OK) return s;
    if (auto it = scene->meshBytes.find(mesh_id); it != scene->meshBytes.end()) {
      scene->countedBytes -= it->second;
      scene->meshBytes.erase(it);
    }
    return CT_OK;
  });
}

ct_status ct_scene_add_instance(ct_scene scene, uint32_t mesh_id, const double* transform16,
                                uint32_t flags, uint32_t* out_instance_id) {
  return guarded("ct_scene_add_instance", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(out_instance_id, "out_instance_id"); s != CT_OK) return s;
    Mat4 transform;
    if (ct_status s = readTransform(transform16, transform); s != CT_OK) return s;
    if (ct_status s = requireRoomFor(*scene, kCountedBytesPerInstance, "ct_scene_add_instance"); s != CT_OK)
      return s;
    auto id = scene->scene->addInstance(mesh_id, transform, flags);
    if (!id) return fromStatus(id.status());
    scene->countedBytes += kCountedBytesPerInstance;
    *out_instance_id = id.value();
    return CT_OK;
  });
}

ct_status ct_scene_set_transform(ct_scene scene, uint32_t instance_id, const double* transform16) {
  return guarded("ct_scene_set_transform", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    Mat4 transform;
    if (ct_status s = readTransform(transform16, transform); s != CT_OK) return s;
    return fromStatus(scene->scene->setTransform(instance_id, transform));
  });
}

ct_status ct_scene_set_instance_velocity(ct_scene scene, uint32_t instance_id,
                                         const double* linear_velocity3,
                                         const double* angular_velocity3) {
  return guarded("ct_scene_set_instance_velocity", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(linear_velocity3, "linear_velocity3"); s != CT_OK) return s;
    const Vec3 linear(linear_velocity3[0], linear_velocity3[1], linear_velocity3[2]);
    const Vec3 angular =
        angular_velocity3 ? Vec3(angular_velocity3[0], angular_velocity3[1], angular_velocity3[2])
                          : Vec3::Zero();
    return fromStatus(scene->scene->setVelocity(instance_id, linear, angular));
  });
}

ct_status ct_scene_remove_instance(ct_scene scene, uint32_t instance_id) {
  return guarded("ct_scene_remove_instance", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    if (ct_status s = fromStatus(scene->scene->removeInstance(instance_id)); s != CT_OK) return s;
    scene->countedBytes -= kCountedBytesPerInstance;
    return CT_OK;
  });
}

ct_status ct_scene_commit(ct_scene scene) {
  return guarded("ct_scene_commit", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    return fromStatus(scene->scene->commit());
  });
}

ct_status ct_scene_classify_rays(ct_scene scene, const float* origins, const float* targets,
                                 uint32_t count, uint8_t* classes_out) {
  return guarded("ct_scene_classify_rays", [&]() -> ct_status {
    if (ct_status s = requireNotNull(scene, "scene"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(origins, "origins"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(targets, "targets"); s != CT_OK) return s;
    if (ct_status s = requireNotNull(classes_out, "classes_out"); s != CT_OK) return s;
    if (count == 0) return fail(CT_ERROR_INVALID_ARGUMENT, "count: 0 (at least one ray)");
    if (count > CT_MAX_RAYS_PER_CALL)
      return fail(CT_ERROR_INVALID_ARGUMENT, "count: " + std::to_string(count) +
                                                 " is above the maximum " + std::to_string(CT_MAX_RAYS_PER_CALL));
    std::vector<RayQuery> rays(count);
    for (uint32_t i = 0; i < count; ++i) {
      for (int a = 0; a < 3; ++a) {
        const float o = origins[3 * i + a];
        const float t = targets[3 * i + a];
        if (!std::isfinite(o) || !std::isfinite(t) || !withinWorldBounds(o) || !withinWorldBounds(t))
          return fail(CT_ERROR_INVALID_ARGUMENT,
                      std::string(std::isfinite(o) && withinWorldBounds(o) ? "targets" : "origins") + ": ray " +
                          std::to_string(i) + " has a NaN, infinite or out-of-bound (1e7 m) coordinate");
        rays[i].origin[a] = o;
        rays[i].target[a] = t;
      }
    }
    const SceneSnapshotPtr snapshot = scene->scene->snapshot();
    static_assert(sizeof(RayClass) == sizeof(uint8_t), "classes are written as bytes");
    // Into a buffer of our own: on an error (a lost GPU) classes_out stays as it was, as
    // every output of the ABI does, instead of holding the backend's conservative answer.
    std::vector<RayClass> classes(count);
    if (ct_status s = fromStatus(
            snapshot->rays->classifyChecked(rays.data(), rays.size(), 1e-4f, classes.data()));
        s != CT_OK)
      return s;
    std::memcpy(classes_out, classes.data(), count);
    return CT_OK;
  });
}

void ct_scene_destroy(ct_scene scene) {
  if (scene) scene->release();
}

}  // extern "C"
