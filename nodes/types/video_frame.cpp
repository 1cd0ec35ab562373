#include "nodes/types/video_frame.h"

#include <opencv2/imgproc.hpp>

namespace dde::capture {

VideoFrame VideoFrame::withGray() && {
  if (gray.empty() && !image.empty()) cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
  return std::move(*this);
}

cv::Mat VideoFrame::grayImage() const {
  if (!gray.empty() || image.empty()) return gray;
  cv::Mat converted;
  cv::cvtColor(image, converted, cv::COLOR_BGR2GRAY);
  return converted;
}

}  // namespace dde::capture
