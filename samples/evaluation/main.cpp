// SPDX-License-Identifier: MIT
// cinetrack_evaluate: plays the evaluation scenes with the compared camera systems and
// writes their time series and summaries (samples/evaluation/README.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "samples/evaluation/CameraSystem.h"
#include "samples/evaluation/EvaluationRun.h"
#include "samples/evaluation/MatrixReport.h"
#include "samples/evaluation/OrbitScenario.h"
#include "samples/evaluation/ProgressBar.h"

namespace {

using Json = nlohmann::ordered_json;
using namespace ctsamples;

const char* const kUsage = R"(usage:
  cinetrack_evaluate --scene <file|name> --system <name> --seed S --out DIR
                     [--duration SECONDS] [--config-json FILE] [--set key=value ...]
                     [--render-every N] [--render-size WxH] [--render-debug] [--threads N]
                     [--no-target-body] [--realtime]
  cinetrack_evaluate --matrix --out DIR [--seeds 1,2,3] [--systems a,b] [--scenes a,b]
                     [--duration SECONDS] [--config-json FILE] [--set key=value ...]
                     [--no-target-body] [--realtime]
  cinetrack_evaluate --orbit --out DIR

Plays a scene at a fixed 60 Hz step (simulated time) with one camera system and writes
DIR/<scene>/<system>/seed<S>/timeseries.csv and summary.json; --matrix runs every scene x
system x seed, writes DIR/matrix.json and prints a table.

  --scene         a scene file, or a shipped scene: toy_maze, columns_gate, spheres, dynamic,
                  or a hard one as hard/<name> (hard/forest, hard/interiors, ...)
  --system        cinetrack (default), deoccluder, spring_arm, local_sampler, follow
  --seed          cinetrack's track seed, and the dynamic scene's seed (file seed + S - 1);
                  default 1
  --out           output root (required)
  --duration      seconds to play (default: the scene's duration_s)
  --config-json   a JSON object of cinetrack config keys (docs/CONFIG.md)
  --set key=value one config key, repeatable, after --config-json; dotted keys for nested
                  objects (costs.weights.occlusion=0.5); the value is JSON if it parses
                  (tracks.count=800, costs.distance_range_m=[1.5,6]), else a string
                  (evaluation.continuity=c1).
                  For a baseline in a single run it sets the baseline's parameters; with
                  --matrix, --set and --config-json apply to cinetrack only.
  --render-every  write every N-th frame to <run dir>/frames/frame_%05d.png (0 = off)
  --render-size   rendered frame size, default 640x360
  --render-debug  draw cinetrack's debug data (ct_tracker_get_debug) over the frames: the
                  candidate viewpoints and the goal, the five cheapest tracks, the target
                  sphere and distance range, the sight rays by class and the view guard's
                  offset (docs/INTEGRATION.md#debug-drawing gives the colours)
  --threads       cinetrack's context thread budget, worker_threads (0 = the library's
                  default, CT_DEFAULT_WORKER_THREADS)
  --no-target-body  the dynamic scene as it ran before the target had a body: boxes pass
                  through the target (and sit inside its sphere), for comparison
  --realtime      play as a game does: frames paced at the wall clock (60 Hz, each frame
                  started at its time), cinetrack with async plans; the run takes its
                  duration in wall time, and the summary adds the plan latency and late
                  frames (not deterministic)
  --matrix        run scenes x systems x seeds (default: 4 scenes, the 4 systems but
                  follow, seeds 1,2,3)
  --seeds, --systems, --scenes   comma-separated subsets for --matrix
  --orbit         the player input scenario alone (scripted stick and mouse turns of 90
                  and 180 degrees, in the open and between two walls, each against a run
                  without input): DIR/orbit/results.md, summary.json and yaw.csv
cinetrack runs with threads.async false (true with --realtime) and tracks.seed S unless
the config sets them.
)";

struct Options {
  bool matrix = false;
  std::string scene, system = "cinetrack", out;
  uint64_t seed = 1;
  std::optional<double> duration;
  std::optional<std::string> configJson;
  std::vector<std::string> sets;
  int renderEvery = 0, renderWidth = 640, renderHeight = 360;
  bool renderDebug = false;
  uint32_t threads = 0;
  bool targetBody = true;
  bool realtime = false;
  std::vector<uint64_t> seeds = {1, 2, 3};
  std::vector<std::string> systems, scenes;
};

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream stream(text);
  for (std::string item; std::getline(stream, item, ',');)
    if (!item.empty()) items.push_back(item);
  return items;
}

