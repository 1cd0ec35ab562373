// Training of the generic two-level boosted regressor (ESR, Cao et al. 2012): per stage,
// feature points located from each sample's current estimate, then weak learners fitted one
// after another to the residual targets: ferns (ESR: the 400×400 pixel covariance for
// correlation-based test selection, random thresholds) or regression trees (ERT, Kazemi &
// Sullivan 2014: each node's test the best of a few random candidates by the residual's
// reduction, the candidate's two points drawn with a prior on their distance). Multi-threaded (TBB) over samples with fixed chunking, so results depend
// only on the seed, never on the thread count or timing. Each stage's random numbers come
// from (seed, stage index), so resuming from a checkpoint reproduces an uninterrupted run.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "nodes/regression/boosted_regressor.h"
#include "nodes/regression/shape_placement.h"

namespace dde::regression {

enum class WeakLearner { Fern, Tree };
inline const char* learnerName(WeakLearner learner) { return learner == WeakLearner::Tree ? "trees" : "ferns"; }

struct RegressorConfig {
  int stages = 10;            // first level (ESR: 10; DDE paper: 15)
  WeakLearner learner = WeakLearner::Fern;
  int fernsPerStage = 500;    // second level, ferns or trees (ESR: 500; DDE paper: 300; ERT: 500)
  int fernDepth = 5;          // F (both papers: 5; ERT: 4)
  int treeSplits = 20;        // trees: random candidate tests per node (ERT: 20)
  double pairPrior = 0.1;     // trees: λ of the prior exp(−distance/λ) on a candidate's two
                              // points, unit-square units (ERT: 0.1); 0: uniform
  double learningRate = 1.0;  // ν: every bin output scaled by it (ESR: 1; ERT: 0.1)
  int featurePoints = 400;    // P per stage (both papers: 400)
  double featureSigma = 0.25; // Gaussian on the unit square of the mean shape
  double shrinkageBeta = 1000;  // ESR's β: bin output = ν·(sum of its residuals)/(|bin| + β) (ERT: 0)
  // Bin outputs from the median of the bin's residuals (per target-basis coordinate, times
  // ν·|bin|/(|bin| + β)) instead of their mean: boosting on the absolute error (Friedman's
  // LAD-TreeBoost). Where a bin's faces' targets are 0 for most and large for a few (the
  // sparse fitted expressions), the mean comes out on all of them; the median does not.
  bool medianLeaves = false;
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
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  // Reports a stage's progress after each weak learner (its index) and the residual left.
  using Progress = std::function<void(int learner, const RowMatrix& residual)>;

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
  // A weak learner's bin outputs from the residuals Yc of the samples in each bin (binOf).
  void setOutputs(Eigen::Ref<RowMatrix> outputs, const RowMatrix& Yc, const std::vector<int>& binOf) const;
  // One stage's weak learners, fitted to the residuals Yc (basis coefficients) of the samples
  // whose intensities are X; each learner's outputs are subtracted from Yc.
  void fitFerns(Stage& stage, const RowMatrix& X, RowMatrix& Yc, std::mt19937_64& rng, const Progress& progress) const;
  void fitTrees(Stage& stage, const AnchorPoints& unitMean, const RowMatrix& X, RowMatrix& Yc, std::mt19937_64& rng,
                const Progress& progress) const;

  Stage trainStage(int stageIndex, std::vector<TrainingSample>& samples, const AnchorPoints& unitMean,
                   const std::vector<Triangle>& triangles, double elapsedBefore, double totalWork);

  RegressorConfig config_;
  const std::vector<cv::Mat>& images_;
};

}  // namespace dde::regression
