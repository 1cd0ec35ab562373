// Eye opening from the eye's pixels: how far apart the lids are, and how far the lower lid
// lies below the corner line, read from a crop placed by the two eye corners only. The
// regressed lid landmarks hardly move on quick blinks (their opening stays at 0.34 of the eye
// width where MediaPipe's falls to 0.13: docs/expressions.md) nor when the lower lid rises
// (eyeSquint), while the corners stay put, so the crop between them shows the lids.
//
// Method. The crop is 1.5 x 1 eye widths about the corner midpoint, kLidPixels px per eye
// width, turned so the outer corner is on the left for both eyes (the right eye is mirrored).
// Its features are the standardised gray levels at half that resolution and a
// histogram of gradient orientations per 6 x 6 px cell; one ridge regression from them gives the
// opening (the mean distance of the two lid-point pairs over the corner distance, as the iBUG
// labels place them), another the lower lid's depth (lowerLidDepth). Both are trained on both
// eyes of every training photo and teacher-labelled frame, with the corners jittered as the
// tracker's own are (`dde train --config models/eyelids.yaml`). A ridge regression reads rare
// values towards the common one (shut eyes read 0.15); its reading's line against the labelled
// value, measured on faces it was not trained on (two folds), turns a reading back into a
// value, so that a shut eye reads shut (docs/expressions.md, stages 8 and 16).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "framework/binary_io.h"

namespace dde::eyes {

inline constexpr int kLidPixels = 24;  // crop pixels per eye width

// The features of one eye; empty when the eye is narrower than minWidth frame pixels or its
// crop leaves the frame. eye: the eye's six iBUG landmarks (2 x 6); only its corners are used.
Eigen::VectorXf eyelidFeatures(const cv::Mat& gray, const Eigen::Matrix<double, 2, 6>& eye, bool leftEye,
                               double minWidth = 7);

// The lid opening of the six landmarks (mean of |p1 - p5| and |p2 - p4| over |p0 - p3|).
double landmarkOpening(const Eigen::Matrix<double, 2, 6>& eye);

// How far the lower lid (p4, p5) lies below the corner line p0-p3, on average, over |p0 - p3|
// (the ICT model's open eye: 0.10; its eyeSquint at 1 raises it to 0.04).
double lowerLidDepth(const Eigen::Matrix<double, 2, 6>& eye);

// A weight from a measurement and the face model's values of it with the weight at 0 and at
// 1 (eyeBlink from the opening, eyeSquint from the lower lid's depth): the fraction of the way
// from the one to the other, in [0, 1]; 0 for a NaN measurement or a model whose value does
// not fall from weight 0 to 1.
double weightBetween(double measured, double atZero, double atOne);

// A ridge regression from a crop's features to one value, and the line that turns its
// reading back into that value.
struct RidgeReading {
  Eigen::VectorXf weights;  // one per feature
  float bias = 0;
  // The reading's line against the labelled value: reading = readingOffset + readingSlope × value.
  float readingOffset = 0, readingSlope = 1;

  // The regression's reading of one crop's features.
  double reading(const Eigen::VectorXf& features) const;
  // The value a reading stands for: the reading through the reading's line, clamped at 0.
  double valueOf(double reading) const;
  void put(BinaryWriter& out) const;
  // Fails IN (naming the file) for another feature count or implausible numbers.
  static RidgeReading get(BinaryReader& in, int featureCount);
};

// What the eyelid reader reads of one eye.
struct EyelidReading {
  double opening = 0;   // landmarkOpening's unit
  double lowerLid = 0;  // lowerLidDepth's unit
};

struct EyelidModel {
  RidgeReading opening, lowerLid;
  std::uint64_t trainingFingerprint = 0;

  // The eye's opening and lower lid: the mean reading over three crops (shifted across the
  // eye) through each reading's line; none where eyelidFeatures gives none.
  std::optional<EyelidReading> read(const cv::Mat& gray, const Eigen::Matrix<double, 2, 6>& eye, bool leftEye) const;

  void save(const std::filesystem::path& file) const;
  // Throws BinaryFileError naming the file when it is missing, corrupt, of another kind, or
  // made for another crop resolution or feature count.
  static EyelidModel load(const std::filesystem::path& file);
};

struct EyelidTrainingConfig {
  int jitters = 8;            // crops per eye, each with its corners moved at random
  double jitterSigma = 0.04;  // corner jitter per axis, eye widths (the tracker's corner error)
  double ridge = 0.01;        // ridge weight, relative to each standardised feature's variance
  std::uint32_t seed = 1;
  std::uint64_t fingerprint() const;
};

struct EyelidSample {
  Eigen::VectorXf features;
  float opening = 0, lowerLid = 0;  // of the labelled landmarks
  std::uint32_t face = 0;           // which labelled face (the reading's line is measured across faces)
};
// Both eyes of labelled face number FACE (landmarks 2 x 68), `jitters` crops each (the first
// unjittered).
void addEyelidSamples(const cv::Mat& gray, const Eigen::Matrix2Xd& landmarks, std::uint32_t face, int jitters,
                      double jitterSigma, std::mt19937& random, std::vector<EyelidSample>& samples);

// Ridge regressions of the opening and of the lower lid on the standardised features, and
// their readings' lines: the readings of each half of the faces by a regression trained on the
// other half.
EyelidModel trainEyelidModel(const std::vector<EyelidSample>& samples, const EyelidTrainingConfig& config);

}  // namespace dde::eyes
