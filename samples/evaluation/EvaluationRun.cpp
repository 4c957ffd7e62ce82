// SPDX-License-Identifier: MIT
#include "samples/evaluation/EvaluationRun.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include "cinetrack/cinetrack.h"
#include "samples/common/DynamicSimulation.h"
#include "samples/common/PointInMesh.h"
#include "samples/common/SceneLoader.h"
#include "samples/common/TargetDriver.h"
#include "samples/evaluation/CameraSystem.h"
#include "samples/evaluation/RunMetrics.h"
#include "samples/evaluation/SceneQueries.h"
#include "samples/evaluation/VisibilityProbe.h"

#ifdef CINETRACK_EVALUATION_HAS_RENDERER
#include "samples/render/DebugOverlay.h"
#include "samples/render/SceneRenderer.h"
#endif

namespace ctsamples {
namespace {

#ifdef CINETRACK_EVALUATION_HAS_RENDERER
// The colours of --render-debug (docs/INTEGRATION.md#debug-drawing lists them).
constexpr OverlayColour kCandidateColour{255, 255, 255};
constexpr OverlayColour kGoalColour{255, 220, 0};
constexpr OverlayColour kBestTrackColour{0, 230, 80};
constexpr OverlayColour kOtherTrackColour{70, 140, 255};
constexpr OverlayColour kSphereColour{0, 230, 230};
constexpr OverlayColour kRangeColour{160, 160, 160};
constexpr OverlayColour kGuardColour{255, 0, 255};
OverlayColour rayColour(int rayClass) {
  if (rayClass == CT_RAY_OCCLUDED) return {255, 140, 0};
  if (rayClass == CT_RAY_COLLIDED) return {200, 0, 0};
  return {0, 230, 80};
}

// A horizontal circle about centre, for the distance range.
void horizontalCircle(DebugOverlay& overlay, const Eigen::Vector3d& centre, double radius,
                      OverlayColour colour) {
  constexpr int kSegments = 48;
  constexpr double kStep = 2 * 3.14159265358979323846 / kSegments;
  for (int s = 0; s < kSegments; ++s) {
    const double a = kStep * s, b = kStep * (s + 1);
    overlay.line(centre + radius * Eigen::Vector3d(std::cos(a), 0, std::sin(a)),
                 centre + radius * Eigen::Vector3d(std::cos(b), 0, std::sin(b)), colour);
  }
}

// What a host's debug drawing would show of a planner's decisions.
DebugOverlay overlayOf(const PlannerDebug& debug) {
  DebugOverlay overlay;
  for (size_t v = 0; v < debug.viewpoints.size(); ++v) {
    const bool goal = static_cast<int>(v) == debug.goalViewpoint;
    overlay.cross(debug.viewpoints[v], goal ? 0.4 : 0.2, goal ? kGoalColour : kCandidateColour);
  }
  // The cheaper tracks last, so that the played one is on top.
  for (size_t t = debug.tracks.size(); t-- > 0;)
    overlay.polyline(debug.tracks[t], t == 0 ? kBestTrackColour : kOtherTrackColour);
  overlay.sphere(debug.targetCentre, debug.targetRadius, kSphereColour);
  horizontalCircle(overlay, debug.targetCentre, debug.distanceMin, kRangeColour);
  horizontalCircle(overlay, debug.targetCentre, debug.distanceMax, kRangeColour);
  // Seen from the camera they leave, the rays are points: their ends on the sphere,
  // marked in the ray's colour, show which parts of the target are blocked.
  for (const PlannerDebug::SightRay& ray : debug.sightRays) {
    overlay.line(ray.from, ray.to, rayColour(ray.rayClass));
    overlay.cross(ray.to, 0.06, rayColour(ray.rayClass));
  }
  if (debug.viewGuardActive && !debug.sightRays.empty()) {
    const Eigen::Vector3d played = debug.sightRays.front().from;  // the rays leave the track
    overlay.cross(played, 0.15, kGuardColour);
    overlay.line(played, played + debug.viewGuardOffset, kGuardColour);
  }
  return overlay;
}
#endif

// A context (Embree, the reference, when built; else AUTO) and one scene on it.
class CtWorld {
 public:
  static Result<std::unique_ptr<CtWorld>> create(uint32_t workerThreads) {
    std::unique_ptr<CtWorld> world(new CtWorld);
    ct_context_desc desc;
    std::memset(&desc, 0, sizeof desc);
    desc.struct_size = sizeof desc;
    desc.backend = CT_BACKEND_EMBREE;
    desc.worker_threads = workerThreads;
    if (ct_context_create(&desc, &world->context_) != CT_OK) {
      desc.backend = CT_BACKEND_AUTO;
      if (ct_context_create(&desc, &world->context_) != CT_OK)
        return Result<std::unique_ptr<CtWorld>>::failure(std::string("ct_context_create: ") +
                                                         ct_last_error_message());
    }
    if (ct_scene_create(world->context_, &world->scene_) != CT_OK)
      return Result<std::unique_ptr<CtWorld>>::failure(std::string("ct_scene_create: ") +
                                                       ct_last_error_message());
    return world;
  }
  ~CtWorld() {
    ct_scene_destroy(scene_);
    ct_context_destroy(context_);
  }
  CtWorld(const CtWorld&) = delete;
  CtWorld& operator=(const CtWorld&) = delete;
  ct_scene scene() const { return scene_; }

