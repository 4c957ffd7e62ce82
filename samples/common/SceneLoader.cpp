// SPDX-License-Identifier: MIT
#include "samples/common/SceneLoader.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "samples/common/FallingBoxSpawner.h"
#include "samples/common/MeshFile.h"
#include "samples/common/PathMover.h"
#include "samples/common/PrimitiveMeshes.h"
#include "samples/common/TargetDriver.h"

namespace ctsamples {

const char* shapeName(ShapeKind shape) {
  switch (shape) {
    case ShapeKind::Box:
      return "box";
    case ShapeKind::Sphere:
      return "sphere";
    case ShapeKind::Cylinder:
      return "cylinder";
    case ShapeKind::Ramp:
      return "ramp";
    case ShapeKind::Mesh:
      return "mesh";
  }
  return "?";
}

bool SceneDescription::isDynamic() const {
  if (dynamic && !dynamic->boxes.empty()) return true;
  return std::any_of(objects.begin(), objects.end(), [](const SceneObject& o) {
    return o.slide.has_value() || o.path.has_value();
  });
}

namespace {

using nlohmann::json;

constexpr const char* kFormatName = "cinetrack-scene";
constexpr int kFormatVersion = 1;
// Sanity limits: beyond them a value is taken for a mistake, not a wish.
constexpr double kMaxCoordinate = 1e5;  // m
constexpr double kMaxDurationS = 3600;
constexpr double kMaxSpeed = 50;  // m/s
constexpr int kMaxSegments = 256;
constexpr int kMaxBoxesPerGroup = 1000;

// Thrown inside this file only; parseScene turns it into a returned failure.
struct FormatError {
  std::string path;  // the key path, "" for the whole document
  std::string message;
};

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw FormatError{path, message};
}

std::string child(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string element(const std::string& path, size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

std::string numberText(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", value);
  return text;
}

// "a string (\"5\")", for messages about a wrong type.
std::string describe(const json& value) {
  std::string text = value.dump();
  if (text.size() > 40) text = text.substr(0, 37) + "...";
  return std::string(value.type_name()) + " (" + text + ")";
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// One JSON object being read: rejects keys it does not know (suggesting the nearest known
// one), hands out the known ones.
class ObjectReader {
 public:
  ObjectReader(const json& value, std::string path, std::vector<std::string> knownKeys)
      : value_(value), path_(std::move(path)) {
    if (!value.is_object()) fail(path_, "must be an object, got " + describe(value));
    for (const auto& item : value.items()) {
      if (std::find(knownKeys.begin(), knownKeys.end(), item.key()) != knownKeys.end()) continue;
      std::string message = "unknown key";
      size_t best = 3;
      for (const std::string& known : knownKeys) {
        const size_t distance = editDistance(item.key(), known);
        if (distance < best) {
          best = distance;
          message = "unknown key (did you mean \"" + known + "\"?)";
        }
      }
      fail(child(path_, item.key()), message);
    }
  }

  const std::string& path() const { return path_; }
  std::string pathOf(const std::string& key) const { return child(path_, key); }
  bool has(const std::string& key) const { return value_.contains(key); }
  const json* find(const std::string& key) const {
    const auto it = value_.find(key);
    return it == value_.end() ? nullptr : &*it;
  }
  const json& require(const std::string& key) const {
    const json* value = find(key);
    if (!value) fail(pathOf(key), "missing (required)");
    return *value;
  }
  // A key the format knows but this kind of object does not use.
  void forbid(const std::string& key, const std::string& why) const {
    if (has(key)) fail(pathOf(key), why);
  }

 private:
  const json& value_;
  std::string path_;
};

double readNumber(const json& value, const std::string& path) {
  if (!value.is_number()) fail(path, "must be a number, got " + describe(value));
  const double number = value.get<double>();
  if (!std::isfinite(number)) fail(path, "must be finite");
  return number;
}

double readPositive(const json& value, const std::string& path, double max = 1e300) {
  const double number = readNumber(value, path);
  if (!(number > 0) || number > max)
    fail(path, "must be > 0" + (max < 1e300 ? " and <= " + numberText(max) : std::string()) +
                   ", got " + numberText(number));
  return number;
}

double readInRange(const json& value, const std::string& path, double low, double high) {
  const double number = readNumber(value, path);
  if (number < low || number > high)
    fail(path, "must be in [" + numberText(low) + ", " + numberText(high) + "], got " +
                   numberText(number));
  return number;
}

// Integers may be written as floats with an integral value ("2.0"), as some writers do.
int64_t readInteger(const json& value, const std::string& path, int64_t low, int64_t high) {
  const std::string range = "[" + std::to_string(low) + ", " + std::to_string(high) + "]";
  if (!value.is_number()) fail(path, "must be an integer in " + range + ", got " + describe(value));
  if (value.is_number_float()) {
    const double number = value.get<double>();
    if (std::floor(number) != number || number < static_cast<double>(low) ||
        number > static_cast<double>(high))
      fail(path, "must be an integer in " + range + ", got " + numberText(number));
    return static_cast<int64_t>(number);
  }
  if (value.is_number_unsigned() && value.get<uint64_t>() > static_cast<uint64_t>(high))
    fail(path, "must be an integer in " + range + ", got " + value.dump());
  const int64_t number = value.get<int64_t>();
  if (number < low || number > high)
    fail(path, "must be an integer in " + range + ", got " + value.dump());
  return number;
}

uint64_t readSeed(const json& value, const std::string& path) {
  if (value.is_number_unsigned()) return value.get<uint64_t>();
  if (value.is_number_float()) {
    const double number = value.get<double>();
    if (std::floor(number) == number && number >= 0 && number <= 9007199254740992.0)
      return static_cast<uint64_t>(number);
  }
  fail(path,
       "must be an integer in [0, 2^64 - 1] (as a float only up to 2^53), got " + describe(value));
}

std::string readString(const json& value, const std::string& path) {
  if (!value.is_string()) fail(path, "must be a string, got " + describe(value));
  return value.get<std::string>();
}

Vec3 readVec3(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 3)
    fail(path, "must be an array of 3 numbers, got " + describe(value));
  Vec3 v;
  for (size_t k = 0; k < 3; ++k) v[static_cast<int>(k)] = readNumber(value[k], element(path, k));
  return v;
}

Vec3 readPoint(const json& value, const std::string& path) {
  const Vec3 v = readVec3(value, path);
  for (int k = 0; k < 3; ++k)
    if (std::abs(v[k]) > kMaxCoordinate)
      fail(element(path, static_cast<size_t>(k)),
           "must be within +-" + numberText(kMaxCoordinate) + " m, got " + numberText(v[k]));
  return v;
}

Vec3 readPositiveVec3(const json& value, const std::string& path) {
  const Vec3 v = readVec3(value, path);
  for (int k = 0; k < 3; ++k)
    if (!(v[k] > 0) || v[k] > kMaxCoordinate)
      fail(element(path, static_cast<size_t>(k)),
           "must be > 0 and <= " + numberText(kMaxCoordinate) + ", got " + numberText(v[k]));
  return v;
}

// A size given as one number (a cube) or three.
Vec3 readPositiveVec3OrScalar(const json& value, const std::string& path) {
  if (value.is_number()) return Vec3::Constant(readPositive(value, path, kMaxCoordinate));
  return readPositiveVec3(value, path);
}

Color readColor(const json& value, const std::string& path) {
  const Vec3 v = readVec3(value, path);
  for (int k = 0; k < 3; ++k)
    if (v[k] < 0 || v[k] > 1)
      fail(element(path, static_cast<size_t>(k)), "must be in [0, 1], got " + numberText(v[k]));
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// [low, high] with low <= high.
std::pair<double, double> readInterval(const json& value, const std::string& path) {
  if (!value.is_array() || value.size() != 2)
    fail(path, "must be an array [min, max], got " + describe(value));
  const double low = readNumber(value[0], element(path, 0));
  const double high = readNumber(value[1], element(path, 1));
  if (high < low)
    fail(element(path, 1),
         "must be >= the minimum " + numberText(low) + ", got " + numberText(high));
  return {low, high};
}

void requireOrdered(const Vec3& low, const Vec3& high, const std::string& lowPath,
                    const std::string& highPath) {
  for (int k = 0; k < 3; ++k)
    if (high[k] < low[k])
      fail(element(highPath, static_cast<size_t>(k)),
           "must be >= " + lowPath + "[" + std::to_string(k) + "] (" + numberText(low[k]) +
               "), got " + numberText(high[k]));
}

// ---- JSON text with duplicate keys found --------------------------------------------------

// nlohmann::json keeps the last of two equal keys without a word; a scene file with
// "speed" twice almost certainly has a typo, so the parse callback tracks where it is and
// records the first duplicate.
class DuplicateKeyFinder {
 public:
  bool onEvent(json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames_.push_back({pathOfNextValue(), true, 0, {}, {}});
        break;
      case json::parse_event_t::array_start:
        frames_.push_back({pathOfNextValue(), false, 0, {}, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames_.empty()) frames_.pop_back();
        break;
      case json::parse_event_t::key:
        if (!frames_.empty() && parsed.is_string()) {
          Frame& top = frames_.back();
          top.key = parsed.get<std::string>();
          if (!top.keys.insert(top.key).second && !duplicate_)
            duplicate_ = FormatError{child(top.path, top.key), "duplicate key"};
        }
        break;
      case json::parse_event_t::value:
        pathOfNextValue();
        break;
    }
    return true;
  }
  const std::optional<FormatError>& duplicate() const { return duplicate_; }

 private:
  struct Frame {
    std::string path;
    bool isObject;
    size_t nextIndex;
    std::string key;
    std::set<std::string> keys;
  };
  std::string pathOfNextValue() {
    if (frames_.empty()) return "";
    Frame& top = frames_.back();
    return top.isObject ? child(top.path, top.key) : element(top.path, top.nextIndex++);
  }
  std::vector<Frame> frames_;
  std::optional<FormatError> duplicate_;
};

json parseJson(const std::string& text) {
  DuplicateKeyFinder finder;
  json root;
  try {
    root = json::parse(text, [&finder](int, json::parse_event_t event, json& parsed) {
      return finder.onEvent(event, parsed);
    });
  } catch (const json::exception& e) {
    // what() is "[json.exception.parse_error.101] parse error at line 3, column 5: ...".
    std::string message = e.what();
    if (const size_t bracket = message.find("] ");
        message.rfind("[json.exception", 0) == 0 && bracket != std::string::npos)
      message = message.substr(bracket + 2);
    fail("", "malformed JSON: " + message);
  }
  if (finder.duplicate()) throw *finder.duplicate();
  return root;
}

// ---- The sections -------------------------------------------------------------------------

SlideMotion readSlide(const json& value, const std::string& path) {
  const ObjectReader r(value, path, {"axis", "range", "speed", "pause_max_s"});
  SlideMotion slide;
  const Vec3 axis = readVec3(r.require("axis"), r.pathOf("axis"));
  if (!(axis.norm() > 1e-9)) fail(r.pathOf("axis"), "must not be zero");
  slide.axis = axis.normalized();
  std::tie(slide.rangeMin, slide.rangeMax) = readInterval(r.require("range"), r.pathOf("range"));
  if (slide.rangeMin > 0 || slide.rangeMax < 0 || !(slide.rangeMax > slide.rangeMin))
    fail(r.pathOf("range"), "must contain 0 (the object's position) and have min < max");
  if (slide.rangeMax - slide.rangeMin > kMaxCoordinate) fail(r.pathOf("range"), "is too long");
  std::tie(slide.speedMin, slide.speedMax) = readInterval(r.require("speed"), r.pathOf("speed"));
  if (!(slide.speedMin > 0) || slide.speedMax > kMaxSpeed)
    fail(r.pathOf("speed"), "must lie in (0, " + numberText(kMaxSpeed) + "] m/s");
  slide.pauseMaxS = 1.0;
  if (const json* v = r.find("pause_max_s"))
    slide.pauseMaxS = readInRange(*v, r.pathOf("pause_max_s"), 0, 600);
  return slide;
}

// A mover's route: waypoints as offsets from the object's position, like the target's
// ("[x, y, z]" or {"position", "speed", "wait_s"}), a default speed, a mode and where along
// the route it starts.
PathMotion readPath(const json& value, const std::string& path) {
  const ObjectReader r(value, path, {"waypoints", "speed", "mode", "start_s"});
  PathMotion motion;
  motion.speed = readPositive(r.require("speed"), r.pathOf("speed"), kMaxSpeed);
  if (const json* v = r.find("mode")) {
    const std::string mode = readString(*v, r.pathOf("mode"));
    if (mode == "loop")
      motion.mode = PathMode::Loop;
    else if (mode == "ping_pong")
      motion.mode = PathMode::PingPong;
    else if (mode == "once")
      motion.mode = PathMode::Once;
    else
      fail(r.pathOf("mode"), "must be one of loop, ping_pong, once; got \"" + mode + "\"");
  }
  if (const json* v = r.find("start_s")) {
    if (v->is_array()) {
      std::tie(motion.startMinS, motion.startMaxS) = readInterval(*v, r.pathOf("start_s"));
      if (motion.startMinS < 0 || motion.startMaxS > kMaxDurationS)
        fail(r.pathOf("start_s"), "must lie in [0, " + numberText(kMaxDurationS) + "] s");
    } else {
      motion.startMinS = motion.startMaxS = readInRange(*v, r.pathOf("start_s"), 0, kMaxDurationS);
    }
  }
  const json& waypoints = r.require("waypoints");
  const std::string waypointsPath = r.pathOf("waypoints");
  if (!waypoints.is_array()) fail(waypointsPath, "must be an array, got " + describe(waypoints));
  if (waypoints.size() < 2)
    fail(waypointsPath, "needs at least 2 waypoints, got " + std::to_string(waypoints.size()));
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const std::string at = element(waypointsPath, i);
    PathLeg leg;
    if (waypoints[i].is_array()) {
      leg.offset = readPoint(waypoints[i], at);
    } else {
      const ObjectReader w(waypoints[i], at, {"position", "speed", "wait_s"});
      leg.offset = readPoint(w.require("position"), w.pathOf("position"));
      if (const json* v = w.find("speed"))
        leg.speed = readPositive(*v, w.pathOf("speed"), kMaxSpeed);
      if (const json* v = w.find("wait_s"))
        leg.waitS = readInRange(*v, w.pathOf("wait_s"), 0, kMaxDurationS);
    }
    // Standing still is a wait, never a zero-length leg (which has no direction).
    if (i > 0 && (leg.offset - motion.waypoints.back().offset).norm() < 1e-3)
      fail(at, "must be at least 1 mm from waypoints[" + std::to_string(i - 1) +
                   "] (to stand still, give that waypoint a wait_s)");
    motion.waypoints.push_back(leg);
  }
  if (motion.mode == PathMode::Loop &&
      (motion.waypoints.back().offset - motion.waypoints.front().offset).norm() < 1e-3)
    fail(waypointsPath, "a loop closes itself: the last waypoint must not repeat the first");
  return motion;
}

std::string joinDirectory(const std::string& directory, const std::string& file) {
  if (directory.empty() || (!file.empty() && file[0] == '/')) return file;
  return directory.back() == '/' ? directory + file : directory + "/" + file;
}

SceneObject readObject(const json& value, const std::string& path,
                       const std::string& baseDirectory) {
  const ObjectReader r(value, path,
                       {"name", "shape", "position", "size", "radius", "height", "rotation_deg",
                        "color", "segments", "rings", "file", "scale", "slide", "path"});
  SceneObject object;
  if (const json* v = r.find("name")) {
    object.name = readString(*v, r.pathOf("name"));
    if (object.name.empty()) fail(r.pathOf("name"), "must not be empty");
  } else {
    object.name = path;
  }
  const std::string shape = readString(r.require("shape"), r.pathOf("shape"));
  if (shape == "box")
    object.shape = ShapeKind::Box;
  else if (shape == "sphere")
    object.shape = ShapeKind::Sphere;
  else if (shape == "cylinder" || shape == "column")
    object.shape = ShapeKind::Cylinder;
  else if (shape == "ramp" || shape == "wedge")
    object.shape = ShapeKind::Ramp;
  else if (shape == "mesh")
    object.shape = ShapeKind::Mesh;
  else
    fail(r.pathOf("shape"),
         "must be one of box, sphere, cylinder (or column), ramp (or wedge), mesh; got \"" + shape +
             "\"");
  const std::string a = std::string("not a key of a ") + shapeName(object.shape);

  object.position = readPoint(r.require("position"), r.pathOf("position"));
  if (const json* v = r.find("rotation_deg")) {
    object.rotationDeg = readVec3(*v, r.pathOf("rotation_deg"));
    for (int k = 0; k < 3; ++k)
      if (std::abs(object.rotationDeg[k]) > 3600)
        fail(element(r.pathOf("rotation_deg"), static_cast<size_t>(k)),
             "must be within +-3600 degrees");
  }
  if (const json* v = r.find("color")) object.color = readColor(*v, r.pathOf("color"));

  auto readSegments = [&](int fallback) {
    const json* v = r.find("segments");
    return v ? static_cast<int>(readInteger(*v, r.pathOf("segments"), 3, kMaxSegments)) : fallback;
  };
  switch (object.shape) {
    case ShapeKind::Box:
    case ShapeKind::Ramp:
      for (const char* key : {"radius", "height", "segments", "rings", "file", "scale"})
        r.forbid(key, a);
      object.size = readPositiveVec3OrScalar(r.require("size"), r.pathOf("size"));
      break;
    case ShapeKind::Sphere:
      for (const char* key : {"height", "file", "scale"}) r.forbid(key, a);
      if (r.has("size") == r.has("radius"))
        fail(path, "a sphere needs either size or radius (exactly one)");
      object.size = r.has("radius")
                        ? Vec3::Constant(2 * readPositive(r.require("radius"), r.pathOf("radius"),
                                                          kMaxCoordinate))
                        : readPositiveVec3OrScalar(r.require("size"), r.pathOf("size"));
      object.segments = readSegments(24);
      object.rings = r.has("rings") ? static_cast<int>(readInteger(
                                          r.require("rings"), r.pathOf("rings"), 2, kMaxSegments))
                                    : 12;
      break;
    case ShapeKind::Cylinder:
      for (const char* key : {"rings", "file", "scale"}) r.forbid(key, a);
      if (r.has("size") == (r.has("radius") || r.has("height")))
        fail(path, "a cylinder needs either size or radius and height");
      if (r.has("size")) {
        object.size = readPositiveVec3OrScalar(r.require("size"), r.pathOf("size"));
      } else {
        const double diameter =
            2 * readPositive(r.require("radius"), r.pathOf("radius"), kMaxCoordinate);
        object.size =
            Vec3(diameter, readPositive(r.require("height"), r.pathOf("height"), kMaxCoordinate),
                 diameter);
      }
      object.segments = readSegments(24);
      break;
    case ShapeKind::Mesh:
      for (const char* key : {"size", "radius", "height", "segments", "rings"})
        r.forbid(key, a + " (scale it with \"scale\")");
      object.meshFile = readString(r.require("file"), r.pathOf("file"));
      if (object.meshFile.empty()) fail(r.pathOf("file"), "must not be empty");
      object.meshFile = joinDirectory(baseDirectory, object.meshFile);
      object.size = r.has("scale") ? readPositiveVec3OrScalar(r.require("scale"), r.pathOf("scale"))
                                   : Vec3::Ones();
      break;
  }
  if (const json* v = r.find("slide")) object.slide = readSlide(*v, r.pathOf("slide"));
  if (const json* v = r.find("path")) {
    if (object.slide) fail(r.pathOf("path"), "an object either slides or follows a path, not both");
    object.path = readPath(*v, r.pathOf("path"));
  }
  return object;
}

Waypoint readWaypoint(const json& value, const std::string& path) {
  Waypoint waypoint;
  if (value.is_array()) {
    waypoint.position = readPoint(value, path);
    return waypoint;
  }
  const ObjectReader r(value, path, {"position", "speed", "wait_s"});
  waypoint.position = readPoint(r.require("position"), r.pathOf("position"));
  if (const json* v = r.find("speed"))
    waypoint.speed = readPositive(*v, r.pathOf("speed"), kMaxSpeed);
  if (const json* v = r.find("wait_s"))
    waypoint.waitS = readInRange(*v, r.pathOf("wait_s"), 0, kMaxDurationS);
  return waypoint;
}

TargetPath readTarget(const json& value, const std::string& path) {
  const ObjectReader r(value, path,
                       {"speed", "turn_radius", "waypoints", "passes_through_geometry"});
  TargetPath target;
  if (const json* v = r.find("passes_through_geometry")) {
    if (!v->is_boolean())
      fail(r.pathOf("passes_through_geometry"), "must be true or false, got " + describe(*v));
    target.passesThroughGeometry = v->get<bool>();
  }
  target.speed = readPositive(r.require("speed"), r.pathOf("speed"), kMaxSpeed);
  if (const json* v = r.find("turn_radius"))
    target.turnRadius = readInRange(*v, r.pathOf("turn_radius"), 0, 100);
  const json& waypoints = r.require("waypoints");
  const std::string waypointsPath = r.pathOf("waypoints");
  if (!waypoints.is_array()) fail(waypointsPath, "must be an array, got " + describe(waypoints));
  if (waypoints.size() < 2)
    fail(waypointsPath, "needs at least 2 waypoints, got " + std::to_string(waypoints.size()));
  for (size_t i = 0; i < waypoints.size(); ++i) {
    target.waypoints.push_back(readWaypoint(waypoints[i], element(waypointsPath, i)));
    // Nothing follows the last waypoint: a speed or wait there would silently do nothing.
    if (i + 1 == waypoints.size() && waypoints[i].is_object())
      for (const char* key : {"speed", "wait_s"})
        if (waypoints[i].contains(key))
          fail(child(element(waypointsPath, i), key),
               "not used on the last waypoint (nothing follows it)");
    if (i > 0) {
      const Vec3 step = target.waypoints[i].position - target.waypoints[i - 1].position;
      if (std::hypot(step.x(), step.z()) < 1e-3)
        fail(element(waypointsPath, i),
             "must be at least 1 mm from waypoints[" + std::to_string(i - 1) +
                 "] horizontally (to stand still, give that waypoint a wait_s)");
    }
  }
  return target;
}

FallingBoxes readFallingBoxes(const json& value, const std::string& path, size_t index) {
  const ObjectReader r(value, path,
                       {"name", "count", "spawn_min", "spawn_max", "size_min", "size_max",
                        "velocity_min", "velocity_max", "angular_speed_max", "lifetime_s",
                        "density", "friction", "restitution", "color"});
  FallingBoxes boxes;
  boxes.name = "boxes" + std::to_string(index);
  if (const json* v = r.find("name")) {
    boxes.name = readString(*v, r.pathOf("name"));
    if (boxes.name.empty()) fail(r.pathOf("name"), "must not be empty");
  }
  boxes.count =
      static_cast<int>(readInteger(r.require("count"), r.pathOf("count"), 1, kMaxBoxesPerGroup));
  boxes.spawnMin = readPoint(r.require("spawn_min"), r.pathOf("spawn_min"));
  boxes.spawnMax = readPoint(r.require("spawn_max"), r.pathOf("spawn_max"));
  requireOrdered(boxes.spawnMin, boxes.spawnMax, r.pathOf("spawn_min"), r.pathOf("spawn_max"));
  boxes.sizeMin = readPositiveVec3OrScalar(r.require("size_min"), r.pathOf("size_min"));
  boxes.sizeMax = readPositiveVec3OrScalar(r.require("size_max"), r.pathOf("size_max"));
  requireOrdered(boxes.sizeMin, boxes.sizeMax, r.pathOf("size_min"), r.pathOf("size_max"));
  if (const json* v = r.find("velocity_min"))
    boxes.velocityMin = readVec3(*v, r.pathOf("velocity_min"));
  if (const json* v = r.find("velocity_max"))
    boxes.velocityMax = readVec3(*v, r.pathOf("velocity_max"));
  requireOrdered(boxes.velocityMin, boxes.velocityMax, r.pathOf("velocity_min"),
                 r.pathOf("velocity_max"));
  for (int k = 0; k < 3; ++k)
    if (std::abs(boxes.velocityMin[k]) > kMaxSpeed || std::abs(boxes.velocityMax[k]) > kMaxSpeed)
      fail(r.pathOf("velocity_max"),
           "velocities must be within +-" + numberText(kMaxSpeed) + " m/s");
  if (const json* v = r.find("angular_speed_max"))
    boxes.angularSpeedMax = readInRange(*v, r.pathOf("angular_speed_max"), 0, 100);
  boxes.lifetimeMinS = boxes.lifetimeMaxS = kMaxDurationS;  // by default thrown once
  if (const json* v = r.find("lifetime_s")) {
    std::tie(boxes.lifetimeMinS, boxes.lifetimeMaxS) = readInterval(*v, r.pathOf("lifetime_s"));
    if (!(boxes.lifetimeMinS > 0) || boxes.lifetimeMaxS > kMaxDurationS)
      fail(r.pathOf("lifetime_s"), "must lie in (0, " + numberText(kMaxDurationS) + "] s");
  }
  if (const json* v = r.find("density")) boxes.density = readPositive(*v, r.pathOf("density"), 1e5);
  if (const json* v = r.find("friction"))
    boxes.friction = readInRange(*v, r.pathOf("friction"), 0, 10);
  if (const json* v = r.find("restitution"))
    boxes.restitution = readInRange(*v, r.pathOf("restitution"), 0, 1);
  if (const json* v = r.find("color")) boxes.color = readColor(*v, r.pathOf("color"));
  return boxes;
}

DynamicSection readDynamic(const json& value, const std::string& path) {
  const ObjectReader r(value, path, {"seed", "step_hz", "gravity", "kill_height", "falling_boxes"});
  DynamicSection dynamic;
  dynamic.seed = readSeed(r.require("seed"), r.pathOf("seed"));
  if (const json* v = r.find("step_hz"))
    dynamic.stepHz = readInRange(*v, r.pathOf("step_hz"), 10, 10000);
  if (const json* v = r.find("gravity"))
    dynamic.gravity = readInRange(*v, r.pathOf("gravity"), 0, 100);
  if (const json* v = r.find("kill_height"))
    dynamic.killHeight = readInRange(*v, r.pathOf("kill_height"), -kMaxCoordinate, kMaxCoordinate);
  if (const json* v = r.find("falling_boxes")) {
    const std::string boxesPath = r.pathOf("falling_boxes");
    if (!v->is_array()) fail(boxesPath, "must be an array, got " + describe(*v));
    for (size_t i = 0; i < v->size(); ++i)
      dynamic.boxes.push_back(readFallingBoxes((*v)[i], element(boxesPath, i), i));
  }
  return dynamic;
}

SceneDescription readScene(const json& root, const std::string& baseDirectory) {
  const ObjectReader r(root, "",
                       {"format", "version", "name", "description", "duration_s", "camera",
                        "objects", "target", "dynamic"});
  SceneDescription scene;
  if (readString(r.require("format"), "format") != kFormatName)
    fail("format", std::string("must be \"") + kFormatName + "\"");
  readInteger(r.require("version"), "version", kFormatVersion, kFormatVersion);
  scene.name = readString(r.require("name"), "name");
  if (scene.name.empty()) fail("name", "must not be empty");
  if (const json* v = r.find("description")) scene.description = readString(*v, "description");
  scene.durationS = readPositive(r.require("duration_s"), "duration_s", kMaxDurationS);
  if (const json* v = r.find("camera")) {
    const ObjectReader camera(*v, "camera", {"position"});
    scene.cameraPosition = readPoint(camera.require("position"), camera.pathOf("position"));
  }

  const json& objects = r.require("objects");
  if (!objects.is_array()) fail("objects", "must be an array, got " + describe(objects));
  std::map<std::string, size_t> names;
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string path = element("objects", i);
    scene.objects.push_back(readObject(objects[i], path, baseDirectory));
    const auto [it, inserted] = names.emplace(scene.objects.back().name, i);
    if (!inserted)
      fail(child(path, "name"), "\"" + scene.objects.back().name +
                                    "\" is already the name of objects[" +
                                    std::to_string(it->second) + "]");
  }
  scene.target = readTarget(r.require("target"), "target");
  if (const json* v = r.find("dynamic")) scene.dynamic = readDynamic(*v, "dynamic");

  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (scene.objects[i].slide && !scene.dynamic)
      fail(child(element("objects", i), "slide"),
           "needs the scene's \"dynamic\" section (its seed drives the motion)");
    if (scene.objects[i].path && !scene.dynamic)
      fail(child(element("objects", i), "path"),
           "needs the scene's \"dynamic\" section (its seed draws the start and steps the motion)");
  }

  // The run must see the whole path.
  const Result<TargetPathTimeline> timeline = TargetPathTimeline::build(scene.target);
  if (!timeline) fail("target", timeline.error());
  if (timeline->duration() > scene.durationS)
    fail("duration_s", "the target's path takes " + numberText(timeline->duration()) +
                           " s, longer than " + numberText(scene.durationS) + " s");
  return scene;
}

std::string directoryOf(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string() : path.substr(0, slash);
}

std::string ctError(const char* call, ct_status status) {
  return std::string(call) + " failed: " + ct_status_name(status) + " (" + ct_last_error_message() +
         ")";
}

}  // namespace

