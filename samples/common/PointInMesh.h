/* SPDX-License-Identifier: MIT */
#pragma once
// An independent "is this point inside the scene's geometry" test for the evaluation
// harness and the tests: pure geometry over the triangles the loader kept, sharing no
// code with the ray backends, so it can judge the planner's collision rays rather than
// repeat them.
//
// Each instance is a closed mesh, so a point is inside it when a ray from the point
// crosses its surface an odd number of times. Instances may overlap (walls meeting at a
// corner), so parity is counted per instance, never over the whole scene. A ray that
// grazes an edge or a vertex may count a crossing twice or not at all; three rays in
// unrelated directions vote, so one unlucky ray is outvoted.

#include <Eigen/Core>

#include "samples/common/SceneGeometry.h"

namespace ctsamples {

// Whether localPoint (mesh coordinates) is inside the closed mesh.
bool isInsideClosedMesh(const MeshData& mesh, const Aabb& bounds,
                        const Eigen::Vector3d& localPoint);

enum class InstanceFilter { All, StaticOnly };

// The index of an instance whose mesh contains the world point, or -1.
int findInstanceContaining(const SceneGeometry& geometry, const Eigen::Vector3d& point,
                           InstanceFilter filter = InstanceFilter::All);

}  // namespace ctsamples
