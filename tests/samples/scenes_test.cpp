// SPDX-License-Identifier: MIT
// The paper's four evaluation scenes and the hard scenes as shipped data, the loader's
// validation, mesh files through assimp, path movers, the dynamic scene's determinism,
// the target driver and the target's path clear of geometry (the tracker through each
// paper scene: sync_runs_test.cpp). Everything reaches cinetrack through its C ABI, as a
// sample.
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cinetrack/cinetrack.h"
#include "samples/common/DynamicSimulation.h"
#include "samples/common/MeshFile.h"
#include "samples/common/PathMover.h"
#include "samples/common/PointInMesh.h"
#include "samples/common/PrimitiveMeshes.h"
#include "samples/common/SceneLoader.h"
#include "samples/common/TargetDriver.h"
#include "tests/samples/CtWorld.h"

namespace ctsamples {
namespace {

const char* const kSceneNames[] = {"toy_maze", "columns_gate", "spheres", "dynamic"};
// The scenes where today's cameras fail (samples/scenes/hard/README.md).
const char* const kHardSceneNames[] = {"hard/forest", "hard/interiors", "hard/crowd", "hard/chase",
                                       "hard/vertical"};

std::string scenePath(const std::string& name) {
  return std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/" + name + ".json";
}

using test::classify;
using test::CtWorld;
using test::toVec3;

LoadedScene loadOrFail(const std::string& name, CtWorld& world) {
  Result<LoadedScene> loaded = loadSceneFile(scenePath(name), world.scene());
  if (!loaded) {
    ADD_FAILURE() << loaded.error();
    return {};
  }
  return std::move(loaded).value();
}

// ---- The shipped scenes ---------------------------------------------------------------

TEST(SceneFiles, EveryShippedSceneLoadsAndValidates) {
  for (const char* name : kSceneNames) {
    SCOPED_TRACE(name);
    CtWorld world;
    const LoadedScene scene = loadOrFail(name, world);
    EXPECT_EQ(scene.description.name, name);
    EXPECT_FALSE(scene.geometry.instances.empty());
    for (const GeometryInstance& inst : scene.geometry.instances)
      EXPECT_NE(inst.ctInstanceId, 0u) << inst.name;
    // The paper's runs: the maze a minute or more, the comparison scenes half a minute.
    const double duration = scene.description.durationS;
    if (std::string(name) == "toy_maze") {
      EXPECT_GE(duration, 60);
      EXPECT_LE(duration, 90);
    } else {
      EXPECT_GE(duration, 30);
      EXPECT_LE(duration, 45);
    }
    Result<TargetPathTimeline> timeline = TargetPathTimeline::build(scene.description.target);
    ASSERT_TRUE(timeline) << timeline.error();
    EXPECT_LE(timeline->duration(), duration);
    EXPECT_GT(timeline->duration(), 0.8 * duration) << "the run would be mostly standing still";
    EXPECT_EQ(scene.description.isDynamic(), std::string(name) == "dynamic");
    std::printf(
        "%-13s %3zu instances, %6zu triangles, %zu meshes, path %.1f m in %.1f s (run %.0f s)\n",
        name, scene.geometry.instances.size(), scene.geometry.triangleCount(),
        scene.geometry.meshes.size(), timeline->length(), timeline->duration(), duration);
  }
}

TEST(SceneFiles, EveryHardSceneLoadsAndValidates) {
  int exempt = 0;
  for (const char* name : kHardSceneNames) {
    SCOPED_TRACE(name);
    CtWorld world;
    const LoadedScene scene = loadOrFail(name, world);
    EXPECT_FALSE(scene.geometry.instances.empty());
    Result<TargetPathTimeline> timeline = TargetPathTimeline::build(scene.description.target);
    ASSERT_TRUE(timeline) << timeline.error();
    EXPECT_LE(timeline->duration(), scene.description.durationS);
    EXPECT_GT(timeline->duration(), 0.8 * scene.description.durationS);
    if (scene.description.target.passesThroughGeometry) ++exempt;
    std::printf("%-15s %4zu instances, %7zu triangles, path %.1f m in %.1f s%s\n", name,
                scene.geometry.instances.size(), scene.geometry.triangleCount(), timeline->length(),
                timeline->duration(),
                scene.description.target.passesThroughGeometry ? " (passes through geometry)" : "");
  }
  // Only the crowd walks into the target on purpose.
  EXPECT_EQ(exempt, 1);
  // The crowd: at least 30 people-sized path movers; the chase: 10 to 15 m/s.
  Result<SceneDescription> crowd = readSceneFile(scenePath("hard/crowd"));
  ASSERT_TRUE(crowd) << crowd.error();
  EXPECT_TRUE(crowd->target.passesThroughGeometry);
  int people = 0;
  for (const SceneObject& o : crowd->objects)
    if (o.path && o.size.y() >= 1.6 && o.size.y() <= 2.0 && o.size.x() <= 0.8) ++people;
  EXPECT_GE(people, 30);
  Result<SceneDescription> chase = readSceneFile(scenePath("hard/chase"));
  ASSERT_TRUE(chase) << chase.error();
  EXPECT_GE(chase->target.speed, 10);
  EXPECT_LE(chase->target.speed, 15);
}

TEST(SceneFiles, ToyMazeHasItsCorridorsRoomAndRamp) {
  CtWorld world;
  const LoadedScene scene = loadOrFail("toy_maze", world);
  int ramps = 0, ceilings = 0, corridorWalls = 0;
  for (const SceneObject& o : scene.description.objects) {
    ramps += o.shape == ShapeKind::Ramp;
    ceilings += o.name.find("ceiling") != std::string::npos;
    corridorWalls += o.name.rfind("corridor", 0) == 0;
  }
  EXPECT_EQ(ramps, 1);
  EXPECT_EQ(ceilings, 1);
  EXPECT_GE(corridorWalls, 8);
  // The path ends up on the platform, 1.5 m above the floor.
  EXPECT_NEAR(scene.description.target.waypoints.back().position.y(), 1.5, 1e-12);
}

TEST(SceneFiles, PrimitiveMeshesAreClosedAndWoundOutward) {
  const MeshData meshes[] = {makeUnitBox(),        makeUnitRamp(),       makeUnitCylinder(3),
                             makeUnitCylinder(24), makeUnitSphere(3, 2), makeUnitSphere(32, 16)};
  for (const MeshData& mesh : meshes) {
    const Status closed = checkClosedAndOutward(mesh);
    EXPECT_TRUE(closed) << closed.message();
    const Aabb bounds = mesh.bounds();
    EXPECT_LE(bounds.max.maxCoeff(), 0.5 + 1e-12);
    EXPECT_GE(bounds.min.minCoeff(), -0.5 - 1e-12);
  }
  EXPECT_NEAR(makeUnitBox().signedVolume6() / 6, 1.0, 1e-12);
  EXPECT_NEAR(makeUnitRamp().signedVolume6() / 6, 0.5, 1e-12);
  // A flipped triangle and a missing one are both caught.
  MeshData flipped = makeUnitBox();
  std::swap(flipped.indices[1], flipped.indices[2]);
  EXPECT_FALSE(checkClosedAndOutward(flipped));
  MeshData open = makeUnitBox();
  open.indices.resize(open.indices.size() - 3);
  EXPECT_NE(checkClosedAndOutward(open).message().find("not closed"), std::string::npos);
  MeshData inward = makeUnitBox();
  for (size_t t = 0; t < inward.indices.size(); t += 3)
    std::swap(inward.indices[t + 1], inward.indices[t + 2]);
  EXPECT_NE(checkClosedAndOutward(inward).message().find("inward"), std::string::npos);
}

// Every object's interior point is inside it by the point-in-mesh test, and the ray
// backend agrees: rays from there leave through back faces, so the loader's winding is
// outward as the backends read it. Each object is checked alone in a scene of its own:
// neighbours touching it (a lintel on its wall) would make exits through shared faces ties.
TEST(SceneFiles, RayBackendAndPointInMeshAgreeThatObjectsAreSolid) {
  // Tilted off the axes, so no ray runs exactly through a sphere's pole or along an edge.
  const Vec3 directions[] = {Vec3(1, 0.13, 0.07).normalized(),  Vec3(-1, -0.11, 0.05).normalized(),
                             Vec3(0.09, 1, -0.12).normalized(), Vec3(-0.08, -1, 0.1).normalized(),
                             Vec3(0.06, 0.12, 1).normalized(),  Vec3(-0.1, 0.07, -1).normalized()};
  for (const char* name : kSceneNames) {
    SCOPED_TRACE(name);
    CtWorld world;
    const LoadedScene scene = loadOrFail(name, world);
    for (size_t i = 0; i < scene.geometry.instances.size(); ++i) {
      const GeometryInstance& inst = scene.geometry.instances[i];
      const GeometryMesh& mesh = scene.geometry.meshes[inst.mesh];
      // The vertices' mean is inside every convex primitive (a wedge's box centre is not:
      // it lies on the slope).
      Vec3 local = Vec3::Zero();
      for (const Vec3& v : mesh.data.vertices) local += v;
      local /= static_cast<double>(mesh.data.vertices.size());
      const Vec3 centre =
          inst.transform.topLeftCorner<3, 3>() * local + inst.transform.topRightCorner<3, 1>();
      EXPECT_TRUE(isInsideClosedMesh(mesh.data, mesh.localBounds, local)) << inst.name;
      EXPECT_GE(findInstanceContaining(scene.geometry, centre), 0) << inst.name;
      // A point just outside the object's bounds is not inside it.
      const Vec3 outside = scene.geometry.worldBounds(i).max + Vec3::Constant(0.05);
      EXPECT_FALSE(isInsideClosedMesh(
          mesh.data, mesh.localBounds,
          inst.inverse.topLeftCorner<3, 3>() * outside + inst.inverse.topRightCorner<3, 1>()))
          << inst.name;

      SceneGeometry alone;
      alone.meshes = {mesh};
      alone.instances = {inst};
      alone.instances[0].mesh = 0;
      CtWorld own;
      const Status uploaded = uploadSceneGeometry(alone, own.scene());
      ASSERT_TRUE(uploaded) << uploaded.message();
      std::vector<std::pair<Vec3, Vec3>> rays;
      // Out to 200 m: past the far side of anything in the scenes.
      for (const Vec3& d : directions) rays.emplace_back(centre, centre + 200.0 * d);
      const std::vector<uint8_t> classes = classify(own.scene(), rays);
      EXPECT_EQ(std::count(classes.begin(), classes.end(), uint8_t{CT_RAY_COLLIDED}), 6)
          << inst.name;
    }
  }
}

// The parity test against shapes whose inside is known exactly: a rotated, stretched box
// and a sphere (points within 2 % of the sphere's surface are skipped: the tessellation
// lies between the inscribed and the true sphere there).
TEST(PointInMesh, MatchesShapesWhoseInsideIsKnown) {
  SceneGeometry geometry;
  geometry.meshes.resize(2);
  geometry.meshes[0].data = makeUnitBox();
  geometry.meshes[1].data = makeUnitSphere(48, 24);
  for (GeometryMesh& mesh : geometry.meshes) mesh.localBounds = mesh.data.bounds();
  geometry.instances.resize(2);
  geometry.instances[1].mesh = 1;
  const Vec3 boxSize(2.0, 0.5, 1.0), boxRotation(10, 35, -20), sphereCentre(5, 1, 0);
  geometry.setTransform(0, objectTransform(Vec3::Zero(), boxRotation, boxSize));
  geometry.setTransform(1, objectTransform(sphereCentre, Vec3(0, 17, 0), Vec3::Constant(3.0)));
  const Eigen::Matrix3d toBoxFrame = rotationFromDegrees(boxRotation).transpose();
  uint64_t state = 12345;
  auto uniform = [&state](double low, double high) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return low + (high - low) * static_cast<double>(state >> 11) / 9007199254740992.0;
  };
  int disagreements = 0, checked = 0;
  for (int i = 0; i < 4000; ++i) {
    const Vec3 p(uniform(-1.5, 1.5), uniform(-1.5, 1.5), uniform(-1.5, 1.5));
    const Vec3 local = toBoxFrame * p;
    const bool inBox =
        std::abs(local.x()) < 1.0 && std::abs(local.y()) < 0.25 && std::abs(local.z()) < 0.5;
    disagreements += (findInstanceContaining(geometry, p) == 0) != inBox;
    const Vec3 q = sphereCentre + Vec3(uniform(-2, 2), uniform(-2, 2), uniform(-2, 2));
    const double r = (q - sphereCentre).norm();
    if (r > 1.5 * 0.98 && r < 1.5) continue;
    disagreements += (findInstanceContaining(geometry, q) == 1) != (r < 1.5);
    ++checked;
  }
  EXPECT_EQ(disagreements, 0);
  EXPECT_GT(checked, 3000);
  // A mirrored instance is still solid inside and empty outside.
  geometry.setTransform(0, objectTransform(Vec3::Zero(), Vec3::Zero(), Vec3(-1, 1, 1)));
  EXPECT_EQ(findInstanceContaining(geometry, Vec3(0.2, 0.1, -0.3)), 0);
  EXPECT_EQ(findInstanceContaining(geometry, Vec3(0.6, 0.1, -0.3)), -1);
}

// ---- Loader errors --------------------------------------------------------------------

const char* const kMinimalScene = R"({
  "format": "cinetrack-scene",
  "version": 1,
  "name": "minimal",
  "duration_s": 10,
  "objects": [
    {"name": "floor", "shape": "box", "position": [0, -0.5, 0], "size": [20, 1, 20]}
  ],
  "target": {"speed": 1.0, "waypoints": [[0, 0, 0], [0, 0, -5]]}
})";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The error of parsing text as "broken.json", which must fail.
std::string parseError(const std::string& text) {
  Result<SceneDescription> scene = parseScene(text, "broken.json");
  EXPECT_FALSE(scene) << "parsed:\n" << text;
  if (scene) return "";
  EXPECT_EQ(scene.error().rfind("broken.json: ", 0), 0u) << scene.error();
  return scene.error();
}

