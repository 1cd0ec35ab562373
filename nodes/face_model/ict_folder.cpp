#include "nodes/face_model/ict_folder.h"

#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string_view>

#include "nodes/face_model/face_model.h"

namespace dde::face::ict {

namespace {

std::string readWholeFile(const std::filesystem::path& file, const char* what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ModelError("cannot open " + std::string(what) + " '" + file.string() + "'.");
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(in.tellg());
  in.seekg(0);
  std::string text(size, '\0');
  if (!in.read(text.data(), static_cast<std::streamsize>(size)))
    throw ModelError("cannot read " + std::string(what) + " '" + file.string() + "'.");
  return text;
}

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\r'; }

void skipSpaces(const char*& p, const char* end) {
  while (p < end && isSpace(*p)) ++p;
}

}  // namespace

ObjGeometry readObj(const std::filesystem::path& file, int vertexLimit, int polygonLimit) {
  const std::string text = readWholeFile(file, "OBJ file");
  ObjGeometry geometry;
  geometry.vertices.resize(3, vertexLimit);
  const char* p = text.data();
  const char* const end = p + text.size();
  int lineNumber = 0;
  auto fail = [&](const std::string& why) {
    throw ModelError("OBJ file '" + file.string() + "' line " + std::to_string(lineNumber) +
                     ": " + why + ".");
  };
  while (p < end) {
    const char* lineEnd = static_cast<const char*>(std::memchr(p, '\n', end - p));
    if (!lineEnd) lineEnd = end;
    ++lineNumber;
    if (lineEnd - p >= 2 && p[0] == 'v' && isSpace(p[1])) {
      if (geometry.totalVertexCount < vertexLimit) {
        const char* q = p + 2;
        for (int axis = 0; axis < 3; ++axis) {
          skipSpaces(q, lineEnd);
          double value = 0;
          const auto [next, error] = std::from_chars(q, lineEnd, value);
          if (error != std::errc()) fail("expected three numbers after 'v'");
          geometry.vertices(axis, geometry.totalVertexCount) = value;
          q = next;
        }
      }
      ++geometry.totalVertexCount;
    } else if (lineEnd - p >= 2 && p[0] == 'f' && isSpace(p[1]) &&
               static_cast<int>(geometry.polygons.size()) < polygonLimit) {
      std::vector<int> polygon;
      const char* q = p + 2;
      while (true) {
        skipSpaces(q, lineEnd);
        if (q >= lineEnd) break;
        int index = 0;
        const auto [next, error] = std::from_chars(q, lineEnd, index);
        if (error != std::errc() || index == 0) fail("expected vertex indices after 'f'");
        // OBJ indices are 1-based; negative ones count back from the last vertex read.
        polygon.push_back(index > 0 ? index - 1 : geometry.totalVertexCount + index);
        q = next;
        while (q < lineEnd && !isSpace(*q)) ++q;  // skip "/uv/normal"
      }
      if (polygon.size() < 3) fail("a face needs at least three vertices");
      geometry.polygons.push_back(std::move(polygon));
    }
    p = lineEnd + 1;
  }
  if (geometry.totalVertexCount < vertexLimit)
    throw ModelError("OBJ file '" + file.string() + "' has " +
                     std::to_string(geometry.totalVertexCount) + " vertices, expected at least " +
                     std::to_string(vertexLimit) + ".");
  if (static_cast<int>(geometry.polygons.size()) < polygonLimit)
    throw ModelError("OBJ file '" + file.string() + "' has " +
                     std::to_string(geometry.polygons.size()) + " faces, expected at least " +
                     std::to_string(polygonLimit) + ".");
  return geometry;
}

namespace {

// Finds `"key"` followed by ':' and '[' and returns the text between the brackets.
std::string_view jsonArray(std::string_view text, const std::string& key,
                           const std::filesystem::path& file) {
  const std::string quoted = "\"" + key + "\"";
  const auto at = text.find(quoted);
  const auto open = at == std::string_view::npos ? at : text.find('[', at + quoted.size());
  const auto close = open == std::string_view::npos ? open : text.find(']', open);
  if (close == std::string_view::npos)
    throw ModelError("'" + file.string() + "' has no list \"" + key + "\".");
  return text.substr(open + 1, close - open - 1);
}

}  // namespace

VertexIndices readVertexIndices(const std::filesystem::path& file) {
  const std::string text = readWholeFile(file, "vertex index file");
  VertexIndices indices;
  std::string_view names = jsonArray(text, "expressions", file);
  for (std::size_t pos = 0;;) {
    const auto open = names.find('"', pos);
    if (open == std::string_view::npos) break;
    const auto close = names.find('"', open + 1);
    if (close == std::string_view::npos)
      throw ModelError("'" + file.string() + "': unterminated name in \"expressions\".");
    indices.expressions.emplace_back(names.substr(open + 1, close - open - 1));
    pos = close + 1;
  }
  std::string_view numbers = jsonArray(text, "idx_to_landmark_verts", file);
  const char* p = numbers.data();
  const char* const end = p + numbers.size();
  while (p < end) {
    while (p < end && (isSpace(*p) || *p == ',' || *p == '\n')) ++p;
    if (p >= end) break;
    int value = 0;
    const auto [next, error] = std::from_chars(p, end, value);
    if (error != std::errc())
      throw ModelError("'" + file.string() + "': \"idx_to_landmark_verts\" must hold integers.");
    indices.landmarkVertices.push_back(value);
    p = next;
  }
  return indices;
}

}  // namespace dde::face::ict
