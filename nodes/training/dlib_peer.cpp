#include "nodes/training/dlib_peer.h"

#include <cmath>
#include <stdexcept>

#include <dlib/image_processing.h>
#include <dlib/image_processing/shape_predictor_trainer.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/serialize.h>

namespace dde::regression {

namespace {
// An OpenCV grayscale image copied into a dlib image.
dlib::array2d<unsigned char> toDlib(const cv::Mat& gray) {
  dlib::array2d<unsigned char> image(gray.rows, gray.cols);
  for (int y = 0; y < gray.rows; ++y) {
    const auto* row = gray.ptr<unsigned char>(y);
    for (int x = 0; x < gray.cols; ++x) image[y][x] = row[x];
  }
  return image;
}
}  // namespace

void trainDlibPredictor(const std::vector<DlibTrainingFace>& faces, const DlibTrainerConfig& config,
                        const std::filesystem::path& out) {
  dlib::array<dlib::array2d<unsigned char>> images(faces.size());
  std::vector<std::vector<dlib::full_object_detection>> objects(faces.size());
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const auto& face = faces[i];
    images[i] = toDlib(face.gray);
    std::vector<dlib::point> parts;
    for (Eigen::Index k = 0; k < face.points.rows(); ++k)
      parts.emplace_back(std::lround(face.points(k, 0)), std::lround(face.points(k, 1)));
    const dlib::rectangle rect(std::lround(face.box.x), std::lround(face.box.y),
                               std::lround(face.box.x + face.box.width - 1), std::lround(face.box.y + face.box.height - 1));
    objects[i].emplace_back(rect, parts);
  }
  dlib::shape_predictor_trainer trainer;
  trainer.set_cascade_depth(config.cascadeDepth);
  trainer.set_tree_depth(config.treeDepth);
  trainer.set_num_trees_per_cascade_level(config.treesPerLevel);
  trainer.set_nu(config.nu);
  trainer.set_oversampling_amount(config.oversampling);
  trainer.set_feature_pool_size(config.featurePoolSize);
  trainer.set_lambda(config.lambda);
  trainer.set_num_test_splits(config.testSplits);
  trainer.set_feature_pool_region_padding(config.featurePoolPadding);
  trainer.set_num_threads(config.threads);
  if (config.verbose) trainer.be_verbose();
  const dlib::shape_predictor predictor = trainer.train(images, objects);
  try {
    dlib::serialize(out.string()) << predictor;
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot write the dlib model " + out.string() + ": " + e.what());
  }
}

struct DlibLandmarkPeer::Impl {
  dlib::shape_predictor predictor;
  mutable dlib::frontal_face_detector detector = dlib::get_frontal_face_detector();
};

bool DlibLandmarkPeer::available() { return true; }

std::filesystem::path DlibLandmarkPeer::defaultModelPath() {
  return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

DlibLandmarkPeer::DlibLandmarkPeer(const std::filesystem::path& model) : impl_(std::make_unique<Impl>()) {
  if (!std::filesystem::exists(model))
    throw std::runtime_error("dlib model " + model.string() + " not found (install Debian's libdlib-data)");
  try {
    dlib::deserialize(model.string()) >> impl_->predictor;
  } catch (const std::exception& e) {
    throw std::runtime_error("dlib model " + model.string() + " cannot be read: " + e.what());
  }
}

DlibLandmarkPeer::~DlibLandmarkPeer() = default;

Eigen::MatrixX2d DlibLandmarkPeer::predict(const cv::Mat& gray, const cv::Rect2d& box) const {
  const auto image = toDlib(gray);
  const dlib::rectangle rect(std::lround(box.x), std::lround(box.y), std::lround(box.x + box.width - 1),
                             std::lround(box.y + box.height - 1));
  const auto shape = impl_->predictor(image, rect);
  Eigen::MatrixX2d points(shape.num_parts(), 2);
  for (unsigned long k = 0; k < shape.num_parts(); ++k) points.row(k) << shape.part(k).x(), shape.part(k).y();
  return points;
}

std::vector<cv::Rect2d> DlibLandmarkPeer::detect(const cv::Mat& gray) const {
  const auto image = toDlib(gray);
  std::vector<cv::Rect2d> boxes;
  for (const auto& r : impl_->detector(image))
    boxes.emplace_back(r.left(), r.top(), r.width(), r.height());
  return boxes;
}

}  // namespace dde::regression
