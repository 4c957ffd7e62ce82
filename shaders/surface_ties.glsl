// SPDX-License-Identifier: MIT
// The tie rule (docs/ARCHITECTURE.md, "When surfaces meet"; sdk/ray/SurfaceTies.h),
// shared by classify.rgen and evaluate_tracks.rgen, which include it after declaring
// their acceleration structure as `scene` (and enable GL_EXT_ray_query).
//
// One inline ray query settles the rule in one traversal. Every candidate comes back to
// the shader (the geometry is traced as non-opaque): a back face is committed, which
// shortens the ray to it, and a front face only lowers the nearest front distance.
// Traversal so ends at the first back face, having seen every front face before it;
// the ray is collided when that back face lies within the tie epsilon behind the
// nearest front face (or before it), occluded when a front face comes earlier, visible
// when nothing is hit. On a ray that enters a closed mesh the first back face is that
// mesh's far side, so the query runs a little past the closest hit, never to tmax.
// A candidate's facing is decided in its instance's object space against the
// counter-clockwise winding, so it is physical for mirrored instances too: the same answer
// as comparing the object-space normal with the object-space direction, which the CPU
// backend does.

// The class of the ray origin + s * dir, s in [CT_SURFACE_TIE_EPSILON, tmax], dir a unit
// vector: a camera within the tie epsilon of a surface is on it, and the direction its
// ray leaves in decides, whichever side of the surface float rounding put it.
uint classifyWithTieRule(vec3 origin, vec3 dir, float tmax) {
  if (!(tmax > CT_SURFACE_TIE_EPSILON)) return CT_RAY_CLASS_VISIBLE;
  rayQueryEXT query;
  rayQueryInitializeEXT(query, scene, gl_RayFlagsNoOpaqueEXT, 0xFF, origin,
                        CT_SURFACE_TIE_EPSILON, dir, tmax);
  float nearestFront = tmax + 1.0;
  while (rayQueryProceedEXT(query)) {
    if (rayQueryGetIntersectionFrontFaceEXT(query, false))
      nearestFront = min(nearestFront, rayQueryGetIntersectionTEXT(query, false));
    else
      rayQueryConfirmIntersectionEXT(query);
  }
  if (rayQueryGetIntersectionTypeEXT(query, true) ==
      gl_RayQueryCommittedIntersectionTriangleEXT) {
    const float firstBack = rayQueryGetIntersectionTEXT(query, true);
    return firstBack <= nearestFront + CT_SURFACE_TIE_EPSILON ? CT_RAY_CLASS_COLLIDED
                                                              : CT_RAY_CLASS_OCCLUDED;
  }
  return nearestFront <= tmax ? CT_RAY_CLASS_OCCLUDED : CT_RAY_CLASS_VISIBLE;
}
