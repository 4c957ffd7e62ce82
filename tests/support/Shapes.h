/* SPDX-License-Identifier: MIT */
#pragma once
// Closed triangle meshes for tests and benchmarks, all counter-clockwise seen from outside
// (outward normals), as the SDK asks of hosts. Each is centred on the origin.

#include <memory>

#include "sdk/math/Types.h"
#include "sdk/ray/RayTypes.h"

namespace cinetrack::test {

// Axis-aligned box with the given half extents: 8 vertices, 12 triangles.
MeshData makeBox(const Vec3& halfExtents);

// UV sphere: `slices` segments around +Y, `stacks` bands from pole to pole; one vertex per
// pole. 2 * slices * (stacks - 1) triangles.
MeshData makeUvSphere(double radius, int slices, int stacks);

// Torus around +Y: ring of radius majorRadius, tube of radius minorRadius. Closed, genus
// one: 2 * majorSegments * minorSegments triangles.
MeshData makeTorus(double majorRadius, double minorRadius, int majorSegments, int minorSegments);

inline MeshDataPtr share(MeshData mesh) {
  return std::make_shared<const MeshData>(std::move(mesh));
}

// Checks used by the tests on the generators themselves.
// Every directed edge appears once and its reverse once: closed and consistently wound.
bool isClosedAndConsistentlyWound(const MeshData& mesh);
// Divergence theorem: positive when the normals cross(v1-v0, v2-v0) point outward.
double signedVolume(const MeshData& mesh);

}  // namespace cinetrack::test
