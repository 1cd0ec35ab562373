#include "nodes/eyes/mouth_shape.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "framework/binary_io.h"
#include "nodes/appearance/crop_features.h"

namespace dde::eyes {

namespace {

constexpr int kPoints = 20;  // iBUG 48-67
constexpr int kShapeSize = 2 * kPoints;
constexpr double kCropSize = 1.6;  // mouth widths, wide and tall
constexpr double kAbove = 0.6;     // mouth widths of the crop above the corner line
const BinaryFormat kFileFormat{"DDEMSHAP", 1, "mouth shape model",
                               "retrain it (dde train --config models/mouth_shape.yaml)"};

constexpr int kPatchPixels = 8;
const appearance::CropFeatureLayout kPatchLayout{kPatchPixels, kPatchPixels, 2, 4, 8};

// The weights are kept on an 8-bit grid per component, as the file stores them (models/ has
// little room): each row is its integers times the row's step.
Eigen::VectorXf weightSteps(const Eigen::MatrixXf& weights) {
  return (weights.cwiseAbs().rowwise().maxCoeff() / 127.0f).cwiseMax(1e-30f);
}
Eigen::Matrix<std::int8_t, Eigen::Dynamic, Eigen::Dynamic> weightIntegers(const Eigen::MatrixXf& weights,
                                                                         const Eigen::VectorXf& steps) {
  return (weights.array().colwise() / steps.array()).round().cwiseMax(-127.0f).cwiseMin(127.0f).cast<std::int8_t>();
}
Eigen::MatrixXf weightsOf(const Eigen::Matrix<std::int8_t, Eigen::Dynamic, Eigen::Dynamic>& integers,
                          const Eigen::VectorXf& steps) {
  return (integers.cast<float>().array().colwise() * steps.array()).matrix();
}

appearance::CropFeatureLayout layoutOf(int pixels, int cell) {
  const int side = static_cast<int>(std::lround(kCropSize * pixels));
  return {side, side, 2, cell, 8};
}

struct CornerFrame {
  Eigen::Vector2d origin, u, v;
  double width = 0;
  CornerFrame(const Eigen::Vector2d& from, const Eigen::Vector2d& to)
      : origin(0.5 * (from + to)), width((to - from).norm()) {
    u = width > 0 ? Eigen::Vector2d((to - from) / width) : Eigen::Vector2d(1, 0);
    v = Eigen::Vector2d(-u.y(), u.x());
  }
};

}  // namespace

Eigen::VectorXf toCornerFrame(const MouthPoints& mouth, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const CornerFrame f(from, to);
  Eigen::VectorXf shape(kShapeSize);
  const double scale = f.width > 0 ? 1 / f.width : 0;
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::Vector2d d = mouth.col(i) - f.origin;
    shape[2 * i] = static_cast<float>(d.dot(f.u) * scale);
    shape[2 * i + 1] = static_cast<float>(d.dot(f.v) * scale);
  }
  return shape;
}

MouthPoints fromCornerFrame(const Eigen::VectorXf& shape, const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
  const CornerFrame f(from, to);
  MouthPoints mouth;
  for (int i = 0; i < kPoints; ++i)
    mouth.col(i) = f.origin + f.width * (shape[2 * i] * f.u + shape[2 * i + 1] * f.v);
  return mouth;
}

MouthPoints MouthShapeStage::applied(const MouthPoints& mouth, const Eigen::VectorXf& features) const {
  const Eigen::Vector2d from = mouth.col(0), to = mouth.col(6);
  Eigen::VectorXf read = mean + basis * (weights * features + bias);  // the shape, or its correction
  if (atPoints) read += toCornerFrame(mouth, from, to);
  return fromCornerFrame(read, from, to);
}

int MouthShapeModel::featureCount() const { return layoutOf(pixels, cell).count(); }

