/* SPDX-License-Identifier: MIT */
#pragma once
// The last line of defence against what a plan never saw. A box thrown across the line of
// sight after the played plan traced the scene is news to the plan; the occlusion trigger
// asks for a new one at once, but a scored, smooth track still takes 0.1 to 0.4 s to get
// round a box close to the camera, where a follow camera's deoccluder or a spring arm
// snaps in front of it within a frame. The guard gives the tracker that reflex without
// giving up the plan: while the view from the played track is blocked, it picks the
// nearest of a fixed set of nearby spots from which the whole target sphere is in view
// (pulled along the line of sight towards the target, lifted, or moved to a side), and
// once the view is clear it lets the camera back onto the track. The plans go on from
// the track itself, so the guard never feeds back into what is planned.
//
// The shown offset is steered: a critically damped spring pulls it towards the spot
// (time constant engageS, 0: there in the frame the spot is found) or back to zero
// (releaseS), its acceleration and speed limited. At the spot it is held until the view
// from the track itself is clear, so that a mover passing the line of sight is waited
// out rather than followed back into. What is shown is never inside a surface nor closer
// than the camera's radius to one, nor reached through one: where the damped step would
// break that (the spot lies beyond the occluder, along the line of sight), the camera is
// put at the spot at once, a jump, counted apart.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

struct ViewGuardSettings {
  // Time constant of the offset's way back onto the track, seconds; 0 turns the guard off.
  double releaseS = 0.5;
  // Time constant of the offset's way to a clear spot, seconds; 0 puts the camera there
  // in the frame the spot is found.
  double engageS = 0.0;
  // Limits on the offset's speed (m/s) and acceleration (m/s^2) along both ways.
  double maxSpeedMS = 12.0;
  double maxAccelMS2 = 150.0;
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
  // played plan traced it. With sceneChanged false and the guard idle it casts no ray but
  // the clearance rays of a camera radius: everything in view then was scored by the
  // plan, which chose how to pass it, but its samples may pass a surface closer than the
  // radius between them. While the offset is on its way it checks the one spot the
  // damped step reaches (and, engaged, its goal) each frame.
  Vec3 apply(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre, double dt,
             bool sceneChanged);

  // Takes effect from the next apply(); the offset shown so far fades on under them.
  void setSettings(const ViewGuardSettings& settings) { settings_ = settings; }

  // Drops the offset (after a reset or a cut, the camera starts on its new track).
  void reset();

  // What the guard is doing, as ct_tracker_stats.view_guard_state reports it.
  enum class State : uint32_t {
    Idle = 0,       // the camera is shown on the track
    Engaging = 1,   // on its way to a clear spot
    Releasing = 2,  // on its way back onto the track
    Holding = 3,    // at the spot, until the view from the track is clear
  };
  State state() const;
  // The shown camera minus the track's point.
  const Vec3& offset() const { return offset_; }
  // Whether the shown camera is off the track: an offset is held or on its way.
  bool active() const { return state() != State::Idle; }
  // Frames in which the guard had to look for a new spot (the view from where it showed
  // the camera was blocked), and those of them, or of the frames on the way to a spot,
  // in which the camera was put at the spot at once.
  uint64_t moves() const { return moves_; }
  uint64_t jumps() const { return jumps_; }

 private:
  struct Spot {
    Vec3 offset = Vec3::Zero();
    // The camera may not pass through a surface on the way from pathFrom to the spot.
    bool needsClearPath = false;
    Vec3 pathFrom = Vec3::Zero();
  };
  struct SpotVerdict {
    bool sees = false;  // every sphere point in view
    bool safe = false;  // not inside a closed mesh, the camera's radius kept
    bool path = false;  // the way from pathFrom crosses no surface (true where not asked)
    bool clear() const { return sees && safe && path; }
  };
  // Judges each spot: its sphere rays, its inside probe (sdk/ray/InsideProbe.h), its
  // clearance rays and, where asked, its path.
  void classifySpots(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre,
                     const std::vector<Spot>& spots, std::vector<SpotVerdict>& verdicts);
  // Looks for the clear spot nearest to `from` (an offset); false where none is.
  // safeSpot, where no spot is clear: the nearest one that is safe and reached by a clear
  // path, though it does not see the target (empty if there is none).
  bool findSpot(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre, const Vec3& from,
                Vec3& spot, std::optional<Vec3>& safeSpot);
  // Where no spot sees the target and the way is not safe either (the track runs through
  // a surface): never a camera inside geometry. The camera waits where it was last shown
  // if that is still safe, else takes safeSpot (findSpot's), else, with no safe place
  // found, is shown on the track.
  Vec3 showOutOfGeometry(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre,
                         const std::optional<Vec3>& safeSpot);
  // Whether the held spot is kept this frame (false: the way back starts, or a new spot
  // is needed).
  bool keepHolding(const RaySnapshot& rays, const Vec3& planned, const Vec3& centre);
  // The offset and velocity after dt on the damped way towards `to`.
  void steer(const Vec3& to, double timeConstantS, double dt, Vec3& offset, Vec3& velocity) const;
  // Shows the damped step towards goal_ where it is safe and the way to the goal crosses
  // no surface, else jumps to the goal.
  Vec3 moveTowards(const Vec3& planned, const Vec3& offset, const Vec3& velocity,
                   const SpotVerdict& step, const SpotVerdict& goal);
  Vec3 show(const Vec3& planned, const Vec3& offset, const Vec3& velocity);
  Vec3 jumpTo(const Vec3& planned, const Vec3& spot);

  ViewGuardSettings settings_;
  std::vector<Vec3> spherePoints_;
  Vec3 offset_ = Vec3::Zero();
  Vec3 velocity_ = Vec3::Zero();
  // The spot the offset is steered to while engaged.
  Vec3 goal_ = Vec3::Zero();
  bool engaged_ = false;
  bool holding_ = false;
  // Where the camera was shown last frame (valid once shownValid_), for the path rule.
  Vec3 lastShown_ = Vec3::Zero();
  bool shownValid_ = false;
  uint64_t moves_ = 0;
  uint64_t jumps_ = 0;
  // Scratch, kept to spare the per-frame allocations.
  std::vector<Spot> spots_;
  std::vector<RayQuery> queries_;
  std::vector<RayClass> classes_;
  std::vector<SpotVerdict> verdicts_;
};

}  // namespace cinetrack
