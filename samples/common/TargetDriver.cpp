// SPDX-License-Identifier: MIT
#include "samples/common/TargetDriver.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

namespace ctsamples {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector2d horizontal(const Vec3& v) {
  return Eigen::Vector2d(v.x(), v.z());
}

// Rotation about +Y by angle (right-handed: positive turns -Z towards -X, to the left).
Eigen::Vector2d rotateAboutUp(const Eigen::Vector2d& xz, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return Eigen::Vector2d(xz.x() * c + xz.y() * s, -xz.x() * s + xz.y() * c);
}

// Positive when b is a left turn from a.
double turnAngle(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(a.y() * b.x() - a.x() * b.y(), a.dot(b));
}

struct Fillet {
  bool present = false;
  Vec3 entry = Vec3::Zero(), exit = Vec3::Zero();
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d entryDirection = Eigen::Vector2d::Zero();
  double sweep = 0;
  double radius = 0;
};

}  // namespace

Result<TargetPathTimeline> TargetPathTimeline::build(const TargetPath& path) {
  const std::vector<Waypoint>& w = path.waypoints;
  if (w.size() < 2) return Result<TargetPathTimeline>::failure("a path needs at least 2 waypoints");
  if (!(path.speed > 0) || !(path.turnRadius >= 0))
    return Result<TargetPathTimeline>::failure(
        "the path's speed must be > 0 and its turn radius >= 0");
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    if (horizontal(w[i + 1].position - w[i].position).norm() < 1e-6)
      return Result<TargetPathTimeline>::failure("waypoints " + std::to_string(i) + " and " +
                                                 std::to_string(i + 1) +
                                                 " are not apart horizontally");
    if (w[i].speed && !(*w[i].speed > 0))
      return Result<TargetPathTimeline>::failure("waypoint " + std::to_string(i) +
                                                 " has a speed <= 0");
  }

  // A rounded corner at each inner waypoint where the target does not stop. Each segment
  // gives at most half its length to each of its two corners, so arcs never overlap.
  std::vector<Fillet> fillets(w.size());
  for (size_t i = 1; i + 1 < w.size(); ++i) {
    if (w[i].waitS > 0 || path.turnRadius <= 0) continue;
    const Vec3 in = w[i].position - w[i - 1].position, out = w[i + 1].position - w[i].position;
    const double inLength = horizontal(in).norm(), outLength = horizontal(out).norm();
    const Eigen::Vector2d a = horizontal(in) / inLength, b = horizontal(out) / outLength;
    const double phi = turnAngle(a, b);
    if (std::abs(phi) < 1e-9 || std::abs(phi) > kPi - 1e-6) continue;  // straight on, or a U-turn
    const double halfTan = std::tan(std::abs(phi) / 2);
    const double cut = std::min(path.turnRadius * halfTan, 0.5 * std::min(inLength, outLength));
    Fillet& f = fillets[i];
    f.present = true;
    f.radius = cut / halfTan;
    f.entry = w[i].position - in * (cut / inLength);
    f.exit = w[i].position + out * (cut / outLength);
    const Eigen::Vector2d leftNormal(a.y(), -a.x());
    f.centre =
        horizontal(f.entry) + (phi > 0 ? leftNormal : Eigen::Vector2d(-leftNormal)) * f.radius;
    f.entryDirection = a;
    f.sweep = phi;
  }

  TargetPathTimeline timeline;
  double time = 0;
  auto push = [&](Piece piece, double speed) {
    if (piece.kind != PieceKind::Wait) {
      if (piece.length < 1e-12) return;
      piece.duration = piece.length / speed;
    }
    piece.startTime = time;
    time += piece.duration;
    timeline.length_ += piece.length;
    timeline.pieces_.push_back(piece);
  };
  auto speedFrom = [&](size_t i) { return w[i].speed.value_or(path.speed); };

  if (w[0].waitS > 0) {
    Piece wait;
    wait.kind = PieceKind::Wait;
    wait.from = wait.to = w[0].position;
    wait.duration = w[0].waitS;
    push(wait, 1.0);
  }
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    Piece line;
    line.kind = PieceKind::Line;
    line.from = fillets[i].present ? fillets[i].exit : w[i].position;
    line.to = fillets[i + 1].present ? fillets[i + 1].entry : w[i + 1].position;
    line.length = (line.to - line.from).norm();
    push(line, speedFrom(i));
    const size_t next = i + 1;
    if (next + 1 == w.size()) break;  // the end: nothing to wait for or turn into
    if (w[next].waitS > 0) {
      Piece wait;
      wait.kind = PieceKind::Wait;
      wait.from = wait.to = w[next].position;
      wait.duration = w[next].waitS;
      push(wait, 1.0);
    } else if (fillets[next].present) {
      const Fillet& f = fillets[next];
      Piece arc;
      arc.kind = PieceKind::Arc;
      arc.from = f.entry;
      arc.to = f.exit;
      arc.centre = f.centre;
      arc.sweep = f.sweep;
      arc.entryDirection = f.entryDirection;
      arc.length = std::hypot(f.radius * std::abs(f.sweep), f.exit.y() - f.entry.y());
      push(arc, speedFrom(next));
    }
  }
  timeline.end_ = w.back().position;
  timeline.duration_ = time;
  return timeline;
}

