// SPDX-License-Identifier: MIT
// The tie rule (docs/ARCHITECTURE.md, "When surfaces meet"; sdk/ray/SurfaceTies.h),
// shared by classify.rgen and evaluate_tracks.rgen. The includer declares the snapshot's
// acceleration structure as `scene`, its tie-free edge heights as `tieFreeEdgeHeights` and
// its mover bounds as `moverBounds` (ShaderBindings.h), and enables GL_EXT_ray_query.
//
// The static triangles that can tie only where the rule is degenerate (the tie-free ones,
// sdk/ray/TieFreeTriangles.h) are opaque: the query commits their hits itself and never
// returns them. Every other candidate (the tie-prone static triangles, every moving
// instance) comes back to the shader: a back face is committed, which shortens the ray to
// it, and a front face only lowers the nearest front distance. So the query ends at the
// first back face or the first tie-free hit, having seen every other front face before it.
// - A committed back face: collided when it lies within the tie epsilon behind the nearest
//   front face (or before it), else occluded.
// - A committed front face is a tie-free one. The commit cut off the tie window behind it,
//   where a back face would make the ray collided; a second, short query traces that
//   window with every candidate seen: among the moving instances when the hit lies inside
//   one of their bounds (they can stand anywhere), and among the static ones when it lies
//   within CT_TIE_FREE_EDGE_BAND of its triangle's edges (a ray clipping a box's edge
//   leaves through the next face within the epsilon). Elsewhere no static back face can
//   lie in the window except where the rule is degenerate.
// - No hit: visible, or occluded when a front face was seen.
// On a ray that enters a closed tie-prone mesh the first back face is that mesh's far
// side, so the query runs a little past the closest hit, never to tmax.
// A candidate's facing is decided in its instance's object space against the
// counter-clockwise winding, so it is physical for mirrored instances too: the same answer
// as comparing the object-space normal with the object-space direction, which the CPU
// backend does.

// Whether a back face lies on origin + s * dir, s in [lo, hi], among the instances of
// mask, every candidate seen.
bool backFaceWithin(vec3 origin, vec3 dir, float lo, float hi, uint mask) {
  if (!(hi >= lo)) return false;
  rayQueryEXT window;
  rayQueryInitializeEXT(window, scene, gl_RayFlagsNoOpaqueEXT, mask, origin, lo, dir, hi);
  bool back = false;
  while (rayQueryProceedEXT(window)) {
    if (!rayQueryGetIntersectionFrontFaceEXT(window, false)) {
      back = true;
      rayQueryTerminateEXT(window);
    }
  }
  return back;
}

// Whether the committed tie-free hit of query lies within CT_TIE_FREE_EDGE_BAND of its
// triangle's edges: a corner's barycentric weight times its height over the opposite edge
// is the hit's distance to that edge (withinTieFreeEdgeBand, sdk/ray/StaticTriangles.h).
bool committedNearTieFreeEdge(rayQueryEXT query) {
  const vec2 uv = rayQueryGetIntersectionBarycentricsEXT(query, true);
  const uint h = 3u * uint(rayQueryGetIntersectionInstanceCustomIndexEXT(query, true) +
                           rayQueryGetIntersectionPrimitiveIndexEXT(query, true));
  const float closest =
      min(min((1.0 - uv.x - uv.y) * tieFreeEdgeHeights[h], uv.x * tieFreeEdgeHeights[h + 1u]),
          uv.y * tieFreeEdgeHeights[h + 2u]);
  return !(closest >= float(CT_TIE_FREE_EDGE_BAND));
}

// Whether p lies inside one of the mover bounds.
bool insideMoverBounds(vec3 p) {
  const uint boxes = uint(moverBounds.length()) / 6u;
  for (uint b = 0u; b < boxes; ++b) {
    const uint o = 6u * b;
    const vec3 lo = vec3(moverBounds[o], moverBounds[o + 1u], moverBounds[o + 2u]);
    const vec3 hi = vec3(moverBounds[o + 3u], moverBounds[o + 4u], moverBounds[o + 5u]);
    if (all(greaterThanEqual(p, lo)) && all(lessThanEqual(p, hi))) return true;
  }
  return false;
}

// The class of the ray origin + s * dir, s in [CT_SURFACE_TIE_EPSILON, tmax], dir a unit
// vector: a camera within the tie epsilon of a surface is on it, and the direction its
// ray leaves in decides, whichever side of the surface float rounding put it.
uint classifyWithTieRule(vec3 origin, vec3 dir, float tmax) {
  if (!(tmax > CT_SURFACE_TIE_EPSILON)) return CT_RAY_CLASS_VISIBLE;
  rayQueryEXT query;
  rayQueryInitializeEXT(query, scene, gl_RayFlagsNoneEXT, 0xFF, origin, CT_SURFACE_TIE_EPSILON,
                        dir, tmax);
  float nearestFront = tmax + 1.0;
  while (rayQueryProceedEXT(query)) {
    if (rayQueryGetIntersectionFrontFaceEXT(query, false))
      nearestFront = min(nearestFront, rayQueryGetIntersectionTEXT(query, false));
    else
      rayQueryConfirmIntersectionEXT(query);
  }
  if (rayQueryGetIntersectionTypeEXT(query, true) !=
      gl_RayQueryCommittedIntersectionTriangleEXT)
    return nearestFront <= tmax ? CT_RAY_CLASS_OCCLUDED : CT_RAY_CLASS_VISIBLE;
  const float t = rayQueryGetIntersectionTEXT(query, true);
  if (!rayQueryGetIntersectionFrontFaceEXT(query, true))
    return t <= nearestFront + CT_SURFACE_TIE_EPSILON ? CT_RAY_CLASS_COLLIDED
                                                      : CT_RAY_CLASS_OCCLUDED;
  nearestFront = min(nearestFront, t);
  uint window = 0u;
  if (insideMoverBounds(origin + t * dir)) window |= CT_TLAS_MASK_MOVING;
  if (committedNearTieFreeEdge(query)) window |= CT_TLAS_MASK_STATIC;
  // The window starts an epsilon early: a back face there would have been committed, so
  // the margin only covers rounding of the hit distance between the two queries.
  if (window == 0u) return CT_RAY_CLASS_OCCLUDED;
  const float lo = max(CT_SURFACE_TIE_EPSILON, t - CT_SURFACE_TIE_EPSILON);
  const float hi = min(tmax, nearestFront + CT_SURFACE_TIE_EPSILON);
  return backFaceWithin(origin, dir, lo, hi, window) ? CT_RAY_CLASS_COLLIDED
                                                     : CT_RAY_CLASS_OCCLUDED;
}