 private:
  CtWorld() = default;
  ct_context context_ = nullptr;
  ct_scene scene_ = nullptr;
};

int framesFor(double durationS) {
  return static_cast<int>(std::ceil(durationS / kEvaluationFrameSeconds - 1e-9));
}

Eigen::Vector3d vec(const double* xyz) {
  return Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
}

FrameInput frameInput(const ct_target_state& target, double time, double dt, const Framing& framing,
                      const Eigen::Vector3d& lastHeading) {
  FrameInput input;
  input.time = time;
  input.dt = dt;
  input.target = target;
  input.targetCentre = vec(target.position) + framing.targetOffset;
  input.heading = horizontalHeading(vec(target.velocity),
                                    horizontalHeading(vec(target.desired_velocity), lastHeading));
  return input;
}

Status writeJson(const std::string& path, const nlohmann::ordered_json& json) {
  std::ofstream out(path);
  out << json.dump(2) << "\n";
  if (!out) return Status::failure("cannot write " + path);
  return {};
}

// The dynamic scene's seed for run seed S: the file's own seed for S = 1, and one apart
// for each further seed, so seed 1 is the scene as shipped and tested.
uint64_t sceneSeedFor(uint64_t fileSeed, uint64_t runSeed) {
  return fileSeed + (runSeed - 1);
}

}  // namespace

std::string resolveScenePath(const std::string& sceneArgument) {
  if (std::filesystem::exists(sceneArgument)) return sceneArgument;
  const std::string shipped =
      std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/" + sceneArgument + ".json";
  if (std::filesystem::exists(shipped)) return shipped;
  return sceneArgument;  // the loader says it is missing
}

std::string sceneNameOf(const std::string& scenePath) {
  return std::filesystem::path(scenePath).stem().string();
}

Result<int> plannedFrames(const std::string& scenePath, std::optional<double> durationS) {
  if (durationS) return framesFor(*durationS);
  Result<SceneDescription> description = readSceneFile(scenePath);
  if (!description) return description.status();
  return framesFor(description->durationS);
}

bool renderingAvailable() {
#ifdef CINETRACK_EVALUATION_HAS_RENDERER
  return true;
#else
  return false;
#endif
}

Result<nlohmann::ordered_json> runEvaluation(const RunRequest& request,
                                             const FrameProgress& progress) {
  using Json = nlohmann::ordered_json;
  if (request.durationS && !(*request.durationS > 0 && *request.durationS <= 3600))
    return Result<Json>::failure("duration: must be in (0, 3600] s");
  if (request.renderEvery < 0) return Result<Json>::failure("render-every: must be >= 0");
  if (request.renderEvery > 0 && !renderingAvailable())
    return Result<Json>::failure(
        "render-every: this build has no renderer (samples/render, target "
        "cinetrack_samples_render)");
  if (request.seed == 0) return Result<Json>::failure("seed: must be >= 1");

  Result<std::unique_ptr<CtWorld>> world = CtWorld::create(request.workerThreads);
  if (!world) return world.status();
  const ct_scene ctScene = world.value()->scene();

  Result<SceneDescription> description = readSceneFile(request.scenePath);
  if (!description) return description.status();
  std::optional<uint64_t> sceneSeed;
  if (description->dynamic) {
    sceneSeed = sceneSeedFor(description->dynamic->seed, request.seed);
    description->dynamic->seed = *sceneSeed;
  }
  Result<SceneGeometry> geometry = buildSceneGeometry(description.value());
  if (!geometry) return geometry.status();
  LoadedScene scene{std::move(description).value(), std::move(geometry).value()};
  if (Status s = uploadSceneGeometry(scene.geometry, ctScene); !s) return s;
  Result<TargetDriver> driver =
      TargetDriver::create(scene.description.target, kEvaluationFrameSeconds);
  if (!driver) return driver.status();
  const Framing framing;
  // The target has a body in the dynamic world, its top hemisphere the framed sphere:
  // boxes bounce off the avatar rather than sitting inside the sphere every camera probes.
  std::optional<DynamicSimulation::AvatarBody> avatar;
  if (request.targetBody)
    avatar = DynamicSimulation::AvatarBody{framing.targetRadius, framing.targetOffset.y(),
                                           vec(driver->state().position)};
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene, avatar);
  if (!simulation) return simulation.status();

