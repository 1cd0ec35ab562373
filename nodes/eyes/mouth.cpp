#include "nodes/eyes/mouth.h"

#include <sstream>

#include <opencv2/imgproc.hpp>

#include "framework/binary_io.h"
#include "nodes/appearance/crop_features.h"

namespace dde::eyes {

namespace {

constexpr int kCropWidth = kMouthPixels * 8 / 5;   // 1.6 mouth widths
constexpr int kCropHeight = kMouthPixels * 8 / 5;  // 0.6 above the corner line, 1.0 below
constexpr double kAbove = 0.6;                     // mouth widths above the corner line
// Gray levels at half resolution, gradient histograms in 6 x 6 px cells of 8 orientations.
const appearance::CropFeatureLayout kFeatures{kCropWidth, kCropHeight, 2, 6, 8};
const int kFeatureCount = kFeatures.count();

const BinaryFormat kFileFormat{"DDEMOUTH", 1, "mouth model", "retrain it (dde train --config models/mouth.yaml)"};

// The crop from the corners on the image's left and right (frame pixels); false when the mouth
// is too narrow or the crop leaves the frame.
bool mouthCrop(const cv::Mat& gray, const Eigen::Vector2d& left, const Eigen::Vector2d& right, double minWidth,
               cv::Mat& crop) {
  const double width = (right - left).norm();
  if (!(width >= minWidth) || gray.empty() || gray.type() != CV_8UC1) return false;
  const Eigen::Vector2d u = (right - left) / width;  // crop x
  const Eigen::Vector2d v(-u.y(), u.x());            // crop y, "down"
  const double a = width / kMouthPixels;
  // Crop (cx, top) is the corner midpoint: kAbove mouth widths of the crop lie above it.
  const double cx = 0.5 * (kCropWidth - 1), cy = kAbove * kMouthPixels;
  const Eigen::Vector2d origin = 0.5 * (left + right) - a * (cx * u + cy * v);
  return appearance::frameCrop(gray, origin, u, v, a, cv::Size(kCropWidth, kCropHeight), crop);
}

}  // namespace

double mouthOpening(const Eigen::Matrix<double, 2, 20>& mouth) {
  // Mouth columns: 0 = 48 and 6 = 54 the corners; inner lips 13-15 (61-63) above 19-17 (67-65).
  const double width = (mouth.col(6) - mouth.col(0)).norm();
  if (!(width > 0)) return 0;
  return ((mouth.col(13) - mouth.col(19)).norm() + (mouth.col(14) - mouth.col(18)).norm() +
          (mouth.col(15) - mouth.col(17)).norm()) /
         (3 * width);
}

int mouthFeatureCount() { return kFeatureCount; }

Eigen::VectorXf mouthFeatures(const cv::Mat& gray, const Eigen::Matrix<double, 2, 20>& mouth, double minWidth) {
  // iBUG 48 is the subject's right corner, on the image's left on a frontal face; a mirrored or
  // rolled face keeps the crop's x from the image-left corner.
  Eigen::Vector2d left = mouth.col(0), right = mouth.col(6);
  if (left.x() > right.x()) std::swap(left, right);
  cv::Mat crop;
  if (!mouthCrop(gray, left, right, minWidth, crop)) return {};
  return appearance::cropFeatures(crop, kFeatures);
}

double MouthModel::predict(const Eigen::VectorXf& features) const {
  return static_cast<double>(weights.dot(features) + bias);
}

std::optional<double> MouthModel::opening(const cv::Mat& gray, const Eigen::Matrix<double, 2, 20>& mouth) const {
  constexpr double kTestShift = 0.04;  // mouth widths, as the eyelids' three crops
  const Eigen::Vector2d along = (mouth.col(6) - mouth.col(0)) * kTestShift;
  const Eigen::Vector2d across(-along.y(), along.x());
  double sum = 0;
  for (const double side : {0.0, 1.0, -1.0}) {
    Eigen::Matrix<double, 2, 20> moved = mouth;
    moved.colwise() += side * across;
    const Eigen::VectorXf f = mouthFeatures(gray, moved);
    if (f.size() != weights.size()) return std::nullopt;
    sum += predict(f);
  }
  return openingOf(sum / 3);
}

void MouthModel::save(const std::filesystem::path& file) const { RidgeReading::save(file, kFileFormat, kMouthPixels); }

MouthModel MouthModel::load(const std::filesystem::path& file) {
  MouthModel model;
  static_cast<RidgeReading&>(model) = RidgeReading::load(file, kFileFormat, kMouthPixels, kFeatureCount);
  return model;
}

std::uint64_t mouthFingerprint(const MouthTrainingConfig& config) {
  std::ostringstream text;
  text << "mouth " << kMouthPixels << ' ' << kFeatureCount << ' ' << config.jitters << ' ' << config.jitterSigma << ' '
       << config.ridge << ' ' << config.seed;
  return fnv1a64(text.str());
}

void addMouthSamples(const cv::Mat& gray, const Eigen::Matrix2Xd& landmarks, std::uint32_t group, int jitters,
                     double jitterSigma, std::mt19937& random, std::vector<EyelidSample>& samples) {
  std::normal_distribution<double> normal(0.0, 1.0);
  const Eigen::Matrix<double, 2, 20> mouth = mouthLandmarks(landmarks);
  const double width = (mouth.col(6) - mouth.col(0)).norm();
  const auto opening = static_cast<float>(mouthOpening(mouth));
  for (int j = 0; j < std::max(jitters, 1); ++j) {
    Eigen::Matrix<double, 2, 20> moved = mouth;
    if (j > 0) {
      for (const int corner : {0, 6}) moved.col(corner) += jitterSigma * width * Eigen::Vector2d(normal(random), normal(random));
    }
    Eigen::VectorXf f = mouthFeatures(gray, moved);
    if (f.size() > 0) samples.push_back({std::move(f), opening, group});
  }
}

MouthModel trainMouthModel(const std::vector<EyelidSample>& samples, const MouthTrainingConfig& config,
                           std::uint32_t lineGroups) {
  MouthModel model;
  static_cast<RidgeReading&>(model) = trainEyelidModel(samples, config);
  model.trainingFingerprint = mouthFingerprint(config) ^ lineGroups;
  if (lineGroups == 0) return model;

  // The line on the groups from lineGroups: each half of them read by a regression without it.
  std::vector<double> reading, opening;
  for (const std::uint32_t fold : {0u, 1u}) {
    const auto held = [&](const EyelidSample& s) { return s.face >= lineGroups && s.face % 2 == fold; };
    std::vector<EyelidSample> rest;
    for (const auto& s : samples)
      if (!held(s)) rest.push_back(s);
    if (rest.size() == samples.size()) continue;
    const EyelidModel other = trainEyelidModel(rest, config);
    for (const auto& s : samples)
      if (held(s)) reading.push_back(other.predict(s.features)), opening.push_back(s.opening);
  }
  if (reading.size() < 2) return model;
  const Eigen::Map<const Eigen::ArrayXd> r(reading.data(), static_cast<Eigen::Index>(reading.size())),
      o(opening.data(), static_cast<Eigen::Index>(opening.size()));
  const double covariance = ((r - r.mean()) * (o - o.mean())).mean(), variance = (o - o.mean()).square().mean();
  if (variance > 0 && covariance > 0) {
    model.readingSlope = static_cast<float>(covariance / variance);
    model.readingOffset = static_cast<float>(r.mean() - covariance / variance * o.mean());
  }
  return model;
}

}  // namespace dde::eyes