TEST(SceneLoader, TheMinimalSceneParses) {
  Result<SceneDescription> scene = parseScene(kMinimalScene, "minimal.json");
  ASSERT_TRUE(scene) << scene.error();
  EXPECT_EQ(scene->objects.size(), 1u);
  EXPECT_EQ(scene->objects[0].size, Vec3(20, 1, 20));
  EXPECT_EQ(scene->target.waypoints.size(), 2u);
  EXPECT_FALSE(scene->cameraPosition);
}

TEST(SceneLoader, BadJsonSyntaxGivesLineAndColumn) {
  // A missing comma after "name" on line 4.
  const std::string error =
      parseError(replaced(kMinimalScene, R"("name": "minimal",)", R"("name": "minimal")"));
  EXPECT_NE(error.find("malformed JSON"), std::string::npos) << error;
  EXPECT_NE(error.find("line 5, column"), std::string::npos) << error;
  const std::string empty = parseError("");
  EXPECT_NE(empty.find("line 1, column 1"), std::string::npos) << empty;
}

TEST(SceneLoader, UnknownKeyIsNamedWithItsPath) {
  const std::string error =
      parseError(replaced(kMinimalScene, R"("size": [20, 1, 20])", R"("sise": [20, 1, 20])"));
  EXPECT_NE(error.find("objects[0].sise: unknown key"), std::string::npos) << error;
  EXPECT_NE(error.find("did you mean \"size\""), std::string::npos) << error;
  const std::string top = parseError(
      replaced(kMinimalScene, R"("duration_s": 10,)", R"("duration_s": 10, "colour": 1,)"));
  EXPECT_NE(top.find("broken.json: colour: unknown key"), std::string::npos) << top;
  // A key of another shape is refused too.
  const std::string shapeKey = parseError(
      replaced(kMinimalScene, R"("size": [20, 1, 20])", R"("size": [20, 1, 20], "radius": 2)"));
  EXPECT_NE(shapeKey.find("objects[0].radius: not a key of a box"), std::string::npos) << shapeKey;
}

