// The build without dlib: the peer reports that it is unavailable.
#include <stdexcept>

#include "nodes/training/dlib_peer.h"

namespace dde::regression {

void trainDlibPredictor(const std::vector<DlibTrainingFace>&, const DlibTrainerConfig&, const std::filesystem::path&) {
  throw std::runtime_error("dlib is not available in this build (install libdlib-dev and reconfigure)");
}

struct DlibLandmarkPeer::Impl {};

bool DlibLandmarkPeer::available() { return false; }

std::filesystem::path DlibLandmarkPeer::defaultModelPath() {
  return "/usr/share/dlib/shape_predictor_68_face_landmarks.dat";
}

DlibLandmarkPeer::DlibLandmarkPeer(const std::filesystem::path&) {
  throw std::runtime_error("dlib is not available in this build (install libdlib-dev and reconfigure)");
}

DlibLandmarkPeer::~DlibLandmarkPeer() = default;

Eigen::MatrixX2d DlibLandmarkPeer::predict(const cv::Mat&, const cv::Rect2d&) const {
  throw std::runtime_error("dlib is not available in this build");
}

std::vector<cv::Rect2d> DlibLandmarkPeer::detect(const cv::Mat&) const {
  throw std::runtime_error("dlib is not available in this build");
}

}  // namespace dde::regression
