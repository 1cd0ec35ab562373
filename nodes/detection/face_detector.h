// Viola-Jones face detection (paper §4.2, first frame / lost track) with OpenCV's Haar
// cascade from Debian's opencv-data, and the choice of the detection that belongs to a
// known face (the one overlapping a reference box most).
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

namespace dde::detection {

class DetectorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// haarcascade_frontalface_alt2.xml, else haarcascade_frontalface_default.xml, in
// /usr/share/opencv4/haarcascades (or $DDE_HAAR_CASCADE when set). Throws DetectorError
// naming the files looked for when none exists.
std::filesystem::path defaultCascadePath();

struct DetectorSettings {
  double scaleFactor = 1.1;  // OpenCV's default pyramid step
  int minNeighbors = 3;      // OpenCV's default
  double minSizeFraction = 0.1;  // smallest face, as a fraction of the image's shorter side
};

class FaceDetector {
 public:
  // Throws DetectorError naming the file when it is missing or not a cascade.
  explicit FaceDetector(const std::filesystem::path& cascade = defaultCascadePath(), DetectorSettings settings = {});

  // Faces in an 8-bit grayscale (or BGR) image, largest first.
  std::vector<cv::Rect2d> detect(const cv::Mat& image) const;

 private:
  mutable cv::CascadeClassifier cascade_;  // detectMultiScale is not const in OpenCV
  DetectorSettings settings_;
};

// Intersection over union of two boxes.
double overlap(const cv::Rect2d& a, const cv::Rect2d& b);

// The detection overlapping `reference` most (IoU > 0), or nothing.
std::optional<cv::Rect2d> bestOverlapping(const std::vector<cv::Rect2d>& detections, const cv::Rect2d& reference);

}  // namespace dde::detection
