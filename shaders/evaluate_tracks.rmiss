// SPDX-License-Identifier: MIT
#version 460
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require
// Nothing before tmax: the sample is visible.

#include "ShaderBindings.h"

layout(location = 0) rayPayloadInEXT uint rayClass;

void main() {
  rayClass = CT_RAY_CLASS_VISIBLE;
}
