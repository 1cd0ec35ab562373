#include "nodes/eyes/eyelid.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <opencv2/imgproc.hpp>

#include "framework/binary_io.h"
#include "nodes/appearance/crop_features.h"

namespace dde::eyes {

namespace {

constexpr int kCropWidth = kLidPixels * 3 / 2;  // 1.5 eye widths
constexpr int kCropHeight = kLidPixels;         // 1 eye width
// Gray levels at half resolution, gradient histograms in 6 x 6 px cells of 8 orientations.
const appearance::CropFeatureLayout kFeatures{kCropWidth, kCropHeight, 2, 6, 8};
const int kFeatureCount = kFeatures.count();

const BinaryFormat kFileFormat{"DDEEYELD", 3, "eyelid model", "retrain it (dde train --config models/eyelids.yaml)"};

// The crop of an eye from its corners (frame pixels), outer corner on the left; false when
// the eye is too narrow or the crop leaves the frame.
bool eyeCrop(const cv::Mat& gray, const Eigen::Vector2d& outer, const Eigen::Vector2d& inner, bool leftEye,
             double minWidth, cv::Mat& crop) {
  const double width = (inner - outer).norm();
  if (!(width >= minWidth) || gray.empty() || gray.type() != CV_8UC1) return false;
  // d runs from the corner on the image's left to the one on its right; v is "down".
  const Eigen::Vector2d d = (leftEye ? outer - inner : inner - outer) / width;
  const Eigen::Vector2d v(-d.y(), d.x());
  const Eigen::Vector2d u = leftEye ? Eigen::Vector2d(-d) : d;  // crop x: outer → inner
  const Eigen::Vector2d centre = 0.5 * (outer + inner);
  const double a = width / kLidPixels;
  const double cx = 0.5 * (kCropWidth - 1), cy = 0.5 * (kCropHeight - 1);
  const Eigen::Vector2d origin = centre - a * (cx * u + cy * v);
  return appearance::frameCrop(gray, origin, u, v, a, cv::Size(kCropWidth, kCropHeight), crop);
}

}  // namespace

double landmarkOpening(const Eigen::Matrix<double, 2, 6>& eye) {
  const double width = (eye.col(3) - eye.col(0)).norm();
  if (!(width > 0)) return 0;
  return 0.5 * ((eye.col(1) - eye.col(5)).norm() + (eye.col(2) - eye.col(4)).norm()) / width;
}

double lowerLidDepth(const Eigen::Matrix<double, 2, 6>& eye) {
  const Eigen::Vector2d along = eye.col(3) - eye.col(0);
  const double width = along.norm();
  if (!(width > 0)) return 0;
  const Eigen::Vector2d down = Eigen::Vector2d(-along.y(), along.x()) / width;  // p0 → p3 runs to the image's right
  return 0.5 * (eye.col(4) + eye.col(5) - 2 * eye.col(0)).dot(down) / width;
}

double weightBetween(double measured, double atZero, double atOne) {
  const double range = atZero - atOne;
  if (!(range > 1e-6) || std::isnan(measured)) return 0;
  return std::clamp((atZero - measured) / range, 0.0, 1.0);
}

Eigen::VectorXf eyelidFeatures(const cv::Mat& gray, const Eigen::Matrix<double, 2, 6>& eye, bool leftEye,
                               double minWidth) {
  // iBUG: the right eye's point 0 (36) is its outer corner, the left eye's point 3 (45).
  const Eigen::Vector2d outer = leftEye ? eye.col(3) : eye.col(0);
  const Eigen::Vector2d inner = leftEye ? eye.col(0) : eye.col(3);
  cv::Mat crop;
  if (!eyeCrop(gray, outer, inner, leftEye, minWidth, crop)) return {};
  return appearance::cropFeatures(crop, kFeatures);
}

double RidgeReading::reading(const Eigen::VectorXf& features) const {
  return static_cast<double>(weights.dot(features) + bias);
}

double RidgeReading::valueOf(double reading) const {
  return std::max(0.0, (reading - readingOffset) / readingSlope);
}

void RidgeReading::put(BinaryWriter& out) const {
  out.putArray(weights.data(), static_cast<std::size_t>(weights.size()));
  out.put(bias);
  out.put(readingOffset);
  out.put(readingSlope);
}

RidgeReading RidgeReading::get(BinaryReader& in, int featureCount) {
  RidgeReading model;
  const auto w = in.getVector<float>("weights", 1 << 16);
  if (static_cast<int>(w.size()) != featureCount) in.fail("made for another feature layout");
  model.weights = Eigen::Map<const Eigen::VectorXf>(w.data(), static_cast<Eigen::Index>(w.size()));
  model.bias = in.get<float>("bias");
  model.readingOffset = in.get<float>("reading offset");
  model.readingSlope = in.get<float>("reading slope");
  if (!model.weights.allFinite() || !std::isfinite(model.bias)) in.fail("weights are not finite");
  if (!std::isfinite(model.readingOffset) || !(model.readingSlope > 0.05 && model.readingSlope < 20))
    in.fail("has an implausible reading line");
  return model;
}

std::optional<EyelidReading> EyelidModel::read(const cv::Mat& gray, const Eigen::Matrix<double, 2, 6>& eye,
                                               bool leftEye) const {
  // The mean over the crop at the corners and two with both corners moved up and down by
  // kTestShift eye widths: the reading's frame-to-frame noise falls (eyeBlink's correlation
  // with MediaPipe on cap12: one crop 0.65, three 0.71, five 0.72), at ~7 µs a crop.
  constexpr double kTestShift = 0.04;
  const Eigen::Vector2d along = (eye.col(3) - eye.col(0)) * kTestShift;
  const Eigen::Vector2d across(-along.y(), along.x());
  double openingSum = 0, lowerLidSum = 0;
  for (const double side : {0.0, 1.0, -1.0}) {
    Eigen::Matrix<double, 2, 6> moved = eye;
    moved.colwise() += side * across;
    const Eigen::VectorXf f = eyelidFeatures(gray, moved, leftEye);
    if (f.size() != opening.weights.size() || f.size() != lowerLid.weights.size()) return std::nullopt;
    openingSum += opening.reading(f);
    lowerLidSum += lowerLid.reading(f);
  }
  return EyelidReading{opening.valueOf(openingSum / 3), lowerLid.valueOf(lowerLidSum / 3)};
}

void EyelidModel::save(const std::filesystem::path& file) const {
  BinaryWriter out;
  out.put(trainingFingerprint);
  out.put<std::int32_t>(kLidPixels);
  opening.put(out);
  lowerLid.put(out);
  writeBinaryFile(file, kFileFormat, out.bytes());
}

EyelidModel EyelidModel::load(const std::filesystem::path& file) {
  const std::string payload = readBinaryFile(file, kFileFormat);
  BinaryReader in(payload, kFileFormat.name + " " + file.string());
  EyelidModel model;
  model.trainingFingerprint = in.get<std::uint64_t>("training fingerprint");
  if (in.get<std::int32_t>("crop resolution") != kLidPixels) in.fail("made for another crop resolution");
  model.opening = RidgeReading::get(in, kFeatureCount);
  model.lowerLid = RidgeReading::get(in, kFeatureCount);
  if (!in.atEnd()) in.fail("unexpected bytes after the model");
  return model;
}

std::uint64_t EyelidTrainingConfig::fingerprint() const {
  std::ostringstream text;
  text << "eyelids " << kLidPixels << ' ' << kFeatureCount << ' ' << jitters << ' ' << jitterSigma << ' ' << ridge
       << ' ' << seed;
  return fnv1a64(text.str());
}

void addEyelidSamples(const cv::Mat& gray, const Eigen::Matrix2Xd& landmarks, std::uint32_t face, int jitters,
                      double jitterSigma, std::mt19937& random, std::vector<EyelidSample>& samples) {
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const bool leftEye : {true, false}) {
    const Eigen::Matrix<double, 2, 6> eye = landmarks.middleCols<6>(leftEye ? 42 : 36);
    const double width = (eye.col(3) - eye.col(0)).norm();
    const auto opening = static_cast<float>(landmarkOpening(eye)), lowerLid = static_cast<float>(lowerLidDepth(eye));
    for (int j = 0; j < std::max(jitters, 1); ++j) {
      Eigen::Matrix<double, 2, 6> moved = eye;
      if (j > 0) {
        for (const int corner : {0, 3})
          moved.col(corner) += jitterSigma * width * Eigen::Vector2d(normal(random), normal(random));
      }
      Eigen::VectorXf f = eyelidFeatures(gray, moved, leftEye);
      if (f.size() > 0) samples.push_back({std::move(f), opening, lowerLid, face});
    }
  }
}

