// SPDX-License-Identifier: MIT
#include "samples/evaluation/OrbitScenario.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/evaluation/SceneQueries.h"
#include "samples/evaluation/VisibilityProbe.h"

namespace ctsamples {

namespace {

using Vec = Eigen::Vector3d;

constexpr double kDt = 1.0 / 60.0;
constexpr double kSpeed = 1.5;         // m/s along -z
constexpr double kSettleS = 2.0;       // before the input starts
constexpr double kStickRate = M_PI;    // rad/s: 90 degrees in 0.5 s
constexpr double kAfterS = 2.5;        // after the input: idle 1 s, recentering 1 s
constexpr double kWindowAfterS = 1.0;  // the input's window runs on this long after it
constexpr double kCameraRadius = 0.2;  // evaluation.camera_radius_m's default
constexpr double kDegrees = 180.0 / M_PI;

struct Box {
  Vec min, max;
};

struct Case {
  const char* name;
  bool wall;       // walls along both sides of the target's path, 1.5 m from it
  bool mouse;      // one delta of the whole turn, else the stick at kStickRate
  double turnDeg;  // the turn to the right the player asks for
};

const Case kCases[] = {
    {"open_stick_90", false, false, 90},  {"open_stick_180", false, false, 180},
    {"open_mouse_90", false, true, 90},   {"wall_stick_90", true, false, 90},
    {"wall_stick_180", true, false, 180}, {"wall_mouse_90", true, true, 90},
};

struct Frame {
  double t = 0;
  double requestedDeg = 0;  // of the turn asked for so far
  double turnedDeg = 0;     // the shown camera's azimuth turned since the input began
  double visibility = 0;
  bool inside = false;  // within a box
  bool closer = false;  // closer than the camera radius to a box
  bool blocked = false;
};

const float kCube[8 * 3] = {-0.5f, -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, 0.5f, 0.5f,
                            -0.5f, -0.5f, 0.5f,  -0.5f, -0.5f, -0.5f, 0.5f, 0.5f,
                            -0.5f, 0.5f,  0.5f,  0.5f,  0.5f,  -0.5f, 0.5f, 0.5f};
const uint32_t kCubeTriangles[12 * 3] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                         3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};

std::vector<Box> boxesOf(const Case& c) {
  std::vector<Box> boxes = {{Vec(-60, -1, -60), Vec(60, 0, 60)}};  // floor
  if (c.wall) {                                                    // a corridor 3 m wide
    boxes.push_back({Vec(-2.0, 0, -40), Vec(-1.5, 4, 10)});
    boxes.push_back({Vec(1.5, 0, -40), Vec(2.0, 4, 10)});
  }
  return boxes;
}

double distanceToBox(const Vec& p, const Box& b) {
  const Vec outside = (b.min - p).cwiseMax(p - b.max).cwiseMax(Vec::Zero());
  return outside.norm();
}

bool insideBox(const Vec& p, const Box& b) {
  return (p.array() > b.min.array()).all() && (p.array() < b.max.array()).all();
}

// Frames with input: one mouse delta, or the stick held until the turn is asked for.
int inputFrames(const Case& c) {
  return c.mouse ? 1 : static_cast<int>(std::lround(c.turnDeg / kDegrees / kStickRate / kDt));
}
double inputSeconds(const Case& c) {
  return inputFrames(c) * kDt;
}

// The turn asked for by the end of input frame k (0 the first).
double requestedAt(const Case& c, int k) {
  if (k < 0) return 0;
  if (c.mouse) return c.turnDeg;
  return std::min(c.turnDeg, (k + 1) * kDt * kStickRate * kDegrees);
}

struct World {
  ct_context context = nullptr;
  ct_scene scene = nullptr;
  ~World() {
    ct_scene_destroy(scene);
    ct_context_destroy(context);
  }
};

bool check(ct_status s, const char* what) {
  if (s == CT_OK) return true;
  std::fprintf(stderr, "orbit scenario: %s: %s (%s)\n", what, ct_status_name(s),
               ct_last_error_message());
  return false;
}

bool buildWorld(const std::vector<Box>& boxes, World& w) {
  ct_context_desc desc;
  std::memset(&desc, 0, sizeof desc);
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  uint32_t mesh = 0;
  if (!check(ct_context_create(&desc, &w.context), "ct_context_create") ||
      !check(ct_scene_create(w.context, &w.scene), "ct_scene_create") ||
      !check(ct_scene_add_mesh(w.scene, kCube, 8, kCubeTriangles, 12, &mesh), "add mesh"))
    return false;
  for (const Box& b : boxes) {
    double t[16] = {0};
    const Vec size = b.max - b.min, mid = 0.5 * (b.min + b.max);
    t[0] = size.x(), t[5] = size.y(), t[10] = size.z(), t[15] = 1;
    t[12] = mid.x(), t[13] = mid.y(), t[14] = mid.z();
    uint32_t id = 0;
    if (!check(ct_scene_add_instance(w.scene, mesh, t, 0, &id), "add instance")) return false;
  }
  return check(ct_scene_commit(w.scene), "commit");
}

const char* const kConfig =
    R"({"threads": {"async": false}, "prediction": {"predictor": "constant_velocity"},
        "tracks": {"count": 600},
        "orbit": {"recenter_idle_s": 1.0, "recenter_time_s": 1.0}})";

