// SPDX-License-Identifier: MIT
#version 460
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
// The hit kind is decided in the instance's object space against the counter-clockwise
// winding, so it is physical for mirrored instances too: the same answer as comparing
// the object-space normal with the object-space direction, which the CPU backend does.

#include "ShaderBindings.h"

layout(location = 0) rayPayloadInEXT uint rayClass;

void main() {
  rayClass = gl_HitKindEXT == gl_HitKindFrontFacingTriangleEXT ? CT_RAY_CLASS_OCCLUDED
                                                               : CT_RAY_CLASS_COLLIDED;
}