Eigen::VectorXf MouthShapeModel::features(const cv::Mat& gray, const MouthPoints& mouth, bool atPoints) const {
  constexpr double kMinWidth = 10;  // frame pixels
  const Eigen::Vector2d from = mouth.col(0), to = mouth.col(6);
  const double width = (to - from).norm();
  if (!(width >= kMinWidth) || gray.empty() || gray.type() != CV_8UC1) return {};
  const Eigen::Vector2d u = (to - from) / width, v(-u.y(), u.x());
  cv::Mat crop;
  if (!atPoints) {
    const appearance::CropFeatureLayout layout = layoutOf(pixels, cell);
    const double a = width / pixels;
    // Crop (cx, cy) is the corner midpoint.
    const double cx = 0.5 * (layout.width - 1), cy = kAbove * pixels;
    if (!appearance::frameCrop(gray, 0.5 * (from + to) - a * (cx * u + cy * v), u, v, a,
                               cv::Size(layout.width, layout.height), crop))
      return {};
    return appearance::cropFeatures(crop, layout);
  }
  const double a = patch * width / kPatchPixels, half = 0.5 * (kPatchPixels - 1);
  const int per = kPatchLayout.count();
  Eigen::VectorXf f(kPoints * per);
  for (int i = 0; i < kPoints; ++i) {
    if (!appearance::frameCrop(gray, mouth.col(i) - a * half * (u + v), u, v, a, cv::Size(kPatchPixels, kPatchPixels),
                               crop))
      return {};
    f.segment(i * per, per) = appearance::cropFeatures(crop, kPatchLayout);
  }
  return f;
}

std::optional<MouthPoints> MouthShapeModel::read(const cv::Mat& gray, const MouthPoints& start) const {
  if (stages.empty() || stages.front().atPoints) return std::nullopt;
  MouthPoints mouth = start;  // a crop stage uses only its corners
  for (const MouthShapeStage& stage : stages) {
    const Eigen::VectorXf f = features(gray, mouth, stage.atPoints);
    if (f.size() != stage.weights.cols()) return std::nullopt;
    mouth = stage.applied(mouth, f);
  }
  return mouth;
}

void MouthShapeModel::save(const std::filesystem::path& file) const {
  BinaryWriter out;
  out.put(trainingFingerprint);
  out.put<std::int32_t>(pixels);
  out.put<std::int32_t>(cell);
  out.put(patch);
  out.put<std::int32_t>(static_cast<std::int32_t>(stages.size()));
  for (const MouthShapeStage& stage : stages) {
    out.put<std::uint8_t>(stage.atPoints);
    out.put<std::int32_t>(static_cast<std::int32_t>(stage.basis.cols()));
    out.putArray(stage.basis.data(), static_cast<std::size_t>(stage.basis.size()));
    const Eigen::VectorXf steps = weightSteps(stage.weights);
    const auto integers = weightIntegers(stage.weights, steps);
    out.putArray(steps.data(), static_cast<std::size_t>(steps.size()));
    out.putArray(integers.data(), static_cast<std::size_t>(integers.size()));
    for (const Eigen::VectorXf* v : {&stage.mean, &stage.bias})
      out.putArray(v->data(), static_cast<std::size_t>(v->size()));
  }
  writeBinaryFile(file, kFileFormat, out.bytes());
}