  Result<std::unique_ptr<CameraSystem>> made =
      makeCameraSystem(request.system, request.parameters, ctScene, framing,
                       CinetrackRunSettings{request.seed, /*asyncPlans=*/request.realtime});
  if (!made) return made.status();
  CameraSystem& system = *made.value();

  const std::string sceneName = sceneNameOf(request.scenePath);
  const std::filesystem::path runDir = std::filesystem::path(request.outRoot) / sceneName /
                                       system.name() / ("seed" + std::to_string(request.seed));
  std::error_code error;
  std::filesystem::create_directories(runDir, error);
  if (error)
    return Result<Json>::failure("cannot create " + runDir.string() + ": " + error.message());
  if (request.renderEvery > 0) {
    std::filesystem::create_directories(runDir / "frames", error);
    if (error) return Result<Json>::failure("cannot create " + (runDir / "frames").string());
  }

  const double dt = kEvaluationFrameSeconds;
  const double duration = request.durationS ? *request.durationS : scene.description.durationS;
  const int frames = framesFor(duration);
  Eigen::Vector3d heading = horizontalHeading(
      vec(driver->state().velocity),
      horizontalHeading(vec(driver->state().desired_velocity), Eigen::Vector3d(0, 0, -1)));
  FrameInput input = frameInput(driver->state(), 0.0, dt, framing, heading);
  heading = input.heading;
  if (Status s = system.reset(input, scene.description.cameraPosition); !s) return s;

#ifdef CINETRACK_EVALUATION_HAS_RENDERER
  std::unique_ptr<SceneRenderer> renderer;
  if (request.renderEvery > 0) renderer = std::make_unique<SceneRenderer>(scene.geometry);
#endif

