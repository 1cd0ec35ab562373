// Teacher labels: 68 iBUG points for frames nobody labelled, from teachers beside the project
// (issue 29). MediaPipe FaceLandmarker's 468-vertex mesh is mapped to the 68 points by a map
// learnt on the labelled training photos: each iBUG point an affine combination of the mesh
// vertices around it (least squares, the weights summing to 1, so the map commutes with any
// similarity of the image), which turns MediaPipe's jaw into 300-W's jaw outline. Per region,
// the label is the map's point or its average with a second teacher (our 2D regressor), as
// measured on the validation photos; each point's confidence says how well the two teachers
// agree there, against their usual disagreement in that region.
//
//   auto recipe = dde::teacher::loadRecipe("build/teacher/teacher.txt");
//   Landmarks mapped = recipe.map.apply(meshPoints);
//   auto label = dde::teacher::combine(recipe, mapped, regressorPoints);  // points + confidences
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "nodes/dataset/dataset.h"
#include "tools/dde/mediapipe_csv.h"

namespace dde::teacher {

using dataset::Landmarks;
constexpr int kMeshVertices = 468;  // MediaPipe's mesh without the 10 iris points

// The iBUG 68-point regions: jaw 0-16, brows 17-26, nose 27-35, eyes 36-47, mouth 48-67.
enum class Region { Jaw, Brows, Nose, Eyes, Mouth };
constexpr int kRegionCount = 5;
Region regionOf(int point);
const char* regionName(Region region);

struct MeshMap {
  std::array<std::vector<int>, dataset::kLandmarkCount> vertices;    // per iBUG point, its mesh vertices
  std::array<std::vector<double>, dataset::kLandmarkCount> weights;  // summing to 1
  // Throws std::invalid_argument when the mesh has fewer than kMeshVertices points.
  Landmarks apply(const mediapipe::MeshPoints& mesh) const;
};

// Learns the map from faces with both a mesh and labels (same order). Each point's vertices are
// the `neighbours` nearest on average (distances over the outer-eye-corner distance); the
// weights minimise the squared error over IOD, with a small ridge toward equal weights' change.
// Throws std::invalid_argument with fewer faces than `neighbours` or mismatched sizes.
MeshMap learnMeshMap(const std::vector<mediapipe::MeshPoints>& meshes, const std::vector<Landmarks>& labels,
                     int neighbours = 16, double ridge = 1e-4);

// Mean point error over IOD (of the truth) per region and over all 68, averaged over faces,
// and the median over faces of the all-68 error.
struct RegionErrors {
  std::array<double, kRegionCount> region{};
  double mean = 0, median = 0;
};
RegionErrors regionErrors(const std::vector<Landmarks>& predicted, const std::vector<Landmarks>& truth);

// How a label is made: per region, the map's point alone or the mean with the second teacher,
// and the second teacher's typical distance from the map there (its p90 over the validation
// photos, over IOD), the scale of the confidence.
struct Recipe {
  MeshMap map;
  std::array<bool, kRegionCount> averageWithRegressor{};
  std::array<double, kRegionCount> agreementScale{};
};

struct Label {
  Landmarks points;
  std::array<double, dataset::kLandmarkCount> confidence{};  // exp(−½ (d / scale)²), d the teachers' distance / IOD
  double meanConfidence() const;
};
Label combine(const Recipe& recipe, const Landmarks& mapped, const Landmarks& regressor);

// The pool of expressive clips (models/teacher.yaml): the clips labelled for training and the
// clips kept out as checks, paths relative to $DDE_DATA_DIR/expressive.
struct PoolSettings {
  int every = 1;              // every n-th frame with a face
  double faceSize = 220;      // crops downscaled so the landmark box is at most this many pixels
  double minConfidence = 0.2; // frames with a lower mean confidence are left out
  std::vector<std::string> train, check;
};
// Throws std::runtime_error naming the file and key when it is unreadable or a value is wrong.
PoolSettings readSettings(const std::filesystem::path& file);
// "liveportrait-source/s13.mp4" -> "liveportrait-source__s13": the reference's and the folder's name.
std::string clipKey(const std::string& clip);

// A text file ("dde-teacher 1", a line per region, a line per point). Both throw
// std::runtime_error with one sentence naming the file (and line).
void saveRecipe(const std::filesystem::path& file, const Recipe& recipe);
Recipe loadRecipe(const std::filesystem::path& file);

}  // namespace dde::teacher
