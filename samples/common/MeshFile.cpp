// SPDX-License-Identifier: MIT
#include "samples/common/MeshFile.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>

namespace ctsamples {

Result<MeshData> readMeshFile(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    return Result<MeshData>::failure(path + ": cannot open the file");
  Assimp::Importer importer;
  // Points and lines would be dropped silently by a renderer's import; here they are an
  // error, so the importer keeps them apart (SortByPType) for the check below.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, 0);
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                  aiProcess_PreTransformVertices | aiProcess_SortByPType |
                                  aiProcess_ValidateDataStructure);
  if (!scene) return Result<MeshData>::failure(path + ": " + importer.GetErrorString());
  MeshData mesh;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* part = scene->mMeshes[m];
    if (part->mPrimitiveTypes & (aiPrimitiveType_POINT | aiPrimitiveType_LINE))
      return Result<MeshData>::failure(path + ": mesh '" + part->mName.C_Str() +
                                       "' has points or lines; only closed surfaces are scenery");
    const uint32_t base = static_cast<uint32_t>(mesh.vertices.size());
    for (unsigned v = 0; v < part->mNumVertices; ++v) {
      const aiVector3D& p = part->mVertices[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        return Result<MeshData>::failure(path + ": mesh '" + part->mName.C_Str() +
                                         "' has a vertex that is not finite");
      mesh.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < part->mNumFaces; ++f) {
      const aiFace& face = part->mFaces[f];
      if (face.mNumIndices != 3)
        return Result<MeshData>::failure(path + ": mesh '" + part->mName.C_Str() +
                                         "' has a face that is not a triangle");
      for (unsigned k = 0; k < 3; ++k) mesh.indices.push_back(base + face.mIndices[k]);
    }
  }
  if (mesh.indices.empty()) return Result<MeshData>::failure(path + ": no faces");
  return mesh;
}

}  // namespace ctsamples
