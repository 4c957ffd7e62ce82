// SPDX-License-Identifier: MIT
#include "samples/evaluation/RunMetrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <numeric>

namespace ctsamples {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// The finite values of a column.
std::vector<double> defined(const std::vector<double>& column) {
  std::vector<double> out;
  for (double v : column)
    if (std::isfinite(v)) out.push_back(v);
  return out;
}

double maxOf(const std::vector<double>& values) {
  return values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
}

double meanOf(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// A number for the CSV to 12 significant digits (an hour's time to 10 ns, a position a
// kilometre out to a micrometre), or nothing when it is undefined.
void putNumber(std::FILE* f, double v) {
  if (std::isfinite(v)) std::fprintf(f, "%.12g", v);
}

}  // namespace

double quantile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double position = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, values.size() - 1);
  const double t = position - static_cast<double>(below);
  return values[below] + t * (values[above] - values[below]);
}

std::vector<double> asyncPlanLatenciesMs(const std::vector<FrameRecord>& records) {
  std::vector<double> latencies;
  std::optional<double> launchedAtMs;
  uint64_t plans = 0, resolved = 0;  // played, and played + dropped + failed
  for (const FrameRecord& r : records) {
    if (!r.planner) continue;
    const PlannerStats& p = *r.planner;
    const uint64_t resolvedNow = p.plans + p.droppedPlans + p.failedPlans;
    if (resolvedNow != resolved) {
      // The plan in flight came back in this update: played, or dropped, or failed.
      if (launchedAtMs && p.plans > plans) latencies.push_back(r.wallMs - *launchedAtMs);
      launchedAtMs.reset();
    }
    // One plan in flight at a time: once the last one came back, a plan in flight is new.
    if (p.planInFlight && !launchedAtMs) launchedAtMs = r.wallMs;
    plans = p.plans;
    resolved = resolvedNow;
  }
  return latencies;
}

void RunMetrics::add(const FrameRecord& record) {
  const size_t n = records_.size();
  records_.push_back(record);
  Eigen::Vector3d v = Eigen::Vector3d::Constant(kNaN), a = v, j = v;
  if (n >= 1) v = (record.camera - records_[n - 1].camera) / dt_;
  if (n >= 2) a = (v - velocity_[n - 1]) / dt_;
  if (n >= 3) j = (a - acceleration_[n - 1]) / dt_;
  velocity_.push_back(v);
  acceleration_.push_back(a);
  jerkVector_.push_back(j);
  speed_.push_back(n >= 1 ? v.norm() : kNaN);
  accel_.push_back(n >= 2 ? a.norm() : kNaN);
  jerk_.push_back(n >= 3 ? j.norm() : kNaN);
}

