/* SPDX-License-Identifier: MIT */
#pragma once
// The triangles of a loaded scene as the samples keep them beside the ct_scene: each
// distinct mesh once, in its own coordinates, and every instance with its transform and
// colour. A renderer draws from it, the evaluation harness runs its independent
// point-in-mesh test on it, and the dynamic simulation keeps its transforms current.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "samples/common/MeshData.h"
#include "samples/common/SceneDescription.h"

namespace ctsamples {

// World from object: translate(position) * Ry * Rx * Rz * scale(size), rotations in degrees
// about the object's axes (Z applied first, then X, then Y: yaw last, as Unity orders them).
Eigen::Matrix4d objectTransform(const Vec3& position, const Vec3& rotationDeg, const Vec3& size);
Eigen::Matrix3d rotationFromDegrees(const Vec3& rotationDeg);

struct GeometryMesh {
  std::string key;  // what it is, e.g. "sphere 24x12" or the OBJ's path; shared by instances
  MeshData data;    // in mesh coordinates
  Aabb localBounds;
  uint32_t ctMeshId = 0;  // set once uploaded
};

enum class InstanceRole {
  Static,      // never moves: the static structure of the ct_scene
  Sliding,     // an object with a "slide" motion, moved by DynamicSimulation
  FallingBox,  // one of the "falling_boxes", moved by DynamicSimulation
  PathMover,   // an object with a "path" motion, moved by DynamicSimulation
};

struct GeometryInstance {
  std::string name;
  size_t mesh = 0;                                          // index in SceneGeometry::meshes
  Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();  // world from mesh, column-major
  Eigen::Matrix4d inverse = Eigen::Matrix4d::Identity();    // mesh from world
  Color color = {0.7f, 0.7f, 0.7f};
  InstanceRole role = InstanceRole::Static;
  int object = -1;            // index in SceneDescription::objects, or -1 for a falling box
  int boxGroup = -1;          // falling boxes: index of the group in DynamicSection::boxes
  int boxIndex = -1;          // ... and of the box within it
  uint32_t ctInstanceId = 0;  // set once uploaded

  bool dynamic() const { return role != InstanceRole::Static; }
};

struct SceneGeometry {
  std::vector<GeometryMesh> meshes;
  std::vector<GeometryInstance> instances;

  // Keeps the inverse in step; the transform must be invertible.
  void setTransform(size_t instance, const Eigen::Matrix4d& transform);
  Aabb worldBounds(size_t instance) const;
  // The instance's triangles in world coordinates, counter-clockwise seen from outside
  // (a mirroring transform gets its winding reversed so that stays true).
  std::vector<std::array<Eigen::Vector3d, 3>> worldTriangles(size_t instance) const;
  size_t triangleCount() const;  // over all instances
};

}  // namespace ctsamples
