// Trains the 2D landmark regressor (LandmarkModel2d) from labelled grayscale images: the
// training configuration (a YAML file, see models/cpr2d.yaml), the guess-truth pairs of ESR
// (each image paired with the shapes of other images placed in its landmark box, the box
// optionally jittered) and per-stage checkpoints from which an interrupted run resumes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "nodes/regression/landmark_model_2d.h"
#include "nodes/training/regressor_trainer.h"
#include "nodes/training/training_synthesis.h"

namespace dde::regression {

struct LandmarkTrainingConfig {
  RegressorConfig regressor;
  int initialGuesses = 20;    // guess-truth pairs per training image (ESR: 20)
  double boxJitter = 0.0;     // std. dev. of the box centre shift and log size, in box sizes
  bool mirror = true;         // also train on every image flipped (done by the caller)
  int maxImages = 0;          // use only the first N training faces; 0 = all
  bool calibrateDetector = true;  // learn the detector → landmark box mapping (dde train)
  // Turned, photometric and occluded copies of the training faces (training_synthesis.h),
  // made by `dde train` from the train split's fits (dde fit), which it then needs.
  SynthesisCounts synthesis;
  int storedGuesses = 20;     // training shapes kept in the model as test-time guesses
  int runtimeGuesses = 10;    // guesses used by default at test time (ESR: 5; 10 measured better)

  // Hash of every setting that changes the trained stages (not threads/progress or the
  // runtime settings, and not the stage count: a longer run extends a shorter one).
  std::uint64_t fingerprint() const;
};

// Reads a training configuration; every error names the file and the key and what was
// expected (unknown keys are errors, so a typo does not silently train the default).
LandmarkTrainingConfig loadLandmarkTrainingConfig(const std::filesystem::path& file);

struct LabelledImage {
  std::string name;
  cv::Mat gray;       // CV_8UC1
  Points2d points;    // pixels
};

class LandmarkTrainer2d {
 public:
  explicit LandmarkTrainer2d(LandmarkTrainingConfig config) : config_(std::move(config)) {}

  // Trains on `images` (mirrored copies included by the caller when config.mirror). With a
  // checkpoint path, writes the model after every stage there and resumes from it when it
  // exists and was made by the same configuration and images.
  LandmarkModel2d train(const std::vector<LabelledImage>& images,
                        const std::filesystem::path& checkpoint = {}) const;

  // The guess-truth pairs (deterministic for the seed); exposed for tests.
  std::vector<TrainingSample> makeSamples(const std::vector<LabelledImage>& images,
                                          const std::shared_ptr<const Eigen::VectorXd>& meanShape) const;

 private:
  LandmarkTrainingConfig config_;
};

}  // namespace dde::regression
