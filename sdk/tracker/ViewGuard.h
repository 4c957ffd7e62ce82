/* SPDX-License-Identifier: MIT */
#pragma once
// The last line of defence against what a plan never saw. A box thrown across the line of
// sight after the played plan traced the scene is news to the plan; the occlusion trigger
// asks for a new one at once, but a scored, smooth track still takes 0.1 to 0.4 s to get
// round a box close to the camera, where a follow camera's deoccluder or a spring arm
// snaps in front of it within a frame. The guard gives the tracker that reflex without
// giving up the plan: while the view from the played track is blocked, the camera is
// shown at the nearest of a fixed set of nearby spots from which the whole target sphere
// is in view (pulled along the line of sight towards the target, lifted, or moved to a
// side), and once the view is clear the offset fades back onto the track. The plans go
// on from the track itself, so the guard never feeds back into what is planned.

#include <array>
#include <cstdint>
#include <vector>

#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

struct ViewGuardSettings {
  // Time constant of the offset's fade back onto the track, seconds; 0 turns the guard off.
  double releaseS = 0.5;
  // The guard never shows the camera closer than this to the target sphere's centre, so a
  // box next to the target cannot pull the camera into it.
  double minDistanceM = 1.0;
  double targetRadius = 0.4;
  float rayEpsilon = 1e-4f;
  // The camera's radius, metres (sdk/ray/CameraClearance.h): no spot closer than it to a
  // surface is clear, and above 0 the guard checks each frame that the camera shown on
  // the track keeps it, moving it off the track where it does not.
  float cameraRadius = 0;
};

class ViewGuard {
 public:
  // Sphere rays per spot (each spot also casts its path and its inside probe): points on
  // the target sphere, more than the tracker's six so that a box edge covering part of
  // the sphere between those six is seen.
  static constexpr int kSphereRays = 16;
  // Spots along the line of sight, from the track's point towards the target.
  static constexpr int kPullSpots = 16;
  // Lifted and sideways spots: up, left, right and the two upper diagonals, at
  // kSideStepM, 2 kSideStepM, ... kSideSteps kSideStepM from the track's point.
  static constexpr int kSideSteps = 4;
  static constexpr double kSideStepM = 0.5;

  explicit ViewGuard(const ViewGuardSettings& settings);

  // Where to show the camera this frame. planned: the played track's position; centre:
  // the target sphere's centre; sceneChanged: whether the scene was committed since the
  // played plan traced it. With sceneChanged false and no offset left the guard casts no
  // ray but the clearance rays of a camera radius: everything in view then was scored by
  // the plan, which chose how to pass it, but its samples may pass a surface closer than
  // the radius between them.
  Vec3 apply(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre, double dt,
             bool sceneChanged);

  // Takes effect from the next apply(); the offset shown so far fades on under them.
  void setSettings(const ViewGuardSettings& settings) { settings_ = settings; }

  // Drops the offset (after a reset or a cut, the camera starts on its new track).
  void reset() { offset_ = Vec3::Zero(); }

  const Vec3& offset() const { return offset_; }
  // Whether the shown camera is off the track: an offset is held or fading.
  bool active() const { return !offset_.isZero(); }
  // Frames in which the guard had to look for a new spot (the view from where it showed
  // the camera was blocked).
  uint64_t moves() const { return moves_; }

 private:
  struct Spot {
    Vec3 offset;
    bool needsClearPath;  // the camera may not jump through a surface to get there
  };
  // Whether each spot sees every sphere point, is not inside a closed mesh (its inside
  // probe, sdk/ray/InsideProbe.h), keeps the camera's radius from every surface (its
  // clearance rays) and, where asked, has a clear path from the track's point.
  void classifySpots(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre,
                     const std::vector<Spot>& spots, std::vector<char>& clear);

  ViewGuardSettings settings_;
  std::vector<Vec3> spherePoints_;
  Vec3 offset_ = Vec3::Zero();
  uint64_t moves_ = 0;
  // Scratch, kept to spare the per-frame allocations.
  std::vector<Spot> spots_;
  std::vector<RayQuery> queries_;
  std::vector<RayClass> classes_;
  std::vector<char> clear_;
};

}  // namespace cinetrack
