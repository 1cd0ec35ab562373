#include "nodes/appearance/crop_features.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/imgproc.hpp>

namespace dde::appearance {

double orientation(double gx, double gy) {
  const double ax = std::abs(gx), ay = std::abs(gy);
  const double a = std::min(ax, ay) / std::max(ax, ay), s = a * a;
  double angle = ((-0.0464964749 * s + 0.15931422) * s - 0.327622764) * s * a + a;
  if (ay > ax) angle = M_PI / 2 - angle;
  if ((gx < 0) != (gy < 0)) angle = M_PI - angle;  // the second (or fourth) quadrant
  return angle >= M_PI ? 0.0 : angle;
}

Eigen::VectorXf cropFeatures(const cv::Mat& crop, const CropFeatureLayout& layout) {
  const int thumbW = layout.width / layout.thumbDivisor, thumbH = layout.height / layout.thumbDivisor;
  const int cellsX = layout.width / layout.cell, cellsY = layout.height / layout.cell, bins = layout.bins;
  Eigen::VectorXf f(layout.count());
  // Gray levels at the thumbnail's resolution, zero mean and unit spread.
  cv::Mat thumb;
  cv::resize(crop, thumb, cv::Size(thumbW, thumbH), 0, 0, cv::INTER_AREA);
  double mean = 0, square = 0;
  for (int y = 0; y < thumbH; ++y)
    for (int x = 0; x < thumbW; ++x) {
      const double g = thumb.at<std::uint8_t>(y, x);
      mean += g, square += g * g;
    }
  const double n = thumbW * thumbH;
  mean /= n;
  const double spread = std::sqrt(std::max(square / n - mean * mean, 0.0)) + 4.0;  // 4: flat crops stay finite
  int k = 0;
  for (int y = 0; y < thumbH; ++y)
    for (int x = 0; x < thumbW; ++x) f[k++] = static_cast<float>((thumb.at<std::uint8_t>(y, x) - mean) / spread);

  // Gradient orientation histograms per cell, the whole histogram scaled to unit length.
  Eigen::VectorXf hist = Eigen::VectorXf::Zero(cellsX * cellsY * bins);
  for (int y = 1; y + 1 < layout.height; ++y) {
    const int cellY = y / layout.cell;
    if (cellY >= cellsY) break;
    for (int x = 1; x + 1 < layout.width; ++x) {
      const int cellX = x / layout.cell;
      if (cellX >= cellsX) break;
      const double gx = crop.at<std::uint8_t>(y, x + 1) - crop.at<std::uint8_t>(y, x - 1);
      const double gy = crop.at<std::uint8_t>(y + 1, x) - crop.at<std::uint8_t>(y - 1, x);
      const double magnitude = std::sqrt(gx * gx + gy * gy);
      if (magnitude == 0) continue;
      const double position = orientation(gx, gy) / M_PI * bins - 0.5;  // bin centres at (b + 0.5)·180°/bins
      const int b0 = static_cast<int>(std::floor(position));
      const double t = position - b0;
      const int cell = (cellY * cellsX + cellX) * bins;
      hist[cell + (b0 + bins) % bins] += static_cast<float>((1 - t) * magnitude);
      hist[cell + (b0 + 1) % bins] += static_cast<float>(t * magnitude);
    }
  }
  const float norm = hist.norm();
  if (norm > 0) hist *= std::sqrt(static_cast<float>(cellsX * cellsY)) / norm;
  f.tail(hist.size()) = hist;
  return f;
}

bool frameCrop(const cv::Mat& gray, const Eigen::Vector2d& origin, const Eigen::Vector2d& u, const Eigen::Vector2d& v,
               double scale, cv::Size size, cv::Mat& crop) {
  for (const double X : {0.0, size.width - 1.0}) {
    for (const double Y : {0.0, size.height - 1.0}) {
      const Eigen::Vector2d p = origin + scale * (X * u + Y * v);
      if (!(p.x() >= 0 && p.y() >= 0 && p.x() <= gray.cols - 1 && p.y() <= gray.rows - 1)) return false;
    }
  }
  const cv::Matx23d toFrame(scale * u.x(), scale * v.x(), origin.x(), scale * u.y(), scale * v.y(), origin.y());
  cv::warpAffine(gray, crop, toFrame, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  return true;
}

}  // namespace dde::appearance