bool parseUnsigned(const std::string& text, uint64_t& out) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  try {
    out = std::stoull(text);
  } catch (...) {
    return false;
  }
  return true;
}

bool parseNumber(const std::string& text, double& out) {
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return !text.empty() && end && *end == '\0' && std::isfinite(out);
}

// Parses argv into options; an error message when they are wrong.
std::optional<std::string> parseArguments(int argc, char** argv, Options& o) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& out) -> bool {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--matrix") {
      o.matrix = true;
    } else if (arg == "--no-target-body") {
      o.targetBody = false;
    } else if (arg == "--realtime") {
      o.realtime = true;
    } else if (arg == "--render-debug") {
      o.renderDebug = true;
    } else if (arg == "--scene" || arg == "--system" || arg == "--out" || arg == "--seed" ||
               arg == "--duration" || arg == "--config-json" || arg == "--set" ||
               arg == "--render-every" || arg == "--render-size" || arg == "--threads" ||
               arg == "--seeds" || arg == "--systems" || arg == "--scenes") {
      if (!value(v)) return arg + ": needs a value";
      if (arg == "--scene") {
        o.scene = v;
      } else if (arg == "--system") {
        o.system = v;
      } else if (arg == "--out") {
        o.out = v;
      } else if (arg == "--seed") {
        if (!parseUnsigned(v, o.seed) || o.seed == 0) return "--seed: must be an integer >= 1";
      } else if (arg == "--duration") {
        double d = 0;
        if (!parseNumber(v, d) || !(d > 0) || d > 3600)
          return "--duration: must be a number of seconds in (0, 3600]";
        o.duration = d;
      } else if (arg == "--config-json") {
        o.configJson = v;
      } else if (arg == "--set") {
        o.sets.push_back(v);
      } else if (arg == "--render-every") {
        uint64_t n = 0;
        if (!parseUnsigned(v, n) || n > 1000000) return "--render-every: must be an integer >= 0";
        o.renderEvery = static_cast<int>(n);
      } else if (arg == "--render-size") {
        const size_t x = v.find('x');
        uint64_t w = 0, h = 0;
        if (x == std::string::npos || !parseUnsigned(v.substr(0, x), w) ||
            !parseUnsigned(v.substr(x + 1), h) || w < 1 || h < 1 || w > 8192 || h > 8192)
          return "--render-size: must be WxH, e.g. 640x360";
        o.renderWidth = static_cast<int>(w);
        o.renderHeight = static_cast<int>(h);
      } else if (arg == "--threads") {
        uint64_t n = 0;
        if (!parseUnsigned(v, n) || n > CT_MAX_WORKER_THREADS)
          return "--threads: must be an integer in [0, 1024]";
        o.threads = static_cast<uint32_t>(n);
      } else if (arg == "--seeds") {
        o.seeds.clear();
        for (const std::string& s : splitList(v)) {
          uint64_t seed = 0;
          if (!parseUnsigned(s, seed) || seed == 0)
            return "--seeds: must be integers >= 1, comma-separated";
          o.seeds.push_back(seed);
        }
        if (o.seeds.empty()) return "--seeds: empty";
      } else if (arg == "--systems") {
        o.systems = splitList(v);
      } else if (arg == "--scenes") {
        o.scenes = splitList(v);
      }
    } else {
      return "unknown argument " + arg;
    }
  }
  if (o.out.empty()) return "--out: required";
  if (!o.matrix && o.scene.empty()) return "--scene: required (or --matrix)";
  return std::nullopt;
}

// Sets a dotted key in config, creating nested objects on the way.
std::optional<std::string> applySet(Json& config, const std::string& assignment) {
  const size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0)
    return "--set " + assignment + ": must be key=value";
  const std::string key = assignment.substr(0, equals), text = assignment.substr(equals + 1);
  Json value = Json::parse(text, nullptr, false);
  if (value.is_discarded()) value = text;
  std::vector<std::string> path;
  std::stringstream stream(key);
  for (std::string part; std::getline(stream, part, '.');) {
    if (part.empty()) return "--set " + assignment + ": empty key part";
    path.push_back(part);
  }
  Json* node = &config;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    Json& child = (*node)[path[i]];
    if (child.is_null()) child = Json::object();
    if (!child.is_object()) return "--set " + assignment + ": " + path[i] + " is not an object";
    node = &child;
  }
  (*node)[path.back()] = value;
  return std::nullopt;
}

