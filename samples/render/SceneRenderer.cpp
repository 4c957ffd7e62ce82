// SPDX-License-Identifier: MIT
#include "samples/render/SceneRenderer.h"

#include <embree3/rtcore.h>
#include <png.h>
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

namespace ctsamples {

namespace {

using Vec3f = Eigen::Vector3f;

constexpr float kInfinity = std::numeric_limits<float>::infinity();
constexpr int kMaxImageSide = 16384;
constexpr int kTileSide = 16;

// Lighting: one sun from the upper front right, a sky fill from above, an ambient floor
// so that faces turned away from the sun keep their colour.
const Vec3f kToSun = Vec3f(0.35f, 0.85f, 0.40f).normalized();
constexpr float kAmbient = 0.22f;
constexpr float kSkyFill = 0.12f;
constexpr float kShadowedSun = 0.25f;  // share of the sun a shadowed point still gets
const Vec3f kZenith(0.28f, 0.48f, 0.85f);
const Vec3f kSkyHorizon(0.78f, 0.84f, 0.92f);
const Vec3f kGroundHorizon(0.52f, 0.49f, 0.44f);
const Vec3f kGroundNadir(0.28f, 0.26f, 0.23f);
constexpr float kFogDistance = 250.0f;  // m; far geometry fades into the horizon colour
// The target and how a hidden target still shows.
const Vec3f kTargetColor(0.95f, 0.06f, 0.04f);
const Vec3f kTargetOutline(1.0f, 0.12f, 0.10f);
constexpr float kHiddenTargetTint = 0.35f;
constexpr float kOutlinePixels = 1.2f;
// A back face is seen only from inside a closed mesh: the camera is in the geometry.
const Vec3f kInsideTint(0.55f, 0.0f, 0.55f);
constexpr float kInsideTintShare = 0.5f;

Vec3f mix(const Vec3f& a, const Vec3f& b, float t) {
  return a + (b - a) * t;
}

Vec3f background(const Vec3f& direction) {
  if (direction.y() >= 0) return mix(kSkyHorizon, kZenith, std::pow(direction.y(), 0.6f));
  return mix(kGroundHorizon, kGroundNadir, std::pow(-direction.y(), 0.6f));
}

uint8_t toSrgbByte(float linear) {
  const float clamped = std::min(std::max(linear, 0.0f), 1.0f);
  const float srgb =
      clamped <= 0.0031308f ? 12.92f * clamped : 1.055f * std::pow(clamped, 1.0f / 2.4f) - 0.055f;
  return static_cast<uint8_t>(std::lround(srgb * 255.0f));
}

struct InstanceShading {
  Vec3f albedo = Vec3f::Constant(0.7f);
  Eigen::Matrix3f normalToWorld = Eigen::Matrix3f::Identity();  // inverse transpose
};

// What a geometry's layout is, to tell whether updateTransforms can keep the Embree
// scenes: the meshes' sizes and each instance's mesh.
std::vector<size_t> layoutOf(const SceneGeometry& geometry) {
  std::vector<size_t> layout;
  layout.push_back(geometry.meshes.size());
  for (const GeometryMesh& mesh : geometry.meshes) {
    layout.push_back(mesh.data.vertices.size());
    layout.push_back(mesh.data.indices.size());
  }
  for (const GeometryInstance& instance : geometry.instances) layout.push_back(instance.mesh);
  return layout;
}

void columnMajor3x4(const Eigen::Matrix4d& transform, float out[12]) {
  for (int column = 0; column < 4; ++column)
    for (int row = 0; row < 3; ++row)
      out[column * 3 + row] = static_cast<float>(transform(row, column));
}

struct CameraBasis {
  Vec3f origin, forward, right, up;
  float tanHalfFov = 0, aspect = 1;
  Vec3f direction(float ndcX, float ndcY) const {
    return (forward + right * (ndcX * tanHalfFov * aspect) + up * (ndcY * tanHalfFov)).normalized();
  }
};

CameraBasis basisOf(const RenderCamera& camera, int width, int height) {
  CameraBasis basis;
  basis.origin = camera.position.cast<float>();
  Eigen::Vector3d forward = camera.lookAt - camera.position;
  if (forward.squaredNorm() < 1e-18) forward = -Eigen::Vector3d::UnitZ();
  forward.normalize();
  Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitY());
  // Straight up or down has no roll-free right; pick the world's +X, as any choice rolls.
  if (right.squaredNorm() < 1e-12) right = Eigen::Vector3d::UnitX();
  right.normalize();
  basis.forward = forward.cast<float>();
  basis.right = right.cast<float>();
  basis.up = right.cross(forward).normalized().cast<float>();
  const double fov = std::min(std::max(camera.verticalFovDeg, 1.0), 179.0);
  basis.tanHalfFov = static_cast<float>(std::tan(fov * 3.14159265358979323846 / 360.0));
  basis.aspect = static_cast<float>(width) / static_cast<float>(height);
  return basis;
}

}  // namespace

