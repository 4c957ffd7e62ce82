// SPDX-License-Identifier: MIT
#include "samples/evaluation/LocalSamplerCamera.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "samples/evaluation/ParameterReader.h"

namespace ctsamples {
namespace {

// The limit |v| <= limit, keeping the direction.
Eigen::Vector3d clampedLength(const Eigen::Vector3d& v, double limit) {
  const double length = v.norm();
  return length > limit ? Eigen::Vector3d(v * (limit / length)) : v;
}

}  // namespace

Result<LocalSamplerParameters> LocalSamplerParameters::fromJson(
    const nlohmann::ordered_json& overrides) {
  nlohmann::ordered_json rest =
      overrides.is_object() ? overrides : nlohmann::ordered_json::object();
  LocalSamplerParameters p;
  if (rest.contains("candidate_radii")) {
    const nlohmann::ordered_json radii = rest["candidate_radii"];
    rest.erase("candidate_radii");
    if (!radii.is_array() || radii.empty() || radii.size() > 16)
      return Status::failure("local_sampler: candidate_radii: must be an array of 1..16 numbers");
    p.candidateRadii.clear();
    for (const auto& r : radii) {
      if (!r.is_number() || !(r.get<double>() > 0) || r.get<double>() > 100)
        return Status::failure("local_sampler: candidate_radii: each must be in (0, 100], got " +
                               r.dump());
      p.candidateRadii.push_back(r.get<double>());
    }
  }
  ParameterReader reader("local_sampler", rest);
  p.raysPerCandidate =
      static_cast<int>(reader.number("rays_per_candidate", p.raysPerCandidate, 1, 256));
  p.weightVisibility = reader.number("w_visibility", p.weightVisibility, 0, 1e6);
  p.weightDistanceRange = reader.number("w_distance_range", p.weightDistanceRange, 0, 1e6);
  p.weightViewpoint = reader.number("w_viewpoint", p.weightViewpoint, 0, 1e6);
  p.weightGoalChange = reader.number("w_goal_change", p.weightGoalChange, 0, 1e6);
  p.springOmega = reader.number("spring_omega", p.springOmega, 1e-3, 1e3);
  p.maxAccel = reader.number("max_accel", p.maxAccel, 1e-3, 1e6);
  p.maxSpeed = reader.number("max_speed", p.maxSpeed, 1e-3, 1e4);
  if (Status s = reader.finish(); !s) return s;
  return p;
}

nlohmann::ordered_json LocalSamplerParameters::toJson() const {
  return {{"candidate_radii", candidateRadii},
          {"rays_per_candidate", raysPerCandidate},
          {"w_visibility", weightVisibility},
          {"w_distance_range", weightDistanceRange},
          {"w_viewpoint", weightViewpoint},
          {"w_goal_change", weightGoalChange},
          {"spring_omega", springOmega},
          {"max_accel", maxAccel},
          {"max_speed", maxSpeed}};
}

LocalSamplerCamera::LocalSamplerCamera(ct_scene scene, const Framing& framing,
                                       const LocalSamplerParameters& parameters)
    : BaselineCamera(scene, framing, parameters) {
  offsets_.push_back(Eigen::Vector3d::Zero());
  for (double radius : parameters_.candidateRadii)
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z)
          if (x != 0 || y != 0 || z != 0)
            offsets_.push_back(radius * Eigen::Vector3d(x, y, z).normalized());
  const double goldenAngle = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  const int n = parameters_.raysPerCandidate;
  for (int i = 0; i < n; ++i) {
    const double y = 1.0 - (2.0 * i + 1.0) / n;
    const double ring = std::sqrt(std::max(0.0, 1.0 - y * y));
    spherePoints_.emplace_back(ring * std::cos(goldenAngle * i), y,
                               ring * std::sin(goldenAngle * i));
  }
}

Status LocalSamplerCamera::reset(const FrameInput& start,
                                 const std::optional<Eigen::Vector3d>& cameraStart) {
  velocity_.setZero();
  if (cameraStart) {
    position_ = *cameraStart;
  } else {
    // The preferred place, pulled in front of whatever hides it so the camera never
    // starts inside a wall.
    const Eigen::Vector3d preferred = framing_.preferredCamera(start.targetCentre, start.heading);
    Result<double> travel = queries_.sweepSphere(start.targetCentre, preferred, 0.1);
    if (!travel) return travel.status();
    position_ = start.targetCentre + travel.value() * (preferred - start.targetCentre);
  }
  goal_ = position_;
  return {};
}

Result<CameraPose> LocalSamplerCamera::update(const FrameInput& frame) {
  const Eigen::Vector3d& centre = frame.targetCentre;
  const Eigen::Vector3d preferred = framing_.preferredCamera(centre, frame.heading);
  const size_t candidates = offsets_.size();
  const size_t raysEach = spherePoints_.size() + 1;  // sphere rays, then the way there
  origins_.clear();
  targets_.clear();
  for (const Eigen::Vector3d& offset : offsets_) {
    const Eigen::Vector3d candidate = position_ + offset;
    for (const Eigen::Vector3d& point : spherePoints_) {
      origins_.push_back(candidate);
      targets_.push_back(centre + framing_.targetRadius * point);
    }
    origins_.push_back(position_);
    targets_.push_back(candidate);
  }
  if (Status s = queries_.classify(origins_, targets_, classes_); !s) return s;

  const double largestRadius =
      *std::max_element(parameters_.candidateRadii.begin(), parameters_.candidateRadii.end());
  double bestCost = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best = position_;
  for (size_t c = 0; c < candidates; ++c) {
    const uint8_t* classes = classes_.data() + c * raysEach;
    const bool wayBlocked = c > 0 && classes[raysEach - 1] != CT_RAY_VISIBLE;
    int visible = 0;
    bool inside = false;
    for (size_t r = 0; r + 1 < raysEach; ++r) {
      visible += classes[r] == CT_RAY_VISIBLE;
      inside = inside || classes[r] == CT_RAY_COLLIDED;
    }
    if (wayBlocked || inside) continue;
    const Eigen::Vector3d candidate = position_ + offsets_[c];
    const double visibility = static_cast<double>(visible) / static_cast<double>(raysEach - 1);
    const double cost =
        parameters_.weightVisibility * (1.0 - visibility) +
        parameters_.weightDistanceRange * (framing_.inRange((candidate - centre).norm()) ? 0 : 1) +
        parameters_.weightViewpoint * (candidate - preferred).norm() / framing_.distance +
        parameters_.weightGoalChange * (candidate - goal_).norm() / largestRadius;
    if (cost < bestCost) {
      bestCost = cost;
      best = candidate;
    }
  }
  goal_ = best;

  const double omega = parameters_.springOmega;
  const Eigen::Vector3d accel = clampedLength(
      omega * omega * (goal_ - position_) - 2.0 * omega * velocity_, parameters_.maxAccel);
  velocity_ = clampedLength(velocity_ + accel * frame.dt, parameters_.maxSpeed);
  const Eigen::Vector3d next = position_ + velocity_ * frame.dt;
  if (Status s = queries_.classify({position_}, {next}, classes_); !s) return s;
  if (classes_[0] == CT_RAY_VISIBLE) {
    position_ = next;
  } else {
    velocity_.setZero();
  }

  CameraPose pose;
  pose.position = position_;
  pose.lookAt = centre;
  return pose;
}

}  // namespace ctsamples