Result<SceneDescription> parseScene(const std::string& text, const std::string& source,
                                    const std::string& baseDirectory) {
  try {
    SceneDescription scene = readScene(parseJson(text), baseDirectory);
    scene.source = source;
    return scene;
  } catch (const FormatError& e) {
    return Result<SceneDescription>::failure(source + ": " + (e.path.empty() ? "" : e.path + ": ") +
                                             e.message);
  } catch (const std::bad_alloc&) {
    return Result<SceneDescription>::failure(source + ": out of memory");
  } catch (const std::exception& e) {
    return Result<SceneDescription>::failure(source + ": " + e.what());
  }
}

Result<SceneDescription> readSceneFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Result<SceneDescription>::failure(path + ": cannot open the file");
  std::ostringstream contents;
  contents << file.rdbuf();
  if (file.bad()) return Result<SceneDescription>::failure(path + ": cannot read the file");
  return parseScene(contents.str(), path, directoryOf(path));
}

Result<SceneGeometry> buildSceneGeometry(const SceneDescription& scene) {
  try {
    SceneGeometry geometry;
    std::map<std::string, size_t> meshByKey;
    // Each distinct tessellation once: a hundred columns share one cylinder.
    auto meshFor = [&](const SceneObject* object, const std::string& objectPath) -> Result<size_t> {
      std::string key = "box";
      if (object) {
        switch (object->shape) {
          case ShapeKind::Box:
            key = "box";
            break;
          case ShapeKind::Ramp:
            key = "ramp";
            break;
          case ShapeKind::Sphere:
            key =
                "sphere " + std::to_string(object->segments) + "x" + std::to_string(object->rings);
            break;
          case ShapeKind::Cylinder:
            key = "cylinder " + std::to_string(object->segments);
            break;
          case ShapeKind::Mesh:
            key = "mesh " + object->meshFile;
            break;
        }
      }
      if (const auto it = meshByKey.find(key); it != meshByKey.end()) return it->second;
      GeometryMesh mesh;
      mesh.key = key;
      if (!object || object->shape == ShapeKind::Box) {
        mesh.data = makeUnitBox();
      } else if (object->shape == ShapeKind::Ramp) {
        mesh.data = makeUnitRamp();
      } else if (object->shape == ShapeKind::Sphere) {
        mesh.data = makeUnitSphere(object->segments, object->rings);
      } else if (object->shape == ShapeKind::Cylinder) {
        mesh.data = makeUnitCylinder(object->segments);
      } else {
        Result<MeshData> obj = readMeshFile(object->meshFile);
        if (!obj)
          return Result<size_t>::failure(scene.source + ": " + objectPath +
                                         ".file: " + obj.error());
        if (Status closed = checkClosedAndOutward(obj.value()); !closed)
          return Result<size_t>::failure(scene.source + ": " + objectPath +
                                         ".file: " + object->meshFile + ": " + closed.message());
        mesh.data = std::move(obj).value();
      }
      mesh.localBounds = mesh.data.bounds();
      geometry.meshes.push_back(std::move(mesh));
      meshByKey.emplace(key, geometry.meshes.size() - 1);
      return geometry.meshes.size() - 1;
    };

    for (size_t i = 0; i < scene.objects.size(); ++i) {
      const SceneObject& object = scene.objects[i];
      const std::string path = "objects[" + std::to_string(i) + "]";
      Result<size_t> mesh = meshFor(&object, path);
      if (!mesh) return mesh.status();
      GeometryInstance instance;
      instance.name = object.name;
      instance.mesh = mesh.value();
      instance.color = object.color;
      instance.role = object.slide  ? InstanceRole::Sliding
                      : object.path ? InstanceRole::PathMover
                                    : InstanceRole::Static;
      instance.object = static_cast<int>(i);
      // A mover starts where its route has it at time 0, so the first frame's scene is
      // already the moving one.
      Vec3 position = object.position;
      if (object.path) {
        Result<PathRoute> route = PathRoute::build(*object.path);
        if (!route)
          return Result<SceneGeometry>::failure(scene.source + ": " + path +
                                                ".path: " + route.error());
        const uint64_t seed = scene.dynamic ? scene.dynamic->seed : 0;
        position += route->offsetAt(pathStartSeconds(*object.path, seed, i));
      }
      geometry.instances.push_back(instance);
      geometry.setTransform(geometry.instances.size() - 1,
                            objectTransform(position, object.rotationDeg, object.size));
    }
    if (scene.dynamic) {
      const DynamicSection& dynamic = *scene.dynamic;
      for (size_t g = 0; g < dynamic.boxes.size(); ++g) {
        Result<size_t> mesh = meshFor(nullptr, "");
        if (!mesh) return mesh.status();
        for (int b = 0; b < dynamic.boxes[g].count; ++b) {
          GeometryInstance instance;
          instance.name = dynamic.boxes[g].name + "[" + std::to_string(b) + "]";
          instance.mesh = mesh.value();
          instance.color = dynamic.boxes[g].color;
          instance.role = InstanceRole::FallingBox;
          instance.boxGroup = static_cast<int>(g);
          instance.boxIndex = b;
          const BoxThrow first = fallingBoxThrow(dynamic, static_cast<int>(g), b, 0);
          Eigen::Matrix4d transform = Eigen::Matrix4d::Identity();
          transform.topLeftCorner<3, 3>() =
              first.orientation.toRotationMatrix() *
              fallingBoxSize(dynamic, static_cast<int>(g), b).asDiagonal();
          transform.topRightCorner<3, 1>() = first.position;
          geometry.instances.push_back(instance);
          geometry.setTransform(geometry.instances.size() - 1, transform);
        }
      }
    }
    return geometry;
  } catch (const std::bad_alloc&) {
    return Result<SceneGeometry>::failure(scene.source + ": out of memory");
  } catch (const std::exception& e) {
    return Result<SceneGeometry>::failure(scene.source + ": " + e.what());
  }
}

