// Face detection (paper §4.2: the first frame and a lost track) by either of two detectors:
// - YuNet (the default): OpenCV's cv::FaceDetectorYN, a light CNN with five points per face
//   (ONNX model from $DDE_DATA_DIR/detectors, README there). On the 300-W photos it finds every
//   labelled face (AFW 337/337, HELEN 870/870) in ~10 ms a photo;
// - Viola-Jones: OpenCV's Haar cascade from Debian's opencv-data (AFW 298/337, ~46 ms).
// Plus the choice of the detection that belongs to a known face (the one overlapping a
// reference box most).
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/objdetect.hpp>

namespace dde::detection {

class DetectorError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// YuNet's five points, image pixels: the subject's right eye, left eye, nose tip, right and
// left mouth corner (the right eye is on the image's left in a frontal face).
using FivePoints = std::array<cv::Point2d, 5>;

struct DetectedFace {
  cv::Rect2d box;                   // the detector's own box convention
  std::optional<FivePoints> points;  // YuNet only
  double score = 1;                  // YuNet's face score in [0, 1]; 1 for Viola-Jones
};

class FaceDetector {
 public:
  virtual ~FaceDetector() = default;
  // Faces in an 8-bit BGR or grayscale image, largest first. Not thread-safe (OpenCV's
  // detectors keep state between calls): one detector per thread.
  virtual std::vector<DetectedFace> detect(const cv::Mat& image) const = 0;
  // Whether detect() works on gray levels (a BGR image is converted first).
  virtual bool readsGray() const { return false; }
};

enum class DetectorKind { YuNet, ViolaJones };
// "yunet" or "viola-jones"; none for anything else.
std::optional<DetectorKind> detectorKind(const std::string& name);
const char* detectorName(DetectorKind kind);

// $DDE_DATA_DIR/detectors/face_detection_yunet_2022mar.onnx.
std::filesystem::path defaultYuNetPath();
// haarcascade_frontalface_alt2.xml, else haarcascade_frontalface_default.xml, in
// /usr/share/opencv4/haarcascades (or $DDE_HAAR_CASCADE when set). Throws DetectorError
// naming the files looked for when none exists.
std::filesystem::path defaultCascadePath();

struct YuNetSettings {
  double scoreThreshold = 0.6;  // the OpenCV zoo's default
  double nmsThreshold = 0.3;    // the OpenCV zoo's default
  int searchWidth = 640;        // wider images are searched at this width (0: full size)
};

class YuNetDetector : public FaceDetector {
 public:
  // Throws DetectorError naming the file when it is missing or not a YuNet model.
  explicit YuNetDetector(const std::filesystem::path& model = defaultYuNetPath(), YuNetSettings settings = {});
  std::vector<DetectedFace> detect(const cv::Mat& image) const override;

 private:
  mutable cv::Ptr<cv::FaceDetectorYN> net_;  // detect() is not const in OpenCV
  mutable cv::Size inputSize_;
  YuNetSettings settings_;
};

struct ViolaJonesSettings {
  double scaleFactor = 1.1;      // OpenCV's default pyramid step
  int minNeighbors = 3;          // OpenCV's default
  double minSizeFraction = 0.1;  // smallest face, as a fraction of the image's shorter side
};

class ViolaJonesDetector : public FaceDetector {
 public:
  // Throws DetectorError naming the file when it is missing or not a cascade.
  explicit ViolaJonesDetector(const std::filesystem::path& cascade = defaultCascadePath(),
                              ViolaJonesSettings settings = {});
  std::vector<DetectedFace> detect(const cv::Mat& image) const override;
  bool readsGray() const override { return true; }

 private:
  mutable cv::CascadeClassifier cascade_;  // detectMultiScale is not const in OpenCV
  ViolaJonesSettings settings_;
};

// The detector of that kind with its default model (`model` empty) or the given one.
std::unique_ptr<FaceDetector> makeDetector(DetectorKind kind, const std::filesystem::path& model = {});

// Intersection over union of two boxes.
double overlap(const cv::Rect2d& a, const cv::Rect2d& b);

// The detection overlapping `reference` most (IoU > 0), or nothing.
std::optional<DetectedFace> bestOverlapping(const std::vector<DetectedFace>& detections, const cv::Rect2d& reference);

}  // namespace dde::detection
