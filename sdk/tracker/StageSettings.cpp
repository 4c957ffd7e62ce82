// SPDX-License-Identifier: MIT
#include "sdk/tracker/StageSettings.h"

#include <cmath>

namespace cinetrack {

ReplanSettings replanSettingsOf(const PlannerConfig& c) {
  const ScheduleConfig& s = c.schedule;
  return ReplanSettings{s.minIntervalS, s.intervalS, s.progress, s.deviationM};
}
SightProbeSettings sightProbeSettingsOf(const PlannerConfig& c) {
  return SightProbeSettings{c.target.radiusM, static_cast<float>(c.evaluation.rayEpsilonM),
                            c.schedule.occludedRays,
                            static_cast<float>(c.evaluation.cameraRadiusM)};
}
ViewGuardSettings viewGuardSettingsOf(const PlannerConfig& c) {
  ViewGuardSettings s;
  s.releaseS = c.viewGuard.releaseS;
  s.engageS = c.viewGuard.engageS;
  s.maxSpeedMS = c.viewGuard.maxSpeedMS;
  s.maxAccelMS2 = c.viewGuard.maxAccelMS2;
  s.minDistanceM = c.viewGuard.minDistanceM;
  s.targetRadius = c.target.radiusM;
  s.rayEpsilon = static_cast<float>(c.evaluation.rayEpsilonM);
  s.cameraRadius = static_cast<float>(c.evaluation.cameraRadiusM);
  return s;
}
EditorCutSettings editorCutSettingsOf(const PlannerConfig& c) {
  const double near = c.costs.distanceMinM;
  return EditorCutSettings{c.cuts.enabled,
                           c.cuts.minIntervalS,
                           c.cuts.unseenS,
                           c.cuts.minAngleDeg,
                           c.target.radiusM,
                           static_cast<float>(c.evaluation.rayEpsilonM),
                           static_cast<float>(c.evaluation.cameraRadiusM),
                           near,
                           0.5 * (near + c.costs.distanceMaxM)};
}

FramingSettings framingSettingsOf(const PlannerConfig& c) {
  const FramingConfig& f = c.framing;
  return FramingSettings{f.screenX, f.screenY,       f.verticalFovDeg,
                         f.aspect,  f.deadZoneWidth, f.deadZoneHeight};
}

OrbitSettings orbitSettingsOf(const PlannerConfig& c) {
  constexpr double kRadiansPerDegree = M_PI / 180.0;
  return OrbitSettings{c.orbit.pitchMinDeg * kRadiansPerDegree,
                       c.orbit.pitchMaxDeg * kRadiansPerDegree,
                       c.orbit.recenterIdleS,
                       c.orbit.recenterTimeS,
                       c.costs.distanceMinM,
                       c.costs.distanceMaxM,
                       static_cast<float>(c.evaluation.rayEpsilonM),
                       static_cast<float>(c.evaluation.cameraRadiusM)};
}

}  // namespace cinetrack
