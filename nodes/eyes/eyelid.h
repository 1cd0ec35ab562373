// Eye opening from the eye's pixels: how far apart the lids are, read from a crop placed by
// the two eye corners only. The regressed lid landmarks hardly move on quick blinks (their
// opening stays at 0.34 of the eye width where MediaPipe's falls to 0.13: models/expressions.md),
// while the corners stay put, so the crop between them shows the closed lid.
//
// Method. The crop is 1.5 x 1 eye widths about the corner midpoint, kLidPixels px per eye
// width, turned so the outer corner is on the left for both eyes (the right eye is mirrored).
// Its features are the standardised gray levels at half that resolution and a
// histogram of gradient orientations per 6 x 6 px cell; a ridge regression from them gives the
// opening, in the unit of EyeObservation::opening (the mean distance of the two lid-point
// pairs over the corner distance, as the iBUG labels place them). It is trained on both eyes
// of every training photo with the corners jittered as the tracker's own are
// (`dde train --config models/eyelids.yaml`). A ridge regression reads rare openings towards
// the common one (shut eyes read 0.15); its reading's line against the labelled opening,
// measured on faces it was not trained on (two folds of the train split), turns a reading back
// into an opening, so that a shut eye reads shut (models/expressions.md, stage 8).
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

// An eye's ARKit eyeBlink from its measured opening and the face model's openings with that
// eye's blink at 0 and at 1: the fraction of the way from open to shut, in [0, 1] (0 for a
// NaN measurement).
double blinkWeight(double measured, double openAtZero, double openAtOne);

// What the eyelid reader stores: a ridge regression from a crop's features to an opening, and
// the line that turns its reading back into an opening.
struct RidgeReading {
  Eigen::VectorXf weights;  // one per feature
  float bias = 0;
  // The reading's line against the labelled opening: reading = readingOffset + readingSlope × opening.
  float readingOffset = 0, readingSlope = 1;
  std::uint64_t trainingFingerprint = 0;

  // The opening a reading stands for: the reading through the reading's line, clamped at 0.
  double openingOf(double reading) const;
  // The file of FORMAT, made for crops of RESOLUTION pixels per width. load() throws
  // BinaryFileError naming the file when it is missing, corrupt, of another kind, or made for
  // another resolution or feature count.
  void save(const std::filesystem::path& file, const BinaryFormat& format, int resolution) const;
  static RidgeReading load(const std::filesystem::path& file, const BinaryFormat& format, int resolution,
                           int featureCount);
};

struct EyelidModel : RidgeReading {
  // The regression's reading of one crop's features (eyelidFeatures), clamped at 0.
  double predict(const Eigen::VectorXf& features) const;
  // The eye's opening: the mean reading over three crops (shifted across the eye) through the
  // reading's line, clamped at 0; none where eyelidFeatures gives none.
  std::optional<double> opening(const cv::Mat& gray, const Eigen::Matrix<double, 2, 6>& eye, bool leftEye) const;

  void save(const std::filesystem::path& file) const;
  // Throws BinaryFileError naming the file when it is missing, corrupt or of another kind.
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
  float opening = 0;       // of the labelled landmarks
  std::uint32_t face = 0;  // which labelled face (the reading's line is measured across faces)
};
// Both eyes of labelled face number FACE (landmarks 2 x 68), `jitters` crops each (the first
// unjittered).
void addEyelidSamples(const cv::Mat& gray, const Eigen::Matrix2Xd& landmarks, std::uint32_t face, int jitters,
                      double jitterSigma, std::mt19937& random, std::vector<EyelidSample>& samples);

// Ridge regression of the opening on the standardised features, and the reading's line: the
// readings of each half of the faces by a regression trained on the other half.
EyelidModel trainEyelidModel(const std::vector<EyelidSample>& samples, const EyelidTrainingConfig& config);

}  // namespace dde::eyes
