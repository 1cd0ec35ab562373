#include "nodes/regression/landmark_model_2d.h"

#include <algorithm>
#include <stdexcept>

#include <Eigen/Dense>

#include "framework/shared_file.h"

namespace dde::regression {

namespace {
const BinaryFormat kFileFormat{LandmarkModel2d::kMagic, LandmarkModel2d::kFormatVersion, "DDECPR2D model",
                               "retrain it with dde train"};
}  // namespace

cv::Rect2d boundingBox(const Points2d& points) {
  const Eigen::RowVector2d low = points.colwise().minCoeff(), high = points.colwise().maxCoeff();
  return {low.x(), low.y(), high.x() - low.x(), high.y() - low.y()};
}

Eigen::VectorXd normaliseToBox(const Points2d& points, const cv::Rect2d& box) {
  Eigen::VectorXd shape(points.rows() * 2);
  const double cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  for (Eigen::Index k = 0; k < points.rows(); ++k) {
    shape(2 * k) = (points(k, 0) - cx) / box.width;
    shape(2 * k + 1) = (points(k, 1) - cy) / box.height;
  }
  return shape;
}

Points2d placeInBox(const Eigen::VectorXd& shape, const cv::Rect2d& box) {
  Points2d points(shape.size() / 2, 2);
  const double cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  for (Eigen::Index k = 0; k < points.rows(); ++k) {
    points(k, 0) = cx + shape(2 * k) * box.width;
    points(k, 1) = cy + shape(2 * k + 1) * box.height;
  }
  return points;
}

BoxPlacement2d::BoxPlacement2d(const cv::Rect2d& box, std::shared_ptr<const Eigen::VectorXd> meanShape)
    : box_(box), meanShape_(std::move(meanShape)) {
  if (!(box.width > 0 && box.height > 0)) throw std::invalid_argument("face box must have a positive size");
}

AnchorPoints BoxPlacement2d::anchors(const Eigen::VectorXd& estimate) const { return placeInBox(estimate, box_); }

Eigen::Matrix2d BoxPlacement2d::similarity(const Eigen::VectorXd& estimate) const {
  const auto& mean = *meanShape_;
  const Eigen::Index n = mean.size() / 2;
  Eigen::Vector2d meanCentre = Eigen::Vector2d::Zero(), estimateCentre = Eigen::Vector2d::Zero();
  for (Eigen::Index k = 0; k < n; ++k) {
    meanCentre += mean.segment<2>(2 * k);
    estimateCentre += estimate.segment<2>(2 * k);
  }
  meanCentre /= static_cast<double>(n);
  estimateCentre /= static_cast<double>(n);
  double a = 0, b = 0, norm = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::Vector2d m = mean.segment<2>(2 * k) - meanCentre, e = estimate.segment<2>(2 * k) - estimateCentre;
    a += m.dot(e);
    b += m.x() * e.y() - m.y() * e.x();
    norm += m.squaredNorm();
  }
  a /= norm;
  b /= norm;
  Eigen::Matrix2d transform;
  transform << a, -b, b, a;
  return transform;
}

Eigen::VectorXd BoxPlacement2d::toLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& delta) const {
  const Eigen::Matrix2d inverse = similarity(estimate).inverse();
  Eigen::VectorXd local(delta.size());
  for (Eigen::Index k = 0; k < delta.size() / 2; ++k) local.segment<2>(2 * k) = inverse * delta.segment<2>(2 * k);
  return local;
}

Eigen::VectorXd BoxPlacement2d::fromLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& local) const {
  const Eigen::Matrix2d transform = similarity(estimate);
  Eigen::VectorXd delta(local.size());
  for (Eigen::Index k = 0; k < local.size() / 2; ++k) delta.segment<2>(2 * k) = transform * local.segment<2>(2 * k);
  return delta;
}

cv::Rect2d DetectorBoxMapping::toLandmarkBox(const cv::Rect2d& d) const {
  const double cx = d.x + d.width * (0.5 + shiftX), cy = d.y + d.height * (0.5 + shiftY);
  const double w = d.width * scaleX, h = d.height * scaleY;
  return {cx - w / 2, cy - h / 2, w, h};
}

namespace {
double median(std::vector<double> values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  if (values.size() % 2) return *middle;
  return 0.5 * (*middle + *std::max_element(values.begin(), middle));
}
}  // namespace

DetectorBoxMapping DetectorBoxMapping::fit(const std::vector<std::pair<cv::Rect2d, cv::Rect2d>>& pairs) {
  if (pairs.empty()) throw std::invalid_argument("no detections to calibrate the detector box mapping with");
  std::vector<double> sx, sy, kx, ky;
  for (const auto& [d, l] : pairs) {
    sx.push_back((l.x + l.width / 2 - d.x - d.width / 2) / d.width);
    sy.push_back((l.y + l.height / 2 - d.y - d.height / 2) / d.height);
    kx.push_back(l.width / d.width);
    ky.push_back(l.height / d.height);
  }
  DetectorBoxMapping mapping;
  mapping.calibrated = true;
  mapping.shiftX = median(sx);
  mapping.shiftY = median(sy);
  mapping.scaleX = median(kx);
  mapping.scaleY = median(ky);
  mapping.samples = static_cast<int>(pairs.size());
  return mapping;
}

