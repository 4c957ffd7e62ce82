/* SPDX-License-Identifier: MIT */
#pragma once
// Which triangles of a static triangle set can take part in a tie of the surface rule
// (sdk/ray/SurfaceTies.h) only where the parity rule already calls a ray degenerate. A
// backend may trace those as a plain closest-hit query does, instead of looking on
// through the tie window behind a front face on them; behind a front face hit nearer than
// kTieFreeEdgeBand to the triangle's edges it traces the window again under the full
// rule, so that a ray clipping an edge (in through one face, out through the next) keeps
// the full rule's answer (docs/ARCHITECTURE.md, "When surfaces meet").
//
// Why this is safe: a tie is a front face hit at p and a back face hit at q on one ray,
// with q at most kSurfaceTieEpsilon past p (the other order, a back face first, is
// Collided whatever follows). Along such a ray p lies behind the back face's plane and q
// behind the front face's plane. So two triangles T and U can tie away from their edges
// only if T' (T with every edge moved inwards by kTieFreeInset) has points behind U's
// plane, U' has points behind T's plane, and those two parts come within the epsilon. A
// triangle for which no other triangle of the set does that, by more than
// kTieFreeClearance, can tie only
//   - within kTieFreeInset of an edge of T or U (under the reference's edge tolerance,
//     1e-4 m),
//   - or with the back face between kTieFreeClearance and the epsilon behind the front
//     face (inside the reference's 1e-5 m tie band about the window's far edge),
// both degenerate. Parallel triangles of the same facing cannot tie (a ray cannot meet one
// from the front and the other from the back), and a sliver with no inset copy is near an
// edge everywhere: it is never tie-free, and no tie with it rules another triangle out.
// The margins between the constants and the reference's tolerances (4.5e-6 m) cover float
// rounding of hit distances at level scale; the marking reads the vertices in double, as
// the reference does.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sdk/math/Types.h"
#include "sdk/ray/SurfaceTies.h"
#include "sdk/threads/WorkerPool.h"

namespace cinetrack {

constexpr double kTieFreeInset = 0.955 * kSurfaceTieEpsilon;
constexpr double kTieFreeClearance = 0.945 * kSurfaceTieEpsilon;
// Behind a front face hit on a tie-free triangle nearer than this to one of its edges
// (metres, in the triangle's plane) the tie window is traced again under the full rule.
constexpr double kTieFreeEdgeBand = 2.0 * kSurfaceTieEpsilon;
// How far past a plane a point still counts as behind it (metres): float rounding.
constexpr double kTieFreePlaneSlack = 1e-5;

using TriangleCorners = std::array<Vec3, 3>;

// One flag per triangle (1: tie-free) of the triangles indices[3t..3t+2] into positions
// (xyz, one world space for the whole set, physical counter-clockwise winding). Every
// other triangle of the set counts, the triangle's own mesh neighbours included; triangles
// outside the set (moving ones) are the caller's to handle. Triangles with an index out of
// range or a coordinate that is not finite are not tie-free. With a pool the work runs as
// its tasks (from outside any of them); the answer is the same.
std::vector<uint8_t> markTieFreeTriangles(const double* positions, size_t vertexCount,
                                          const uint32_t* indices, size_t triangleCount,
                                          WorkerPool* pool = nullptr);

// Whether t and u may tie away from their edges, as above (symmetric). Exposed for its
// unit tests.
bool mayTieAwayFromEdges(const TriangleCorners& t, const TriangleCorners& u);

// The distance between two solid triangles (0 where they touch or cross).
double triangleDistance(const TriangleCorners& a, const TriangleCorners& b);

// The triangle with every edge moved inwards by inset, parallel to itself (a copy scaled
// about the incentre). False when the inradius is not above inset.
bool insetTriangle(const TriangleCorners& t, double inset, TriangleCorners& out);

}  // namespace cinetrack