TEST(SceneLoader, WrongTypeIsNamed) {
  const std::string error =
      parseError(replaced(kMinimalScene, R"("speed": 1.0)", R"("speed": "fast")"));
  EXPECT_NE(error.find("target.speed: must be a number, got string"), std::string::npos) << error;
  const std::string vector = parseError(
      replaced(kMinimalScene, R"("position": [0, -0.5, 0])", R"("position": [0, -0.5])"));
  EXPECT_NE(vector.find("objects[0].position: must be an array of 3 numbers"), std::string::npos)
      << vector;
  const std::string element =
      parseError(replaced(kMinimalScene, R"([0, 0, -5])", R"([0, true, -5])"));
  EXPECT_NE(element.find("target.waypoints[1][1]: must be a number, got boolean"),
            std::string::npos)
      << element;
}

TEST(SceneLoader, MissingRequiredKeyIsNamed) {
  const std::string error =
      parseError(replaced(kMinimalScene, R"("position": [0, -0.5, 0], )", ""));
  EXPECT_NE(error.find("objects[0].position: missing"), std::string::npos) << error;
  const std::string path = parseError(replaced(
      kMinimalScene, R"("speed": 1.0, "waypoints": [[0, 0, 0], [0, 0, -5]])", R"("speed": 1.0)"));
  EXPECT_NE(path.find("target.waypoints: missing"), std::string::npos) << path;
}

TEST(SceneLoader, OutOfRangeValuesAreNamed) {
  const std::string size = parseError(replaced(kMinimalScene, "[20, 1, 20]", "[20, -1, 20]"));
  EXPECT_NE(size.find("objects[0].size[1]: must be > 0"), std::string::npos) << size;
  const std::string colour = parseError(replaced(kMinimalScene, R"("size": [20, 1, 20])",
                                                 R"("size": [20, 1, 20], "color": [0.5, 2, 0])"));
  EXPECT_NE(colour.find("objects[0].color[1]: must be in [0, 1], got 2"), std::string::npos)
      << colour;
  const std::string shape =
      parseError(replaced(kMinimalScene, R"("shape": "box")", R"("shape": "cube")"));
  EXPECT_NE(shape.find("objects[0].shape: must be one of"), std::string::npos) << shape;
  const std::string version =
      parseError(replaced(kMinimalScene, R"("version": 1)", R"("version": 2)"));
  EXPECT_NE(version.find("version: must be an integer in [1, 1]"), std::string::npos) << version;
  const std::string one =
      parseError(replaced(kMinimalScene, "[[0, 0, 0], [0, 0, -5]]", "[[0, 0, 0]]"));
  EXPECT_NE(one.find("target.waypoints: needs at least 2 waypoints"), std::string::npos) << one;
  const std::string same =
      parseError(replaced(kMinimalScene, "[[0, 0, 0], [0, 0, -5]]", "[[0, 0, 0], [0, 1, 0]]"));
  EXPECT_NE(same.find("target.waypoints[1]: must be at least 1 mm"), std::string::npos) << same;
  const std::string lastWait = parseError(
      replaced(kMinimalScene, "[0, 0, -5]]", R"({"position": [0, 0, -5], "wait_s": 2}])"));
  EXPECT_NE(lastWait.find("target.waypoints[1].wait_s: not used on the last waypoint"),
            std::string::npos)
      << lastWait;
  // 5 m at 1 m/s does not fit in 4 s.
  const std::string longPath =
      parseError(replaced(kMinimalScene, R"("duration_s": 10)", R"("duration_s": 4)"));
  EXPECT_NE(longPath.find("duration_s: the target's path takes 5 s"), std::string::npos)
      << longPath;
}

TEST(SceneLoader, DuplicateKeysAndNamesAreRefused) {
  const std::string key =
      parseError(replaced(kMinimalScene, R"("speed": 1.0)", R"("speed": 1.0, "speed": 2.0)"));
  EXPECT_NE(key.find("target.speed: duplicate key"), std::string::npos) << key;
  const std::string name = parseError(replaced(
      kMinimalScene, R"("size": [20, 1, 20]})",
      R"("size": [20, 1, 20]}, {"name": "floor", "shape": "sphere", "position": [5, 1, 5], "radius": 1})"));
  EXPECT_NE(name.find("objects[1].name: \"floor\" is already the name of objects[0]"),
            std::string::npos)
      << name;
}

TEST(SceneLoader, SlidingObjectNeedsTheDynamicSection) {
  const std::string error = parseError(replaced(
      kMinimalScene, R"("size": [20, 1, 20]})",
      R"("size": [20, 1, 20]}, {"shape": "box", "position": [5, 1, 5], "size": 1, "slide": {"axis": [1, 0, 0], "range": [-2, 2], "speed": [1, 2]}})"));
  EXPECT_NE(error.find("objects[1].slide: needs the scene's \"dynamic\" section"),
            std::string::npos)
      << error;
}

TEST(SceneLoader, MissingFileIsNamed) {
  Result<SceneDescription> scene = readSceneFile("/nonexistent/nowhere.json");
  ASSERT_FALSE(scene);
  EXPECT_NE(scene.error().find("/nonexistent/nowhere.json: cannot open"), std::string::npos)
      << scene.error();
}

