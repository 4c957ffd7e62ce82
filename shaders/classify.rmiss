#version 460
#extension GL_EXT_ray_tracing : require
#extension GL_GOOGLE_include_directive : require

#include "ShaderBindings.h"

#include "ray_payload.glsl"

layout(location = 0) rayPayloadInEXT CtRayHit rayHit;

void main() {
  rayHit.cls = CT_RAY_CLASS_VISIBLE;
}
