/* SPDX-License-Identifier: MIT */
#pragma once
// A scene file as read and validated by the loader (samples/scenes/README.md describes
// every key). Plain data: the loader fills it, the geometry builder, the target driver
// and the dynamic simulation read it.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ctsamples {

using Vec3 = Eigen::Vector3d;
using Color = std::array<float, 3>;  // linear RGB in [0, 1], for renderers only

enum class ShapeKind { Box, Sphere, Cylinder, Ramp, Mesh };

const char* shapeName(ShapeKind shape);

// A kinematic object that slides back and forth along an axis, at random from the
// scene's seed: it picks a goal offset in [rangeMin, rangeMax], slides there at a speed
// drawn in [speedMin, speedMax], rests for up to pauseMaxS, and picks again.
struct SlideMotion {
  Vec3 axis = Vec3::UnitX();  // unit, world space
  double rangeMin = 0;        // offsets from the object's position along axis, m; 0 in range
  double rangeMax = 0;
  double speedMin = 0;  // m/s, > 0
  double speedMax = 0;
  double pauseMaxS = 0;
};

// A kinematic object that follows a route of waypoints (people in a crowd, a bus): the
// straight legs between them at their speeds, standing at a waypoint for its wait, and
// then, by mode, standing at the end (Once), going on from the last waypoint back to the
// first (Loop) or walking the route backwards (PingPong), forever. Its position at time t
// is a pure function of t and startS, so every run sees the same motion for a seed.
enum class PathMode { Once, Loop, PingPong };

struct PathLeg {
  Vec3 offset = Vec3::Zero();   // from the object's position, m
  std::optional<double> speed;  // m/s from this waypoint on; else the path's speed
  double waitS = 0;             // stands here this long before going on
};

struct PathMotion {
  std::vector<PathLeg> waypoints;  // at least 2
  double speed = 1.4;              // m/s, > 0
  PathMode mode = PathMode::Loop;
  // How far along its route (in seconds of its own motion) the object is at time 0:
  // startMinS when startMinS == startMaxS, else drawn in [startMinS, startMaxS] from the
  // scene's seed (one stream per object), so another seed gives another crowd.
  double startMinS = 0;
  double startMaxS = 0;
};

struct SceneObject {
  std::string name;  // unique in the scene; generated ("objects[3]") when the file has none
  ShapeKind shape = ShapeKind::Box;
  // Primitives: the centre of the shape's box and its full extents along its local axes
  // (a sphere's diameters, a cylinder's diameters and height). Meshes: where the OBJ's
  // origin goes, and size is the scale applied to its coordinates.
  Vec3 position = Vec3::Zero();
  Vec3 size = Vec3::Ones();
  Vec3 rotationDeg = Vec3::Zero();  // about local X, Y, Z; applied Z first, then X, then Y
  Color color = {0.7f, 0.7f, 0.7f};
  int segments = 24;     // around a sphere or cylinder
  int rings = 12;        // latitude bands of a sphere
  std::string meshFile;  // shape Mesh: the OBJ's path, resolved against the scene file's folder
  std::optional<SlideMotion> slide;  // set: a dynamic, kinematic object
  std::optional<PathMotion> path;    // set: a dynamic, kinematic object (never with slide)
};

struct Waypoint {
  Vec3 position = Vec3::Zero();  // the target's feet
  std::optional<double> speed;   // m/s from this waypoint on; else the path's speed
  double waitS = 0;              // stands still here this long before going on
};

// The target's recorded path: a polyline of waypoints walked at their speeds, its
// corners rounded in the horizontal plane with turnRadius (as a walking character turns),
// replayed by TargetDriver.
struct TargetPath {
  double speed = 1.4;               // m/s
  double turnRadius = 0.5;          // m; 0 = sharp corners
  std::vector<Waypoint> waypoints;  // at least 2
  // The scene means the target's body to meet geometry somewhere (a door the collision
  // shuts, a mover that overruns it), so the test that the path stays clear of geometry
  // skips this scene. False for every scene whose path is meant to be clear.
  bool passesThroughGeometry = false;
};

// Boxes thrown into the scene: each appears at a random place and pose in the spawn
// region with a random velocity and spin, falls, bounces and rolls, and is thrown again
// after its random lifetime or when it falls below the kill height.
struct FallingBoxes {
  std::string name;  // instances are named name[0], name[1], ...
  int count = 0;
  Vec3 spawnMin = Vec3::Zero();  // box centres are drawn uniformly in [spawnMin, spawnMax]
  Vec3 spawnMax = Vec3::Zero();
  Vec3 sizeMin = Vec3::Constant(0.5);  // edge lengths, each axis drawn in [sizeMin, sizeMax]
  Vec3 sizeMax = Vec3::Constant(0.5);
  Vec3 velocityMin = Vec3::Zero();  // initial velocity, each axis in [velocityMin, velocityMax]
  Vec3 velocityMax = Vec3::Zero();
  double angularSpeedMax = 0;  // rad/s, each axis in [-max, max]
  double lifetimeMinS = 5;     // thrown again after a time drawn in [min, max]
  double lifetimeMaxS = 5;
  double density = 200;  // kg/m^3
  double friction = 0.6;
  double restitution = 0.3;
  Color color = {0.8f, 0.5f, 0.2f};
};

struct DynamicSection {
  uint64_t seed = 0;        // the one source of every random motion in the scene
  double stepHz = 120;      // physics step; frame steps must be whole multiples of it
  double gravity = 9.81;    // m/s^2, along -Y
  double killHeight = -10;  // a box below this height is thrown again
  std::vector<FallingBoxes> boxes;
};

struct SceneDescription {
  std::string source;  // the file it came from (or the caller's label for text)
  std::string name;
  std::string description;
  double durationS = 0;                // how long a run lasts; the path ends at or before it
  std::optional<Vec3> cameraPosition;  // the camera's start; else the tracker picks one
  std::vector<SceneObject> objects;
  TargetPath target;
  std::optional<DynamicSection> dynamic;

  bool isDynamic() const;  // anything moves: falling boxes, a sliding object or a path mover
};

}  // namespace ctsamples