// A scratch folder for files written by a test, removed after it.
class ScratchFolder {
 public:
  ScratchFolder() {
    path_ =
        std::filesystem::temp_directory_path() /
        ("cinetrack_scenes_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::create_directories(path_);
  }
  ~ScratchFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const std::string file = (path_ / name).string();
    std::ofstream(file) << text;
    return file;
  }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

const char* const kTetrahedronObj =
    "# a closed tetrahedron, counter-clockwise seen from outside\n"
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "vn 0 0 1\n"
    "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

TEST(SceneLoader, ObjMeshesLoadRelativeToTheSceneFile) {
  ScratchFolder folder;
  folder.write("tetra.obj", kTetrahedronObj);
  const std::string scenePath = folder.write(
      "with_mesh.json",
      replaced(
          kMinimalScene, R"("size": [20, 1, 20]})",
          R"("size": [20, 1, 20]}, {"name": "tetra", "shape": "mesh", "file": "tetra.obj", "position": [3, 0, 3], "scale": 2})"));
  CtWorld world;
  Result<LoadedScene> scene = loadSceneFile(scenePath, world.scene());
  ASSERT_TRUE(scene) << scene.error();
  ASSERT_EQ(scene->geometry.instances.size(), 2u);
  const GeometryInstance& tetra = scene->geometry.instances[1];
  EXPECT_EQ(scene->geometry.meshes[tetra.mesh].data.triangleCount(), 4u);
  // Scaled by 2 and moved: (3.3, 0.3, 3.3) is inside, (4.1, 0.1, 4.1) is not.
  EXPECT_EQ(findInstanceContaining(scene->geometry, Vec3(3.3, 0.3, 3.3)), 1);
  EXPECT_EQ(findInstanceContaining(scene->geometry, Vec3(4.1, 0.1, 4.1)), -1);
}

// The OBJ corners and polygons the hand-written reader took, read through assimp: a cube
// of quads with "v//vn" and "v/vt/vn" corners and negative indices gives the 12 triangles
// and the bounds that reader gave (each polygon fanned into n - 2 triangles).
const char* const kQuadCubeObj =
    "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
    "vt 0 0\nvn 0 0 1\n"
    "f 1//1 4//1 3//1 2//1\nf 5/1/1 6/1/1 7/1/1 8/1/1\n"
    "f -8 -7 -3 -4\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

TEST(MeshFile, ObjFilesReadAsTheOldReaderReadThem) {
  ScratchFolder folder;
  Result<MeshData> tetra = readMeshFile(folder.write("tetra.obj", kTetrahedronObj));
  ASSERT_TRUE(tetra) << tetra.error();
  EXPECT_EQ(tetra->triangleCount(), 4u);
  EXPECT_EQ(tetra->bounds().min, Vec3(0, 0, 0));
  EXPECT_EQ(tetra->bounds().max, Vec3(1, 1, 1));
  EXPECT_TRUE(checkClosedAndOutward(tetra.value()));
  Result<MeshData> cube = readMeshFile(folder.write("cube.obj", kQuadCubeObj));
  ASSERT_TRUE(cube) << cube.error();
  EXPECT_EQ(cube->triangleCount(), 12u);
  EXPECT_EQ(cube->bounds().min, Vec3(-1, -1, -1));
  EXPECT_EQ(cube->bounds().max, Vec3(1, 1, 1));
  EXPECT_NEAR(cube->signedVolume6(), 48.0, 1e-12);
  EXPECT_TRUE(checkClosedAndOutward(cube.value()));
}

// FBX (ASCII) and binary glTF as assimp's own exporter writes them from the cube: the same
// 12 triangles, bounds and enclosed volume. (Binary FBX written by assimp 5.2's exporter is
// not read back by its importer, a known fault of that exporter; files from modelling
// tools are.)
TEST(MeshFile, FbxAndGlbReadLikeTheObj) {
  ScratchFolder folder;
  const std::string obj = folder.write("cube.obj", kQuadCubeObj);
  Assimp::Importer importer;
  const aiScene* cube = importer.ReadFile(obj, 0);
  ASSERT_NE(cube, nullptr) << importer.GetErrorString();
  Assimp::Exporter exporter;
  for (const auto& [format, extension] :
       {std::pair<const char*, const char*>{"fbxa", ".fbx"}, {"glb2", ".glb"}}) {
    SCOPED_TRACE(format);
    const std::string file = folder.write(std::string("cube") + extension, "");
    ASSERT_EQ(exporter.Export(cube, format, file), AI_SUCCESS) << exporter.GetErrorString();
    Result<MeshData> read = readMeshFile(file);
    ASSERT_TRUE(read) << read.error();
    EXPECT_EQ(read->triangleCount(), 12u);
    EXPECT_LT((read->bounds().min - Vec3(-1, -1, -1)).norm(), 1e-6);
    EXPECT_LT((read->bounds().max - Vec3(1, 1, 1)).norm(), 1e-6);
    EXPECT_NEAR(read->signedVolume6(), 48.0, 1e-5);
    EXPECT_TRUE(checkClosedAndOutward(read.value()));
  }
}

TEST(MeshFile, GltfFromTheHardScenesReads) {
  // The chase scene's bus, written by samples/scenes/hard/generate.py: 16 triangles, 2.5 m
  // wide, 3.2 m high, 11 m long, closed and wound outward.
  Result<MeshData> bus = readMeshFile(std::string(CINETRACK_SAMPLE_SCENES_DIR) + "/hard/bus.gltf");
  ASSERT_TRUE(bus) << bus.error();
  EXPECT_EQ(bus->triangleCount(), 16u);
  EXPECT_NEAR((bus->bounds().min - Vec3(-1.25, 0, -5.5)).norm(), 0, 1e-6);
  EXPECT_NEAR((bus->bounds().max - Vec3(1.25, 3.2, 5.5)).norm(), 0, 1e-6);
  EXPECT_TRUE(checkClosedAndOutward(bus.value()));
}

TEST(MeshFile, BadMeshFilesAreNamed) {
  ScratchFolder folder;
  Result<MeshData> missing = readMeshFile(folder.write("dir_only", "") + ".nothing");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("cannot open"), std::string::npos) << missing.error();
  // An index past the vertices, and a file of lines only: refused, naming the file.
  const std::string badIndex = folder.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
  Result<MeshData> bad = readMeshFile(badIndex);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().rfind(badIndex + ": ", 0), 0u) << bad.error();
  const std::string linesOnly = folder.write("lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2 3\n");
  Result<MeshData> lines = readMeshFile(linesOnly);
  ASSERT_FALSE(lines);
  EXPECT_EQ(lines.error().rfind(linesOnly + ": ", 0), 0u) << lines.error();

  // An open mesh in a scene is refused, naming the scene, the key and the file.
  folder.write("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string scenePath = folder.write(
      "open.json",
      replaced(
          kMinimalScene, R"("size": [20, 1, 20]})",
          R"("size": [20, 1, 20]}, {"shape": "mesh", "file": "open.obj", "position": [3, 0, 3]})"));
  CtWorld world;
  Result<LoadedScene> scene = loadSceneFile(scenePath, world.scene());
  ASSERT_FALSE(scene);
  EXPECT_NE(scene.error().find("open.json: objects[1].file: "), std::string::npos) << scene.error();
  EXPECT_NE(scene.error().find("not closed"), std::string::npos) << scene.error();
}

// The shipped scenes' triangles, pinned: instances, triangles, distinct meshes and the
// bounds of everything, as the loader gave them before meshes were read through assimp
// (the shipped scenes are built from primitives; nothing may change them).
TEST(SceneFiles, ShippedScenesLoadAsBefore) {
  struct Expected {
    const char* name;
    size_t instances, triangles, meshes;
    Vec3 min, max;
  };
  const Expected expected[] = {
      {"toy_maze", 24, 368, 3, Vec3(-15, -0.5, -70), Vec3(25, 4.3, 10)},
      {"columns_gate", 86, 7920, 2, Vec3(-20, -0.5, -45), Vec3(20, 5, 20)},
      {"spheres", 99, 35212, 3, Vec3(-20, -0.692, -45), Vec3(20, 5.474, 20)},
      {"dynamic", 42, 504, 1, Vec3(-20, -0.5, -45), Vec3(20, 11.651542, 15)},
  };
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.name);
    CtWorld world;
    const LoadedScene scene = loadOrFail(e.name, world);
    Aabb all;
    for (size_t i = 0; i < scene.geometry.instances.size(); ++i) {
      const Aabb b = scene.geometry.worldBounds(i);
      all.extend(b.min);
      all.extend(b.max);
    }
    EXPECT_EQ(scene.geometry.instances.size(), e.instances);
    EXPECT_EQ(scene.geometry.triangleCount(), e.triangles);
    EXPECT_EQ(scene.geometry.meshes.size(), e.meshes);
    EXPECT_LT((all.min - e.min).norm(), 1e-6) << all.min.transpose();
    EXPECT_LT((all.max - e.max).norm(), 1e-6) << all.max.transpose();
  }
}

