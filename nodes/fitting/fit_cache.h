// The fit cache: per labelled face, the DDE unknowns fitted to its landmarks (paper §4.1
// "Training data preparation") — what the regressor's trainer reads instead of re-fitting.
// `dde fit --images DIR --out CACHE` writes it (tools/dde/cmd_fit.cpp).
//
//   dde::fitting::FitCache cache = dde::fitting::loadFitCache("build/faces.ddefit");
//   for (const auto& face : cache.faces) {
//     cv::Mat image = cv::imread(face.image.string());
//     if (face.mirrored) cv::flip(image, image, 1);     // the fit is of the flipped photo
//     // face.points == projection of (u, e, R, t; f, principalPoint) + face.displacement
//   }
//
// Mirroring. The trainer doubles its data with mirrored photos (paper-style augmentation,
// algorithm-notes.md). A mirrored face is stored as its own entry (mirrored = true): its
// landmarks are dataset::mirrorLandmarks(points, imageWidth), its principal point
// dataset::mirrorPoint(...), and all of (u, e, R, t, f) were fitted to those mirrored
// landmarks (the ICT identity modes are not left/right symmetric, so a fit cannot simply be
// mirrored). Entries come in the order original, mirror, original, mirror, ... by name.
//
// File format (".ddefit", little-endian): magic "DDEFIT\0\0" | format version u32 |
// payload size u64 | FNV-1a 64 of the payload | payload. A missing, truncated, corrupt or
// other-version file throws FitCacheError naming the file.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/dataset/dataset.h"
#include "nodes/face_model/landmarks.h"

namespace dde::fitting {

class FitCacheError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kFitCacheVersion = 2;  // 2: the shared binary layout (framework/binary_io.h)

struct FittedFace {
  std::string name;                  // dataset name, e.g. "afw/1051618982_1"
  bool mirrored = false;             // the fit is of the horizontally flipped photo
  std::filesystem::path image;       // the photo as found by `dde fit` (never flipped on disk)
  int imageWidth = 0, imageHeight = 0;
  dataset::Landmarks points;         // labelled landmarks (mirrored when `mirrored`), pixels
  Eigen::Vector2d principalPoint;    // pixels of this (possibly flipped) image
  double focal = 0;                  // f in pixels
  Eigen::VectorXd identity;          // u, size FitCache::identityCount
  Eigen::VectorXd expression;        // e in [0,1], size FitCache::expressionCount
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // R: model → camera
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();         // t, centimetres
  dataset::Landmarks displacement;   // D = points − projection of the fitted mesh
  face::LandmarkBindings bindings{};  // vertex choice of the fit (contour 0-16 for this pose)
  double meanResidual = 0;           // mean |d_k| over the 68 landmarks, pixels
};

struct FitCache {
  int identityCount = 0;             // modes of the face model used for fitting
  int expressionCount = 0;
  std::vector<FittedFace> faces;
};

// The landmark offsets of the fits' model plus, per internal landmark, the median over the
// cache's fits of the labelled point minus the fit's projection without expression, carried
// back into model space at the point's depth (FaceModel::landmarkOffsets; contour 0-16 zero).
Eigen::Matrix3Xd medianLandmarkOffsets(const face::FaceModel& model, const FitCache& cache);

// The face's photo as it was fitted: gray, flipped when the fit is of the mirror. Throws naming
// the photo and `cacheName` when it cannot be read or is not the size it was fitted at.
cv::Mat fittedImage(const FittedFace& face, const std::string& cacheName);

// Writes atomically (temporary file renamed into place). Throws FitCacheError on I/O failure.
void saveFitCache(const std::filesystem::path& file, const FitCache& cache);

// Throws FitCacheError with one sentence naming the file when it is missing, truncated,
// corrupt (checksum), of another format version, or inconsistent.
FitCache loadFitCache(const std::filesystem::path& file);

}  // namespace dde::fitting