MouthShapeModel MouthShapeModel::load(const std::filesystem::path& file) {
  const std::string payload = readBinaryFile(file, kFileFormat);
  BinaryReader in(payload, kFileFormat.name + " " + file.string());
  MouthShapeModel model;
  model.trainingFingerprint = in.get<std::uint64_t>("training fingerprint");
  model.pixels = in.get<std::int32_t>("crop resolution");
  model.cell = in.get<std::int32_t>("cell size");
  if (model.pixels < 8 || model.pixels > 64 || model.cell < 2 || model.cell > model.pixels)
    in.fail("has an implausible crop layout");
  model.patch = in.get<double>("patch size");
  if (!(model.patch > 0.01 && model.patch < 2)) in.fail("has an implausible patch size");
  const int stageCount = in.get<std::int32_t>("stage count");
  if (stageCount < 1 || stageCount > 10) in.fail("has an implausible stage count");
  const Eigen::Index cropFeatures = model.featureCount(), pointFeatures = kPoints * kPatchLayout.count();
  const auto read = [&](const char* what, Eigen::Index rows, Eigen::Index cols) {
    const auto values = in.getVector<float>(what, 1 << 22);
    if (static_cast<Eigen::Index>(values.size()) != rows * cols) in.fail(std::string("has the wrong size of ") + what);
    const Eigen::MatrixXf m = Eigen::Map<const Eigen::MatrixXf>(values.data(), rows, cols);
    if (!m.allFinite()) in.fail(std::string("has ") + what + " that are not finite");
    return m;
  };
  for (int s = 0; s < stageCount; ++s) {
    MouthShapeStage stage;
    stage.atPoints = in.get<std::uint8_t>("stage kind") != 0;
    if (s == 0 && stage.atPoints) in.fail("starts with a point stage");
    const int k = in.get<std::int32_t>("component count");
    if (k < 1 || k > kShapeSize) in.fail("has an implausible component count");
    stage.basis = read("components", kShapeSize, k);
    const Eigen::VectorXf steps = read("weight steps", k, 1);
    const Eigen::Index features = stage.atPoints ? pointFeatures : cropFeatures;
    const auto integers = in.getVector<std::int8_t>("weights", 1 << 22);
    if (static_cast<Eigen::Index>(integers.size()) != k * features) in.fail("has the wrong size of weights");
    stage.weights = weightsOf(Eigen::Map<const Eigen::Matrix<std::int8_t, Eigen::Dynamic, Eigen::Dynamic>>(
                                  integers.data(), k, features),
                              steps);
    stage.mean = read("mean shape", kShapeSize, 1);
    stage.bias = read("bias", k, 1);
    model.stages.push_back(std::move(stage));
  }
  if (!in.atEnd()) in.fail("unexpected bytes after the model");
  return model;
}

std::uint64_t MouthShapeTrainingConfig::fingerprint() const {
  std::ostringstream text;
  text << "mouth shape " << pixels << ' ' << cell << ' ' << cropStages << ' ' << pointStages << ' ' << patch << ' '
       << jitters << ' ' << jitterSigma << ' ' << ridge << ' ' << variance << ' ' << seed;
  return fnv1a64(text.str());
}

namespace {

struct Sample {
  Eigen::VectorXf features;  // at the placing corners
  Eigen::VectorXf shape;     // the labelled mouth in their frame
};

// One stage: the principal components of the samples' targets and their ridge regression.
MouthShapeStage fitStage(const std::vector<Sample>& samples, const MouthShapeTrainingConfig& config) {
  if (samples.size() < 2) throw std::runtime_error("mouth shape training: fewer than two mouth crops");
  const auto n = static_cast<double>(samples.size());
  const Eigen::Index m = samples.front().features.size();

  // The targets' principal components, as many as keep `variance` of their spread.
  Eigen::VectorXd meanShape = Eigen::VectorXd::Zero(kShapeSize);
  for (const auto& s : samples) meanShape += s.shape.cast<double>();
  meanShape /= n;
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(kShapeSize, kShapeSize);
  for (const auto& s : samples) covariance.selfadjointView<Eigen::Lower>().rankUpdate(s.shape.cast<double>() - meanShape);
  covariance = covariance.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(covariance);
  const Eigen::VectorXd values = eigen.eigenvalues().reverse();  // largest first
  int k = 0;
  for (double kept = 0; k < kShapeSize && kept < config.variance * values.sum();) kept += values[k++];
  const Eigen::MatrixXd basis = eigen.eigenvectors().rowwise().reverse().leftCols(k);

  // Ridge regression of the component scores on the standardised features (ZᵀZ has n on its
  // diagonal, so λ·n is relative to each feature's variance), a constant column unpenalised.
  Eigen::VectorXd featureMean = Eigen::VectorXd::Zero(m);
  for (const auto& s : samples) featureMean += s.features.cast<double>();
  featureMean /= n;
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(m);
  for (const auto& s : samples) scale += (s.features.cast<double>() - featureMean).cwiseAbs2();
  scale = (scale / n).cwiseSqrt().cwiseMax(1e-6);
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(m + 1, m + 1), right = Eigen::MatrixXd::Zero(m + 1, k);
  Eigen::VectorXd z(m + 1);
  for (const auto& s : samples) {
    z.head(m) = (s.features.cast<double>() - featureMean).cwiseQuotient(scale);
    z[m] = 1;
    normal.selfadjointView<Eigen::Lower>().rankUpdate(z);
    right += z * (basis.transpose() * (s.shape.cast<double>() - meanShape)).transpose();
  }
  normal = normal.selfadjointView<Eigen::Lower>();
  normal.diagonal().head(m).array() += config.ridge * n;
  const Eigen::MatrixXd w = normal.ldlt().solve(right);  // (m + 1) x k

  MouthShapeStage stage;
  stage.mean = meanShape.cast<float>();
  stage.basis = basis.cast<float>();
  const Eigen::MatrixXf exact = (w.topRows(m).array().colwise() / scale.array()).transpose().cast<float>();
  const Eigen::VectorXf steps = weightSteps(exact);
  stage.weights = weightsOf(weightIntegers(exact, steps), steps);
  stage.bias = (w.row(m).transpose() - stage.weights.cast<double>() * featureMean).cast<float>();
  return stage;
}

}  // namespace

