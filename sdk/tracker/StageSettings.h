// SPDX-License-Identifier: MIT
#pragma once
// Each tracker stage's settings read from the one typed configuration (PlannerConfig):
// a stage knows only its own settings struct, never the configuration's layout, so these
// functions are where a key of docs/CONFIG.md reaches the stage it describes. Units are
// the configuration's, converted here where a stage works in others (degrees to radians,
// double to the float of the rays).

#include "sdk/config/PlannerConfig.h"
#include "sdk/tracker/EditorCut.h"
#include "sdk/tracker/Framing.h"
#include "sdk/tracker/OrbitInput.h"
#include "sdk/tracker/ReplanSchedule.h"
#include "sdk/tracker/SightProbe.h"
#include "sdk/tracker/ViewGuard.h"

namespace cinetrack {

ReplanSettings replanSettingsOf(const PlannerConfig& c);
SightProbeSettings sightProbeSettingsOf(const PlannerConfig& c);
ViewGuardSettings viewGuardSettingsOf(const PlannerConfig& c);
EditorCutSettings editorCutSettingsOf(const PlannerConfig& c);
FramingSettings framingSettingsOf(const PlannerConfig& c);
OrbitSettings orbitSettingsOf(const PlannerConfig& c);

}  // namespace cinetrack
