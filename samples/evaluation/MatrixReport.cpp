// SPDX-License-Identifier: MIT
#include "samples/evaluation/MatrixReport.h"

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <thread>
#include <vector>

namespace ctsamples {
namespace {

using Json = nlohmann::ordered_json;

struct PipeCloser {
  void operator()(std::FILE* f) const { pclose(f); }
};

// Per (scene, system): the mean of each metric over the seeds, and frames summed.
struct Aggregate {
  int runs = 0;
  double visibility = 0, jerkP95 = 0, occlusionMean = 0, inRange = 0;
  long insideFrames = 0, insideStaticFrames = 0;
};

struct Table {
  std::vector<std::string> scenes, systems;  // in the order first met
  std::map<std::pair<std::string, std::string>, Aggregate> cells;
};

Table aggregate(const Json& runs) {
  Table table;
  for (const Json& run : runs) {
    const std::string scene = run.at("scene"), system = run.at("system");
    if (std::find(table.scenes.begin(), table.scenes.end(), scene) == table.scenes.end())
      table.scenes.push_back(scene);
    if (std::find(table.systems.begin(), table.systems.end(), system) == table.systems.end())
      table.systems.push_back(system);
    const Json& m = run.at("metrics");
    Aggregate& a = table.cells[{scene, system}];
    a.runs += 1;
    a.visibility += m.at("visibility_mean").get<double>();
    a.jerkP95 += m.at("jerk_p95").get<double>();
    a.occlusionMean += m.at("partial_occlusion_mean_s").get<double>();
    a.inRange += m.at("in_range_share").get<double>();
    a.insideFrames += m.at("inside_geometry_frames").get<long>();
    a.insideStaticFrames += m.value("inside_static_frames", 0L);
  }
  for (auto& [key, a] : table.cells) {
    a.visibility /= a.runs;
    a.jerkP95 /= a.runs;
    a.occlusionMean /= a.runs;
    a.inRange /= a.runs;
  }
  return table;
}

std::string line(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string line(const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  return buffer;
}

bool isStaticScene(const std::string& scene) {
  return scene != "dynamic";
}

}  // namespace

std::string sourceCommit() {
  const std::string command = std::string("git -C \"") + CINETRACK_EVALUATION_SOURCE_DIR +
                              "\" describe --always --dirty 2>/dev/null";
  std::unique_ptr<std::FILE, PipeCloser> pipe(popen(command.c_str(), "r"));
  if (!pipe) return "unknown";
  char buffer[256] = {0};
  std::string out;
  while (std::fgets(buffer, sizeof buffer, pipe.get())) out += buffer;
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out.empty() ? "unknown" : out;
}

std::string utcNow() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

Json machineDescription() {
  std::string cpu = "unknown";
  std::ifstream info("/proc/cpuinfo");
  for (std::string l; std::getline(info, l);)
    if (l.rfind("model name", 0) == 0) {
      const size_t colon = l.find(':');
      if (colon != std::string::npos) cpu = l.substr(l.find_first_not_of(" \t", colon + 1));
      break;
    }
  return {{"cpu", cpu}, {"cores", std::thread::hardware_concurrency()}};
}

std::string matrixTable(const Json& runs) {
  const Table table = aggregate(runs);
  std::string out = "\nMean over seeds (inside frames: summed over seeds)\n";
  out += line("%-13s %-14s %5s %10s %12s %12s %9s %8s\n", "scene", "system", "runs", "visibility",
              "jerk p95", "occl. mean", "inside", "in range");
  out += line("%-13s %-14s %5s %10s %12s %12s %9s %8s\n", "", "", "", "mean", "m/s^3", "s",
              "frames", "share");
  for (const std::string& scene : table.scenes)
    for (const std::string& system : table.systems) {
      const auto it = table.cells.find({scene, system});
      if (it == table.cells.end()) continue;
      const Aggregate& a = it->second;
      out +=
          line("%-13s %-14s %5d %10.3f %12.1f %12.2f %9ld %8.3f\n", scene.c_str(), system.c_str(),
               a.runs, a.visibility, a.jerkP95, a.occlusionMean, a.insideFrames, a.inRange);
    }
  return out;
}

std::string criteriaReport(const Json& runs) {
  const Table table = aggregate(runs);
  const auto cell = [&](const std::string& scene, const std::string& system) -> const Aggregate* {
    const auto it = table.cells.find({scene, system});
    return it == table.cells.end() ? nullptr : &it->second;
  };
  std::string out = "\nCriteria (cinetrack, means over seeds)\n";
  for (const std::string& scene : table.scenes) {
    const Aggregate* ours = cell(scene, "cinetrack");
    if (!ours) continue;
    double best = ours->visibility;
    std::string bestSystem = "cinetrack";
    for (const std::string& system : table.systems)
      if (const Aggregate* a = cell(scene, system); a && a->visibility > best) {
        best = a->visibility;
        bestSystem = system;
      }
    out += line("%-13s visibility %.3f vs best %.3f (%s): %s\n", scene.c_str(), ours->visibility,
                best, bestSystem.c_str(), ours->visibility >= best - 0.02 ? "met" : "MISSED");
    if (const Aggregate* local = cell(scene, "local_sampler"))
      out += line("%-13s visibility %.3f above local_sampler %.3f: %s\n", scene.c_str(),
                  ours->visibility, local->visibility,
                  ours->visibility > local->visibility ? "met" : "MISSED");
    for (const char* other : {"deoccluder", "local_sampler"})
      if (const Aggregate* a = cell(scene, other))
        out += line("%-13s jerk p95 %.1f below %s %.1f: %s\n", scene.c_str(), ours->jerkP95, other,
                    a->jerkP95, ours->jerkP95 < a->jerkP95 ? "met" : "MISSED");
    if (scene != "toy_maze")
      for (const std::string& system : table.systems)
        if (const Aggregate* a = cell(scene, system); a && system != "cinetrack")
          out += line("%-13s occlusion mean %.3f s at most %s %.3f s: %s\n", scene.c_str(),
                      ours->occlusionMean, system.c_str(), a->occlusionMean,
                      ours->occlusionMean <= a->occlusionMean ? "met" : "MISSED");
    if (isStaticScene(scene))
      out += line("%-13s inside geometry %ld frames: %s\n", scene.c_str(), ours->insideFrames,
                  ours->insideFrames == 0 ? "met" : "MISSED");
    out += line("%-13s in range share %.3f (reported)\n", scene.c_str(), ours->inRange);
  }
  return out;
}

}  // namespace ctsamples