namespace {

// Ridge regression of TARGET on the samples KEEP accepts.
template <class Target, class Keep>
RidgeReading ridgeRegression(const std::vector<EyelidSample>& samples, double ridge, Target target, Keep keep) {
  if (samples.empty()) throw std::runtime_error("eyelid training: fewer than two eye crops");
  Eigen::Index n = 0;
  const Eigen::Index m = samples.front().features.size();
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(m);
  double targetMean = 0;
  for (const auto& s : samples)
    if (keep(s)) mean += s.features.cast<double>(), targetMean += target(s), ++n;
  if (n < 2) throw std::runtime_error("eyelid training: fewer than two eye crops");
  mean /= static_cast<double>(n);
  targetMean /= static_cast<double>(n);
  Eigen::VectorXd scale = Eigen::VectorXd::Zero(m);
  for (const auto& s : samples)
    if (keep(s)) scale += (s.features.cast<double>() - mean).cwiseAbs2();
  scale = (scale / static_cast<double>(n)).cwiseSqrt().cwiseMax(1e-6);
  // Normal equations on standardised features (ZᵀZ has n on its diagonal): (ZᵀZ + λ·n·I) w = Zᵀy.
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd right = Eigen::VectorXd::Zero(m);
  for (const auto& s : samples) {
    if (!keep(s)) continue;
    const Eigen::VectorXd z = (s.features.cast<double>() - mean).cwiseQuotient(scale);
    normal.selfadjointView<Eigen::Lower>().rankUpdate(z);
    right += z * (target(s) - targetMean);
  }
  normal = normal.selfadjointView<Eigen::Lower>();
  normal.diagonal().array() += ridge * static_cast<double>(n);
  const Eigen::VectorXd w = normal.ldlt().solve(right);
  RidgeReading model;
  model.weights = w.cwiseQuotient(scale).cast<float>();
  model.bias = static_cast<float>(targetMean - w.cwiseQuotient(scale).dot(mean));
  return model;
}

// The regression of TARGET on all samples, with its reading's line: each half of the faces
// read by the regression of the other half (readings clamped at 0), and the least-squares line
// of those readings against the labelled values.
template <class Target>
RidgeReading trainReading(const std::vector<EyelidSample>& samples, double ridge, Target target) {
  RidgeReading model = ridgeRegression(samples, ridge, target, [](const EyelidSample&) { return true; });
  std::vector<double> reading(samples.size());
  for (const std::uint32_t fold : {0u, 1u}) {
    const RidgeReading other =
        ridgeRegression(samples, ridge, target, [&](const EyelidSample& s) { return s.face % 2 != fold; });
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (samples[i].face % 2 == fold) reading[i] = std::max(0.0, other.reading(samples[i].features));
  }
  double meanReading = 0, meanValue = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) meanReading += reading[i], meanValue += target(samples[i]);
  meanReading /= static_cast<double>(samples.size());
  meanValue /= static_cast<double>(samples.size());
  double covariance = 0, variance = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double d = target(samples[i]) - meanValue;
    covariance += (reading[i] - meanReading) * d;
    variance += d * d;
  }
  if (variance > 0 && covariance > 0) {
    model.readingSlope = static_cast<float>(covariance / variance);
    model.readingOffset = static_cast<float>(meanReading - covariance / variance * meanValue);
  }
  return model;
}

}  // namespace

EyelidModel trainEyelidModel(const std::vector<EyelidSample>& samples, const EyelidTrainingConfig& config) {
  EyelidModel model;
  model.opening = trainReading(samples, config.ridge, [](const EyelidSample& s) { return double{s.opening}; });
  model.lowerLid = trainReading(samples, config.ridge, [](const EyelidSample& s) { return double{s.lowerLid}; });
  model.trainingFingerprint = config.fingerprint();
  return model;
}

}  // namespace dde::eyes