  const SceneQueries queries(ctScene);
  const VisibilityProbe probe(queries, framing.targetRadius);
  RunMetrics metrics(dt, request.realtime);
  using Clock = std::chrono::steady_clock;
  const Clock::time_point runStart = Clock::now();
  for (int f = 0; f < frames; ++f) {
    double lateMs = 0;
    if (request.realtime) {
      const Clock::time_point due = runStart + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(f * dt));
      std::this_thread::sleep_until(due);
      lateMs = std::chrono::duration<double, std::milli>(Clock::now() - due).count();
    }
    const ct_target_state& target = driver->step();
    simulation.value()->moveAvatarTo(vec(target.position));
    if (Status s = simulation.value()->advance(dt); !s) return s;
    if (Status s = simulation.value()->publish(scene.geometry, ctScene); !s) return s;
    input = frameInput(target, driver->time(), dt, framing, heading);
    heading = input.heading;

    const Clock::time_point began = Clock::now();
    Result<CameraPose> pose = system.update(input);
    const Clock::time_point ended = Clock::now();
    if (!pose)
      return Result<Json>::failure("t = " + std::to_string(input.time) + " s: " + pose.error());

    FrameRecord record;
    record.time = input.time;
    record.targetCentre = input.targetCentre;
    record.camera = pose->position;
    record.lookAt = pose->lookAt;
    if (!record.camera.allFinite() || !record.lookAt.allFinite())
      return Result<Json>::failure("t = " + std::to_string(input.time) + " s: " + system.name() +
                                   " gave a camera pose that is not finite");
    Result<double> visibility = probe.measure(record.camera, record.targetCentre);
    if (!visibility) return visibility.status();
    record.visibility = visibility.value();
    Result<double> atSamples = probe.measureAtPlannerSamples(record.camera, record.targetCentre);
    if (!atSamples) return atSamples.status();
    record.visibilityAtPlannerSamples = atSamples.value();
    record.tooClose = probe.tooClose(record.camera, record.targetCentre);
    record.insideGeometry = findInstanceContaining(scene.geometry, record.camera) >= 0;
    record.insideStatic =
        record.insideGeometry &&
        findInstanceContaining(scene.geometry, record.camera, InstanceFilter::StaticOnly) >= 0;
    record.targetPointsInside = probe.pointsInside(scene.geometry, record.targetCentre);
    record.distance = (record.camera - record.targetCentre).norm();
    record.inRange = framing.inRange(record.distance);
    record.updateUs = std::chrono::duration<double, std::micro>(ended - began).count();
    record.wallMs = std::chrono::duration<double, std::milli>(began - runStart).count();
    record.lateMs = lateMs;
    record.planner = system.plannerStats();
    metrics.add(record);

#ifdef CINETRACK_EVALUATION_HAS_RENDERER
    if (renderer && f % request.renderEvery == 0) {
      if (scene.description.isDynamic()) renderer->updateTransforms(scene.geometry);
      RenderCamera camera;
      camera.position = record.camera;
      camera.lookAt = pose->facedPoint();
      Image image = renderer->render(camera, record.targetCentre, framing.targetRadius,
                                     request.renderWidth, request.renderHeight);
      if (request.renderDebug)
        if (const std::optional<PlannerDebug> debug = system.plannerDebug())
          drawOverlay(image, camera, overlayOf(*debug));
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", f);
      if (!writePng((runDir / "frames" / name).string(), image))
        return Result<Json>::failure("cannot write " + (runDir / "frames" / name).string());
    }
#endif
    if (progress) progress(f + 1, frames);
  }

  if (Status s = metrics.writeCsv((runDir / "timeseries.csv").string()); !s) return s;
  Json summary;
  summary["scene"] = sceneName;
  summary["system"] = system.name();
  summary["seed"] = request.seed;
  summary["frames"] = frames;
  summary["duration_s"] = frames * dt;
  summary["config"] = system.config();
  summary["metrics"] = metrics.summary();
  summary["scene_file"] = std::filesystem::path(request.scenePath).filename().string();
  summary["scene_seed"] = sceneSeed ? Json(*sceneSeed) : Json(nullptr);
  summary["target_body"] = request.targetBody;
  summary["realtime"] = request.realtime;
  if (Status s = writeJson((runDir / "summary.json").string(), summary); !s) return s;
  return summary;
}

}  // namespace ctsamples