MouthShapeModel trainMouthShapeModel(const std::vector<MouthShapeFace>& faces, const MouthShapeTrainingConfig& config) {
  MouthShapeModel model;
  model.pixels = config.pixels, model.cell = config.cell, model.patch = config.patch;
  if (config.cropStages < 1)
    throw std::invalid_argument("mouth shape training: the first stage must read the corners' crop");
  model.trainingFingerprint = config.fingerprint();
  // Each face's mouth as read so far: `jitters` of them per face, the first at the labelled
  // corners, the rest with both corners jittered (a crop stage uses only the corners).
  struct Track {
    std::size_t face;
    MouthPoints mouth;
  };
  std::mt19937 random(config.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Track> tracks;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const MouthPoints& mouth = faces[i].mouth;
    const double sigma = config.jitterSigma * (mouth.col(6) - mouth.col(0)).norm();
    for (int j = 0; j < std::max(config.jitters, 1); ++j) {
      Track t{i, mouth};
      if (j > 0) {
        t.mouth.col(0) += sigma * Eigen::Vector2d(normal(random), normal(random));
        t.mouth.col(6) += sigma * Eigen::Vector2d(normal(random), normal(random));
      }
      tracks.push_back(t);
    }
  }
  // Each stage on the mouths the stages before read (a track whose crop or patch leaves the
  // frame is dropped): a crop stage reads the shape, a point stage its correction.
  for (int s = 0; s < config.cropStages + config.pointStages; ++s) {
    const bool atPoints = s >= config.cropStages;
    std::vector<Sample> samples;
    std::vector<Track> kept;
    for (const Track& t : tracks) {
      Eigen::VectorXf f = model.features(faces[t.face].gray, t.mouth, atPoints);
      if (f.size() == 0) continue;
      const Eigen::Vector2d from = t.mouth.col(0), to = t.mouth.col(6);
      Eigen::VectorXf target = toCornerFrame(faces[t.face].mouth, from, to);
      if (atPoints) target -= toCornerFrame(t.mouth, from, to);
      samples.push_back({std::move(f), std::move(target)});
      kept.push_back(t);
    }
    MouthShapeStage stage = fitStage(samples, config);
    stage.atPoints = atPoints;
    for (std::size_t j = 0; j < kept.size(); ++j) kept[j].mouth = stage.applied(kept[j].mouth, samples[j].features);
    model.stages.push_back(std::move(stage));
    tracks = std::move(kept);
  }
  return model;
}

}  // namespace dde::eyes
