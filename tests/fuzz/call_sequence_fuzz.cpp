// SPDX-License-Identifier: MIT
// Fuzz target: the C ABI driven like a careless host. The input is a program: each byte
// picks a call (create, add, move, remove, commit, classify, update, destroy, ...) and
// the following bytes its arguments, often invalid ones (NULL pointers, NaN and infinite
// numbers, unknown ids, zero and over-maximum counts, wrong struct_size, non-affine or
// singular transforms, handles destroyed in any order).
//
// What the host contract allows is respected (no dangling handle is passed, no buffer is
// shorter than the count given unless the count is above its documented maximum, which
// the library must refuse before reading). Everything else must give a documented status:
// CT_ERROR_INTERNAL, an unknown status, an error without a message, a non-finite pose, a
// ray class outside 0..2 or a crash is a finding. So is a break of the tracker's bound:
// after every update, one horizon or more after the last reset or cut, the camera is at
// most twice its reach (the larger of distance_range's max and the farthest viewpoint)
// from the target sphere's centre. The values that once broke it are drawn on purpose:
// frames as long as the horizon and longer, viewpoints 1e19 and 1e30 m away, scales of
// 1e-20 and 1e6, offsets at and past the bound; and in the fuzz build the ray-check layer
// aborts on any ray that could not be traced.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "cinetrack/cinetrack.h"

// c_enum_arguments.c: enum arguments passed from C, where any 32-bit value is allowed.
extern "C" ct_status ct_fuzz_set_predictor_raw(ct_tracker tracker, int32_t predictor);
extern "C" const char* ct_fuzz_status_name_raw(int32_t status);