TargetSample TargetPathTimeline::sample(double t) const {
  TargetSample out;
  if (pieces_.empty() || t >= duration_) {
    out.position = end_;
    return out;
  }
  t = std::max(t, 0.0);
  // The last piece starting at or before t.
  const auto after =
      std::upper_bound(pieces_.begin(), pieces_.end(), t,
                       [](double time, const Piece& p) { return time < p.startTime; });
  const Piece& p = *(after == pieces_.begin() ? after : after - 1);
  const double f = std::clamp((t - p.startTime) / p.duration, 0.0, 1.0);
  switch (p.kind) {
    case PieceKind::Wait:
      out.position = p.from;
      break;
    case PieceKind::Line:
      out.position = p.from + (p.to - p.from) * f;
      out.velocity = (p.to - p.from) / p.duration;
      out.moving = true;
      break;
    case PieceKind::Arc: {
      const Eigen::Vector2d radial = rotateAboutUp(horizontal(p.from) - p.centre, p.sweep * f);
      const double dy = p.to.y() - p.from.y();
      out.position =
          Vec3(p.centre.x() + radial.x(), p.from.y() + dy * f, p.centre.y() + radial.y());
      const Eigen::Vector2d tangent = rotateAboutUp(p.entryDirection, p.sweep * f);
      const double horizontalLength = std::sqrt(std::max(0.0, p.length * p.length - dy * dy));
      out.velocity =
          Vec3(tangent.x() * horizontalLength, dy, tangent.y() * horizontalLength) / p.duration;
      out.yawRate = p.sweep / p.duration;
      out.moving = true;
      break;
    }
  }
  return out;
}

TargetDriver::TargetDriver(TargetPathTimeline timeline, double stepSeconds)
    : timeline_(std::move(timeline)),
      stepSeconds_(stepSeconds),
      state_(toTargetState(timeline_.sample(0))) {}

Result<TargetDriver> TargetDriver::create(const TargetPath& path, double stepSeconds) {
  if (!(stepSeconds > 0) || !std::isfinite(stepSeconds))
    return Result<TargetDriver>::failure("the driver's step must be a positive number of seconds");
  Result<TargetPathTimeline> timeline = TargetPathTimeline::build(path);
  if (!timeline) return timeline.status();
  return TargetDriver(std::move(timeline).value(), stepSeconds);
}

const ct_target_state& TargetDriver::step() {
  ++frame_;
  state_ = toTargetState(timeline_.sample(time()));
  return state_;
}

ct_target_state TargetDriver::toTargetState(const TargetSample& sample) {
  ct_target_state state;
  std::memset(&state, 0, sizeof state);
  state.struct_size = sizeof state;
  state.behavior = sample.moving ? kBehaviorWalking : kBehaviorStanding;
  for (int k = 0; k < 3; ++k) {
    state.position[k] = sample.position[k];
    state.velocity[k] = sample.velocity[k];
    state.desired_velocity[k] = sample.velocity[k];
  }
  state.yaw_rate = sample.yawRate;
  return state;
}

}  // namespace ctsamples
