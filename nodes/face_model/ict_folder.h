// Reading an ICT-FaceKit model folder (FaceXModel/ or ../shared/data/ict-face-model): the
// OBJ files' `v` and `f` lines and the lists in vertex_indices.json. Internal to face_model.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

namespace dde::face::ict {

// Face area of the ICT topology (ICT-FaceKit README, "Face Area Details").
inline constexpr int kFaceVertexCount = 9409;
inline constexpr int kFacePolygonCount = 9230;
inline constexpr int kNarrowFaceVertexCount = 6706;
// The eyeballs' outer shells (README "Eyeball Details": Sclera left / right), left = +x.
struct EyeballPart {
  int firstVertex, firstPolygon;
};
inline constexpr EyeballPart kEyeballParts[2] = {{21451, 21496}, {23021, 23094}};
inline constexpr int kEyeballVertexCount = 770;
inline constexpr int kEyeballPolygonCount = 800;
// Vertices and polygons to read so both shells are in: up to the end of the right one.
inline constexpr int kEyeballVertexEnd = 23021 + kEyeballVertexCount;    // 23791
inline constexpr int kEyeballPolygonEnd = 23094 + kEyeballPolygonCount;  // 23894
// ICT Face Model Light ships 100 identity modes.
inline constexpr int kMaxIdentityCount = 100;

struct ObjGeometry {
  Eigen::Matrix3Xd vertices;                 // the first `vertexLimit` vertices
  int totalVertexCount = 0;                  // every `v` line in the file
  std::vector<std::vector<int>> polygons;    // the first `polygonLimit` polygons, 0-based
};

// Reads `v` lines (keeping the first vertexLimit) and the first polygonLimit `f` lines.
// Throws ModelError naming the file when it cannot be read, a line is malformed, or it has
// fewer vertices or polygons than asked for.
ObjGeometry readObj(const std::filesystem::path& file, int vertexLimit, int polygonLimit);

struct VertexIndices {
  std::vector<std::string> expressions;  // "expressions"
  std::vector<int> landmarkVertices;     // "idx_to_landmark_verts" (68)
};

// The two lists of vertex_indices.json the model needs. Throws ModelError naming the file.
VertexIndices readVertexIndices(const std::filesystem::path& file);

}  // namespace dde::face::ict