namespace {

[[noreturn]] void broken(const std::string& what) {
  std::fprintf(stderr, "call sequence fuzz: %s\n", what.c_str());
  std::abort();
}

class Bytes {
 public:
  Bytes(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  bool empty() const { return position_ >= size_; }
  uint8_t u8() { return position_ < size_ ? data_[position_++] : 0; }
  uint32_t u32() {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(u8()) << (8 * i);
    return v;
  }
  bool chance(int outOf) { return u8() % outOf == 0; }
  // A frame as long as the default horizon (5 s) or longer, or just short of it.
  double longFrame() {
    static const double kLong[] = {4.99, 5.0, 10.0, 30.0, 59.9, 60.0};
    return kLong[u8() % 6];
  }
  // A uniform scale at or past the edges of what a transform may carry.
  double extremeScale() {
    static const double kScales[] = {1e-30, 1e-20, 0.99e-6, 1e-6, 1e6, 1e7};
    return kScales[u8() % 6];
  }

  // Mostly ordinary values in [-20, 20], sometimes the edges the ABI must refuse or accept.
  double number() {
    const uint8_t kind = u8();
    switch (kind % 24) {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return std::numeric_limits<double>::infinity();
      case 2:
        return -std::numeric_limits<double>::infinity();
      case 3:
        return 1e7;  // CT_MAX_COORDINATE itself
      case 4:
        return 1.5e7;  // beyond it
      case 5:
        return 0.0;
      case 6:
        return std::numeric_limits<double>::denorm_min();
      case 7:
        return -std::numeric_limits<double>::max();
      case 8:
        return 1e19;
      case 9:
        return 1e30;
      case 10:
        return 1e-20;
      case 11:
        return 1e300;
      default:
        return fraction();
    }
  }
  // Like number() but rarely an edge case: for arguments whose bad forms other calls cover.
  double mostlyNumber() {
    if (chance(16)) return number();
    return fraction();
  }
  // Reads its argument before the library call that uses it, one statement each: the
  // order in which C++ evaluates function arguments is unspecified, and an input must mean
  // the same calls under every compiler that replays it.
  template <typename T>
  T* orNull(T* pointer, int outOf = 16) {
    return chance(outOf) ? nullptr : pointer;
  }

 private:
  double fraction() {  // [-20, 20)
    const uint32_t low = u8();
    const uint32_t high = u8();
    return static_cast<int16_t>(low | (high << 8)) / 1638.4;
  }

  const uint8_t* data_;
  size_t size_;
  size_t position_ = 0;
};

void checkStatus(ct_status status, const char* call) {
  const int32_t value = static_cast<int32_t>(status);
  if (value == CT_OK) return;
  if (value == CT_ERROR_INTERNAL)
    broken(std::string(call) + ": CT_ERROR_INTERNAL: " + ct_last_error_message());
  if (value > 0 || value < CT_ERROR_INTERNAL)
    broken(std::string(call) + ": undocumented status " + std::to_string(value));
  if (std::strlen(ct_last_error_message()) == 0)
    broken(std::string(call) + ": error without a message");
  if (std::strcmp(ct_status_name(status), "CT_UNKNOWN_STATUS") == 0)
    broken(std::string(call) + ": unnamed status");
}

void onLog(void* userData, ct_log_level level, const char* message) {
  if (!message) broken("log callback got a NULL message");
  const int32_t raw = static_cast<int32_t>(level);
  if (raw < CT_LOG_DEBUG || raw > CT_LOG_ERROR)
    broken("log callback got level " + std::to_string(raw));
  ++*static_cast<uint64_t*>(userData);
}

// Small configurations, so that a plan costs microseconds and an input thousands of calls.
// The last three place the camera with lengths at the bound (teleport cuts off, so that
// only the bound catches a lost camera), plan over the longest horizon, and pass a
// target offset far past the bound, which must be refused.
const char* const kConfigs[] = {
    R"({"tracks": {"count": 16, "steps": 8}, "threads": {"async": false}})",
    R"({"tracks": {"count": 8, "steps": 4}, "target": {"samples": 4}, "threads": {"async": false}, "prediction": {"predictor": "constant_velocity"}})",
    R"({"tracks": {"count": 12, "steps": 6}, "target": {"samples": 6}, "threads": {"async": true}})",
    R"({"tracks": {"count": 8, "steps": 5}, "threads": {"async": false}, "evaluation": {"continuity": "c1"}, "playback": {"look_damping_s": 0.2}, "prediction": {"predictor": "host"}})",
    R"({"tracks": {"count": 10, "steps": 6}, "threads": {"async": false}, "adaptive_scale": {"enabled": false}, "evaluation": {"continuity": "penalty"}})",
    R"({"tracks": {"count": 8, "steps": 4}, "threads": {"async": false}, "schedule": {"teleport_distance_m": 0}, "target": {"offset_m": [0, 1000, 0]}, "goal": {"viewpoints": [{"distance": 1000, "elevation_deg": 30, "azimuth_deg": 0}]}})",
    R"({"tracks": {"count": 10, "steps": 5, "horizon_s": 60}, "threads": {"async": true}, "costs": {"distance_range_m": [0, 1000]}, "schedule": {"teleport_distance_m": 0}})",
    R"({"tracks": {"count": 8, "steps": 4}, "threads": {"async": false}, "target": {"offset_m": [0, 1e300, 0]}})",
};

// What the invariant needs of a tracker: its reach and offset, read back through
// ct_tracker_get_config, and the tracker clock's time of its last reset or cut.
struct TrackerBound {
  double reach = 0;
  double offset[3] = {0, 0, 0};
  double horizon = 5;
  double restartTime = 0;
  uint64_t cuts = 0;
  bool started = false;
};

void readBound(ct_tracker tracker, TrackerBound& bound) {
  size_t length = 0;
  if (ct_tracker_get_config(tracker, nullptr, 0, &length) != CT_OK) broken("ct_tracker_get_config: size");
  std::string text(length, '\0');
  size_t written = 0;
  if (ct_tracker_get_config(tracker, text.data(), text.size(), &written) != CT_OK || written != length)
    broken("ct_tracker_get_config: text");
  const nlohmann::json config = nlohmann::json::parse(text.c_str());
  bound.reach = config["costs"]["distance_range_m"][1].get<double>();
  for (const auto& v : config["goal"]["viewpoints"]) bound.reach = std::max(bound.reach, v["distance"].get<double>());
  for (int i = 0; i < 3; ++i) bound.offset[i] = config["target"]["offset_m"][i].get<double>();
  bound.horizon = config["tracks"]["horizon_s"].get<double>();
}

struct Harness {
  explicit Harness(Bytes& bytes) : in(bytes) {}

  Bytes& in;
  uint64_t logMessages = 0;
  std::vector<ct_context> contexts;
  std::vector<ct_scene> scenes;
  std::vector<ct_tracker> trackers;
  std::unordered_map<ct_tracker, TrackerBound> bounds;
  std::vector<uint32_t> meshIds;  // every id handed out, by any scene
  std::vector<uint32_t> instanceIds;