Eigen::VectorXd medianShape(const std::vector<Eigen::VectorXd>& shapes) {
  if (shapes.empty()) throw std::invalid_argument("median of no shapes");
  Eigen::VectorXd result(shapes.front().size());
  std::vector<double> column(shapes.size());
  for (Eigen::Index c = 0; c < result.size(); ++c) {
    for (std::size_t i = 0; i < shapes.size(); ++i) column[i] = shapes[i](c);
    result(c) = median(column);
  }
  return result;
}

namespace {
int guessCount(const LandmarkModel2d& model, int guesses) {
  if (model.initialGuesses.empty()) throw std::logic_error("landmark model has no initial guesses");
  const int wanted = guesses < 0 ? model.defaultGuesses : guesses;
  return std::clamp(wanted, 1, static_cast<int>(model.initialGuesses.size()));
}
}  // namespace

Points2d LandmarkModel2d::predict(const cv::Mat& gray, const cv::Rect2d& box, int guesses, int stageCount) const {
  if (gray.type() != CV_8UC1) throw std::invalid_argument("landmark prediction needs an 8-bit grayscale image");
  const BoxPlacement2d placement(box, meanShape);
  const int count = guessCount(*this, guesses);
  const std::vector<Eigen::VectorXd> results =
      regressor.applyAll(gray, std::vector<const ShapePlacement*>(count, &placement),
                         {initialGuesses.begin(), initialGuesses.begin() + count}, stageCount);
  return placeInBox(medianShape(results), box);
}

Points2d LandmarkModel2d::predictReboxed(const cv::Mat& gray, const cv::Rect2d& box, int passes, int guesses) const {
  Points2d points = predict(gray, box, guesses);
  for (int pass = 1; pass < passes; ++pass) points = predict(gray, boundingBox(points), guesses);
  return points;
}

Points2d LandmarkModel2d::initialShape(const cv::Rect2d& box, int guesses) const {
  const int count = guessCount(*this, guesses);
  return placeInBox(medianShape({initialGuesses.begin(), initialGuesses.begin() + count}), box);
}

namespace {
void putMapping(BinaryWriter& out, const DetectorBoxMapping& mapping) {
  out.put<std::uint8_t>(mapping.calibrated ? 1 : 0);
  out.put(mapping.shiftX);
  out.put(mapping.shiftY);
  out.put(mapping.scaleX);
  out.put(mapping.scaleY);
  out.put<std::int32_t>(mapping.samples);
}
DetectorBoxMapping getMapping(BinaryReader& in, const char* what) {
  DetectorBoxMapping mapping;
  mapping.calibrated = in.get<std::uint8_t>(what) != 0;
  mapping.shiftX = in.get<double>(what);
  mapping.shiftY = in.get<double>(what);
  mapping.scaleX = in.get<double>(what);
  mapping.scaleY = in.get<double>(what);
  mapping.samples = in.get<std::int32_t>(what);
  return mapping;
}
}  // namespace

void LandmarkModel2d::save(const std::filesystem::path& file) const {
  BinaryWriter out;
  out.put(trainingFingerprint);
  out.putArray(meanShape->data(), static_cast<std::size_t>(meanShape->size()));
  out.put<std::uint32_t>(static_cast<std::uint32_t>(initialGuesses.size()));
  for (const auto& g : initialGuesses) out.putArray(g.data(), static_cast<std::size_t>(g.size()));
  out.put<std::int32_t>(defaultGuesses);
  putMapping(out, violaJonesMapping);
  regressor.save(out);
  putMapping(out, yunetMapping);
  writeBinaryFile(file, kFileFormat, out.bytes());
}

std::shared_ptr<const LandmarkModel2d> LandmarkModel2d::shared(const std::filesystem::path& file) {
  return sharedFile<LandmarkModel2d>(file, &LandmarkModel2d::load);
}

LandmarkModel2d LandmarkModel2d::load(const std::filesystem::path& file) {
  const std::string payload = readBinaryFile(file, kFileFormat);
  BinaryReader in(payload, "model file " + file.string());
  LandmarkModel2d model;
  model.trainingFingerprint = in.get<std::uint64_t>("training fingerprint");
  const auto mean = in.getVector<double>("mean shape", 1024);
  if (mean.size() < 6 || mean.size() % 2) in.fail("bad mean shape size");
  model.meanShape = std::make_shared<Eigen::VectorXd>(Eigen::Map<const Eigen::VectorXd>(mean.data(), static_cast<Eigen::Index>(mean.size())));
  const auto guessTotal = in.get<std::uint32_t>("initial guess count");
  if (guessTotal < 1 || guessTotal > 100000) in.fail("implausible initial guess count");
  for (std::uint32_t g = 0; g < guessTotal; ++g) {
    const auto values = in.getVector<double>("initial guess", 1024);
    if (values.size() != mean.size()) in.fail("initial guess of the wrong size");
    model.initialGuesses.emplace_back(Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size())));
  }
  model.defaultGuesses = in.get<std::int32_t>("default guesses");
  model.violaJonesMapping = getMapping(in, "Viola-Jones box mapping");
  model.regressor = BoostedRegressor::load(in);
  if (model.regressor.targetDimension != static_cast<int>(mean.size()) ||
      model.regressor.anchorCount != static_cast<int>(mean.size() / 2))
    in.fail("regressor does not match the landmark count");
  if (!in.atEnd()) model.yunetMapping = getMapping(in, "YuNet box mapping");  // absent before 19 Dec
  if (!in.atEnd()) in.fail("trailing bytes after the detector box mappings");
  return model;
}

}  // namespace dde::regression
