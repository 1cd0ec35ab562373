#include "nodes/detection/face_detector.h"

#include <algorithm>
#include <cstdlib>

#include <opencv2/imgproc.hpp>

namespace dde::detection {

std::filesystem::path defaultCascadePath() {
  if (const char* chosen = std::getenv("DDE_HAAR_CASCADE"); chosen && *chosen) {
    if (!std::filesystem::exists(chosen))
      throw DetectorError(std::string("face detector: cascade file ") + chosen + " ($DDE_HAAR_CASCADE) does not exist");
    return chosen;
  }
  const std::filesystem::path folder = "/usr/share/opencv4/haarcascades";
  for (const char* name : {"haarcascade_frontalface_alt2.xml", "haarcascade_frontalface_default.xml"})
    if (std::filesystem::exists(folder / name)) return folder / name;
  throw DetectorError("face detector: no Haar cascade found (looked for haarcascade_frontalface_alt2.xml and "
                      "haarcascade_frontalface_default.xml in " + folder.string() +
                      "); install Debian's opencv-data or set $DDE_HAAR_CASCADE");
}

FaceDetector::FaceDetector(const std::filesystem::path& cascade, DetectorSettings settings) : settings_(settings) {
  if (!std::filesystem::exists(cascade))
    throw DetectorError("face detector: cascade file " + cascade.string() + " does not exist (install Debian's opencv-data)");
  bool loaded = false;
  try {
    loaded = cascade_.load(cascade.string());
  } catch (const cv::Exception&) {
    loaded = false;
  }
  if (!loaded || cascade_.empty())
    throw DetectorError("face detector: " + cascade.string() + " is not a readable OpenCV cascade file");
}

std::vector<cv::Rect2d> FaceDetector::detect(const cv::Mat& image) const {
  if (image.empty()) return {};
  cv::Mat gray;
  if (image.channels() == 3) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  else gray = image;
  cv::Mat equalised;
  cv::equalizeHist(gray, equalised);  // as in OpenCV's face detection sample
  std::vector<cv::Rect> found;
  const int minSide = std::max(1, static_cast<int>(settings_.minSizeFraction * std::min(gray.rows, gray.cols)));
  cascade_.detectMultiScale(equalised, found, settings_.scaleFactor, settings_.minNeighbors, 0, cv::Size(minSide, minSide));
  std::sort(found.begin(), found.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.area() > b.area(); });
  return {found.begin(), found.end()};
}

double overlap(const cv::Rect2d& a, const cv::Rect2d& b) {
  const double intersection = (a & b).area();
  const double united = a.area() + b.area() - intersection;
  return united > 0 ? intersection / united : 0.0;
}

std::optional<cv::Rect2d> bestOverlapping(const std::vector<cv::Rect2d>& detections, const cv::Rect2d& reference) {
  std::optional<cv::Rect2d> best;
  double bestOverlap = 0;
  for (const auto& d : detections)
    if (const double o = overlap(d, reference); o > bestOverlap) bestOverlap = o, best = d;
  return best;
}

}  // namespace dde::detection