  template <typename Handle>
  Handle pick(const std::vector<Handle>& from) {
    if (from.empty() || in.chance(10)) return nullptr;
    return from[in.u8() % from.size()];
  }
  uint32_t pickId(const std::vector<uint32_t>& ids) {
    if (ids.empty() || in.chance(6)) return in.chance(2) ? 0u : in.u32();
    return ids[in.u8() % ids.size()];
  }
  template <typename Handle>
  Handle takeOut(std::vector<Handle>& from) {
    if (from.empty()) return nullptr;
    const size_t i = in.u8() % from.size();
    Handle h = from[i];
    from.erase(from.begin() + static_cast<std::ptrdiff_t>(i));
    return h;
  }

  uint32_t structSize(uint32_t actual, uint32_t firstVersion) {
    switch (in.u8() % 12) {
      case 0:
        return 0;
      case 1:
        return firstVersion - 1;
      case 2:
        return firstVersion;
      case 3:
        return actual + 64;  // a newer caller: extra fields ignored
      default:
        return actual;
    }
  }

  void transform(double m[16]) {
    // A rotation about a random axis, a scale and a translation, then perhaps broken.
    const double angle = in.mostlyNumber();
    double axis[3] = {in.mostlyNumber(), in.mostlyNumber(), in.mostlyNumber()};
    const double length = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    if (!(length > 1e-3))
      axis[0] = 1, axis[1] = axis[2] = 0;
    else
      for (double& a : axis) a /= length;
    const double c = std::cos(angle), s = std::sin(angle), t = 1 - c;
    const double x = axis[0], y = axis[1], z = axis[2];
    const double r[9] = {t * x * x + c,     t * x * y + s * z, t * x * z - s * y,
                         t * x * y - s * z, t * y * y + c,     t * y * z + s * x,
                         t * x * z + s * y, t * y * z - s * x, t * z * z + c};
    const double scale[3] = {0.1 + std::fabs(in.mostlyNumber()), 0.1 + std::fabs(in.mostlyNumber()),
                             in.chance(8) ? -1.0 : 0.1 + std::fabs(in.mostlyNumber())};
    for (int col = 0; col < 3; ++col)
      for (int row = 0; row < 3; ++row) m[4 * col + row] = r[3 * col + row] * scale[col];
    m[3] = m[7] = m[11] = 0;
    m[12] = in.mostlyNumber();
    m[13] = in.mostlyNumber();
    m[14] = in.mostlyNumber();
    m[15] = 1;
    if (in.chance(5)) {  // NaN, a broken bottom row, a zero scale...
      const size_t i = in.u8() % 16;
      m[i] = in.number();
    }
    const uint8_t degenerate = in.u8();
    if (degenerate % 12 == 0)
      for (int i = 0; i < 12; ++i) m[i] = 0;  // singular
    if (degenerate % 12 == 6) {  // a tiny or huge uniform scale
      const double scale = in.extremeScale();
      for (int i = 0; i < 12; ++i) m[i] *= scale;
    }
  }

  void target(ct_target_state& t) {
    std::memset(&t, 0, sizeof t);
    t.struct_size = structSize(sizeof t, 88);
    t.behavior = static_cast<int32_t>(in.u8() % 3);
    for (int a = 0; a < 3; ++a) {
      t.position[a] = in.mostlyNumber();
      t.velocity[a] = in.mostlyNumber() * 0.2;
      t.desired_velocity[a] = in.mostlyNumber() * 0.2;
    }
    t.yaw_rate = in.mostlyNumber() * 0.1;
  }

  void checkPose(const ct_camera_pose& pose, const char* call) {
    const double* values[] = {pose.position, pose.orientation, pose.look_at};
    const int counts[] = {3, 4, 3};
    for (int v = 0; v < 3; ++v)
      for (int i = 0; i < counts[v]; ++i)
        if (!std::isfinite(values[v][i])) broken(std::string(call) + ": non-finite pose");
    const double q = std::sqrt(
        pose.orientation[0] * pose.orientation[0] + pose.orientation[1] * pose.orientation[1] +
        pose.orientation[2] * pose.orientation[2] + pose.orientation[3] * pose.orientation[3]);
    if (std::fabs(q - 1) > 1e-6)
      broken(std::string(call) + ": orientation is not a unit quaternion");
    if (!(pose.visibility >= 0 && pose.visibility <= 1))
      broken(std::string(call) + ": visibility outside 0..1");
  }

