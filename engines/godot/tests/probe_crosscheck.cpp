// SPDX-License-Identifier: MIT
// The probe cross-check: a CinetrackCamera run recorded in Godot (run.gd's CSV, each
// frame's 64 rays as Godot's physics answered them) is replayed through the evaluation
// runner's own probe (SceneQueries over ct_scene_classify_rays, the points of
// VisibilityProbe) on the triangles the glue read from the level (run.gd --triangles,
// Godot's winding, reversed here as the glue does). The two must agree on at least
// --min-agreement of the rays (default 0.99); frames where the camera is too close to
// see the target are left out by both probes alike.
//
//   cinetrack_godot_probe_crosscheck --triangles FILE --csv FILE [--min-agreement X]
//
// Prints the agreement, the disagreements by kind and the frames they fall on; exits 0
// when the agreement is reached, 1 when not, 2 on bad input.
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/evaluation/SceneQueries.h"
#include "samples/evaluation/VisibilityProbe.h"

namespace {

constexpr double kRadius = 0.4;  // run.gd's target sphere

int fail(const std::string& message) {
  std::fprintf(stderr, "probe_crosscheck: %s\n", message.c_str());
  return 2;
}

// VisibilityProbe's points: a Fibonacci sphere (the same formula as probe.gd's).
std::vector<Eigen::Vector3d> unitPoints() {
  std::vector<Eigen::Vector3d> points;
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  const int n = ctsamples::VisibilityProbe::kRays;
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / n;
    const double ring = std::sqrt(1.0 - y * y);
    points.emplace_back(ring * std::cos(golden * i), y, ring * std::sin(golden * i));
  }
  return points;
}

// The distance between segments p0-p1 and q0-q1 (clamped closest points).
double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.dot(d1), e = d2.dot(d2), f = d2.dot(r), c = d1.dot(r), b = d1.dot(d2);
  const double denom = a * e - b * b;
  double s = denom > 1e-12 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  double t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