nlohmann::ordered_json RunMetrics::summary() const {
  const size_t n = records_.size();
  const double frames = n ? static_cast<double>(n) : 1.0;
  double visibilitySum = 0;
  size_t fullyVisible = 0, fullyOccluded = 0, inside = 0, insideStatic = 0, inRange = 0;
  size_t targetInside = 0;
  // The occluded frames (visibility < 1) by what the 20-point measure saw.
  size_t occludedTooClose = 0, occludedMissedAtSamples = 0, occludedSeenAtSamples = 0;
  std::vector<double> episodes, updateUs, planMs, lateMs;
  size_t episodeFrames = 0;
  uint64_t lastPlans = 0;
  for (size_t i = 0; i < n; ++i) {
    const FrameRecord& r = records_[i];
    visibilitySum += r.visibility;
    fullyVisible += r.visibility >= 1.0;
    fullyOccluded += r.visibility <= 0.0;
    inside += r.insideGeometry;
    insideStatic += r.insideStatic;
    targetInside += r.targetPointsInside > 0;
    inRange += r.inRange;
    updateUs.push_back(r.updateUs);
    lateMs.push_back(r.lateMs);
    if (r.visibility < 1.0) {
      if (r.tooClose)
        ++occludedTooClose;
      else if (r.visibilityAtPlannerSamples >= 1.0)
        ++occludedMissedAtSamples;
      else
        ++occludedSeenAtSamples;
      ++episodeFrames;
    } else if (episodeFrames > 0) {
      episodes.push_back(static_cast<double>(episodeFrames) * dt_);
      episodeFrames = 0;
    }
    if (r.planner) {
      if (r.planner->plans != lastPlans) planMs.push_back(r.planner->lastPlanMs);
      lastPlans = r.planner->plans;
    }
  }
  if (episodeFrames > 0) episodes.push_back(static_cast<double>(episodeFrames) * dt_);

  const std::vector<double> speeds = defined(speed_), accels = defined(accel_),
                            jerks = defined(jerk_);
  const bool planner = n > 0 && records_.front().planner.has_value();
  nlohmann::ordered_json m;
  m["visibility_mean"] = visibilitySum / frames;
  m["fully_visible_share"] = static_cast<double>(fullyVisible) / frames;
  m["fully_occluded_share"] = static_cast<double>(fullyOccluded) / frames;
  m["partial_occlusion_mean_s"] = meanOf(episodes);
  m["partial_occlusion_p95_s"] = quantile(episodes, 0.95);
  m["partial_occlusion_max_s"] = maxOf(episodes);
  // The mean alone rewards flicker: a run that avoids a few one-frame episodes but keeps a
  // long one scores a longer mean. The total and the count say how much was lost.
  m["partial_occlusion_total_s"] = std::accumulate(episodes.begin(), episodes.end(), 0.0);
  m["inside_geometry_frames"] = inside;
  m["in_range_share"] = static_cast<double>(inRange) / frames;
  m["speed_median"] = quantile(speeds, 0.5);
  m["speed_p95"] = quantile(speeds, 0.95);
  m["speed_max"] = maxOf(speeds);
  m["accel_median"] = quantile(accels, 0.5);
  m["accel_p95"] = quantile(accels, 0.95);
  m["accel_max"] = maxOf(accels);
  m["jerk_median"] = quantile(jerks, 0.5);
  m["jerk_p95"] = quantile(jerks, 0.95);
  m["jerk_max"] = maxOf(jerks);
  m["update_us_p50"] = quantile(updateUs, 0.5);
  m["update_us_p99"] = quantile(updateUs, 0.99);
  m["update_us_max"] = maxOf(updateUs);
  m["plan_ms_mean"] = planner ? nlohmann::ordered_json(meanOf(planMs)) : nullptr;
  m["plan_ms_max"] = planner ? nlohmann::ordered_json(maxOf(planMs)) : nullptr;
  m["occlusion_episodes"] = episodes.size();
  m["inside_static_frames"] = insideStatic;
  m["target_inside_geometry_frames"] = targetInside;
  m["occluded_frames_too_close"] = occludedTooClose;
  m["occluded_frames_clear_at_20_rays"] = occludedMissedAtSamples;
  m["occluded_frames_seen_at_20_rays"] = occludedSeenAtSamples;
  m["plans"] = planner ? nlohmann::ordered_json(lastPlans) : nullptr;
  // The planner's own counts at the end, async plans' launch-to-adoption wall times (none
  // when plans run inside the update), and in a real-time run how late frames started.
  using Json = nlohmann::ordered_json;
  const auto plannerValue = [&](auto get) -> Json {
    return planner ? Json(get(*records_.back().planner)) : Json(nullptr);
  };
  m["dropped_plans"] = plannerValue([](const PlannerStats& p) { return p.droppedPlans; });
  m["failed_plans"] = plannerValue([](const PlannerStats& p) { return p.failedPlans; });
  m["async_waits"] = plannerValue([](const PlannerStats& p) { return p.asyncWaits; });
  m["editor_cuts"] = plannerValue([](const PlannerStats& p) { return p.editorCuts; });
  m["expected_latency_ms"] =
      plannerValue([](const PlannerStats& p) { return p.expectedLatencyMs; });
  const std::vector<double> latencies = asyncPlanLatenciesMs(records_);
  const bool measured = !latencies.empty();
  m["async_plans_measured"] = latencies.size();
  m["plan_latency_ms_mean"] = measured ? Json(meanOf(latencies)) : Json(nullptr);
  m["plan_latency_ms_p50"] = measured ? Json(quantile(latencies, 0.5)) : Json(nullptr);
  m["plan_latency_ms_p95"] = measured ? Json(quantile(latencies, 0.95)) : Json(nullptr);
  m["plan_latency_ms_max"] = measured ? Json(maxOf(latencies)) : Json(nullptr);
  const size_t late = static_cast<size_t>(
      std::count_if(lateMs.begin(), lateMs.end(), [&](double ms) { return ms > 1000.0 * dt_; }));
  m["late_frames"] = realtime_ ? Json(late) : Json(nullptr);
  m["late_ms_max"] = realtime_ ? Json(maxOf(lateMs)) : Json(nullptr);
  m["wall_s"] = n ? records_.back().wallMs / 1000.0 : 0.0;
  addViewGuardMetrics(m);
  return m;
}

