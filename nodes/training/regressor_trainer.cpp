#include "nodes/training/regressor_trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <Eigen/Eigenvalues>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

namespace dde::regression {

namespace {

using Clock = std::chrono::steady_clock;

// Reductions are summed over a fixed number of chunks in a fixed order: the result does not
// depend on how TBB schedules them.
constexpr int kChunks = 32;

template <class Body>
void forChunks(Eigen::Index count, Body body) {
  tbb::parallel_for(0, kChunks, [&](int chunk) {
    const Eigen::Index begin = count * chunk / kChunks, end = count * (chunk + 1) / kChunks;
    if (end > begin) body(chunk, begin, end);
  });
}

std::string clockText(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char text[32];
  if (s >= 3600) std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  else std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  return text;
}

}  // namespace

RegressorTrainer::RegressorTrainer(RegressorConfig config, const std::vector<cv::Mat>& images)
    : config_(config), images_(images) {
  if (config_.stages < 1 || config_.fernsPerStage < 1 || config_.fernDepth < 1 || config_.fernDepth > 12 ||
      config_.featurePoints < 2 || config_.featurePoints > 65535 || config_.featureSigma <= 0 ||
      config_.shrinkageBeta < 0 || config_.basisDimension < 0 || config_.threads < 1 || config_.treeSplits < 1 ||
      config_.pairPrior < 0 || !(config_.learningRate > 0 && config_.learningRate <= 1))
    throw std::invalid_argument("regressor configuration out of range");
}

double RegressorTrainer::residual(const std::vector<TrainingSample>& samples) {
  double sum = 0;
  Eigen::Index count = 0;
  for (const auto& s : samples) {
    sum += s.placement->toLocal(s.estimate, s.truth - s.estimate).squaredNorm();
    count += s.truth.size();
  }
  return count ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

BoostedRegressor RegressorTrainer::train(std::vector<TrainingSample>& samples, BoostedRegressor partial,
                                         const std::function<void(const BoostedRegressor&, const StageReport&)>& onStage,
                                         const std::function<void(int, std::vector<TrainingSample>&)>& beforeStage) {
  if (samples.empty()) throw std::invalid_argument("no training samples");
  const int dimension = static_cast<int>(samples.front().truth.size());
  for (const auto& s : samples) {
    if (s.image < 0 || s.image >= static_cast<int>(images_.size()) || !s.placement ||
        s.truth.size() != dimension || s.estimate.size() != dimension)
      throw std::invalid_argument("inconsistent training sample");
    if (images_[s.image].type() != CV_8UC1) throw std::invalid_argument("training images must be 8-bit grayscale");
  }
  tbb::global_control threadLimit(tbb::global_control::max_allowed_parallelism, config_.threads);

  // Reference shape for the triangulation: every truth's anchors in its unit square, averaged.
  std::vector<AnchorPoints> truthAnchors(samples.size());
  tbb::parallel_for(std::size_t{0}, samples.size(),
                    [&](std::size_t i) { truthAnchors[i] = samples[i].placement->anchors(samples[i].truth); });
  const AnchorPoints unitMean = meanUnitSquareShape(truthAnchors);
  const std::vector<Triangle> triangles = delaunayTriangles(unitMean);

  BoostedRegressor regressor = std::move(partial);
  if (regressor.stages.empty()) {
    regressor.targetDimension = dimension;
    regressor.anchorCount = static_cast<int>(unitMean.rows());
    regressor.coding = config_.coding;
  } else {
    if (regressor.targetDimension != dimension || regressor.anchorCount != unitMean.rows() ||
        regressor.coding != config_.coding)
      throw std::invalid_argument("the checkpoint does not match this training configuration");
    // Bring the guesses to where the finished stages put them (the runtime code path).
    tbb::parallel_for(std::size_t{0}, samples.size(), [&](std::size_t i) {
      auto& s = samples[i];
      s.estimate = regressor.apply(images_[s.image], *s.placement, s.estimate);
    });
  }

  const auto start = Clock::now();
  const int first = static_cast<int>(regressor.stages.size());
  const double totalWork = static_cast<double>(config_.stages - first) * config_.fernsPerStage;
  for (int s = first; s < config_.stages; ++s) {
    if (beforeStage) beforeStage(s, samples);
    const auto stageStart = Clock::now();
    StageReport report;
    report.stage = s;
    report.residualBefore = residual(samples);
    const double elapsed = std::chrono::duration<double>(stageStart - start).count();
    regressor.stages.push_back(
        trainStage(s, samples, unitMean, triangles, elapsed, totalWork - static_cast<double>(s - first) * config_.fernsPerStage));
    report.residualAfter = residual(samples);
    report.seconds = std::chrono::duration<double>(Clock::now() - stageStart).count();
    if (config_.progress)
      std::fprintf(stderr, "\r[train] stage %d/%d done in %s: residual %.5f -> %.5f%*s\n", s + 1, config_.stages,
                   clockText(report.seconds).c_str(), report.residualBefore, report.residualAfter, 20, "");
    if (onStage) onStage(regressor, report);
  }
  return regressor;
}

Stage RegressorTrainer::trainStage(int stageIndex, std::vector<TrainingSample>& samples, const AnchorPoints& unitMean,
                                   const std::vector<Triangle>& triangles, double elapsedBefore, double remainingWork) {
  std::seed_seq seeds{static_cast<std::uint32_t>(config_.seed), static_cast<std::uint32_t>(config_.seed >> 32),
                      static_cast<std::uint32_t>(stageIndex)};
  std::mt19937_64 rng(seeds);
  const auto N = static_cast<Eigen::Index>(samples.size());
  const int P = config_.featurePoints;
  const int D = static_cast<int>(samples.front().truth.size());

  Stage stage;
  stage.depth = config_.fernDepth;
  stage.features = TriangleIndexedFeatures::sample(unitMean, triangles, P, config_.featureSigma, rng);

  // Intensities at the feature points and residuals in the local frame, per sample.
  RowMatrix X(N, P);
  RowMatrix Y(N, D);
  tbb::parallel_for(Eigen::Index{0}, N, [&](Eigen::Index i) {
    const auto& s = samples[i];
    stage.features.read(images_[s.image], s.placement->anchors(s.estimate), X.row(i).data());
    Y.row(i) = s.placement->toLocal(s.estimate, s.truth - s.estimate).cast<float>().transpose();
  });

  // Target basis: leading eigenvectors of the residuals' second moment (outputs are bin
  // means of residuals, so they live near that span).
  if (config_.basisDimension > 0 && config_.basisDimension < D) {
    std::vector<Eigen::MatrixXd> partial(kChunks, Eigen::MatrixXd::Zero(D, D));
    forChunks(N, [&](int c, Eigen::Index b, Eigen::Index e) {
      const Eigen::MatrixXd block = Y.middleRows(b, e - b).cast<double>();
      partial[c] = block.transpose() * block;
    });
    Eigen::MatrixXd moment = Eigen::MatrixXd::Zero(D, D);
    for (const auto& m : partial) moment += m;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(moment);
    stage.basis = eigen.eigenvectors().rightCols(config_.basisDimension).rowwise().reverse().cast<float>();
  } else {
    stage.basis = Eigen::MatrixXf::Identity(D, D);
  }
  const int R = static_cast<int>(stage.basis.cols());
  RowMatrix Yc(N, R);
  forChunks(N, [&](int, Eigen::Index b, Eigen::Index e) { Yc.middleRows(b, e - b) = Y.middleRows(b, e - b) * stage.basis; });
  stage.outputs = Eigen::MatrixXf::Zero(static_cast<Eigen::Index>(config_.fernsPerStage) * stage.bins(), R);

  const auto stageStart = Clock::now();
  const bool tty = isatty(2);
  int lastReported = -1;
  const Progress progress = [&](int learner, const RowMatrix& residual) {
    if (!config_.progress) return;
    const double stageSeconds = std::chrono::duration<double>(Clock::now() - stageStart).count();
    const double done = learner + 1;
    const double rate = stageSeconds / done;  // seconds per learner, this stage
    const int percent = static_cast<int>(100.0 * done / config_.fernsPerStage);
    if (tty || percent / 10 != lastReported / 10 || learner + 1 == config_.fernsPerStage) {
      std::fprintf(stderr, "%s[train] stage %d/%d %s %d/%d  elapsed %s  ETA %s  residual %.5f%s", tty ? "\r" : "",
                   stageIndex + 1, config_.stages, config_.learner == WeakLearner::Tree ? "tree" : "fern", learner + 1,
                   config_.fernsPerStage, clockText(elapsedBefore + stageSeconds).c_str(),
                   clockText(rate * (remainingWork - done)).c_str(),
                   std::sqrt(residual.squaredNorm() / (static_cast<double>(N) * D)), tty ? "" : "\n");
      lastReported = percent;
    }
  };
  if (config_.learner == WeakLearner::Tree) fitTrees(stage, unitMean, X, Yc, rng, progress);
  else fitFerns(stage, X, Yc, rng, progress);

  stage.pack(config_.coding);
  // New estimates through the runtime code path, so a resumed run sees the same estimates.
  tbb::parallel_for(Eigen::Index{0}, N, [&](Eigen::Index i) {
    auto& s = samples[i];
    std::vector<float> scratch;
    s.estimate = stage.apply(images_[s.image], *s.placement, s.estimate, scratch);
  });
  return stage;
}

// A bin's output from its samples' residuals: ν × their mean, shrunk by β (ESR), or ν × their
// median with the same shrinkage (config_.medianLeaves).
void RegressorTrainer::setOutputs(Eigen::Ref<RowMatrix> outputs, const RowMatrix& Yc, const std::vector<int>& binOf) const {
  const Eigen::Index bins = outputs.rows(), R = Yc.cols();
  if (!config_.medianLeaves) {  // one pass over the samples
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(bins, R);
    std::vector<int> counts(static_cast<std::size_t>(bins), 0);
    for (Eigen::Index i = 0; i < Yc.rows(); ++i) {
      sums.row(binOf[i]) += Yc.row(i).cast<double>();
      ++counts[static_cast<std::size_t>(binOf[i])];
    }
    for (Eigen::Index b = 0; b < bins; ++b)
      if (counts[b] > 0)
        outputs.row(b) = (config_.learningRate * sums.row(b) / (counts[b] + config_.shrinkageBeta)).cast<float>();
  } else {
    std::vector<std::vector<Eigen::Index>> members(static_cast<std::size_t>(bins));
    for (Eigen::Index i = 0; i < Yc.rows(); ++i) members[static_cast<std::size_t>(binOf[i])].push_back(i);
    tbb::parallel_for(Eigen::Index{0}, bins, [&](Eigen::Index b) {
      const auto& in = members[static_cast<std::size_t>(b)];
      if (in.empty()) return;
      const double n = static_cast<double>(in.size());
      const double scale = config_.learningRate * n / (n + config_.shrinkageBeta);
      std::vector<float> values(in.size());
      const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
      for (Eigen::Index r = 0; r < R; ++r) {
        for (std::size_t k = 0; k < in.size(); ++k) values[k] = Yc(in[k], r);
        std::nth_element(values.begin(), middle, values.end());
        outputs(b, r) = static_cast<float>(scale * *middle);
      }
    });
  }
  quantiseFernOutputs(outputs, config_.coding);
}

void RegressorTrainer::fitFerns(Stage& stage, const RowMatrix& X, RowMatrix& Yc, std::mt19937_64& rng,
                                const Progress& progress) const {
  const Eigen::Index N = X.rows();
  const int P = static_cast<int>(X.cols());
  const int R = static_cast<int>(Yc.cols());
  const int F = stage.depth;
  const int bins = stage.bins();

  // Pixel means and covariance (the covariance trick: var(ρm − ρn) = Σmm + Σnn − 2Σmn).
  Eigen::RowVectorXf mean = Eigen::RowVectorXf::Zero(P);
  {
    std::vector<Eigen::RowVectorXd> partial(kChunks, Eigen::RowVectorXd::Zero(P));
    forChunks(N, [&](int c, Eigen::Index b, Eigen::Index e) {
      partial[c] = X.middleRows(b, e - b).cast<double>().colwise().sum();
    });
    Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(P);
    for (const auto& p : partial) sum += p;
    mean = (sum / static_cast<double>(N)).cast<float>();
  }
  RowMatrix Xc = X.rowwise() - mean;
  Eigen::MatrixXf covariance = Eigen::MatrixXf::Zero(P, P);
  {
    std::vector<Eigen::MatrixXf> partial(kChunks);
    forChunks(N, [&](int c, Eigen::Index b, Eigen::Index e) {
      const auto block = Xc.middleRows(b, e - b);
      partial[c] = block.transpose() * block;
    });
    for (const auto& p : partial)
      if (p.size()) covariance += p;
    covariance /= static_cast<float>(N);
  }

  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<double> quantile(0.25, 0.75);
  std::vector<int> binOf(N);
  std::vector<float> difference(N);
  std::vector<Eigen::MatrixXf> partialC(kChunks);
  stage.ferns.resize(config_.fernsPerStage);

  for (int f = 0; f < config_.fernsPerStage; ++f) {
    // F random directions in target space; the pixel differences that correlate best with
    // the residuals' projections on them become the fern's tests.
    Eigen::MatrixXf V(R, F);
    for (int d = 0; d < F; ++d)
      for (int r = 0; r < R; ++r) V(r, d) = gauss(rng);
    Eigen::MatrixXf Z(N, F);
    forChunks(N, [&](int, Eigen::Index b, Eigen::Index e) { Z.middleRows(b, e - b) = Yc.middleRows(b, e - b) * V; });
    Z.rowwise() -= Z.colwise().mean();
    forChunks(N, [&](int c, Eigen::Index b, Eigen::Index e) {
      partialC[c] = Xc.middleRows(b, e - b).transpose() * Z.middleRows(b, e - b);
    });
    Eigen::MatrixXf C = Eigen::MatrixXf::Zero(P, F);
    for (const auto& p : partialC)
      if (p.size()) C += p;

    Fern& fern = stage.ferns[f];
    fern.tests.resize(F);
    for (int d = 0; d < F; ++d) {
      float best = -1;
      int bestM = 0, bestN = 1;
      for (int m = 0; m < P; ++m)
        for (int n = m + 1; n < P; ++n) {
          const float variance = covariance(m, m) + covariance(n, n) - 2 * covariance(m, n);
          if (variance <= 1e-6f) continue;
          const float c = C(m, d) - C(n, d);
          const float score = c * c / variance;  // squared correlation up to a per-d constant
          if (score > best) best = score, bestM = m, bestN = n;
        }
      for (Eigen::Index i = 0; i < N; ++i) difference[i] = X(i, bestM) - X(i, bestN);
      // Random threshold: a random quantile in the central half of the difference's values
      // (extreme thresholds leave bins empty, which shrinkage then zeroes).
      const auto k = static_cast<std::size_t>(quantile(rng) * static_cast<double>(N - 1));
      std::nth_element(difference.begin(), difference.begin() + static_cast<std::ptrdiff_t>(k), difference.end());
      fern.tests[d] = {static_cast<std::uint16_t>(bestM), static_cast<std::uint16_t>(bestN), difference[k]};
    }

    for (Eigen::Index i = 0; i < N; ++i) binOf[i] = fern.bin(X.row(i).data());
    auto outputs = stage.outputs.middleRows(static_cast<Eigen::Index>(f) * bins, bins);
    setOutputs(outputs, Yc, binOf);
    for (Eigen::Index i = 0; i < N; ++i) Yc.row(i) -= outputs.row(binOf[i]);
    progress(f, Yc);
  }
}

void RegressorTrainer::fitTrees(Stage& stage, const AnchorPoints& unitMean, const RowMatrix& X, RowMatrix& Yc,
                                std::mt19937_64& rng, const Progress& progress) const {
  const Eigen::Index N = X.rows();
  const int P = static_cast<int>(X.cols());
  const int R = static_cast<int>(Yc.cols());
  const int depth = stage.depth;
  const int bins = stage.bins();
  const int candidates = config_.treeSplits;

  // The feature points on the mean shape's unit square, for the prior on a test's two points.
  std::vector<cv::Point2f> position;
  stage.features.locate(unitMean, position);
  std::uniform_int_distribution<int> point(0, P - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Rejection sampling; a prior so narrow that it rejects 10,000 draws takes the last one.
  auto drawPair = [&](PixelTest& test) {
    for (int attempt = 0;; ++attempt) {
      const int m = point(rng), n = point(rng);
      if (m == n) continue;
      const double distance = cv::norm(position[m] - position[n]);
      if (config_.pairPrior <= 0 || attempt >= 10000 || unit(rng) < std::exp(-distance / config_.pairPrior)) {
        test.first = static_cast<std::uint16_t>(m);
        test.second = static_cast<std::uint16_t>(n);
        return;
      }
    }
  };

  std::vector<int> nodeOf(N);    // each sample's node at the current level (index within the level)
  std::vector<Eigen::Index> order(N);  // samples grouped by node
  stage.trees.resize(config_.fernsPerStage);
  for (int t = 0; t < config_.fernsPerStage; ++t) {
    RegressionTree& tree = stage.trees[t];
    tree.nodes.resize(static_cast<std::size_t>(bins - 1));
    std::fill(nodeOf.begin(), nodeOf.end(), 0);
    for (int level = 0; level < depth; ++level) {
      const int width = 1 << level;  // nodes at this level
      // Group the samples by node (stable: the sums below run in a fixed order).
      std::vector<Eigen::Index> begin(width + 1, 0);
      for (Eigen::Index i = 0; i < N; ++i) ++begin[nodeOf[i] + 1];
      for (int k = 0; k < width; ++k) begin[k + 1] += begin[k];
      std::vector<Eigen::Index> fill(begin.begin(), begin.end() - 1);
      for (Eigen::Index i = 0; i < N; ++i) order[fill[nodeOf[i]]++] = i;

      // Candidates per node: a pair from the prior, the threshold the difference of a random
      // sample of the node (so that both sides get samples).
      std::vector<PixelTest> tests(static_cast<std::size_t>(width) * candidates);
      for (int k = 0; k < width; ++k)
        for (int c = 0; c < candidates; ++c) {
          PixelTest& test = tests[static_cast<std::size_t>(k) * candidates + c];
          drawPair(test);
          const Eigen::Index size = begin[k + 1] - begin[k];
          const Eigen::Index i = size > 0 ? order[begin[k] + static_cast<Eigen::Index>(unit(rng) * size) % size] : 0;
          test.threshold = size > 0 ? X(i, test.first) - X(i, test.second) : 0.0f;
        }
      // Each candidate's score: |S_left|²/n_left + |S_right|²/n_right (the residual's reduction).
      // (Float sums, in a fixed order: fast, and the same whatever the thread count.)
      std::vector<double> score(tests.size());
      std::vector<Eigen::RowVectorXf> nodeSum(width, Eigen::RowVectorXf::Zero(R));
      tbb::parallel_for(0, width, [&](int k) {
        for (Eigen::Index j = begin[k]; j < begin[k + 1]; ++j) nodeSum[k] += Yc.row(order[j]);
      });
      tbb::parallel_for(std::size_t{0}, tests.size(), [&](std::size_t c) {
        const int k = static_cast<int>(c / static_cast<std::size_t>(candidates));
        const PixelTest& test = tests[c];
        Eigen::RowVectorXf right = Eigen::RowVectorXf::Zero(R);
        Eigen::Index rightCount = 0;
        for (Eigen::Index j = begin[k]; j < begin[k + 1]; ++j) {
          const Eigen::Index i = order[j];
          if (X(i, test.first) - X(i, test.second) > test.threshold) {
            right += Yc.row(i);
            ++rightCount;
          }
        }
        const Eigen::Index leftCount = begin[k + 1] - begin[k] - rightCount;
        double value = 0;
        if (rightCount > 0) value += right.cast<double>().squaredNorm() / static_cast<double>(rightCount);
        if (leftCount > 0) value += (nodeSum[k] - right).cast<double>().squaredNorm() / static_cast<double>(leftCount);
        score[c] = value;
      });
      for (int k = 0; k < width; ++k) {
        int best = 0;
        for (int c = 1; c < candidates; ++c)
          if (score[static_cast<std::size_t>(k) * candidates + c] > score[static_cast<std::size_t>(k) * candidates + best]) best = c;
        tree.nodes[static_cast<std::size_t>(width - 1 + k)] = tests[static_cast<std::size_t>(k) * candidates + best];
      }
      for (Eigen::Index i = 0; i < N; ++i) {
        const PixelTest& test = tree.nodes[static_cast<std::size_t>(width - 1 + nodeOf[i])];
        nodeOf[i] = 2 * nodeOf[i] + static_cast<int>(X(i, test.first) - X(i, test.second) > test.threshold);
      }
    }
    // Leaves: nodeOf is now the leaf index, the same as RegressionTree::bin gives.
    auto outputs = stage.outputs.middleRows(static_cast<Eigen::Index>(t) * bins, bins);
    setOutputs(outputs, Yc, nodeOf);
    for (Eigen::Index i = 0; i < N; ++i) Yc.row(i) -= outputs.row(nodeOf[i]);
    progress(t, Yc);
  }
}

}  // namespace dde::regression