std::optional<std::string> buildParameters(const Options& o, Json& parameters) {
  parameters = Json::object();
  if (o.configJson) {
    std::ifstream in(*o.configJson);
    if (!in) return "--config-json: cannot read " + *o.configJson;
    std::stringstream text;
    text << in.rdbuf();
    parameters = Json::parse(text.str(), nullptr, false);
    if (parameters.is_discarded() || !parameters.is_object())
      return "--config-json: " + *o.configJson + " is not a JSON object";
  }
  for (const std::string& s : o.sets)
    if (auto error = applySet(parameters, s)) return error;
  return std::nullopt;
}

std::string runLabel(const std::string& scene, const std::string& system, uint64_t seed) {
  return scene + "/" + system + "/seed" + std::to_string(seed);
}

// A real-time run's host-thread and plan timings, for the terminal.
std::string realtimeLine(const Json& m) {
  const auto number = [&](const char* key) {
    return m[key].is_number() ? m[key].get<double>() : std::nan("");
  };
  char line[512];
  std::snprintf(line, sizeof line,
                "  real time: update p50 %.1f us, p99 %.1f us, max %.1f us; plans %.0f, dropped "
                "%.0f, async waits %.0f; plan latency launch to use mean %.1f ms, max %.1f ms; "
                "late frames %.0f",
                number("update_us_p50"), number("update_us_p99"), number("update_us_max"),
                number("plans"), number("dropped_plans"), number("async_waits"),
                number("plan_latency_ms_mean"), number("plan_latency_ms_max"),
                number("late_frames"));
  return line;
}

int runSingle(const Options& o, const Json& parameters) {
  RunRequest request;
  request.scenePath = resolveScenePath(o.scene);
  request.system = o.system;
  request.seed = o.seed;
  request.durationS = o.duration;
  request.parameters = parameters;
  request.outRoot = o.out;
  request.renderEvery = o.renderEvery;
  request.renderWidth = o.renderWidth;
  request.renderHeight = o.renderHeight;
  request.renderDebug = o.renderDebug;
  request.workerThreads = o.threads;
  request.targetBody = o.targetBody;
  request.realtime = o.realtime;
  const std::string label = runLabel(sceneNameOf(request.scenePath), o.system, o.seed);
  Result<int> frames = plannedFrames(request.scenePath, o.duration);
  if (!frames) {
    std::fprintf(stderr, "cinetrack_evaluate: %s\n", frames.error().c_str());
    return 1;
  }
  const Result<Json> summary = [&] {
    ProgressBar bar(static_cast<uint64_t>(frames.value()));
    return runEvaluation(request, [&](int done, int) { bar.update(done, label); });
  }();
  if (!summary) {
    std::fprintf(stderr, "cinetrack_evaluate: %s: %s\n", label.c_str(), summary.error().c_str());
    return 1;
  }
  const Json& m = summary.value()["metrics"];
  std::printf(
      "%s: %d frames, visibility mean %.3f, jerk p95 %.1f m/s^3, occlusion episodes mean %.2f "
      "s, inside geometry %d frames, in range %.3f\n",
      label.c_str(), summary.value()["frames"].get<int>(), m["visibility_mean"].get<double>(),
      m["jerk_p95"].get<double>(), m["partial_occlusion_mean_s"].get<double>(),
      m["inside_geometry_frames"].get<int>(), m["in_range_share"].get<double>());
  if (o.realtime) std::printf("%s\n", realtimeLine(m).c_str());
  return 0;
}

