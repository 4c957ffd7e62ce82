// SPDX-License-Identifier: MIT
#include "samples/evaluation/SceneQueries.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

namespace ctsamples {
namespace {

constexpr int kSearchRounds = 3;
constexpr int kProbesPerRound = 15;  // interior points: the bracket splits into 16
constexpr int kRingRays = 8;

// Any unit vector perpendicular to d (unit).
Eigen::Vector3d perpendicular(const Eigen::Vector3d& d) {
  const Eigen::Vector3d helper =
      std::abs(d.y()) < 0.9 ? Eigen::Vector3d(0, 1, 0) : Eigen::Vector3d(1, 0, 0);
  return d.cross(helper).normalized();
}

}  // namespace

Status SceneQueries::classify(const std::vector<Eigen::Vector3d>& origins,
                              const std::vector<Eigen::Vector3d>& targets,
                              std::vector<uint8_t>& classes) const {
  classes.assign(origins.size(), CT_RAY_VISIBLE);
  if (origins.empty()) return {};
  origins_.resize(origins.size() * 3);
  targets_.resize(origins.size() * 3);
  for (size_t i = 0; i < origins.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      origins_[3 * i + k] = static_cast<float>(origins[i][k]);
      targets_[3 * i + k] = static_cast<float>(targets[i][k]);
    }
  const ct_status status =
      ct_scene_classify_rays(scene_, origins_.data(), targets_.data(),
                             static_cast<uint32_t>(origins.size()), classes.data());
  if (status != CT_OK)
    return Status::failure(std::string("ct_scene_classify_rays: ") + ct_last_error_message());
  return {};
}

Status SceneQueries::clearFractions(const std::vector<Eigen::Vector3d>& origins,
                                    const std::vector<Eigen::Vector3d>& targets,
                                    std::vector<double>& fractions) const {
  const size_t count = origins.size();
  fractions.assign(count, 1.0);
  std::vector<uint8_t> classes;
  if (Status s = classify(origins, targets, classes); !s) return s;
  // Bracket [clear, blocked] of every blocked segment.
  std::vector<size_t> open;
  std::vector<double> clear, blocked;
  for (size_t i = 0; i < count; ++i)
    if (classes[i] != CT_RAY_VISIBLE) {
      open.push_back(i);
      clear.push_back(0.0);
      blocked.push_back(1.0);
    }
  std::vector<Eigen::Vector3d> probeOrigins, probeTargets;
  for (int round = 0; round < kSearchRounds && !open.empty(); ++round) {
    probeOrigins.clear();
    probeTargets.clear();
    for (size_t j = 0; j < open.size(); ++j) {
      const Eigen::Vector3d& a = origins[open[j]];
      const Eigen::Vector3d d = targets[open[j]] - a;
      for (int p = 1; p <= kProbesPerRound; ++p) {
        const double f = clear[j] + (blocked[j] - clear[j]) * p / (kProbesPerRound + 1.0);
        probeOrigins.push_back(a);
        probeTargets.push_back(a + f * d);
      }
    }
    if (Status s = classify(probeOrigins, probeTargets, classes); !s) return s;
    for (size_t j = 0; j < open.size(); ++j) {
      const double lo = clear[j], width = blocked[j] - clear[j];
      int firstBlocked = kProbesPerRound + 1;
      for (int p = 1; p <= kProbesPerRound; ++p)
        if (classes[j * kProbesPerRound + (p - 1)] != CT_RAY_VISIBLE) {
          firstBlocked = p;
          break;
        }
      clear[j] = lo + width * (firstBlocked - 1) / (kProbesPerRound + 1.0);
      blocked[j] = lo + width * firstBlocked / (kProbesPerRound + 1.0);
    }
  }
  for (size_t j = 0; j < open.size(); ++j) fractions[open[j]] = clear[j];
  return {};
}

Result<double> SceneQueries::sweepSphere(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                         double radius) const {
  const Eigen::Vector3d delta = to - from;
  const double length = delta.norm();
  if (length < 1e-9) return 1.0;
  const Eigen::Vector3d axis = delta / length;
  const Eigen::Vector3d u = perpendicular(axis), w = axis.cross(u);
  const double reach = length + radius;  // each ray runs past the end by the radius
  std::vector<Eigen::Vector3d> origins, targets;
  origins.push_back(from);
  targets.push_back(from + reach * axis);
  for (int k = 0; k < kRingRays; ++k) {
    const double angle = 2.0 * 3.14159265358979323846 * k / kRingRays;
    const Eigen::Vector3d offset = radius * (std::cos(angle) * u + std::sin(angle) * w);
    origins.push_back(from + offset);
    targets.push_back(from + offset + reach * axis);
  }
  std::vector<double> fractions;
  if (Status s = clearFractions(origins, targets, fractions); !s) return s;
  // Distance the centre may travel along the axis before each ray's contact.
  double travel = fractions[0] * reach - radius;
  for (int k = 1; k <= kRingRays; ++k)
    if (fractions[static_cast<size_t>(k)] < 1.0)
      travel = std::min(travel, fractions[static_cast<size_t>(k)] * reach);
  return std::clamp(travel / length, 0.0, 1.0);
}

}  // namespace ctsamples
