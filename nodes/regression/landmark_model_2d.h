// The 2D landmark regressor (the first-frame / lost-track regressor of DDE paper §4.2, ESR of
// Cao et al. 2012): the boosted regressor with the 2D points themselves as the shape. A shape
// is stored normalised to its face box, u = (x − cx)/w, v = (y − cy)/h, where the box is the
// bounding box of the landmarks (the box convention of training and `--box landmarks`);
// increments are learnt in the similarity frame of the mean shape, as ESR does.
// Prediction runs several initial guesses (training shapes placed in the box) and takes the
// coordinate-wise median.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "nodes/regression/boosted_regressor.h"
#include "nodes/regression/shape_placement.h"

namespace dde::regression {

using Points2d = Eigen::MatrixX2d;  // row k = (x, y) in pixels

// The bounding box of a set of points.
cv::Rect2d boundingBox(const Points2d& points);

// Box-normalised shape vector (x0, y0, x1, y1, ...) of points, and back.
Eigen::VectorXd normaliseToBox(const Points2d& points, const cv::Rect2d& box);
Points2d placeInBox(const Eigen::VectorXd& shape, const cv::Rect2d& box);

// Places box-normalised 2D shapes in one image; increments are learnt in the frame of the
// least-squares similarity taking the mean shape to the estimate.
class BoxPlacement2d : public ShapePlacement {
 public:
  BoxPlacement2d(const cv::Rect2d& box, std::shared_ptr<const Eigen::VectorXd> meanShape);
  AnchorPoints anchors(const Eigen::VectorXd& estimate) const override;
  Eigen::VectorXd toLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& delta) const override;
  Eigen::VectorXd fromLocal(const Eigen::VectorXd& estimate, const Eigen::VectorXd& local) const override;

 private:
  Eigen::Matrix2d similarity(const Eigen::VectorXd& estimate) const;  // mean → estimate (rotation·scale)
  cv::Rect2d box_;
  std::shared_ptr<const Eigen::VectorXd> meanShape_;
};

// Maps a face detector's box to the landmark-box convention the model was trained with:
// centre shift and size ratios, medians over the training images (learnt in `dde train`).
struct DetectorBoxMapping {
  bool calibrated = false;
  double shiftX = 0, shiftY = 0;  // (landmark centre − detection centre) / detection size
  double scaleX = 1, scaleY = 1;  // landmark box size / detection size
  int samples = 0;                // training images the medians came from

  cv::Rect2d toLandmarkBox(const cv::Rect2d& detection) const;
  // Medians over (detection, landmark box) pairs; throws std::invalid_argument when empty.
  static DetectorBoxMapping fit(const std::vector<std::pair<cv::Rect2d, cv::Rect2d>>& detectionAndLandmarkBoxes);
};

class LandmarkModel2d {
 public:
  static constexpr std::uint32_t kFormatVersion = 1;
  static constexpr const char* kMagic = "DDECPR2D";

  BoostedRegressor regressor;
  std::shared_ptr<const Eigen::VectorXd> meanShape;  // box-normalised
  std::vector<Eigen::VectorXd> initialGuesses;        // box-normalised training shapes
  int defaultGuesses = 10;                            // ESR uses 5; 10 measured better here
  DetectorBoxMapping violaJonesMapping;  // a Viola-Jones box → the landmark box
  DetectorBoxMapping yunetMapping;       // a YuNet box → the landmark box (files before 19 Dec lack it)
  std::uint64_t trainingFingerprint = 0;              // hash of config + training image names

  int landmarkCount() const { return meanShape ? static_cast<int>(meanShape->size() / 2) : 0; }
  // Landmarks of the face in `box` (landmark-box convention) of a CV_8UC1 image, from
  // `guesses` initial guesses (−1: defaultGuesses; at most initialGuesses.size()).
  Points2d predict(const cv::Mat& gray, const cv::Rect2d& box, int guesses = -1, int stageCount = -1) const;
  // For boxes of another convention (a detector's, even after DetectorBoxMapping): predict,
  // then predict again from the bounding box of that prediction (the training convention),
  // `passes` times in all.
  Points2d predictReboxed(const cv::Mat& gray, const cv::Rect2d& box, int passes, int guesses = -1) const;
  // The shape before any regression: the median of the initial guesses placed in the box.
  Points2d initialShape(const cv::Rect2d& box, int guesses = -1) const;

  void save(const std::filesystem::path& file) const;
  // Throws BinaryFileError naming the file when it is missing, corrupt or of another version.
  static LandmarkModel2d load(const std::filesystem::path& file);
  // load(), once for every node that names the file (framework/shared_file.h).
  static std::shared_ptr<const LandmarkModel2d> shared(const std::filesystem::path& file);
};

// Coordinate-wise median of shape vectors (ESR's combination of several guesses).
Eigen::VectorXd medianShape(const std::vector<Eigen::VectorXd>& shapes);

}  // namespace dde::regression
