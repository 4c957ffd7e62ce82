#include "samples/common/ObjMesh.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace ctsamples {
namespace {

// The token as a finite double, or false.
bool parseFiniteDouble(const std::string& token, double& out) {
  if (token.empty()) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size() && errno == 0 && std::isfinite(out);
}

// The vertex part of a face corner ("7", "7/2", "7//3", "-1/4/4") as an index in
// [0, vertexCount), or a message.
bool parseCorner(const std::string& token, size_t vertexCount, uint32_t& out, std::string& error) {
  const std::string vertexPart = token.substr(0, token.find('/'));
  char* end = nullptr;
  errno = 0;
  const long long value = std::strtoll(vertexPart.c_str(), &end, 10);
  if (vertexPart.empty() || end != vertexPart.c_str() + vertexPart.size() || errno != 0) {
    error = "face corner '" + token + "' is not a vertex index";
    return false;
  }
  const long long count = static_cast<long long>(vertexCount);
  const long long zeroBased = value > 0 ? value - 1 : count + value;
  if (value == 0 || zeroBased < 0 || zeroBased >= count) {
    error = "face corner '" + token + "' names vertex " + std::to_string(value) + ", but " +
            std::to_string(vertexCount) + " vertices are defined so far";
    return false;
  }
  out = static_cast<uint32_t>(zeroBased);
  return true;
}

}  // namespace

Result<MeshData> parseObj(const std::string& text, const std::string& sourceName) {
  MeshData mesh;
  std::istringstream lines(text);
  std::string line;
  int lineNumber = 0;
  auto fail = [&](const std::string& message) {
    return Result<MeshData>::failure(sourceName + ":" + std::to_string(lineNumber) + ": " +
                                     message);
  };
  while (std::getline(lines, line)) {
    ++lineNumber;
    if (const size_t comment = line.find('#'); comment != std::string::npos) line.erase(comment);
    std::istringstream tokens(line);
    std::string keyword;
    if (!(tokens >> keyword)) continue;
    if (keyword == "v") {
      double xyz[3];
      std::string token;
      for (double& c : xyz) {
        if (!(tokens >> token) || !parseFiniteDouble(token, c))
          return fail("a vertex needs three finite coordinates");
      }
      double weight = 1;
      if (tokens >> token && !parseFiniteDouble(token, weight))
        return fail("bad vertex weight '" + token + "'");
      mesh.vertices.emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (keyword == "f") {
      std::vector<uint32_t> corners;
      std::string token, error;
      while (tokens >> token) {
        uint32_t index = 0;
        if (!parseCorner(token, mesh.vertices.size(), index, error)) return fail(error);
        corners.push_back(index);
      }
      if (corners.size() < 3) return fail("a face needs at least 3 corners");
      for (size_t k = 1; k + 1 < corners.size(); ++k)
        mesh.indices.insert(mesh.indices.end(), {corners[0], corners[k], corners[k + 1]});
    } else if (keyword == "vt" || keyword == "vn" || keyword == "vp" || keyword == "g" ||
               keyword == "o" || keyword == "s" || keyword == "usemtl" || keyword == "mtllib") {
      continue;  // appearance and grouping: nothing the scene's geometry needs
    } else {
      return fail("unsupported statement '" + keyword + "'");
    }
  }
  if (mesh.indices.empty()) return Result<MeshData>::failure(sourceName + ": no faces");
  return mesh;
}

Result<MeshData> readObjFile(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) return Result<MeshData>::failure(path + ": cannot open the file");
  std::ostringstream contents;
  contents << file.rdbuf();
  if (file.bad()) return Result<MeshData>::failure(path + ": cannot read the file");
  return parseObj(contents.str(), path);
}

}  // namespace ctsamples
