// The tie rule (docs/ARCHITECTURE.md, "When surfaces meet"; sdk/ray/SurfaceTies.h),
// shared by classify.rgen and evaluate_tracks.rgen. Included after the shader declares
// its acceleration structure as `scene`; declares the location-0 payload.
//
// Where the first hit is a front face at t, a second ray over [t - epsilon, min(t +
// epsilon, tmax)] that culls front faces and stops at its first hit asks whether a back
// face meets it there; if so the ray is collided. Only rays whose first hit is a front
// face pay for the second one, and it is short. Culling needs the instances to allow it
// (no VK_GEOMETRY_INSTANCE_TRIANGLE_FACING_CULL_DISABLE_BIT_KHR).

#include "ray_payload.glsl"

layout(location = 0) rayPayloadEXT CtRayHit rayHit;

// The class of the ray origin + s * dir, s in [CT_SURFACE_TIE_EPSILON, tmax], dir a unit
// vector: a camera within the tie epsilon of a surface is on it, and the direction its
// ray leaves in decides, whichever side of the surface float rounding put it.
uint classifyWithTieRule(vec3 origin, vec3 dir, float tmax) {
  if (!(tmax > CT_SURFACE_TIE_EPSILON)) return CT_RAY_CLASS_VISIBLE;
  rayHit.cls = CT_RAY_CLASS_VISIBLE;
  traceRayEXT(scene, gl_RayFlagsOpaqueEXT, 0xFF, 0, 0, 0, origin, CT_SURFACE_TIE_EPSILON, dir,
              tmax, 0);
  if (rayHit.cls != CT_RAY_CLASS_OCCLUDED) return rayHit.cls;
  const float t = rayHit.t;
  rayHit.cls = CT_RAY_CLASS_VISIBLE;
  traceRayEXT(scene,
              gl_RayFlagsOpaqueEXT | gl_RayFlagsCullFrontFacingTrianglesEXT |
                  gl_RayFlagsTerminateOnFirstHitEXT,
              0xFF, 0, 0, 0, origin, max(t - CT_SURFACE_TIE_EPSILON, CT_SURFACE_TIE_EPSILON), dir,
              min(t + CT_SURFACE_TIE_EPSILON, tmax), 0);
  return rayHit.cls == CT_RAY_CLASS_COLLIDED ? CT_RAY_CLASS_COLLIDED : CT_RAY_CLASS_OCCLUDED;
}