struct SceneRenderer::State {
  RTCDevice device = nullptr;
  RTCScene top = nullptr;
  std::vector<RTCScene> meshScenes;      // per mesh; null for a mesh without triangles
  std::vector<RTCGeometry> instances;    // per instance; null where its mesh is empty
  std::vector<InstanceShading> shading;  // per instance, indexed by the hit's instID
  std::vector<size_t> layout;
  std::string error;

  ~State() { release(); }

  void release() {
    for (RTCGeometry geometry : instances)
      if (geometry) rtcReleaseGeometry(geometry);
    instances.clear();
    for (RTCScene scene : meshScenes)
      if (scene) rtcReleaseScene(scene);
    meshScenes.clear();
    if (top) rtcReleaseScene(top);
    top = nullptr;
    if (device) rtcReleaseDevice(device);
    device = nullptr;
  }

  bool fail(const std::string& what) {
    const RTCError code = device ? rtcGetDeviceError(device) : RTC_ERROR_UNKNOWN;
    error = what + " (embree error " + std::to_string(static_cast<int>(code)) + ")";
    release();
    return false;
  }

  bool build(const SceneGeometry& geometry) {
    release();
    error.clear();
    device = rtcNewDevice("verbose=0");
    if (!device) return fail("rtcNewDevice failed");
    for (const GeometryMesh& mesh : geometry.meshes) {
      if (mesh.data.triangleCount() == 0 || mesh.data.vertices.empty()) {
        meshScenes.push_back(nullptr);
        continue;
      }
      RTCGeometry triangles = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      if (!triangles) return fail("rtcNewGeometry failed");
      // Embree pads buffers it allocates itself, as its vector loads need.
      auto* vertices = static_cast<float*>(
          rtcSetNewGeometryBuffer(triangles, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                  3 * sizeof(float), mesh.data.vertices.size()));
      auto* indices = static_cast<uint32_t*>(
          rtcSetNewGeometryBuffer(triangles, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                  3 * sizeof(uint32_t), mesh.data.triangleCount()));
      if (!vertices || !indices) {
        rtcReleaseGeometry(triangles);
        return fail("out of memory for a mesh's buffers");
      }
      for (size_t v = 0; v < mesh.data.vertices.size(); ++v)
        for (int k = 0; k < 3; ++k)
          vertices[3 * v + k] = static_cast<float>(mesh.data.vertices[v][k]);
      std::copy(mesh.data.indices.begin(),
                mesh.data.indices.begin() + static_cast<long>(3 * mesh.data.triangleCount()),
                indices);
      rtcCommitGeometry(triangles);
      RTCScene scene = rtcNewScene(device);
      rtcAttachGeometry(scene, triangles);
      rtcReleaseGeometry(triangles);
      rtcCommitScene(scene);
      meshScenes.push_back(scene);
    }
    top = rtcNewScene(device);
    if (!top) return fail("rtcNewScene failed");
    shading.assign(geometry.instances.size(), InstanceShading());
    instances.assign(geometry.instances.size(), nullptr);
    for (size_t i = 0; i < geometry.instances.size(); ++i) {
      const GeometryInstance& source = geometry.instances[i];
      if (source.mesh >= meshScenes.size() || !meshScenes[source.mesh]) continue;
      RTCGeometry instance = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_INSTANCE);
      if (!instance) return fail("rtcNewGeometry (instance) failed");
      rtcSetGeometryInstancedScene(instance, meshScenes[source.mesh]);
      instances[i] = instance;
      // The id is the instance's index, so a hit's instID indexes shading directly.
      rtcAttachGeometryByID(top, instance, static_cast<unsigned>(i));
    }
    layout = layoutOf(geometry);
    if (!applyTransforms(geometry)) return false;
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) return fail("building the scene failed");
    return true;
  }

  bool applyTransforms(const SceneGeometry& geometry) {
    for (size_t i = 0; i < geometry.instances.size(); ++i) {
      const GeometryInstance& source = geometry.instances[i];
      shading[i].albedo = Vec3f(source.color[0], source.color[1], source.color[2]);
      const Eigen::Matrix3d linear = source.transform.topLeftCorner<3, 3>();
      shading[i].normalToWorld = linear.inverse().transpose().cast<float>();
      if (!instances[i]) continue;
      float xfm[12];
      columnMajor3x4(source.transform, xfm);
      rtcSetGeometryTransform(instances[i], 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(instances[i]);
    }
    rtcCommitScene(top);
    if (rtcGetDeviceError(device) != RTC_ERROR_NONE) return fail("committing the scene failed");
    return true;
  }

  // The nearest surface along a ray, or false.
  bool trace(const Vec3f& origin, const Vec3f& direction, float tNear, float tFar,
             RTCRayHit& rayHit) const {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    rayHit.ray.org_x = origin.x();
    rayHit.ray.org_y = origin.y();
    rayHit.ray.org_z = origin.z();
    rayHit.ray.dir_x = direction.x();
    rayHit.ray.dir_y = direction.y();
    rayHit.ray.dir_z = direction.z();
    rayHit.ray.tnear = tNear;
    rayHit.ray.tfar = tFar;
    rayHit.ray.time = 0;
    rayHit.ray.mask = 0xFFFFFFFFu;
    rayHit.ray.id = 0;
    rayHit.ray.flags = 0;
    rayHit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rayHit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(top, &context, &rayHit);
    return rayHit.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  }

  // The colour of the scene along a ray and the distance to it (infinite for the sky).
  // Shadows use the intersect path too: Embree 3.13.5's occlusion queries are the ones
  // known to misbehave on AVX-512 (see backends/embree_cpu/README.md).
  Vec3f shade(const Vec3f& origin, const Vec3f& direction, float& distance) const {
    distance = kInfinity;
    if (!top) return background(direction);
    RTCRayHit rayHit;
    if (!trace(origin, direction, 0.0f, kInfinity, rayHit)) return background(direction);
    distance = rayHit.ray.tfar;
    const unsigned instance = rayHit.hit.instID[0];
    const InstanceShading& material =
        instance < shading.size() ? shading[instance] : InstanceShading();
    Vec3f normal =
        material.normalToWorld * Vec3f(rayHit.hit.Ng_x, rayHit.hit.Ng_y, rayHit.hit.Ng_z);
    if (normal.squaredNorm() < 1e-20f) normal = -direction;
    normal.normalize();
    const bool backFace = normal.dot(direction) > 0;
    if (backFace) normal = -normal;
    const Vec3f point = origin + direction * distance;
    float sun = std::max(0.0f, normal.dot(kToSun));
    if (sun > 0) {
      RTCRayHit shadowHit;
      const float bias = 1e-3f * (1.0f + point.cwiseAbs().maxCoeff() * 1e-3f);
      if (trace(point + normal * bias, kToSun, 0.0f, kInfinity, shadowHit)) sun *= kShadowedSun;
    }
    const float light = kAmbient + (1.0f - kAmbient) * sun + kSkyFill * (0.5f + 0.5f * normal.y());
    Vec3f color = material.albedo * light;
    if (backFace) color = mix(color, kInsideTint, kInsideTintShare);
    const float fog = 1.0f - std::exp(-distance / kFogDistance);
    return mix(color, kSkyHorizon, fog);
  }
};

