#include "nodes/training/dlib_peer.h"

#include <cmath>
#include <stdexcept>

#include <dlib/image_processing.h>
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
