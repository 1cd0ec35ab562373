// The mouth's 20 landmarks read from its pixels, as the eyelids' opening is (eyelid.h): from a
// crop placed by the two mouth corners alone, by ridge regression, so that the fit gets the
// lips' shape (how far each lip moves, round against wide) where the DDE regressor's own mouth
// is least precise (docs/expressions.md, stage 14).
//
// Method. A cascade of ridge regressions, each to the principal components of its target (one
// regression with a column per component). The shape is written in the frame of the corners
// that placed the crop (origin their midpoint, x towards iBUG 54, unit their distance), so the
// corners' own error is read too. The crop stages read the shape from a crop 1.6 mouth widths
// wide and tall, from 0.6 above the corner line to 1.0 below it (room for a dropped jaw), turned
// with it, `pixels` px per mouth width, each placed by the corners the one before read; then each
// point stage reads the shape's correction from an 8 x 8 px patch about each point read so far,
// as a supervised descent method does. The features are the eyelids'
// (nodes/appearance/crop_features.h). Trained on the train split's photos and their mirrors
// plus the teacher-labelled frames of the expressive pool's training clips (`dde train
// --config models/mouth_shape.yaml`), each mouth from its labelled corners and from corners
// jittered as the tracker's are.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>

namespace dde::eyes {

using MouthPoints = Eigen::Matrix<double, 2, 20>;  // iBUG 48-67

// The mouth's 20 landmarks of a 2 x 68 landmark matrix.
inline MouthPoints mouthLandmarks(const Eigen::Matrix2Xd& points) { return points.middleCols<20>(48); }

// The mouth in the frame of `from` (iBUG 48's place) and `to` (54's): 40 values x0 y0 x1 y1 ...;
// fromCornerFrame is its inverse.
Eigen::VectorXf toCornerFrame(const MouthPoints& mouth, const Eigen::Vector2d& from, const Eigen::Vector2d& to);
MouthPoints fromCornerFrame(const Eigen::VectorXf& shape, const Eigen::Vector2d& from, const Eigen::Vector2d& to);

struct MouthShapeStage {
  // false: the crop placed by the corners reads the shape in their frame; true: patches at the
  // current points read its correction, in the frame of the current corners.
  bool atPoints = false;
  Eigen::VectorXf mean;     // 40: the mean shape (or correction)
  Eigen::MatrixXf basis;    // 40 x K orthonormal components
  Eigen::MatrixXf weights;  // K x features
  Eigen::VectorXf bias;     // K

  // The mouth after this stage, from the mouth before it and the stage's features of it.
  MouthPoints applied(const MouthPoints& mouth, const Eigen::VectorXf& features) const;
};

struct MouthShapeModel {
  int pixels = 20;  // crop pixels per mouth width
  int cell = 6;     // gradient histogram cell, crop pixels
  double patch = 0.25;  // the point stages' patch side, mouth widths (8 x 8 px each)
  std::vector<MouthShapeStage> stages;
  std::uint64_t trainingFingerprint = 0;

  int featureCount() const;
  // A stage's features of the mouth read so far: a crop stage's the crop placed by its corners
  // (columns 0 and 6), a point stage's a patch about each of the 20 points, turned with the
  // corner line. Empty when the mouth is narrower than 10 frame pixels or a crop leaves the frame.
  Eigen::VectorXf features(const cv::Mat& gray, const MouthPoints& mouth, bool atPoints) const;
  // The mouth in frame pixels: the cascade from the corners of `start` (only its columns 0 and
  // 6 are used); none where a crop or a patch cannot be had. (The mean of three cascades from
  // corners moved across, as the eyelids are read, cost 3x for no gain: docs/expressions.md.)
  std::optional<MouthPoints> read(const cv::Mat& gray, const MouthPoints& start) const;

  void save(const std::filesystem::path& file) const;
  // Throws BinaryFileError naming the file when it is missing, corrupt or of another kind.
  static MouthShapeModel load(const std::filesystem::path& file);
};

struct MouthShapeTrainingConfig {
  int pixels = 20, cell = 6;  // the crop's layout (MouthShapeModel)
  int cropStages = 1;         // stages read from the corners' crop
  int pointStages = 2;        // then stages read from patches at the points
  double patch = 0.25;        // the point stages' patch side, mouth widths
  int jitters = 8;            // placements per mouth, the first at the labelled corners
  double jitterSigma = 0.04;  // corner jitter per axis, mouth widths
  double ridge = 0.01;        // relative to each standardised feature's variance
  double variance = 0.95;     // the share of the shapes' variance each stage's components keep
  std::uint32_t seed = 1;
  std::uint64_t fingerprint() const;
};

struct MouthShapeFace {
  cv::Mat gray;
  MouthPoints mouth;  // labelled
};

// The stages on `jitters` placements of every face.
MouthShapeModel trainMouthShapeModel(const std::vector<MouthShapeFace>& faces, const MouthShapeTrainingConfig& config);

}  // namespace dde::eyes
