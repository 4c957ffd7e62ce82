/* SPDX-License-Identifier: MIT */
#pragma once
// The editor's cut (docs/DESIGN.md#editor-cuts): when the target has been out of sight of
// the shown camera for a while and the played plan shows no way back to it (the target
// walked through a door the camera cannot follow in time), the tracker cuts to a viewpoint
// that sees it, as a film editor would, instead of flying round the walls on screen. A cut
// obeys two rules of continuity editing:
// - it changes the viewing direction by at least minAngleDeg (a smaller change reads as a
//   jump in the picture, not as a new shot);
// - it keeps the camera on the same side of the line of action, the vertical plane through
//   the target along its heading (crossing it flips the target's screen direction).
// The stage watches the sight from the shown camera every update, says when a cut is due
// and picks its viewpoint with rays; the tracker restarts its played curve there, as it
// does for its other cuts.

#include <cstdint>
#include <vector>

#include "sdk/config/PlannerConfig.h"
#include "sdk/math/Types.h"
#include "sdk/ray/RayBackend.h"

namespace cinetrack {

struct PlanResult;

struct EditorCutSettings {
  bool enabled = true;
  double minIntervalS = 10.0;  // s between two editor cuts, at least
  double unseenS = 1.0;        // s the target must have been out of sight before a cut
  double minAngleDeg = 30.0;   // degrees the viewing direction turns at a cut, at least
  double targetRadius = 0.4;   // m, the sphere the sight rays aim at
  float rayEpsilon = 1e-4f;
  float cameraRadius = 0;  // m: a candidate closer to a surface is rejected (CameraClearance.h)
  // The distances (m) of the candidates the stage adds around the target, besides the
  // viewpoints it is given.
  double nearDistanceM = 2.0;
  double farDistanceM = 5.0;
};

// The side of the line of action a camera at offset (camera minus target) stands on, for
// a target heading along heading (horizontal, unit): +1 on the target's right (heading x
// up), -1 on its left, 0 within kLineOfActionToleranceDeg of the line, where either side
// may follow.
constexpr double kLineOfActionToleranceDeg = 5.0;
int sideOfLineOfAction(const Vec3& offset, const Vec3& heading);

// Whether a cut from camera to candidate, both looking at centre, obeys the two rules:
// the viewing direction turns by at least minAngleDeg, and candidate is not across the
// line of action from camera (sideOfLineOfAction; a side of 0 on either end is no crossing).
bool cutKeepsContinuity(const Vec3& camera, const Vec3& candidate, const Vec3& centre,
                        const Vec3& heading, double minAngleDeg);

// A plan shows a way out when its track, from now on, reaches a step where the plan
// expects to see at least kWayOutVisibility of the target, through free space: every
// segment between its steps from now to there is clear. A track through a wall (which the
// planner may choose, paying the collision, when nothing else sees the target) is none.
constexpr double kWayOutVisibility = 0.5;
class EditorCut {
 public:
  // Sphere rays per candidate, as many as the view guard's, so that a candidate behind a
  // door frame that sees half the target is not taken for one that sees it all.
  static constexpr int kSphereRays = 16;
  // The candidates added around the target: every kAroundAzimuthStepDeg, at each of the
  // elevations, at nearDistanceM and farDistanceM.
  static constexpr double kAroundAzimuthStepDeg = 30.0;
  static constexpr double kAroundElevationsDeg[3] = {5.0, 20.0, 40.0};
  // While a cut is due but no candidate qualifies, the search is repeated this often (s)
  // rather than every frame.
  static constexpr double kRetryS = 0.25;

  explicit EditorCut(const EditorCutSettings& settings);

  void setSettings(const EditorCutSettings& settings) { settings_ = settings; }
  const EditorCutSettings& settings() const { return settings_; }

  // After any reset or cut: the target counts as seen again. The interval runs from the
  // last editor cut alone (forgetCuts() after a host reset).
  void restart() {
    unseenForS_ = 0;
    lastSearchS_ = -1e300;
  }
  void forgetCuts() { lastCutS_ = -1e300; }

  // Records dt (s) of sight from camera of the sphere around centre: out of sight when no
  // sphere ray (nor the ray to the centre) reads Visible. Casts rays only while enabled.
  void observe(const RaySnapshot& rays, const Vec3& camera, const Vec3& centre, double dt);
  double unseenForS() const { return unseenForS_; }

  // Whether a cut is due at time now (s): enabled, the target out of sight for unseenS,
  // the last editor cut minIntervalS ago or more, no search in the last kRetryS, and no
  // way out (above) in the played plan nor in the one waiting for its start (either may
  // be null), by rays against rays.
  bool due(const RaySnapshot& rays, double now, const PlanResult* played,
           const PlanResult* waiting);
  // Whether plan (may be null) shows a way out from now on, against rays.
  bool planShowsWayOut(const RaySnapshot& rays, const PlanResult* plan, double now);

  // Searches for the cut's camera at time now: the first, in order, of viewpoints (placed
  // in the target frame of centre and heading; a heading without a horizontal part places
  // them as TargetFrame does and sets no line of action) and then the candidates around the target,
  // whose cut from camera keeps continuity (cutKeepsContinuity), that sees the whole
  // sphere, is outside every closed mesh (sdk/ray/InsideProbe.h) and keeps the camera
  // radius from every surface. On success writes it to chosen and records the cut.
  bool choose(const RaySnapshot& rays, double now, const Vec3& camera, const Vec3& centre,
              const Vec3& heading, const std::vector<Viewpoint>& viewpoints, Vec3& chosen);

 private:
  // The candidates that keep continuity, in order, into candidates_.
  void gatherCandidates(const Vec3& camera, const Vec3& centre, const Vec3& heading,
                        const std::vector<Viewpoint>& viewpoints);
  // The index of the first candidate with a clear view, or -1.
  int firstClearCandidate(const RaySnapshot& rays, const Vec3& centre);

  EditorCutSettings settings_;
  std::vector<Vec3> spherePoints_;
  double unseenForS_ = 0;
  double lastCutS_ = -1e300;
  double lastSearchS_ = -1e300;
  // Scratch, kept to spare allocations.
  std::vector<Vec3> candidates_;
  std::vector<RayQuery> queries_;
  std::vector<RayClass> classes_;
};

}  // namespace cinetrack
