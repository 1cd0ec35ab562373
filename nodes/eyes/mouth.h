// Mouth opening from the mouth's pixels, as the eyelids are read (eyelid.h): how far apart the
// inner lips are, read from a crop placed by the two mouth corners only. The DDE regressor's
// inner lips follow a wide-open mouth at about half its amplitude (cap12's jawOpen p95 0.19
// where MediaPipe's is 0.47: models/teacher.md), while its mouth corners sit well.
//
// Method. The crop is 1.6 mouth widths wide and tall about the corner midpoint, from 0.6 above
// the corner line to 1.0 below it (room for a dropped jaw), kMouthPixels px per mouth width,
// turned with the corner line. Its features are the eyelids' (nodes/appearance/crop_features.h);
// a ridge regression gives the opening in the unit of mouthOpening() (the mean of the three
// inner-lip pairs' distances over the corner distance, as the labels place them), with the
// reading's line measured on folds of faces it was not trained on (eyelid.h), so that rare wide
// openings read full. Trained on the train split's photos and their mirrors plus the
// teacher-labelled frames of the expressive pool's training clips (`dde train --config
// models/mouth.yaml`).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/eyes/eyelid.h"

namespace dde::eyes {

inline constexpr int kMouthPixels = 20;  // crop pixels per mouth width

// The mouth's 20 iBUG landmarks (48-67) of a 2 x 68 landmark matrix.
inline Eigen::Matrix<double, 2, 20> mouthLandmarks(const Eigen::Matrix2Xd& points) { return points.middleCols<20>(48); }

// The inner-lip opening of the 20 mouth landmarks: the mean of |61-67|, |62-66|, |63-65| over
// the corner distance |48-54| (0 when the corners coincide).
double mouthOpening(const Eigen::Matrix<double, 2, 20>& mouth);

// The crop's features; empty when the mouth is narrower than minWidth frame pixels or its crop
// leaves the frame. Only the corners (mouth columns 0 and 6) place it.
Eigen::VectorXf mouthFeatures(const cv::Mat& gray, const Eigen::Matrix<double, 2, 20>& mouth, double minWidth = 10);
int mouthFeatureCount();

struct MouthModel : RidgeReading {
  double predict(const Eigen::VectorXf& features) const;  // the regression's reading of one crop
  // The mouth's opening: the mean reading over three crops (the corners, and both moved up and
  // down by 0.04 mouth widths) through the reading's line; none where mouthFeatures gives none.
  std::optional<double> opening(const cv::Mat& gray, const Eigen::Matrix<double, 2, 20>& mouth) const;

  void save(const std::filesystem::path& file) const;
  // Throws BinaryFileError naming the file when it is missing, corrupt or of another kind.
  static MouthModel load(const std::filesystem::path& file);
};

// The eyelids' settings (jitters, jitter sigma in mouth widths, ridge, seed).
using MouthTrainingConfig = EyelidTrainingConfig;
std::uint64_t mouthFingerprint(const MouthTrainingConfig& config);

// The mouth of one labelled face (landmarks 2 x 68), `jitters` crops (the first unjittered,
// the rest with each corner moved by jitterSigma mouth widths per axis). `group` says which
// faces belong together (a photo and its mirror, or one clip's frames): the reading's line is
// measured on folds of groups (sample.face = group).
void addMouthSamples(const cv::Mat& gray, const Eigen::Matrix2Xd& landmarks, std::uint32_t group, int jitters,
                     double jitterSigma, std::mt19937& random, std::vector<EyelidSample>& samples);

// The eyelids' ridge regression (trainEyelidModel) on mouth crops. Its reading's line is the
// eyelids' (two folds of all groups) when lineGroups is 0; otherwise it is measured on the
// samples of groups >= lineGroups alone (the video frames, the tracker's domain), each half of
// those groups read by a regression trained on everything but them.
MouthModel trainMouthModel(const std::vector<EyelidSample>& samples, const MouthTrainingConfig& config,
                           std::uint32_t lineGroups = 0);

}  // namespace dde::eyes