// How close a ray passes to the nearest edge of the scene's triangles: a ray that grazes
// an edge is where two ray casters may honestly disagree.
double nearestEdge(const std::vector<float>& xyz, const Eigen::Vector3d& a,
                   const Eigen::Vector3d& b) {
  double best = 1e300;
  for (size_t t = 0; t + 9 <= xyz.size(); t += 9) {
    Eigen::Vector3d v[3];
    for (int k = 0; k < 3; ++k)
      v[k] = Eigen::Vector3d(xyz[t + 3 * k], xyz[t + 3 * k + 1], xyz[t + 3 * k + 2]);
    for (int k = 0; k < 3; ++k) best = std::min(best, segmentDistance(a, b, v[k], v[(k + 1) % 3]));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::string trianglesPath, csvPath;
  double minAgreement = 0.99;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--triangles")
      trianglesPath = argv[i + 1];
    else if (a == "--csv")
      csvPath = argv[i + 1];
    else if (a == "--min-agreement")
      minAgreement = std::atof(argv[i + 1]);
    else
      return fail("unknown option " + a);
  }
  if (trianglesPath.empty() || csvPath.empty()) return fail("--triangles and --csv are required");

  std::ifstream tf(trianglesPath);
  if (!tf) return fail("cannot read " + trianglesPath);
  std::vector<float> xyz;
  std::vector<uint32_t> indices;
  for (std::string line; std::getline(tf, line);) {
    std::istringstream in(line);
    float v[9];
    for (float& x : v) in >> x;
    if (!in) return fail("bad triangle line: " + line);
    const uint32_t base = static_cast<uint32_t>(xyz.size() / 3);
    xyz.insert(xyz.end(), v, v + 9);
    // Godot's winding is clockwise from outside: reversed, as the glue does.
    indices.insert(indices.end(), {base, base + 2, base + 1});
  }
  if (indices.empty()) return fail("no triangles in " + trianglesPath);

  ct_context context = nullptr;
  ct_scene scene = nullptr;
  ct_context_desc desc{};
  desc.struct_size = sizeof desc;
  desc.backend = CT_BACKEND_EMBREE;
  uint32_t mesh = 0, instance = 0;
  const double identity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (ct_context_create(&desc, &context) != CT_OK || ct_scene_create(context, &scene) != CT_OK ||
      ct_scene_add_mesh(scene, xyz.data(), static_cast<uint32_t>(xyz.size() / 3), indices.data(),
                        static_cast<uint32_t>(indices.size() / 3), &mesh) != CT_OK ||
      ct_scene_add_instance(scene, mesh, identity, 0, &instance) != CT_OK ||
      ct_scene_commit(scene) != CT_OK)
    return fail(std::string("cinetrack: ") + ct_last_error_message());

  const ctsamples::SceneQueries queries(scene);
  const ctsamples::VisibilityProbe probe(queries, kRadius);
  const std::vector<Eigen::Vector3d> unit = unitPoints();

  std::ifstream cf(csvPath);
  if (!cf) return fail("cannot read " + csvPath);
  std::string line;
  std::getline(cf, line);  // header
  size_t rays = 0, agree = 0, frames = 0, shareMismatch = 0;
  std::map<std::string, size_t> kinds;
  std::vector<int> badFrames;
  std::vector<double> edgeDistances;  // of each disagreeing ray
  std::vector<Eigen::Vector3d> origins, targets;
  std::vector<uint8_t> classes;
  while (std::getline(cf, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() != 13 || f[12].size() != unit.size()) return fail("bad CSV row: " + line);
    const Eigen::Vector3d cam(std::stod(f[2]), std::stod(f[3]), std::stod(f[4]));
    const Eigen::Vector3d centre(std::stod(f[5]), std::stod(f[6]), std::stod(f[7]));
    if ((cam - centre).norm() < kRadius + ctsamples::VisibilityProbe::kTooCloseMargin) continue;
    ++frames;
    origins.assign(unit.size(), cam);
    targets.clear();
    for (const Eigen::Vector3d& u : unit) targets.push_back(centre + kRadius * u);
    if (ctsamples::Status s = queries.classify(origins, targets, classes); !s)
      return fail(s.message());
    int ours = 0, frameBad = 0;
    for (size_t i = 0; i < unit.size(); ++i) {
      const bool godotSees = f[12][i] == '1';
      const bool weSee = classes[i] == CT_RAY_VISIBLE;
      ours += weSee;
      ++rays;
      if (godotSees == weSee) {
        ++agree;
        continue;
      }
      ++frameBad;
      edgeDistances.push_back(nearestEdge(xyz, cam, targets[i]));
      kinds[godotSees
                ? (classes[i] == CT_RAY_COLLIDED ? "Godot clear, runner COLLIDED (camera inside)"
                                                 : "Godot clear, runner OCCLUDED")
                : "Godot blocked, runner clear"]++;
    }
    // The runner's probe as the evaluation calls it gives the same share.
    ctsamples::Result<double> share = probe.measure(cam, centre);
    if (!share) return fail(share.status().message());
    if (std::abs(share.value() - ours / 64.0) > 1e-12) ++shareMismatch;
    if (frameBad) badFrames.push_back(std::stoi(f[0]));
  }
  ct_scene_destroy(scene);
  ct_context_destroy(context);
  if (rays == 0) return fail("no frame far enough from the target to compare");
  const double agreement = static_cast<double>(agree) / rays;
  std::printf("probe_crosscheck: %zu frames, %zu rays, agreement %.5f (need %.3f); %zu triangles\n",
              frames, rays, agreement, minAgreement, indices.size() / 3);
  for (const auto& [kind, n] : kinds) std::printf("  %zu rays: %s\n", n, kind.c_str());
  if (!edgeDistances.empty()) {
    std::sort(edgeDistances.begin(), edgeDistances.end());
    std::printf(
        "  distance of those rays from the nearest triangle edge: median %.4f m, max %.4f m\n",
        edgeDistances[edgeDistances.size() / 2], edgeDistances.back());
  }
  if (!badFrames.empty()) {
    std::printf("  on %zu frames:", badFrames.size());
    for (size_t i = 0; i < badFrames.size() && i < 40; ++i) std::printf(" %d", badFrames[i]);
    std::printf("%s\n", badFrames.size() > 40 ? " ..." : "");
  }
  if (shareMismatch) {
    std::printf(
        "probe_crosscheck: VisibilityProbe::measure differs from the per-ray count on %zu frames\n",
        shareMismatch);
    return 1;
  }
  return agreement >= minAgreement ? 0 : 1;
}
