// SPDX-License-Identifier: MIT
#pragma once
// Scene meshes from the files levels are exported in: glTF 2.0 (.gltf with its buffers,
// .glb), FBX and Wavefront OBJ, read through assimp. Every mesh of the file is taken with
// its node's transform applied (the file's whole scene, flattened into one triangle list),
// polygons are triangulated and vertices at equal positions joined. Only positions and
// triangles are kept: normals, texture coordinates and materials are read past.
//
// A file with points or lines in it, or with no triangles, is refused rather than half
// used. Faces must be counter-clockwise seen from outside and the surface closed (checked
// by the loader, not here). Units are the file's own (glTF and OBJ: metres by convention;
// an FBX exported in centimetres needs the scene's "scale"). Errors name the file and
// give assimp's reason.

#include <string>

#include "samples/common/MeshData.h"
#include "samples/common/Result.h"

namespace ctsamples {

Result<MeshData> readMeshFile(const std::string& path);

}  // namespace ctsamples
