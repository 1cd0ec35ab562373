// Training of the generic two-level boosted regressor (ESR, Cao et al. 2012): per stage,
// feature points located from each sample's current estimate, the 400×400 pixel covariance
// for correlation-based feature selection, then ferns fitted one after another to the
// residual targets. Multi-threaded (TBB) over samples with fixed chunking, so results depend
// only on the seed, never on the thread count or timing. Each stage's random numbers come
// from (seed, stage index), so resuming from a checkpoint reproduces an uninterrupted run.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "nodes/regression/boosted_regressor.h"
#include "nodes/regression/shape_placement.h"

namespace dde::regression {

struct RegressorConfig {
  int stages = 10;            // first level (ESR: 10; DDE paper: 15)
  int fernsPerStage = 500;    // second level (ESR: 500; DDE paper: 300)
  int fernDepth = 5;          // F (both papers: 5)
  int featurePoints = 400;    // P per stage (both papers: 400)
  double featureSigma = 0.25; // Gaussian on the unit square of the mean shape
  double shrinkageBeta = 1000;  // ESR's β: bin output shrunk by 1/(1+β/|bin|)
  int basisDimension = 0;     // per-stage target basis size; 0 = the full target space
  OutputCoding coding = OutputCoding::Int16;
  std::uint64_t seed = 1;
  int threads = 2;
  bool progress = true;       // progress and ETA on stderr
};

// One guess-truth pair on one image.
struct TrainingSample {
  int image = 0;                 // index into the training images
  Eigen::VectorXd estimate;      // the current guess (updated by training)
  Eigen::VectorXd truth;         // the target
  std::shared_ptr<const ShapePlacement> placement;
};

struct StageReport {
  int stage = 0;               // 0-based index of the stage just trained
  double residualBefore = 0;   // RMS of the local-frame residual over samples and targets
  double residualAfter = 0;
  double seconds = 0;
};

class RegressorTrainer {
 public:
  // `images` are CV_8UC1; every sample's image index must refer to one of them.
  RegressorTrainer(RegressorConfig config, const std::vector<cv::Mat>& images);

  // Trains the remaining stages after those of `partial` (empty: from scratch), updating the
  // samples' estimates; `onStage` runs after every stage with the regressor so far (for
  // checkpoints); `beforeStage` runs before every stage trained, with its index, and may
  // change the samples' truths (later stages learning another target). Throws
  // std::invalid_argument for inconsistent samples.
  BoostedRegressor train(std::vector<TrainingSample>& samples, BoostedRegressor partial = {},
                         const std::function<void(const BoostedRegressor&, const StageReport&)>& onStage = {},
                         const std::function<void(int, std::vector<TrainingSample>&)>& beforeStage = {});

  // RMS of the local-frame residuals of the samples as they are now.
  static double residual(const std::vector<TrainingSample>& samples);

 private:
  Stage trainStage(int stageIndex, std::vector<TrainingSample>& samples, const AnchorPoints& unitMean,
                   const std::vector<Triangle>& triangles, double elapsedBefore, double totalWork);

  RegressorConfig config_;
  const std::vector<cv::Mat>& images_;
};

}  // namespace dde::regression