  // The bound every pose keeps (see the top of this file).
  void checkBound(ct_tracker tracker, const ct_target_state& state, const ct_camera_pose& pose) {
    TrackerBound& bound = bounds[tracker];
    ct_tracker_stats stats;
    std::memset(&stats, 0, sizeof stats);
    stats.struct_size = sizeof stats;
    if (ct_tracker_get_stats(tracker, &stats) != CT_OK) broken("ct_tracker_get_stats after an update");
    const uint64_t cuts = stats.teleport_cuts + stats.long_frame_cuts + stats.lost_camera_cuts;
    // The first update resets; a cut restarts too. Both leave the camera a horizon to come in.
    if (!bound.started || cuts != bound.cuts) bound.restartTime = stats.time;
    bound.started = true;
    bound.cuts = cuts;
    if (stats.time - bound.restartTime < bound.horizon) return;
    double squared = 0;
    for (int i = 0; i < 3; ++i) {
      const double d = pose.position[i] - (state.position[i] + bound.offset[i]);
      squared += d * d;
    }
    const double limit = 2 * bound.reach;
    if (std::sqrt(squared) > limit * (1 + 1e-9) + 1e-6)
      broken("ct_tracker_update: the camera is " + std::to_string(std::sqrt(squared)) +
             " m from the target sphere's centre, beyond twice its reach (" + std::to_string(limit) +
             " m), " + std::to_string(stats.time - bound.restartTime) + " s after the last reset or cut");
  }