void RunMetrics::addViewGuardMetrics(nlohmann::ordered_json& m) const {
  using Json = nlohmann::ordered_json;
  const bool planner = !records_.empty() && records_.front().planner.has_value();
  if (!planner) {
    for (const char* key : {"view_guard_moves", "view_guard_jumps", "view_guard_active_share",
                            "jerk_p95_guard_share"})
      m[key] = nullptr;
    return;
  }
  // A frame's jerk spans its position and the three before it: the guard shares in it
  // when it held the camera off the track in any of those four.
  const size_t n = records_.size();
  size_t active = 0;
  std::vector<char> guarded(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const bool on = records_[i].planner->viewGuardState != 0;
    active += on;
    for (size_t k = i; on && k < std::min(n, i + 4); ++k) guarded[k] = 1;
  }
  // Of the frames whose jerk is above the run's p95, the share the guard shared in.
  const double p95 = quantile(defined(jerk_), 0.95);
  size_t above = 0, aboveGuarded = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!(jerk_[i] > p95)) continue;
    ++above;
    aboveGuarded += guarded[i];
  }
  m["view_guard_moves"] = records_.back().planner->viewGuardMoves;
  m["view_guard_jumps"] = records_.back().planner->viewGuardJumps;
  m["view_guard_active_share"] = static_cast<double>(active) / static_cast<double>(n);
  m["jerk_p95_guard_share"] =
      above ? Json(static_cast<double>(aboveGuarded) / static_cast<double>(above)) : Json(nullptr);
}

const char* RunMetrics::csvHeader() {
  return "frame,time,target_x,target_y,target_z,cam_x,cam_y,cam_z,look_x,look_y,look_z,"
         "visibility,inside_geometry,distance,in_range,speed,accel,jerk,update_us,plan_count,"
         "scale_px,scale_nx,scale_py,scale_ny,fail_px,fail_nx,fail_py,fail_ny,best_cost,"
         "mean5_cost,plan_ms,target_points_inside,wall_ms,late_ms,dropped_plans,failed_plans,"
         "async_waits,plan_in_flight,expected_latency_ms,editor_cuts,view_guard_state,"
         "view_guard_moves,view_guard_jumps,visibility_20";
}

Status RunMetrics::writeCsv(const std::string& path) const {
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "w"));
  if (!file) return Status::failure("cannot write " + path);
  std::FILE* f = file.get();
  std::fprintf(f, "%s\n", csvHeader());
  for (size_t i = 0; i < records_.size(); ++i) {
    const FrameRecord& r = records_[i];
    std::fprintf(f, "%zu", i);
    const double numbers[] = {
        r.time,       r.targetCentre.x(), r.targetCentre.y(), r.targetCentre.z(),
        r.camera.x(), r.camera.y(),       r.camera.z(),       r.lookAt.x(),
        r.lookAt.y(), r.lookAt.z(),       r.visibility};
    for (double v : numbers) {
      std::fputc(',', f);
      putNumber(f, v);
    }
    std::fprintf(f, ",%d", r.insideGeometry ? 1 : 0);
    std::fputc(',', f);
    putNumber(f, r.distance);
    std::fprintf(f, ",%d", r.inRange ? 1 : 0);
    for (double v : {speed_[i], accel_[i], jerk_[i], r.updateUs}) {
      std::fputc(',', f);
      putNumber(f, v);
    }
    if (r.planner) {
      const PlannerStats& p = *r.planner;
      std::fprintf(f, ",%llu", static_cast<unsigned long long>(p.plans));
      const double values[] = {p.scales[0],    p.scales[1],          p.scales[2],    p.scales[3],
                               p.failRatio[0], p.failRatio[1],       p.failRatio[2], p.failRatio[3],
                               p.bestCost,     p.meanCostOfFiveBest, p.lastPlanMs};
      for (double v : values) {
        std::fputc(',', f);
        putNumber(f, v);
      }
    } else {
      std::fputs(",,,,,,,,,,,,", f);  // the 12 planner columns, empty
    }
    std::fprintf(f, ",%d,", r.targetPointsInside);
    putNumber(f, r.wallMs);
    std::fputc(',', f);
    if (realtime_) putNumber(f, r.lateMs);
    if (r.planner) {
      const PlannerStats& p = *r.planner;
      std::fprintf(f, ",%llu,%llu,%llu,%d,", static_cast<unsigned long long>(p.droppedPlans),
                   static_cast<unsigned long long>(p.failedPlans),
                   static_cast<unsigned long long>(p.asyncWaits), p.planInFlight ? 1 : 0);
      putNumber(f, p.expectedLatencyMs);
      std::fprintf(f, ",%llu,%u,%llu,%llu,", static_cast<unsigned long long>(p.editorCuts),
                   p.viewGuardState, static_cast<unsigned long long>(p.viewGuardMoves),
                   static_cast<unsigned long long>(p.viewGuardJumps));
    } else {
      std::fputs(",,,,,,,,,,", f);  // the 9 planner columns, empty, and visibility_20's comma
    }
    putNumber(f, r.visibilityAtPlannerSamples);
    std::fputc('\n', f);
  }
  if (std::ferror(f)) return Status::failure("error writing " + path);
  return {};
}

}  // namespace ctsamples