int runMatrix(const Options& o, const Json& cinetrackParameters) {
  std::vector<std::string> scenes = o.scenes;
  if (scenes.empty()) scenes = {"toy_maze", "columns_gate", "spheres", "dynamic"};
  std::vector<std::string> systems = o.systems;
  if (systems.empty()) systems.assign(std::begin(kCameraSystemNames), std::end(kCameraSystemNames));

  struct Planned {
    RunRequest request;
    std::string label;
    uint64_t units;  // of progress: frames, weighted by the system's cost
  };
  // A cinetrack frame (a plan every 15 frames, thousands of tracks) costs about 30 times a
  // baseline's on 2 cores; weighting by it keeps the time-left estimate honest. At real
  // time every frame takes its 1/60 s.
  const auto frameWeight = [&](const std::string& system) -> uint64_t {
    return system == "cinetrack" && !o.realtime ? 30 : 1;
  };
  std::vector<Planned> planned;
  uint64_t totalUnits = 0;
  for (const std::string& scene : scenes)
    for (const std::string& system : systems)
      for (uint64_t seed : o.seeds) {
        Planned p;
        p.request.scenePath = resolveScenePath(scene);
        p.request.system = system;
        p.request.seed = seed;
        p.request.durationS = o.duration;
        p.request.outRoot = o.out;
        p.request.workerThreads = o.threads;
        p.request.targetBody = o.targetBody;
        p.request.realtime = o.realtime;
        if (system == "cinetrack") p.request.parameters = cinetrackParameters;
        p.label = runLabel(sceneNameOf(p.request.scenePath), system, seed);
        Result<int> frames = plannedFrames(p.request.scenePath, o.duration);
        if (!frames) {
          std::fprintf(stderr, "cinetrack_evaluate: %s\n", frames.error().c_str());
          return 1;
        }
        p.units = static_cast<uint64_t>(frames.value()) * frameWeight(system);
        totalUnits += p.units;
        planned.push_back(std::move(p));
      }

  const std::string started = utcNow();
  // Read now, not when the runs are done: the tree at the start is the one the runner was
  // built from, and edits made while the matrix plays must not mark it dirty.
  const std::string commit = sourceCommit();
  Json runs = Json::array(), failures = Json::array();
  {
    ProgressBar bar(totalUnits);
    uint64_t doneBefore = 0;
    for (size_t i = 0; i < planned.size(); ++i) {
      const Planned& p = planned[i];
      const std::string label =
          "run " + std::to_string(i + 1) + "/" + std::to_string(planned.size()) + " " + p.label;
      const uint64_t weight = frameWeight(p.request.system);
      Result<Json> summary = runEvaluation(p.request, [&](int done, int) {
        bar.update(doneBefore + static_cast<uint64_t>(done) * weight, label);
      });
      doneBefore += p.units;
      if (summary) {
        runs.push_back(summary.value());
      } else {
        failures.push_back({{"run", p.label}, {"error", summary.error()}});
        std::fprintf(stderr, "\ncinetrack_evaluate: %s: %s\n", p.label.c_str(),
                     summary.error().c_str());
      }
    }
  }

  Json matrix;
  matrix["commit"] = commit;
  matrix["date"] = started;
  matrix["machine"] = machineDescription();
  matrix["runs"] = runs;
  if (!failures.empty()) matrix["failures"] = failures;
  const std::string path = (std::filesystem::path(o.out) / "matrix.json").string();
  std::ofstream out(path);
  out << matrix.dump(2) << "\n";
  if (!out) {
    std::fprintf(stderr, "cinetrack_evaluate: cannot write %s\n", path.c_str());
    return 1;
  }
  std::fputs(matrixTable(runs).c_str(), stdout);
  std::fputs(criteriaReport(runs).c_str(), stdout);
  if (o.realtime)
    for (const Json& run : runs)
      std::printf("%s\n%s\n",
                  runLabel(run["scene"].get<std::string>(), run["system"].get<std::string>(),
                           run["seed"].get<uint64_t>())
                      .c_str(),
                  realtimeLine(run["metrics"]).c_str());
  return failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    }
  if (argc == 4 && std::string(argv[1]) == "--orbit" && std::string(argv[2]) == "--out")
    return runOrbitScenario(argv[3]);
  Options options;
  if (auto error = parseArguments(argc, argv, options)) {
    std::fprintf(stderr, "cinetrack_evaluate: %s\n\n%s", error->c_str(), kUsage);
    return 2;
  }
  Json parameters;
  if (auto error = buildParameters(options, parameters)) {
    std::fprintf(stderr, "cinetrack_evaluate: %s\n", error->c_str());
    return 2;
  }
  return options.matrix ? runMatrix(options, parameters) : runSingle(options, parameters);
}
