// SPDX-License-Identifier: MIT
#pragma once
// Cut detection: when the tracker answers a frame with a cut (what a reset does, with the
// clock and the statistics going on) instead of continuing the played curve
// (docs/DESIGN.md#scheduling). Each rule is a pure function of what it is given, except
// the left-behind watch, whose one call per frame both reads and records the distance.

#include "sdk/tracker/TargetState.h"

namespace cinetrack {

// Why the tracker cut on its own; each reason is counted apart in the statistics. Editor:
// the target was out of sight with no way back in the played plan (EditorCut.h).
enum class CutReason { None, LongFrame, TargetJumped, CameraLost, Editor };

struct CutSettings {
  // A jump of the target further than this (m), beyond what its reported speeds cover in
  // the frame, is answered with a cut; <= 0 never cuts for a jump or for a camera left
  // behind.
  double teleportDistanceM = 0;
  // The plan horizon (s): no played track reaches across a frame at least this long, and
  // a camera is judged lost only this long after the last restart.
  double horizonS = 5.0;
};

// Past this many times its reach from the target sphere's centre, one horizon after a
// restart, the camera is cut back: the bound every pose keeps whatever a host feeds.
constexpr double kLostCameraReachRatio = 2.0;

// Checked before the clock advances by dt (s): LongFrame for a frame no played track
// reaches across, TargetJumped for a jump from previous to now, else None.
CutReason cutBeforeAdvance(double dt, const TargetState& previous, const TargetState& now,
                           const CutSettings& settings);

// Whether the shown camera, distanceM from the target sphere's centre, is lost: further
// than kLostCameraReachRatio times reachM, at least one horizon after the last restart.
bool cameraIsLost(double sinceRestartS, double distanceM, double reachM,
                  const CutSettings& settings);

// Whether the camera has been left behind: further than teleportDistanceM from the
// target, once it has come within that distance since the last restart (so a host may
// start the camera further out and let it fly in).
class LeftBehindWatch {
 public:
  void restart() { cameWithin_ = false; }
  // Records this frame's distance (m) from the camera to the target sphere's centre and
  // says whether the camera is left behind.
  bool observe(double distanceM, const CutSettings& settings);

 private:
  bool cameWithin_ = false;
};

}  // namespace cinetrack
