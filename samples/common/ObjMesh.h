#pragma once
// A small Wavefront OBJ reader for scene meshes: positions ("v") and faces ("f", polygons
// fanned into triangles, "v", "v/vt", "v//vn" and "v/vt/vn" forms, negative indices
// relative to the end). Texture coordinates, normals, groups, smoothing and materials are
// read past; any other statement is an error, so a file is never half understood.
// Faces must be counter-clockwise seen from outside and the surface closed (checked by
// the loader, not here). Errors name the file and the line.

#include <string>

#include "samples/common/MeshData.h"
#include "samples/common/Result.h"

namespace ctsamples {

// sourceName is used in messages ("maze.obj:12: ...").
Result<MeshData> parseObj(const std::string& text, const std::string& sourceName);
Result<MeshData> readObjFile(const std::string& path);

}  // namespace ctsamples
