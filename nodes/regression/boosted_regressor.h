// The two-level boosted regressor of Cao et al. 2012 (ESR): a sequence of stages; each
// stage reads the intensities at its own triangle-indexed feature points (located from the
// stage's starting estimate) and sums the bin outputs of its weak learners: ferns (ESR: the
// same F binary tests on pixel differences for every sample) or regression trees (ERT,
// Kazemi & Sullivan 2014: a test per node, 2^F leaves). Bin outputs live in a per-stage basis
// of the targets (identity when no basis is used) and are stored quantised in the model file.
// Generic: the targets are any vector; a ShapePlacement maps them to anchor points.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "framework/binary_io.h"
#include "nodes/regression/shape_placement.h"
#include "nodes/regression/triangle_features.h"

namespace dde::regression {

struct PixelTest {
  std::uint16_t first, second;  // feature point indices: the test is I[first] - I[second] > threshold
  float threshold;
};

class Fern {
 public:
  std::vector<PixelTest> tests;  // depth F, test d sets bit d of the bin index
  int bin(const float* intensities) const {
    // Branch-free: the tests' outcomes are coin flips a branch predictor would miss half the time.
    int index = 0;
    for (std::size_t d = 0; d < tests.size(); ++d)
      index |= static_cast<int>(intensities[tests[d].first] - intensities[tests[d].second] > tests[d].threshold) << d;
    return index;
  }
};

// A depth-F binary tree of pixel tests (ERT): nodes in breadth-first order (node n's
// children are 2n + 1 and 2n + 2), 2^F − 1 of them; the leaf reached is the bin.
class RegressionTree {
 public:
  std::vector<PixelTest> nodes;
  int bin(const float* intensities, int depth) const {
    int node = 0;
    for (int d = 0; d < depth; ++d) {
      const PixelTest& test = nodes[node];
      node = 2 * node + 1 + static_cast<int>(intensities[test.first] - intensities[test.second] > test.threshold);
    }
    return node - ((1 << depth) - 1);
  }
};

// How bin outputs are stored in the file: float32, or int16/int8 codes with a scale per fern.
enum class OutputCoding : std::uint8_t { Float32 = 32, Int16 = 16, Int8 = 8 };

class Stage {
 public:
  TriangleIndexedFeatures features;
  // The stage's weak learners: ferns or trees, never both. Everything said of ferns below
  // (rows, scales) holds for trees alike.
  std::vector<Fern> ferns;
  std::vector<RegressionTree> trees;
  Eigen::MatrixXf basis;    // target dimension × basis dimension (orthonormal columns)
  // (ferns × bins) × basis dimension, row = fern * bins + bin; row-major so that a bin's
  // output is contiguous (the runtime reads one row per fern).
  Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> outputs;
  int depth = 0;

  int bins() const { return 1 << depth; }
  int learnerCount() const { return static_cast<int>(trees.empty() ? ferns.size() : trees.size()); }
  // The bin of weak learner `l` for these intensities.
  int bin(int l, const float* intensities) const {
    return trees.empty() ? ferns[l].bin(intensities) : trees[l].bin(intensities, depth);
  }
  // Sum of the ferns' outputs (basis coefficients) for these intensities.
  Eigen::VectorXf coefficients(const float* intensities) const;
  // Makes coefficients() read int16 codes and one scale per fern instead of `outputs` (which
  // must already be quantised to `coding`; the same sums to float rounding): half the bytes, so a
  // stage's table (~0.6 MB) stays in a 1 MB L2 cache while the guesses run through it.
  void pack(OutputCoding coding);
  // The stage applied once: reads the features from `estimate`, returns the new estimate.
  Eigen::VectorXd apply(const cv::Mat& gray, const ShapePlacement& placement,
                        const Eigen::VectorXd& estimate, std::vector<float>& scratch) const;

 private:
  std::vector<std::int16_t> codes_;  // pack()'s copy of `outputs`: code × the fern's scale
  std::vector<float> codeScales_;
};

class BoostedRegressor {
 public:
  int targetDimension = 0;
  int anchorCount = 0;
  OutputCoding coding = OutputCoding::Int16;
  std::vector<Stage> stages;

  // Runs every stage (or the first `stageCount`) from `estimate`; `gray` is CV_8UC1.
  Eigen::VectorXd apply(const cv::Mat& gray, const ShapePlacement& placement, Eigen::VectorXd estimate,
                        int stageCount = -1) const;
  // The same for several estimates (estimate i placed by placements[i]), stage by stage: a
  // stage's bin outputs (~1 MB) then come from memory once for all of them, not once each
  // (measured: 10 DDE guesses 6.5 → 4.5 ms on one core). `parallel`: the estimates of a stage
  // in parallel when cores are free.
  std::vector<Eigen::VectorXd> applyAll(const cv::Mat& gray, const std::vector<const ShapePlacement*>& placements,
                                        std::vector<Eigen::VectorXd> estimates, int stageCount = -1,
                                        bool parallel = false) const;

  void save(BinaryWriter& out) const;
  static BoostedRegressor load(BinaryReader& in);
};

// Rounds bin outputs to what `coding` stores, one scale per fern (training applies the
// rounded outputs, so training and the loaded model agree exactly).
using OutputRows = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
void quantiseFernOutputs(Eigen::Ref<OutputRows> fernRows, OutputCoding coding);

}  // namespace dde::regression