ct_target_state targetAt(double t) {
  ct_target_state s;
  std::memset(&s, 0, sizeof s);
  s.struct_size = sizeof s;
  s.position[2] = -kSpeed * t;
  s.velocity[2] = s.desired_velocity[2] = -kSpeed;
  return s;
}

// Before input frame k's update (k < 0 before the input begins).
void feedInput(ct_tracker tracker, const Case& c, int k) {
  ct_look_input in;
  std::memset(&in, 0, sizeof in);
  in.struct_size = sizeof in;
  in.mode = c.mouse ? CT_LOOK_DELTA : CT_LOOK_RATE;
  const bool held = k >= 0 && k < inputFrames(c);
  if (c.mouse) {
    if (!held) return;
    in.yaw = c.turnDeg / kDegrees;
  } else {
    in.yaw = held ? kStickRate : 0.0;
  }
  ct_tracker_set_look_input(tracker, &in);
}

// One run of a case, with or without its input.
bool play(const Case& c, bool withInput, std::vector<Frame>& frames) {
  const std::vector<Box> boxes = boxesOf(c);
  World w;
  if (!buildWorld(boxes, w)) return false;
  ct_tracker tracker = nullptr;
  if (!check(ct_tracker_create(w.scene, kConfig, &tracker), "ct_tracker_create")) return false;
  SceneQueries queries(w.scene);
  VisibilityProbe probe(queries, 0.4);
  ct_camera_pose pose;
  std::memset(&pose, 0, sizeof pose);
  pose.struct_size = sizeof pose;
  ct_tracker_stats stats;
  std::memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  const int settle = static_cast<int>(std::lround(kSettleS / kDt));
  const int total = settle + inputFrames(c) + static_cast<int>(std::lround(kAfterS / kDt));
  double azimuthBefore = 0;
  bool ok = true;
  for (int f = 1; f <= total && ok; ++f) {
    const double t = f * kDt;
    const int k = f - settle - 1;  // the input frame
    if (withInput) feedInput(tracker, c, k);
    const ct_target_state target = targetAt(t);
    ok = check(ct_tracker_update(tracker, kDt, &target, &pose), "update") &&
         check(ct_tracker_get_stats(tracker, &stats), "stats");
    const Vec camera(pose.position[0], pose.position[1], pose.position[2]);
    const Vec centre(target.position[0], 1.2, target.position[2]);
    const double azimuth = std::atan2(camera.x() - centre.x(), camera.z() - centre.z());
    if (k < 0) {
      azimuthBefore = azimuth;
      continue;
    }
    Frame fr;
    fr.t = (k + 1) * kDt;
    fr.requestedDeg = withInput ? requestedAt(c, k) : 0.0;
    fr.turnedDeg = std::remainder(azimuthBefore - azimuth, 2 * M_PI) * kDegrees;
    auto seen = probe.measure(camera, centre);
    fr.visibility = seen ? seen.value() : 0.0;
    for (const Box& b : boxes) {
      fr.inside = fr.inside || insideBox(camera, b);
      fr.closer = fr.closer || distanceToBox(camera, b) < kCameraRadius;
    }
    fr.blocked = stats.look_blocked != 0;
    frames.push_back(fr);
  }
  ct_tracker_destroy(tracker);
  return ok;
}

struct Window {
  double visibility = 0;
  int inside = 0, closer = 0, blocked = 0, frames = 0;
};