  void step(uint8_t op) {
    switch (op % 24) {
      case 0: {  // ct_context_create
        if (contexts.size() >= 2) return;
        ct_context_desc desc{};
        desc.struct_size = structSize(sizeof desc, 32);
        const int32_t backends[] = {
            CT_BACKEND_AUTO, CT_BACKEND_EMBREE, CT_BACKEND_EMBREE, CT_BACKEND_VULKAN_RT, 3, -1,
            0x7FFFFFFF};
        desc.backend = backends[in.u8() % 7];
        const uint32_t threads[] = {0, 1, 2, 1024, 1025, 0xFFFFFFFFu};
        desc.worker_threads = threads[in.u8() % 6];
        if (desc.worker_threads == 1024)
          desc.worker_threads = 2;  // valid, but not 1024 threads per input
        if (!in.chance(4)) {
          desc.log_callback = onLog;
          desc.log_user_data = &logMessages;
        }
        ct_context context = nullptr;
        if (in.chance(3)) desc.scene_memory_limit_bytes = 64u * in.u8();  // often too small
        const ct_context_desc* descArg = in.orNull(&desc, 12);
        ct_context* out = in.orNull(&context);
        const ct_status s = ct_context_create(descArg, out);
        checkStatus(s, "ct_context_create");
        if (s == CT_OK) {
          if (!context) broken("ct_context_create: CT_OK without a handle");
          contexts.push_back(context);
        }
        return;
      }
      case 1:
        ct_context_destroy(takeOut(contexts));
        return;
      case 2: {  // ct_scene_create
        if (scenes.size() >= 4) return;
        ct_scene scene = nullptr;
        ct_context context = pick(contexts);
        ct_scene* out = in.orNull(&scene);
        const ct_status s = ct_scene_create(context, out);
        checkStatus(s, "ct_scene_create");
        if (s == CT_OK) scenes.push_back(scene);
        return;
      }
      case 3:
        ct_scene_destroy(takeOut(scenes));
        return;
      case 4: {  // ct_scene_add_mesh
        uint32_t vertexCount = 1 + in.u8() % 24;
        uint32_t triangleCount = 1 + in.u8() % 16;
        std::vector<float> xyz(3 * vertexCount);
        for (float& v : xyz)
          v = static_cast<float>(in.chance(24) ? in.number() : in.mostlyNumber());
        std::vector<uint32_t> indices(3 * triangleCount);
        for (uint32_t& i : indices) {
          const uint32_t past = in.chance(16) ? 3 : 0;  // an index at or past the vertex count
          i = in.u8() % (vertexCount + past);
        }
        if (in.chance(16)) vertexCount = in.chance(2) ? 0 : CT_MAX_MESH_VERTICES + 1;
        if (in.chance(16)) triangleCount = in.chance(2) ? 0 : CT_MAX_MESH_TRIANGLES + 1;
        uint32_t id = 0;
        ct_scene scene = pick(scenes);
        const float* xyzArg = in.orNull(xyz.data());
        const uint32_t* indicesArg = in.orNull(indices.data());
        uint32_t* out = in.orNull(&id);
        const ct_status s =
            ct_scene_add_mesh(scene, xyzArg, vertexCount, indicesArg, triangleCount, out);
        checkStatus(s, "ct_scene_add_mesh");
        if (s == CT_OK) meshIds.push_back(id);
        return;
      }
      case 5: {
        ct_scene scene = pick(scenes);
        const uint32_t id = pickId(meshIds);
        checkStatus(ct_scene_remove_mesh(scene, id), "ct_scene_remove_mesh");
        return;
      }
      case 6: {  // ct_scene_add_instance
        double m[16];
        transform(m);
        const uint32_t flags = in.u8() % 6;  // 4 and 5 carry an unknown bit
        uint32_t id = 0;
        ct_scene scene = pick(scenes);
        const uint32_t mesh = pickId(meshIds);
        const double* transformArg = in.orNull(m);
        uint32_t* out = in.orNull(&id);
        const ct_status s = ct_scene_add_instance(scene, mesh, transformArg, flags, out);
        checkStatus(s, "ct_scene_add_instance");
        if (s == CT_OK) instanceIds.push_back(id);
        return;
      }
      case 7: {
        double m[16];
        transform(m);
        ct_scene scene = pick(scenes);
        const uint32_t id = pickId(instanceIds);
        const double* transformArg = in.orNull(m);
        checkStatus(ct_scene_set_transform(scene, id, transformArg), "ct_scene_set_transform");
        return;
      }
      case 8: {
        ct_scene scene = pick(scenes);
        const uint32_t id = pickId(instanceIds);
        checkStatus(ct_scene_remove_instance(scene, id), "ct_scene_remove_instance");
        return;
      }
      case 9:
        checkStatus(ct_scene_commit(pick(scenes)), "ct_scene_commit");
        return;
      case 10: {  // ct_scene_classify_rays
        uint32_t count = 1 + in.u8() % 32;
        std::vector<float> origins(3 * count), targets(3 * count);
        for (uint32_t i = 0; i < 3 * count; ++i) {
          origins[i] = static_cast<float>(in.chance(32) ? in.number() : in.mostlyNumber());
          targets[i] = static_cast<float>(in.chance(32) ? in.number() : in.mostlyNumber());
        }
        std::vector<uint8_t> classes(count, 0xEE);
        if (in.chance(16)) count = in.chance(2) ? 0 : CT_MAX_RAYS_PER_CALL + 1;
        ct_scene scene = pick(scenes);
        const float* originsArg = in.orNull(origins.data());
        const float* targetsArg = in.orNull(targets.data());
        uint8_t* classesArg = in.orNull(classes.data());
        const ct_status s =
            ct_scene_classify_rays(scene, originsArg, targetsArg, count, classesArg);
        checkStatus(s, "ct_scene_classify_rays");
        if (s == CT_OK)
          for (uint8_t c : classes)
            if (c > CT_RAY_COLLIDED) broken("ct_scene_classify_rays: class " + std::to_string(c));
        return;
      }
      case 11: {  // ct_tracker_create
        if (trackers.size() >= 3) return;
        const uint8_t which = in.u8();
        std::string fuzzedJson;
        const char* config = kConfigs[which % (sizeof kConfigs / sizeof kConfigs[0])];
        const bool throwaway =
            which >= 224;  // made and destroyed at once: its config may be anything
        if (throwaway) {
          const size_t length = in.u8() % 48;
          for (size_t i = 0; i < length; ++i) fuzzedJson.push_back(static_cast<char>(in.u8()));
          config = in.chance(8) ? nullptr : fuzzedJson.c_str();
        }
        ct_tracker tracker = nullptr;
        ct_scene scene = pick(scenes);
        ct_tracker* out = in.orNull(&tracker);
        const ct_status s = ct_tracker_create(scene, config, out);
        checkStatus(s, "ct_tracker_create");
        if (s != CT_OK) return;
        if (throwaway) {
          ct_tracker_destroy(tracker);
        } else {
          trackers.push_back(tracker);
          readBound(tracker, bounds[tracker]);
        }
        return;
      }
      case 12: {
        ct_tracker tracker = takeOut(trackers);
        bounds.erase(tracker);
        ct_tracker_destroy(tracker);
        return;
      }
      case 13: {  // ct_tracker_update, a few frames
        ct_tracker tracker = pick(trackers);
        const int frames = 1 + in.u8() % 8;
        ct_target_state state;
        target(state);
        for (int f = 0; f < frames; ++f) {
          const uint8_t frameKind = in.u8();
          const double dt = frameKind % 12 == 0   ? in.number()
                            : frameKind % 12 == 6 ? in.longFrame()
                                                  : 1.0 / 60.0;
          ct_camera_pose pose;
          std::memset(&pose, 0, sizeof pose);
          pose.struct_size = structSize(sizeof pose, 96);
          const ct_target_state* stateArg = in.orNull(&state, 24);
          ct_camera_pose* poseArg = in.orNull(&pose, 24);
          const ct_status s = ct_tracker_update(tracker, dt, stateArg, poseArg);
          checkStatus(s, "ct_tracker_update");
          if (s == CT_OK && pose.struct_size >= 96) {
            checkPose(pose, "ct_tracker_update");
            checkBound(tracker, state, pose);
          }
          for (int a = 0; a < 3; ++a) state.position[a] += state.velocity[a] / 60.0;
        }
        return;
      }
      case 14: {
        ct_target_state state;
        target(state);
        double camera[3] = {in.mostlyNumber(), in.mostlyNumber(), in.mostlyNumber()};
        if (in.chance(8)) {
          const size_t i = in.u8() % 3;
          camera[i] = in.number();
        }
        ct_tracker tracker = pick(trackers);
        const ct_target_state* stateArg = in.orNull(&state);
        const double* cameraArg = in.orNull(camera, 2);
        const ct_status s = ct_tracker_reset(tracker, stateArg, cameraArg);
        checkStatus(s, "ct_tracker_reset");
        if (s == CT_OK) {  // the clock starts again at 0, the camera may fly in
          TrackerBound& bound = bounds[tracker];
          bound.started = true;
          bound.restartTime = 0;
        }
        return;
      }
      case 15: {
        uint32_t count = 1 + in.u8() % 8;
        std::vector<double> viewpoints(3 * count);
        for (uint32_t i = 0; i < count; ++i) {
          viewpoints[3 * i] = 1 + std::fabs(in.mostlyNumber());
          viewpoints[3 * i + 1] = in.mostlyNumber() * 4;
          viewpoints[3 * i + 2] = in.mostlyNumber() * 9;
        }
        if (in.chance(6)) {
          const size_t i = in.u8() % viewpoints.size();
          viewpoints[i] = in.number();
        }
        if (in.chance(16)) count = in.chance(2) ? 0 : CT_MAX_VIEWPOINTS + 1;
        ct_tracker tracker = pick(trackers);
        const double* viewpointsArg = in.orNull(viewpoints.data());
        const ct_status s = ct_tracker_set_viewpoints(tracker, viewpointsArg, count);
        checkStatus(s, "ct_tracker_set_viewpoints");
        if (s == CT_OK) readBound(tracker, bounds[tracker]);
        return;
      }
      case 16: {
        uint32_t count = 1 + in.u8() % 16;
        std::vector<double> positions(3 * count);
        for (double& p : positions) p = in.mostlyNumber();
        if (in.chance(8)) {
          const size_t i = in.u8() % positions.size();
          positions[i] = in.number();
        }
        if (in.chance(16)) count = in.chance(2) ? 0 : CT_MAX_PREDICTION_POINTS + 1;
        const double step = in.chance(8) ? in.number() : 0.05 + std::fabs(in.mostlyNumber()) * 0.01;
        ct_tracker tracker = pick(trackers);
        const double* positionsArg = in.orNull(positions.data());
        checkStatus(ct_tracker_set_prediction(tracker, positionsArg, count, step),
                    "ct_tracker_set_prediction");
        return;
      }
      case 17: {
        const int32_t kinds[] = {CT_PREDICTOR_BULLET, CT_PREDICTOR_HOST,
                                 CT_PREDICTOR_CONSTANT_VELOCITY, 3, -1};
        const int32_t raw = kinds[in.u8() % 5];
        ct_tracker tracker = pick(trackers);
        checkStatus(ct_fuzz_set_predictor_raw(tracker, raw), "ct_tracker_set_predictor");
        return;
      }
      case 18: {
        ct_tracker_stats stats;
        std::memset(&stats, 0, sizeof stats);
        stats.struct_size = structSize(sizeof stats, 208);
        ct_tracker tracker = pick(trackers);
        ct_tracker_stats* out = in.orNull(&stats);
        const ct_status s = ct_tracker_get_stats(tracker, out);
        checkStatus(s, "ct_tracker_get_stats");
        if (s == CT_OK && !std::isfinite(stats.time))
          broken("ct_tracker_get_stats: non-finite time");
        return;
      }
      case 19: {
        ct_plan_info plan;
        std::memset(&plan, 0, sizeof plan);
        plan.struct_size = structSize(sizeof plan, 72);
        const uint32_t capacity = in.u8() % 24;
        std::vector<double> points(3 * capacity + 1);
        ct_tracker tracker = pick(trackers);
        ct_plan_info* out = in.orNull(&plan);
        double* pointsArg = in.orNull(points.data());
        const ct_status s = ct_tracker_get_plan(tracker, out, pointsArg, capacity);
        checkStatus(s, "ct_tracker_get_plan");
        if (s == CT_OK && plan.has_plan)
          for (uint32_t i = 0; i < 3 * std::min(capacity, plan.point_count); ++i)
            if (!std::isfinite(points[i])) broken("ct_tracker_get_plan: non-finite track point");
        return;
      }
      case 20: {
        ct_backend_kind kind;
        ct_context context = pick(contexts);
        ct_backend_kind* out = in.orNull(&kind, 8);
        const ct_status s = ct_context_backend(context, out);
        checkStatus(s, "ct_context_backend");
        if (s == CT_OK && kind != CT_BACKEND_EMBREE && kind != CT_BACKEND_VULKAN_RT)
          broken("ct_context_backend: not a concrete backend");
        return;
      }
      case 21: {  // ct_scene_set_instance_velocity: plans after it build motion slices
        double linear[3], angular[3];
        for (double& v : linear) v = in.number();
        for (double& v : angular) v = in.mostlyNumber();
        ct_scene scene = pick(scenes);
        const uint32_t id = pickId(instanceIds);
        checkStatus(
            ct_scene_set_instance_velocity(scene, id, in.orNull(linear), in.orNull(angular)),
            "ct_scene_set_instance_velocity");
        return;
      }
      case 22: {  // ct_tracker_get_debug: buffers of any size, NULL or not
        std::vector<double> viewpoints(3 * 8), tracks(3 * 64), rays(6 * 6);
        std::vector<uint8_t> classes(6);
        ct_debug_draw debug;
        std::memset(&debug, 0, sizeof debug);
        debug.struct_size = in.chance(8) ? in.u8() : sizeof debug;
        debug.viewpoint_positions = in.orNull(viewpoints.data());
        debug.track_points = in.orNull(tracks.data());
        debug.sight_ray_points = in.orNull(rays.data());
        debug.sight_ray_classes = in.orNull(classes.data());
        debug.viewpoint_capacity = in.u8() % 9;
        debug.track_point_capacity = in.u8() % 65;
        debug.sight_ray_capacity = in.u8() % 7;
        // Read in this order whatever the compiler's order of arguments.
        ct_tracker tracker = pick(trackers);
        ct_debug_draw* debugArg = in.orNull(&debug);
        const ct_status s = ct_tracker_get_debug(tracker, debugArg);
        checkStatus(s, "ct_tracker_get_debug");
        if (s == CT_OK && debug.sight_ray_classes)
          for (uint32_t r = 0; r < debug.sight_ray_count; ++r)
            if (classes[r] > CT_RAY_COLLIDED) broken("ct_tracker_get_debug: not a ray class");
        return;
      }
      default: {
        const int32_t raw = static_cast<int32_t>(in.u32());
        if (!ct_fuzz_status_name_raw(raw) || !ct_last_error_message()) broken("NULL string");
        if (ct_version() != CT_VERSION) broken("ct_version differs from the header");
        return;
      }
    }
  }

  ~Harness() {
    // Whatever is left goes in an order the input chooses (any order is allowed).
    const bool trackersFirst = in.chance(2);
    if (trackersFirst)
      while (!trackers.empty()) ct_tracker_destroy(takeOut(trackers));
    bounds.clear();
    while (!contexts.empty()) ct_context_destroy(takeOut(contexts));
    while (!scenes.empty()) ct_scene_destroy(takeOut(scenes));
    while (!trackers.empty()) ct_tracker_destroy(takeOut(trackers));
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in(data, size);
  Harness harness(in);
  while (!in.empty()) harness.step(in.u8());
  return 0;
}