SceneRenderer::SceneRenderer(const SceneGeometry& geometry) : state_(std::make_unique<State>()) {
  state_->build(geometry);
}

SceneRenderer::~SceneRenderer() = default;

void SceneRenderer::updateTransforms(const SceneGeometry& geometry) {
  if (!state_->top || layoutOf(geometry) != state_->layout) {
    state_->build(geometry);
    return;
  }
  state_->applyTransforms(geometry);
}

bool SceneRenderer::ok() const {
  return state_->top != nullptr;
}

const std::string& SceneRenderer::error() const {
  return state_->error;
}

Image SceneRenderer::render(const RenderCamera& camera, const Eigen::Vector3d& targetCentre,
                            double targetRadius, int width, int height) const {
  Image image;
  image.width = std::min(std::max(width, 1), kMaxImageSide);
  image.height = std::min(std::max(height, 1), kMaxImageSide);
  image.rgb.assign(static_cast<size_t>(image.width) * image.height * 3, 0);
  const CameraBasis basis = basisOf(camera, image.width, image.height);
  const Vec3f centre = targetCentre.cast<float>();
  const float radius = static_cast<float>(targetRadius);
  const bool drawTarget = radius > 0 && std::isfinite(radius) && centre.allFinite();
  // The angle one pixel spans, to keep the hidden target's outline about a pixel wide at
  // every distance.
  const float pixelAngle = 2.0f * basis.tanHalfFov / static_cast<float>(image.height);
  const State& state = *state_;

  auto pixel = [&](int x, int y) {
    const float ndcX =
        2.0f * (static_cast<float>(x) + 0.5f) / static_cast<float>(image.width) - 1.0f;
    const float ndcY =
        1.0f - 2.0f * (static_cast<float>(y) + 0.5f) / static_cast<float>(image.height);
    const Vec3f direction = basis.direction(ndcX, ndcY);
    float sceneDistance = kInfinity;
    Vec3f color = state.shade(basis.origin, direction, sceneDistance);
    if (drawTarget) {
      const Vec3f toOrigin = basis.origin - centre;
      const float along = toOrigin.dot(direction);  // minus the distance to the closest approach
      const float missSquared = toOrigin.squaredNorm() - along * along;
      const float inside = toOrigin.squaredNorm() - radius * radius;
      if (inside < 0) {
        color = mix(color, kTargetColor, kHiddenTargetTint);  // the camera is in the sphere
      } else if (along < 0) {
        const float discriminant = radius * radius - missSquared;
        if (discriminant >= 0) {
          const float hit = -along - std::sqrt(discriminant);
          if (hit < sceneDistance) {
            const Vec3f normal = (basis.origin + direction * hit - centre).normalized();
            const float sun = std::max(0.0f, normal.dot(kToSun));
            color = kTargetColor * (0.45f + 0.55f * sun) +
                    Vec3f::Constant(0.08f) * std::max(0.0f, -normal.dot(direction));
          } else {
            color = mix(color, kTargetColor, kHiddenTargetTint);
          }
        }
        const float outlineWidth = kOutlinePixels * pixelAngle * -along;
        const float miss = std::sqrt(std::max(0.0f, missSquared));
        const bool hidden = sceneDistance < -along;
        if (hidden && std::abs(miss - radius) < outlineWidth) color = kTargetOutline;
      }
    }
    uint8_t* out = &image.rgb[(static_cast<size_t>(y) * image.width + x) * 3];
    for (int k = 0; k < 3; ++k) out[k] = toSrgbByte(color[k]);
  };

  tbb::parallel_for(
      tbb::blocked_range2d<int>(0, image.height, kTileSide, 0, image.width, kTileSide),
      [&](const tbb::blocked_range2d<int>& tile) {
        for (int y = tile.rows().begin(); y != tile.rows().end(); ++y)
          for (int x = tile.cols().begin(); x != tile.cols().end(); ++x) pixel(x, y);
      });
  return image;
}

bool writePng(const std::string& path, const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<size_t>(image.width) * image.height * 3)
    return false;
  png_image png;
  std::memset(&png, 0, sizeof png);
  png.version = PNG_IMAGE_VERSION;
  png.width = static_cast<png_uint_32>(image.width);
  png.height = static_cast<png_uint_32>(image.height);
  png.format = PNG_FORMAT_RGB;
  const int ok = png_image_write_to_file(&png, path.c_str(), 0, image.rgb.data(),
                                         static_cast<png_int_32>(image.width * 3), nullptr);
  png_image_free(&png);
  return ok != 0;
}

}  // namespace ctsamples
