// SPDX-License-Identifier: MIT
#version 460
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
// The first hit decides, by its facing in the instance's object space (physical for
// mirrored instances too), exactly as classify.rchit: front face occluded, back face
// collided.

#include "ShaderBindings.h"

layout(location = 0) rayPayloadInEXT uint rayClass;

void main() {
  rayClass = gl_HitKindEXT == gl_HitKindFrontFacingTriangleEXT ? CT_RAY_CLASS_OCCLUDED
                                                               : CT_RAY_CLASS_COLLIDED;
}