// ---- Path movers ----------------------------------------------------------------------

TEST(PathMover, FollowsItsLegsWaitsAndModes) {
  PathMotion motion;
  motion.speed = 2.0;
  PathLeg a, b, c;
  b.offset = Vec3(4, 0, 0);
  b.waitS = 1.0;
  b.speed = 1.0;
  c.offset = Vec3(4, 0, 3);
  motion.waypoints = {a, b, c};
  // Once: 2 s to b at 2 m/s, 1 s there, 3 s to c at b's 1 m/s, then stands at c.
  motion.mode = PathMode::Once;
  Result<PathRoute> once = PathRoute::build(motion);
  ASSERT_TRUE(once) << once.error();
  EXPECT_DOUBLE_EQ(once->cycleSeconds(), 6.0);
  EXPECT_LT((once->offsetAt(1.0) - Vec3(2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((once->velocityAt(1.0) - Vec3(2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((once->offsetAt(2.5) - Vec3(4, 0, 0)).norm(), 1e-12);
  EXPECT_EQ(once->velocityAt(2.5), Vec3::Zero());
  EXPECT_LT((once->offsetAt(4.0) - Vec3(4, 0, 1)).norm(), 1e-12);
  EXPECT_LT((once->velocityAt(4.0) - Vec3(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((once->offsetAt(60.0) - Vec3(4, 0, 3)).norm(), 1e-12);
  EXPECT_EQ(once->velocityAt(60.0), Vec3::Zero());
  // Loop: back from c to a at c's speed (inherited 1 m/s, 5 m), then again.
  motion.mode = PathMode::Loop;
  Result<PathRoute> loop = PathRoute::build(motion);
  ASSERT_TRUE(loop);
  EXPECT_DOUBLE_EQ(loop->cycleSeconds(), 11.0);
  EXPECT_LT((loop->offsetAt(8.5) - Vec3(2, 0, 1.5)).norm(), 1e-12);
  EXPECT_LT((loop->offsetAt(12.0) - Vec3(2, 0, 0)).norm(), 1e-12);
  // Ping-pong: c to b at 1 m/s, 1 s at b, b to a at 2 m/s: 12 s a cycle.
  motion.mode = PathMode::PingPong;
  Result<PathRoute> pingPong = PathRoute::build(motion);
  ASSERT_TRUE(pingPong);
  EXPECT_DOUBLE_EQ(pingPong->cycleSeconds(), 12.0);
  EXPECT_LT((pingPong->offsetAt(7.0) - Vec3(4, 0, 2)).norm(), 1e-12);
  EXPECT_LT((pingPong->velocityAt(7.0) - Vec3(0, 0, -1)).norm(), 1e-12);
  EXPECT_LT((pingPong->offsetAt(11.0) - Vec3(2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((pingPong->offsetAt(12.0 + 1.0) - Vec3(2, 0, 0)).norm(), 1e-12);
  // A start interval is drawn from the seed, the same for the same seed and object.
  motion.startMinS = 0;
  motion.startMaxS = 10;
  const double first = pathStartSeconds(motion, 7, 3);
  EXPECT_EQ(first, pathStartSeconds(motion, 7, 3));
  EXPECT_NE(first, pathStartSeconds(motion, 8, 3));
  EXPECT_NE(first, pathStartSeconds(motion, 7, 4));
  EXPECT_GE(first, 0);
  EXPECT_LT(first, 10);
}

const char* const kMoverScene = R"({
  "format": "cinetrack-scene", "version": 1, "name": "mover", "duration_s": 10,
  "objects": [
    {"name": "floor", "shape": "box", "position": [0, -0.5, 0], "size": [40, 1, 40]},
    {"name": "walker", "shape": "box", "position": [0, 0.9, 5], "size": [0.5, 1.8, 0.5],
     "path": {"speed": 1.5, "mode": "ping_pong",
              "waypoints": [[-3, 0, 0], {"position": [3, 0, 0], "wait_s": 0.5}]}}
  ],
  "target": {"speed": 1.0, "waypoints": [[0, 0, 0], [0, 0, -5]]},
  "dynamic": {"seed": 3}
})";

TEST(SceneLoader, PathMoversParseAndNameTheirErrors) {
  Result<SceneDescription> scene = parseScene(kMoverScene, "mover.json");
  ASSERT_TRUE(scene) << scene.error();
  ASSERT_TRUE(scene->objects[1].path);
  EXPECT_TRUE(scene->isDynamic());
  EXPECT_EQ(scene->objects[1].path->mode, PathMode::PingPong);
  EXPECT_EQ(scene->objects[1].path->waypoints[1].waitS, 0.5);
  EXPECT_FALSE(scene->target.passesThroughGeometry);

  const std::string path = R"("path": {"speed": 1.5, "mode": "ping_pong",)";
  EXPECT_NE(parseError(replaced(kMoverScene, path, R"("path": {"speed": 1.5, "mode": "zigzag",)"))
                .find("objects[1].path.mode: must be one of loop, ping_pong, once"),
            std::string::npos);
  EXPECT_NE(parseError(replaced(kMoverScene, path, R"("path": {"speed": 0, "mode": "loop",)"))
                .find("objects[1].path.speed: must be > 0"),
            std::string::npos);
  EXPECT_NE(parseError(replaced(kMoverScene, path, R"("path": {"sped": 1, "mode": "loop",)"))
                .find("objects[1].path.sped: unknown key (did you mean \"speed\"?)"),
            std::string::npos);
  EXPECT_NE(parseError(replaced(kMoverScene, R"({"position": [3, 0, 0], "wait_s": 0.5})",
                                R"({"position": [-3, 0, 0], "wait_s": 0.5})"))
                .find("objects[1].path.waypoints[1]: must be at least 1 mm from waypoints[0]"),
            std::string::npos);
  EXPECT_NE(parseError(replaced(kMoverScene, path,
                                R"("path": {"speed": 1, "start_s": [4, 2], "mode": "loop",)"))
                .find("objects[1].path.start_s[1]: must be >= the minimum 4"),
            std::string::npos);
  EXPECT_NE(
      parseError(
          replaced(kMoverScene, path,
                   R"("slide": {"axis": [1, 0, 0], "range": [-1, 1], "speed": [1, 1]},)" + path))
          .find("objects[1].path: an object either slides or follows a path"),
      std::string::npos);
  EXPECT_NE(parseError(replaced(kMoverScene, R"(,
  "dynamic": {"seed": 3})",
                                ""))
                .find("objects[1].path: needs the scene's \"dynamic\" section"),
            std::string::npos);
  EXPECT_NE(parseError(replaced(kMoverScene, R"("speed": 1.0, "waypoints")",
                                R"("speed": 1.0, "passes_through_geometry": 1, "waypoints")"))
                .find("target.passes_through_geometry: must be true or false"),
            std::string::npos);
  Result<SceneDescription> marked =
      parseScene(replaced(kMoverScene, R"("speed": 1.0, "waypoints")",
                          R"("speed": 1.0, "passes_through_geometry": true, "waypoints")"),
                 "marked.json");
  ASSERT_TRUE(marked) << marked.error();
  EXPECT_TRUE(marked->target.passesThroughGeometry);
}

TEST(DynamicScene, PathMoversMoveAndPublishTheirVelocities) {
  CtWorld world;
  Result<SceneDescription> description = parseScene(kMoverScene, "mover.json");
  ASSERT_TRUE(description) << description.error();
  Result<SceneGeometry> geometry = buildSceneGeometry(description.value());
  ASSERT_TRUE(geometry) << geometry.error();
  ASSERT_TRUE(uploadSceneGeometry(geometry.value(), world.scene()));
  LoadedScene scene{description.value(), geometry.value()};
  ASSERT_EQ(scene.geometry.instances[1].role, InstanceRole::PathMover);
  // Placed at its route's start before any step.
  EXPECT_LT(
      (scene.geometry.instances[1].transform.topRightCorner<3, 1>() - Vec3(-3, 0.9, 5)).norm(),
      1e-12);
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene);
  ASSERT_TRUE(simulation) << simulation.error();
  ASSERT_TRUE(simulation.value()->hasMotion());
  for (int f = 0; f < 60; ++f) ASSERT_TRUE(simulation.value()->advance(1.0 / 60.0));
  ASSERT_TRUE(simulation.value()->publish(scene.geometry, world.scene()));
  // One second at 1.5 m/s along +x from x = -3.
  const std::vector<DynamicSimulation::Pose> poses = simulation.value()->poses();
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_LT((poses[0].transform.topRightCorner<3, 1>() - Vec3(-1.5, 0.9, 5)).norm(), 1e-9);
  EXPECT_LT((poses[0].linearVelocity - Vec3(1.5, 0, 0)).norm(), 1e-12);
  // The rays see it where it went: a ray across z = 5 at x = -1.5 is blocked, at x = -3 not.
  const std::vector<uint8_t> classes = classify(
      world.scene(), {{Vec3(-1.5, 1, 0), Vec3(-1.5, 1, 10)}, {Vec3(-3, 1, 0), Vec3(-3, 1, 10)}});
  EXPECT_NE(classes[0], CT_RAY_VISIBLE);
  EXPECT_EQ(classes[1], CT_RAY_VISIBLE);
  // Its wait at x = 3: from 4 s to 4.5 s it stands, with no velocity.
  for (int f = 0; f < 195; ++f) ASSERT_TRUE(simulation.value()->advance(1.0 / 60.0));
  EXPECT_LT(
      (simulation.value()->poses()[0].transform.topRightCorner<3, 1>() - Vec3(3, 0.9, 5)).norm(),
      1e-9);
  EXPECT_EQ(simulation.value()->poses()[0].linearVelocity, Vec3::Zero());
}

// ---- The dynamic scene ----------------------------------------------------------------

struct DynamicRun {
  std::vector<DynamicSimulation::Pose> poses;
  uint64_t throws = 0;
};

DynamicRun simulate(const LoadedScene& scene, double frameDt, double seconds) {
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene);
  EXPECT_TRUE(simulation) << simulation.error();
  if (!simulation) return {};
  DynamicSimulation& sim = *simulation.value();
  const int frames = static_cast<int>(std::lround(seconds / frameDt));
  for (int f = 0; f < frames; ++f) {
    const Status s = sim.advance(frameDt);
    EXPECT_TRUE(s) << s.message();
  }
  EXPECT_NEAR(sim.time(), seconds, 1e-9);
  return {sim.poses(), sim.throwCount()};
}

bool bitIdentical(const std::vector<DynamicSimulation::Pose>& a,
                  const std::vector<DynamicSimulation::Pose>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i].instance != b[i].instance ||
        std::memcmp(a[i].transform.data(), b[i].transform.data(), 16 * sizeof(double)) != 0)
      return false;
  return true;
}

TEST(DynamicScene, SameSeedGivesBitIdenticalTransforms) {
  CtWorld world;
  const LoadedScene scene = loadOrFail("dynamic", world);
  const double seconds = 12.0;
  const DynamicRun first = simulate(scene, 1.0 / 60.0, seconds);
  const DynamicRun second = simulate(scene, 1.0 / 60.0, seconds);
  ASSERT_FALSE(first.poses.empty());
  EXPECT_TRUE(bitIdentical(first.poses, second.poses));
  EXPECT_EQ(first.throws, second.throws);

  // Things did move: every box was thrown at least once more (lifetimes are 4 to 10 s),
  // and the wall left its start.
  const int boxes = scene.description.dynamic->boxes[0].count;
  EXPECT_GE(first.throws, static_cast<uint64_t>(2 * boxes));
  for (const DynamicSimulation::Pose& pose : first.poses) {
    const GeometryInstance& inst = scene.geometry.instances[pose.instance];
    if (inst.role == InstanceRole::Sliding) {
      EXPECT_GT((pose.transform.col(3) - inst.transform.col(3)).norm(), 0.1)
          << "the wall did not slide";
    }
    EXPECT_TRUE(pose.transform.allFinite()) << inst.name;
  }
  // Some boxes are at rest on the floor or rolling on it by now, none below it.
  int onTheFloor = 0;
  for (const DynamicSimulation::Pose& pose : first.poses) {
    if (scene.geometry.instances[pose.instance].role != InstanceRole::FallingBox) continue;
    const double y = pose.transform(1, 3);
    onTheFloor += y < 1.0;
    EXPECT_GT(y, 0.0) << "a box sank into the floor";
  }
  EXPECT_GT(onTheFloor, 0);
}

TEST(DynamicScene, AnotherSeedGivesAnotherMotion) {
  CtWorld world;
  LoadedScene scene = loadOrFail("dynamic", world);
  const DynamicRun first = simulate(scene, 1.0 / 60.0, 3.0);
  scene.description.dynamic->seed += 1;
  const DynamicRun other = simulate(scene, 1.0 / 60.0, 3.0);
  EXPECT_FALSE(bitIdentical(first.poses, other.poses));
}

// The physics runs at its own fixed step whatever the frame rate, so 30 Hz and 60 Hz
// frames see the same motion at the times they share.
TEST(DynamicScene, FrameRateDoesNotChangeTheMotion) {
  CtWorld world;
  const LoadedScene scene = loadOrFail("dynamic", world);
  EXPECT_TRUE(
      bitIdentical(simulate(scene, 1.0 / 60.0, 5.0).poses, simulate(scene, 1.0 / 30.0, 5.0).poses));
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene);
  ASSERT_TRUE(simulation);
  EXPECT_FALSE(simulation.value()->advance(1.0 / 50.0)) << "2.4 physics steps must be refused";
}

TEST(DynamicScene, PublishedTransformsReachTheRays) {
  CtWorld world;
  LoadedScene scene = loadOrFail("dynamic", world);
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene);
  ASSERT_TRUE(simulation) << simulation.error();
  DynamicSimulation& sim = *simulation.value();
  for (int f = 0; f < 240; ++f) ASSERT_TRUE(sim.advance(1.0 / 60.0));
  const Status published = sim.publish(scene.geometry, world.scene());
  ASSERT_TRUE(published) << published.message();
  // The scene's rays now see each moving instance where the simulation put it: from its
  // centre, rays leave through back faces.
  std::vector<std::pair<Vec3, Vec3>> rays;
  std::vector<size_t> moving;
  for (const DynamicSimulation::Pose& pose : sim.poses()) {
    EXPECT_EQ(scene.geometry.instances[pose.instance].transform, pose.transform);
    const Vec3 centre = pose.transform.col(3).head<3>();
    rays.emplace_back(centre, centre + Vec3(0, 50, 0));
    moving.push_back(pose.instance);
  }
  const std::vector<uint8_t> classes = classify(world.scene(), rays);
  int collided = 0;
  for (uint8_t c : classes) collided += c == CT_RAY_COLLIDED;
  // Boxes may overlap a little at a contact, which can turn one ray into a front hit on
  // the neighbour first; nearly all must read as inside.
  EXPECT_GE(collided, static_cast<int>(classes.size()) - 2) << collided << " of " << classes.size();
}

// The target walks the scene's path through the falling boxes. Without a body, boxes that
// land on the path end up around the target sphere; with the avatar body they are pushed
// aside. Counts the frames in which a point of the sphere, 5 cm inside its surface (room
// for Bullet's contact margin), lies inside a box. Also returns the final poses.
struct AvatarRun {
  int buriedFrames = 0;
  std::vector<DynamicSimulation::Pose> poses;
};

AvatarRun walkThroughBoxes(LoadedScene& scene, bool withBody, double seconds) {
  constexpr double kRadius = 0.4, kCentreHeight = 1.2, kTolerance = 0.05;
  Result<TargetDriver> driver = TargetDriver::create(scene.description.target, 1.0 / 60.0);
  EXPECT_TRUE(driver) << driver.error();
  if (!driver) return {};
  std::optional<DynamicSimulation::AvatarBody> body;
  if (withBody)
    body = DynamicSimulation::AvatarBody{kRadius, kCentreHeight, toVec3(driver->state().position)};
  Result<std::unique_ptr<DynamicSimulation>> simulation = DynamicSimulation::create(scene, body);
  EXPECT_TRUE(simulation) << simulation.error();
  if (!simulation) return {};
  DynamicSimulation& sim = *simulation.value();
  const Vec3 probes[] = {{0, 0, 0},  {1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                         {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  AvatarRun run;
  const int frames = static_cast<int>(std::lround(seconds * 60.0));
  for (int f = 0; f < frames; ++f) {
    const Vec3 feet = toVec3(driver->step().position);
    sim.moveAvatarTo(feet);
    EXPECT_TRUE(sim.advance(1.0 / 60.0));
    for (const DynamicSimulation::Pose& pose : sim.poses())
      scene.geometry.setTransform(pose.instance, pose.transform);
    const Vec3 centre = feet + Vec3(0, kCentreHeight, 0);
    bool buried = false;
    for (const Vec3& u : probes)
      buried = buried || findInstanceContaining(scene.geometry, centre + (kRadius - kTolerance) * u,
                                                InstanceFilter::All) >= 0;
    run.buriedFrames += buried;
  }
  run.poses = sim.poses();
  return run;
}

TEST(DynamicScene, AvatarBodyPushesBoxesOutOfTheTargetSphere) {
  CtWorld world;
  LoadedScene scene = loadOrFail("dynamic", world);
  const double seconds = scene.description.durationS;
  // The case the body is for: without it this seed buries part of the sphere for seconds.
  const AvatarRun bodiless = walkThroughBoxes(scene, false, seconds);
  EXPECT_GT(bodiless.buriedFrames, 60);
  const AvatarRun first = walkThroughBoxes(scene, true, seconds);
  EXPECT_EQ(first.buriedFrames, 0);
  // Still a function of the seed and the path alone.
  const AvatarRun second = walkThroughBoxes(scene, true, seconds);
  EXPECT_TRUE(bitIdentical(first.poses, second.poses));
  EXPECT_FALSE(bitIdentical(first.poses, bodiless.poses));
}

TEST(DynamicScene, AvatarBodyNeedsARadius) {
  CtWorld world;
  const LoadedScene scene = loadOrFail("dynamic", world);
  const auto refused =
      DynamicSimulation::create(scene, DynamicSimulation::AvatarBody{0.0, 1.2, Vec3::Zero()});
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().find("avatar body needs a radius > 0"), std::string::npos)
      << refused.error();
}

// ---- The target driver ----------------------------------------------------------------

bool sameState(const ct_target_state& a, const ct_target_state& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(TargetDriver, ReplaysIdenticallyAndReachesThePathsEnd) {
  for (const char* name : kSceneNames) {
    SCOPED_TRACE(name);
    Result<SceneDescription> scene = readSceneFile(scenePath(name));
    ASSERT_TRUE(scene) << scene.error();
    Result<TargetDriver> first = TargetDriver::create(scene->target, 1.0 / 60.0);
    Result<TargetDriver> second = TargetDriver::create(scene->target, 1.0 / 60.0);
    ASSERT_TRUE(first && second);
    const int frames = static_cast<int>(std::ceil(scene->durationS * 60.0));
    bool identical = true;
    double fastest = 0;
    for (int f = 0; f < frames; ++f) {
      const ct_target_state previous = first->state();
      const ct_target_state& a = first->step();
      const ct_target_state& b = second->step();
      identical = identical && sameState(a, b);
      const double moved = (toVec3(a.position) - toVec3(previous.position)).norm() * 60.0;
      fastest = std::max(fastest, moved);
      ASSERT_TRUE(std::isfinite(a.yaw_rate));
    }
    EXPECT_TRUE(identical);
    EXPECT_TRUE(first->arrived());
    const Vec3 end = scene->target.waypoints.back().position;
    EXPECT_EQ(toVec3(first->state().position), end);
    EXPECT_EQ(toVec3(first->state().velocity), Vec3::Zero());
    EXPECT_EQ(first->state().behavior, TargetDriver::kBehaviorStanding);
    // Never faster than the path's fastest speed (frame to frame).
    EXPECT_LE(fastest, scene->target.speed * (1 + 1e-9));
  }
}

TEST(TargetDriver, SteersAlongThePathWithTheTurnRate) {
  TargetPath path;
  path.speed = 2.0;
  path.turnRadius = 1.0;
  // Along -Z, then a left turn (towards -X), a stop, and a right turn.
  path.waypoints = {{Vec3(0, 0, 0), {}, 0},
                    {Vec3(0, 0, -10), {}, 0},
                    {Vec3(-10, 0, -10), 1.0, 1.5},
                    {Vec3(-10, 0, -20), {}, 0}};
  Result<TargetDriver> driver = TargetDriver::create(path, 1.0 / 60.0);
  ASSERT_TRUE(driver) << driver.error();
  const TargetPathTimeline& timeline = driver->timeline();
  // Two straight 9 m stretches and a quarter circle of 1 m at 2 m/s, 1.5 s standing, 10 m at 1 m/s.
  const double quarter = 3.14159265358979323846 / 2;
  EXPECT_NEAR(timeline.duration(), (18 + quarter) / 2.0 + 1.5 + 10.0, 1e-9);
  double maxLeftTurn = 0, minYaw = 0;
  bool stood = false;
  while (!driver->arrived()) {
    const ct_target_state& s = driver->step();
    maxLeftTurn = std::max(maxLeftTurn, s.yaw_rate);
    minYaw = std::min(minYaw, s.yaw_rate);
    const double speed = toVec3(s.velocity).norm();
    if (s.behavior == TargetDriver::kBehaviorWalking) {
      EXPECT_TRUE(std::abs(speed - 2.0) < 1e-9 || std::abs(speed - 1.0) < 1e-9) << speed;
      EXPECT_EQ(toVec3(s.desired_velocity), toVec3(s.velocity));
    } else {
      stood = true;
      EXPECT_EQ(speed, 0.0);
    }
  }
  // The left turn at 2 m/s on a 1 m radius: +2 rad/s. The right turn is a stop and pivot.
  EXPECT_NEAR(maxLeftTurn, 2.0, 1e-9);
  EXPECT_EQ(minYaw, 0.0);
  EXPECT_TRUE(stood);
  // The rounded corner stays within the corner's inside: never past x = 0 or z = -10.
  for (double t = 0; t < timeline.duration(); t += 0.01) {
    const Vec3 p = timeline.sample(t).position;
    EXPECT_LE(p.x(), 1e-9);
    EXPECT_GE(p.z(), -20 - 1e-9);
    if (p.x() > -9) {
      EXPECT_GE(p.z(), -10 - 1e-9);
    }
  }
}

// ---- The path never passes through geometry --------------------------------------------

// Where a sliding object can ever be: its bounds at both ends of its range.
Aabb sweptBounds(const SceneDescription& description, const SceneGeometry& geometry,
                 size_t instance) {
  const SceneObject& object =
      description.objects[static_cast<size_t>(geometry.instances[instance].object)];
  SceneGeometry probe;
  probe.meshes = {geometry.meshes[geometry.instances[instance].mesh]};
  probe.instances = {geometry.instances[instance]};
  probe.instances[0].mesh = 0;
  Aabb swept;
  for (double offset : {object.slide->rangeMin, object.slide->rangeMax}) {
    probe.setTransform(0, objectTransform(object.position + object.slide->axis * offset,
                                          object.rotationDeg, object.size));
    const Aabb at = probe.worldBounds(0);
    swept.extend(at.min);
    swept.extend(at.max);
  }
  return swept;
}

TEST(ScenePaths, TargetNeverPassesThroughGeometry) {
  constexpr double kBodyHeight = 1.8;  // the Bullet predictor's capsule
  constexpr double kBodyRadius = 0.3;
  std::vector<std::string> names(std::begin(kSceneNames), std::end(kSceneNames));
  names.insert(names.end(), std::begin(kHardSceneNames), std::end(kHardSceneNames));
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    Result<SceneDescription> description = readSceneFile(scenePath(name));
    ASSERT_TRUE(description) << description.error();
    // A scene that means its path to meet geometry says so, and only it is let off.
    if (description->target.passesThroughGeometry) continue;
    Result<SceneGeometry> all = buildSceneGeometry(description.value());
    ASSERT_TRUE(all) << all.error();
    // Static geometry only: falling boxes may fall on the target, that is the point; where
    // sliding objects may go is checked with their swept bounds below.
    SceneGeometry geometry;
    geometry.meshes = all->meshes;
    std::vector<Aabb> sliderSweeps;
    for (size_t i = 0; i < all->instances.size(); ++i) {
      if (!all->instances[i].dynamic()) geometry.instances.push_back(all->instances[i]);
      if (all->instances[i].role == InstanceRole::Sliding)
        sliderSweeps.push_back(sweptBounds(description.value(), all.value(), i));
    }
    CtWorld world;
    const Status uploaded = uploadSceneGeometry(geometry, world.scene());
    ASSERT_TRUE(uploaded) << uploaded.message();

    // Path movers are checked where they are at each frame (their motion is a function of
    // time and the scene's seed), in a world of their own.
    Result<LoadedScene> moving = Status::failure("no movers");
    std::unique_ptr<DynamicSimulation> movers;
    CtWorld moverWorld;
    bool hasMovers = false;
    for (const GeometryInstance& instance : all->instances)
      hasMovers = hasMovers || instance.role == InstanceRole::PathMover;
    if (hasMovers) {
      moving = loadSceneFile(scenePath(name), moverWorld.scene());
      ASSERT_TRUE(moving) << moving.error();
      Result<std::unique_ptr<DynamicSimulation>> made = DynamicSimulation::create(moving.value());
      ASSERT_TRUE(made) << made.error();
      movers = std::move(made).value();
    }
    int insideMover = 0;

    Result<TargetDriver> driver = TargetDriver::create(description->target, 1.0 / 60.0);
    ASSERT_TRUE(driver);
    std::vector<std::pair<Vec3, Vec3>> rays;
    std::vector<double> rayTimes;
    Vec3 previous = toVec3(driver->state().position);
    int insideMesh = 0, insideSweep = 0;
    for (bool first = true; first || !driver->arrived(); first = false) {
      const Vec3 feet = toVec3((first ? driver->state() : driver->step()).position);
      const double t = driver->time();
      if (movers && !first) {
        ASSERT_TRUE(movers->advance(1.0 / 60.0));
        ASSERT_TRUE(movers->publish(moving->geometry, moverWorld.scene()));
      }
      if (movers)
        for (double height : {0.05, 0.9, 1.75})
          for (int k = 0; k < 9; ++k) {
            // The body's axis and 8 points on its skin.
            const double angle = k * 3.14159265358979323846 / 4;
            const Vec3 skin = k == 8
                                  ? Vec3(Vec3::Zero())
                                  : Vec3(kBodyRadius * Vec3(std::cos(angle), 0, std::sin(angle)));
            const int inside =
                findInstanceContaining(moving->geometry, feet + Vec3(0, height, 0) + skin);
            if (inside >= 0 && moving->geometry.instances[inside].role == InstanceRole::PathMover &&
                ++insideMover <= 5)
              ADD_FAILURE() << "at t = " << t << " s the target's body meets "
                            << moving->geometry.instances[inside].name;
          }
      // Nothing in the body's column, and the start of the column is not inside anything.
      rays.emplace_back(feet + Vec3(0, 0.05, 0), feet + Vec3(0, kBodyHeight, 0));
      // A capsule's width of room all around at knee, waist and head height.
      for (double height : {0.35, 1.0, 1.5})
        for (int k = 0; k < 8; ++k) {
          const double angle = k * 3.14159265358979323846 / 4;
          const Vec3 axis = feet + Vec3(0, height, 0);
          rays.emplace_back(axis, axis + kBodyRadius * Vec3(std::cos(angle), 0, std::sin(angle)));
        }
      // No wall between the last frame's position and this one.
      if (!first) rays.emplace_back(previous + Vec3(0, 1.0, 0), feet + Vec3(0, 1.0, 0));
      rayTimes.resize(rays.size(), t);
      for (double height : {0.05, 0.9, 1.75}) {
        const int inside = findInstanceContaining(geometry, feet + Vec3(0, height, 0));
        if (inside >= 0 && ++insideMesh <= 5)
          ADD_FAILURE() << "at t = " << t << " s the target's body is inside "
                        << geometry.instances[inside].name;
        for (const Aabb& sweep : sliderSweeps)
          if (sweep.contains(feet + Vec3(0, height, 0), kBodyRadius) && ++insideSweep <= 5)
            ADD_FAILURE() << "at t = " << t << " s the target is where the sliding wall can be";
      }
      previous = feet;
    }
    EXPECT_EQ(insideMesh, 0);
    EXPECT_EQ(insideSweep, 0);
    EXPECT_EQ(insideMover, 0);
    const std::vector<uint8_t> classes = classify(world.scene(), rays);
    int blocked = 0;
    for (size_t i = 0; i < classes.size(); ++i)
      if (classes[i] != CT_RAY_VISIBLE && ++blocked <= 5)
        ADD_FAILURE() << "at t = " << rayTimes[i] << " s a body ray from ("
                      << rays[i].first.transpose() << ") to (" << rays[i].second.transpose()
                      << ") is " << (classes[i] == CT_RAY_COLLIDED ? "collided" : "occluded");
    EXPECT_EQ(blocked, 0) << "of " << classes.size() << " rays";
  }
}

}  // namespace
}  // namespace ctsamples
