/* SPDX-License-Identifier: MIT */
#pragma once
// Reads a scene file (samples/scenes/README.md), validates it, builds its meshes and
// feeds them to a ct_scene through the C ABI.
//
// Every failure is returned, never thrown, with a message that names the file and the key
// by its path ("toy_maze.json: objects[12].size[1]: must be > 0, got -2"); a JSON syntax
// error gives the line and column. Unknown keys, duplicate keys, wrong types, missing
// required keys and out-of-range values are all errors: a typo never passes silently.

#include <string>

#include "cinetrack/cinetrack.h"
#include "samples/common/Result.h"
#include "samples/common/SceneDescription.h"
#include "samples/common/SceneGeometry.h"

namespace ctsamples {

// Parses scene JSON. source names the text in messages; baseDirectory is where OBJ files
// named by the scene are looked for ("" = the working directory).
Result<SceneDescription> parseScene(const std::string& text, const std::string& source,
                                    const std::string& baseDirectory = "");
Result<SceneDescription> readSceneFile(const std::string& path);

// The scene's meshes (each distinct primitive tessellation or OBJ file once) and its
// instances: every object, and every falling box at its first throw. Reads OBJ files.
Result<SceneGeometry> buildSceneGeometry(const SceneDescription& scene);

// Adds the geometry's meshes and instances to ctScene (moving ones flagged
// CT_INSTANCE_DYNAMIC), records the ids in geometry and commits. On failure removes what
// it added, leaving ctScene as it was.
Status uploadSceneGeometry(SceneGeometry& geometry, ct_scene ctScene);

struct LoadedScene {
  SceneDescription description;
  SceneGeometry geometry;
};

// readSceneFile, buildSceneGeometry and uploadSceneGeometry in one.
Result<LoadedScene> loadSceneFile(const std::string& path, ct_scene ctScene);

}  // namespace ctsamples
