#include "nodes/training/image_augmentation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace dde::regression {

cv::Mat photometricCopy(const cv::Mat& gray, std::mt19937& random) {
  if (gray.type() != CV_8UC1 || gray.empty()) throw std::invalid_argument("photometricCopy: expected an 8-bit gray image");
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  // Light: contrast 0.6-1.4, brightness ±40, gamma 0.6-1.6.
  const double contrast = 0.6 + 0.8 * unit(random), brightness = 80 * unit(random) - 40;
  const double gamma = std::exp(std::log(0.6) + (std::log(1.6) - std::log(0.6)) * unit(random));
  cv::Mat lut(1, 256, CV_8U);
  for (int v = 0; v < 256; ++v) {
    const double lit = std::clamp(contrast * (v - 128) + 128 + brightness, 0.0, 255.0);
    lut.at<std::uint8_t>(v) = cv::saturate_cast<std::uint8_t>(255 * std::pow(lit / 255, gamma));
  }
  cv::Mat out;
  cv::LUT(gray, lut, out);
  // Blur half the time (sigma 0.5-2 px: defocus, motion, a small face upscaled).
  if (unit(random) < 0.5) cv::GaussianBlur(out, out, cv::Size(), 0.5 + 1.5 * unit(random));
  // Sensor noise half the time (sigma 2-10 grey levels).
  if (unit(random) < 0.5) {
    cv::Mat noise(out.size(), CV_16S);
    cv::RNG noiseRandom(random());  // seeded from ours: OpenCV's own generator is per thread
    noiseRandom.fill(noise, cv::RNG::NORMAL, 0, 2 + 8 * unit(random));
    cv::Mat wide;
    out.convertTo(wide, CV_16S);
    cv::add(wide, noise, wide);
    wide.convertTo(out, CV_8U);
  }
  // JPEG compression half the time (quality 15-60).
  if (unit(random) < 0.5) {
    std::vector<std::uint8_t> bytes;
    cv::imencode(".jpg", out, bytes, {cv::IMWRITE_JPEG_QUALITY, 15 + static_cast<int>(45 * unit(random))});
    out = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  }
  return out;
}

cv::Mat occludedCopy(const cv::Mat& gray, const dataset::Landmarks& points, std::mt19937& random) {
  if (gray.type() != CV_8UC1 || gray.empty()) throw std::invalid_argument("occludedCopy: expected an 8-bit gray image");
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector2d low = points.colwise().minCoeff().transpose(), high = points.colwise().maxCoeff().transpose();
  const Eigen::Vector2d size = high - low;
  // A block of 10-35% of the box's area, of random aspect, anywhere over the box.
  const double area = (0.10 + 0.25 * unit(random)) * size.x() * size.y();
  const double aspect = std::exp(std::log(0.4) + (std::log(2.5) - std::log(0.4)) * unit(random));
  const int w = std::max(2, static_cast<int>(std::sqrt(area * aspect))), h = std::max(2, static_cast<int>(std::sqrt(area / aspect)));
  const int x = static_cast<int>(low.x() + (size.x() - w) * unit(random)), y = static_cast<int>(low.y() + (size.y() - h) * unit(random));
  const cv::Rect block = cv::Rect(x, y, w, h) & cv::Rect(0, 0, gray.cols, gray.rows);
  cv::Mat out = gray.clone();
  if (block.area() == 0) return out;
  // Texture from elsewhere in the image: a patch of the same size, darkened or lightened.
  const int sx = static_cast<int>((gray.cols - block.width) * unit(random)), sy = static_cast<int>((gray.rows - block.height) * unit(random));
  cv::Mat patch;
  gray(cv::Rect(sx, sy, block.width, block.height)).convertTo(patch, CV_8U, 0.5 + unit(random), 60 * unit(random) - 30);
  patch.copyTo(out(block));
  return out;
}

}  // namespace dde::regression
