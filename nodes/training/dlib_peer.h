// dlib's ERT landmark predictor (Kazemi & Sullivan 2014; Debian's libdlib-data
// shape_predictor_68_face_landmarks.dat, or one trained here on the project's faces by dlib's
// own trainer) as the side-by-side peer of `dde eval`. Optional at
// build time: without dlib, available() is false and constructing a peer throws a sentence
// saying so. Note dlib's model was trained on 300-W (which includes the project's faces) with
// boxes from dlib's own HOG detector.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace dde::regression {

// dlib's ERT trainer (dlib::shape_predictor_trainer) with its settings; the defaults are
// dlib's own.
struct DlibTrainerConfig {
  int cascadeDepth = 10;
  int treeDepth = 4;
  int treesPerLevel = 500;
  double nu = 0.1;
  int oversampling = 20;
  int featurePoolSize = 400;
  double lambda = 0.1;
  int testSplits = 20;
  double featurePoolPadding = 0;
  int threads = 2;
  bool verbose = true;  // dlib's own progress lines on stdout
};

// One training face: a CV_8UC1 image, the box the predictor starts from and the 68 points.
struct DlibTrainingFace {
  cv::Mat gray;
  cv::Rect2d box;
  Eigen::MatrixX2d points;
};

// Trains dlib's shape predictor on `faces` and writes it to `out` (dlib's .dat format, which
// DlibLandmarkPeer reads). Throws std::runtime_error when dlib is unavailable or `out` cannot
// be written.
void trainDlibPredictor(const std::vector<DlibTrainingFace>& faces, const DlibTrainerConfig& config,
                        const std::filesystem::path& out);

class DlibLandmarkPeer {
 public:
  static bool available();
  static std::filesystem::path defaultModelPath();  // /usr/share/dlib/shape_predictor_68_face_landmarks.dat

  // Throws std::runtime_error naming the file when it is missing or unreadable.
  explicit DlibLandmarkPeer(const std::filesystem::path& model = defaultModelPath());
  ~DlibLandmarkPeer();

  // 68 points for the face in `box` of a CV_8UC1 image.
  Eigen::MatrixX2d predict(const cv::Mat& gray, const cv::Rect2d& box) const;
  // Faces found by dlib's own HOG frontal face detector (the boxes its predictor expects).
  std::vector<cv::Rect2d> detect(const cv::Mat& gray) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dde::regression