Status uploadSceneGeometry(SceneGeometry& geometry, ct_scene ctScene) {
  if (!ctScene) return Status::failure("uploadSceneGeometry: the ct_scene is NULL");
  std::vector<uint32_t> addedMeshes, addedInstances;
  auto rollBack = [&](std::string message) {
    for (uint32_t id : addedInstances) ct_scene_remove_instance(ctScene, id);
    for (uint32_t id : addedMeshes) ct_scene_remove_mesh(ctScene, id);
    for (GeometryMesh& mesh : geometry.meshes) mesh.ctMeshId = 0;
    for (GeometryInstance& instance : geometry.instances) instance.ctInstanceId = 0;
    return Status::failure(std::move(message));
  };
  for (GeometryMesh& mesh : geometry.meshes) {
    std::vector<float> xyz;
    xyz.reserve(mesh.data.vertices.size() * 3);
    for (const Eigen::Vector3d& v : mesh.data.vertices)
      xyz.insert(xyz.end(),
                 {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())});
    const ct_status status = ct_scene_add_mesh(
        ctScene, xyz.data(), static_cast<uint32_t>(mesh.data.vertices.size()),
        mesh.data.indices.data(), static_cast<uint32_t>(mesh.data.triangleCount()), &mesh.ctMeshId);
    if (status != CT_OK)
      return rollBack("mesh '" + mesh.key + "': " + ctError("ct_scene_add_mesh", status));
    addedMeshes.push_back(mesh.ctMeshId);
  }
  for (GeometryInstance& instance : geometry.instances) {
    const ct_status status = ct_scene_add_instance(
        ctScene, geometry.meshes[instance.mesh].ctMeshId, instance.transform.data(),
        instance.dynamic() ? CT_INSTANCE_DYNAMIC : 0u, &instance.ctInstanceId);
    if (status != CT_OK)
      return rollBack("instance '" + instance.name +
                      "': " + ctError("ct_scene_add_instance", status));
    addedInstances.push_back(instance.ctInstanceId);
  }
  if (const ct_status status = ct_scene_commit(ctScene); status != CT_OK)
    return rollBack(ctError("ct_scene_commit", status));
  return Status();
}

Result<LoadedScene> loadSceneFile(const std::string& path, ct_scene ctScene) {
  Result<SceneDescription> description = readSceneFile(path);
  if (!description) return description.status();
  Result<SceneGeometry> geometry = buildSceneGeometry(description.value());
  if (!geometry) return geometry.status();
  if (Status uploaded = uploadSceneGeometry(geometry.value(), ctScene); !uploaded)
    return Status::failure(path + ": " + uploaded.message());
  return LoadedScene{std::move(description).value(), std::move(geometry).value()};
}

}  // namespace ctsamples