Window windowOf(const Case& c, const std::vector<Frame>& frames) {
  Window w;
  const double end = inputSeconds(c) + kWindowAfterS;
  for (const Frame& f : frames) {
    if (f.t > end + 1e-9) break;
    w.visibility += f.visibility;
    w.inside += f.inside;
    w.closer += f.closer;
    w.blocked += f.blocked;
    ++w.frames;
  }
  if (w.frames > 0) w.visibility /= w.frames;
  return w;
}

// The shown turn at the first frame ending at least this many seconds into the input.
double turnedAt(const std::vector<Frame>& frames, double seconds) {
  for (const Frame& f : frames)
    if (f.t >= seconds - 1e-9) return f.turnedDeg;
  return frames.empty() ? 0.0 : frames.back().turnedDeg;
}

nlohmann::ordered_json summarise(const Case& c, const std::vector<Frame>& in,
                                 const std::vector<Frame>& none) {
  const Window wi = windowOf(c, in), wn = windowOf(c, none);
  const double firstRequested = in.empty() ? 0 : in.front().requestedDeg;
  double reached = 0;
  for (const Frame& f : in) reached = std::max(reached, f.turnedDeg);
  nlohmann::ordered_json j;
  j["case"] = c.name;
  j["first_frame_share"] = firstRequested > 0 ? in.front().turnedDeg / firstRequested : 0.0;
  const int halfSecond = static_cast<int>(std::lround(0.5 / kDt)) - 1;
  j["error_at_0_5_s_deg"] = std::abs(requestedAt(c, halfSecond) - turnedAt(in, 0.5));
  j["turn_reached_deg"] = reached;
  j["window_s"] = inputSeconds(c) + kWindowAfterS;
  j["visibility_input"] = wi.visibility;
  j["visibility_no_input"] = wn.visibility;
  j["inside_frames_input"] = wi.inside;
  j["inside_frames_no_input"] = wn.inside;
  j["closer_than_radius_frames_input"] = wi.closer;
  j["closer_than_radius_frames_no_input"] = wn.closer;
  j["blocked_frames"] = wi.blocked;
  j["frames"] = wi.frames;
  return j;
}

void writeTable(const nlohmann::ordered_json& rows, std::ostream& out) {
  out << "| case | first frame, share of the request | error at 0.5 s (deg) | turn reached (deg) "
         "| visibility, input / none | inside frames, input / none | closer than 0.2 m, "
         "input / none | blocked frames |\n|---|---|---|---|---|---|---|---|\n";
  char line[512];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line,
                  "| %s | %.2f | %.2f | %.1f | %.4f / %.4f | %d / %d | %d / %d | %d of %d |\n",
                  r["case"].get<std::string>().c_str(), r["first_frame_share"].get<double>(),
                  r["error_at_0_5_s_deg"].get<double>(), r["turn_reached_deg"].get<double>(),
                  r["visibility_input"].get<double>(), r["visibility_no_input"].get<double>(),
                  r["inside_frames_input"].get<int>(), r["inside_frames_no_input"].get<int>(),
                  r["closer_than_radius_frames_input"].get<int>(),
                  r["closer_than_radius_frames_no_input"].get<int>(),
                  r["blocked_frames"].get<int>(), r["frames"].get<int>());
    out << line;
  }
}

}  // namespace

int runOrbitScenario(const std::string& outDir) {
  const std::filesystem::path dir = std::filesystem::path(outDir) / "orbit";
  std::filesystem::create_directories(dir);
  std::ofstream yaw(dir / "yaw.csv");
  yaw << "case,t,requested_deg,shown_deg,shown_without_input_deg\n";
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  // The runs without input, one per scene, as long as its longest case (the 180-degree
  // stick turn): each case's window is read from it.
  std::vector<Frame> without[2];
  for (const Case& c : kCases)
    if (!c.mouse && c.turnDeg == 180 && !play(c, false, without[c.wall])) return 1;
  for (const Case& c : kCases) {
    std::vector<Frame> in;
    const std::vector<Frame>& none = without[c.wall];
    if (!play(c, true, in)) return 1;
    for (size_t i = 0; i < in.size() && i < none.size(); ++i)
      yaw << c.name << ',' << in[i].t << ',' << in[i].requestedDeg << ',' << in[i].turnedDeg << ','
          << none[i].turnedDeg << '\n';
    rows.push_back(summarise(c, in, none));
  }
  std::ofstream(dir / "summary.json") << rows.dump(2) << '\n';
  std::ofstream table(dir / "results.md");
  writeTable(rows, table);
  writeTable(rows, std::cout);
  return 0;
}

}  // namespace ctsamples
