#include "nodes/eyes/pupil.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace dde::eyes {

namespace {

// The normalised crop: kNormWidth px per eye width, the corner midpoint at (kCropCx, kCropCy).
constexpr int kCropWidth = kNormWidth * 3 / 2;   // 1.5 eye widths
constexpr int kCropHeight = kNormWidth * 15 / 16;  // ~0.94 eye widths
constexpr double kCropCx = 0.5 * (kCropWidth - 1);
constexpr double kCropCy = 0.5 * (kCropHeight - 1);
constexpr double kLidGrow = 1.0;       // the lid polygon is enlarged by this many crop px
constexpr double kRingOuter = 1.6;     // ring: from the disc's edge to this many radii
constexpr double kRingGap = 0.5;       // px between disc and ring (the blurred edge)
constexpr double kMinDiscShare = 0.2;  // of the disc that must be inside the lids
constexpr double kMinRingShare = 0.1;

// The masked crop is padded by kPad on every side so that every offset stays inside.
constexpr int kPad = static_cast<int>(kRingOuter * kIrisRadius * kNormWidth) + 2;  // > the ring's reach
constexpr int kStride = kCropWidth + 2 * kPad;

struct Offsets {
  std::vector<int> disc, ring;  // dy · kStride + dx
};

const Offsets& offsets() {
  static const Offsets o = [] {
    Offsets r;
    const double radius = kIrisRadius * kNormWidth;
    const int reach = static_cast<int>(std::ceil(kRingOuter * radius));
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        const double d = std::hypot(dx, dy);
        if (d < radius) {
          r.disc.push_back(dy * kStride + dx);
        } else if (d >= radius + kRingGap && d < kRingOuter * radius) {
          r.ring.push_back(dy * kStride + dx);
        }
      }
    }
    return r;
  }();
  return o;
}

// Score of a disc centred at crop pixel (x, y): mean of the ring minus mean of the disc over
// pixels inside the lids; -inf when too little of either is visible. `value` is the blurred
// crop with -1 outside the lids, padded so every offset stays inside (see locatePupil).
double score(const std::vector<int>& value, int x, int y) {
  const Offsets& o = offsets();
  const int* centre = value.data() + (y + kPad) * kStride + (x + kPad);
  if (*centre < 0) return -1e9;  // centres inside the lids only
  int discSum = 0, discCount = 0, ringSum = 0, ringCount = 0;
  for (const int k : o.disc) {
    const int v = centre[k];
    if (v >= 0) discSum += v, ++discCount;
  }
  for (const int k : o.ring) {
    const int v = centre[k];
    if (v >= 0) ringSum += v, ++ringCount;
  }
  if (discCount < kMinDiscShare * static_cast<double>(o.disc.size()) ||
      ringCount < kMinRingShare * static_cast<double>(o.ring.size())) {
    return -1e9;
  }
  return static_cast<double>(ringSum) / ringCount - static_cast<double>(discSum) / discCount;
}

}  // namespace

Eigen::Matrix<double, 2, 6> eyeLandmarks(const Eigen::Matrix2Xd& landmarks, bool leftEye) {
  return landmarks.middleCols<6>(leftEye ? 42 : 36);
}

EyeObservation locatePupil(const cv::Mat& gray, const Eigen::Matrix<double, 2, 6>& eye,
                           const PupilOptions& options) {
  EyeObservation result;
  const Eigen::Vector2d p0 = eye.col(0), p3 = eye.col(3);
  const double width = (p3 - p0).norm();
  result.width = width;
  if (!(width >= options.minWidthPixels) || gray.empty() || gray.type() != CV_8UC1) return result;
  result.opening = 0.5 * ((eye.col(1) - eye.col(5)).norm() + (eye.col(2) - eye.col(4)).norm()) / width;
  if (result.opening < options.minOpening) return result;
  for (int k = 0; k < 6; ++k) {
    if (!(eye(0, k) >= 0 && eye(1, k) >= 0 && eye(0, k) <= gray.cols - 1 && eye(1, k) <= gray.rows - 1)) {
      return result;
    }
  }

  // Crop pixel (X, Y) <- frame point origin + a·((X - cx)·u + (Y - cy)·v).
  const Eigen::Vector2d origin = 0.5 * (p0 + p3);
  const Eigen::Vector2d u = (p3 - p0) / width;
  const Eigen::Vector2d v(-u.y(), u.x());  // down in the frame when the eye is level
  const double a = width / kNormWidth;
  const Eigen::Vector2d shift = origin - a * (kCropCx * u + kCropCy * v);
  const cv::Matx23d toFrame(a * u.x(), a * v.x(), shift.x(), a * u.y(), a * v.y(), shift.y());
  cv::Mat crop;
  cv::warpAffine(gray, crop, toFrame, cv::Size(kCropWidth, kCropHeight),
                 cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  cv::GaussianBlur(crop, crop, cv::Size(5, 5), 1.0);

  // The lid polygon in crop pixels, grown by kLidGrow about its centroid.
  std::array<cv::Point2d, 6> poly;
  cv::Point2d centroid(0, 0);
  for (int k = 0; k < 6; ++k) {
    const Eigen::Vector2d d = eye.col(k) - origin;
    poly[k] = {d.dot(u) / a + kCropCx, d.dot(v) / a + kCropCy};
    centroid += poly[k] / 6.0;
  }
  std::array<cv::Point, 6> polyInt;
  double minX = 1e9, maxX = -1e9, minY = 1e9, maxY = -1e9;
  for (int k = 0; k < 6; ++k) {
    cv::Point2d d = poly[k] - centroid;
    const double n = std::hypot(d.x, d.y);
    if (n > 1e-9) d *= (n + kLidGrow) / n;
    const cv::Point2d q = centroid + d;
    // fillPoly's fixed point: 4 fractional bits.
    polyInt[k] = cv::Point(static_cast<int>(std::lround(q.x * 16)), static_cast<int>(std::lround(q.y * 16)));
    minX = std::min(minX, q.x), maxX = std::max(maxX, q.x);
    minY = std::min(minY, q.y), maxY = std::max(maxY, q.y);
  }
  cv::Mat mask = cv::Mat::zeros(crop.size(), CV_8UC1);
  cv::fillConvexPoly(mask, polyInt.data(), 6, cv::Scalar(255), cv::LINE_8, 4);

  // Padded, masked values: -1 outside the lids or the crop.
  std::vector<int> value(static_cast<std::size_t>(kStride) * (kCropHeight + 2 * kPad), -1);
  for (int y = 0; y < kCropHeight; ++y) {
    const std::uint8_t* c = crop.ptr<std::uint8_t>(y);
    const std::uint8_t* m = mask.ptr<std::uint8_t>(y);
    int* row = value.data() + (y + kPad) * kStride + kPad;
    for (int x = 0; x < kCropWidth; ++x) row[x] = m[x] ? c[x] : -1;
  }

  // Candidates: the opening's box (score() rejects centres outside the lids); coarse (step 2)
  // then every pixel around the best.
  const double radius = kIrisRadius * kNormWidth;
  const int x0 = std::max(0, static_cast<int>(std::floor(minX)));
  const int x1 = std::min(kCropWidth - 1, static_cast<int>(std::ceil(maxX)));
  const int y0 = std::max(0, static_cast<int>(std::floor(minY - 0.5 * radius)));
  const int y1 = std::min(kCropHeight - 1, static_cast<int>(std::ceil(maxY + 0.5 * radius)));
  double best = -1e9;
  int bx = -1, by = -1;
  for (int y = y0; y <= y1; y += 2) {
    for (int x = x0; x <= x1; x += 2) {
      const double s = score(value, x, y);
      if (s > best) best = s, bx = x, by = y;
    }
  }
  if (bx < 0) return result;
  {
    const int cx = bx, cy = by;
    for (int y = std::max(y0, cy - 2); y <= std::min(y1, cy + 2); ++y) {
      for (int x = std::max(x0, cx - 2); x <= std::min(x1, cx + 2); ++x) {
        if ((x - cx) % 2 == 0 && (y - cy) % 2 == 0) continue;  // scored already
        const double s = score(value, x, y);
        if (s > best) best = s, bx = x, by = y;
      }
    }
  }
  result.contrast = best;
  if (best < options.minContrast) return result;

  // Sub-pixel: a parabola through the neighbours along each axis.
  auto vertex = [](double sm, double s0, double sp) {
    const double d = sm - 2 * s0 + sp;
    if (!(d < -1e-9) || sm < -1e8 || sp < -1e8) return 0.0;
    return std::clamp(0.5 * (sm - sp) / d, -0.5, 0.5);
  };
  double X = bx, Y = by;
  if (bx > 0 && bx < kCropWidth - 1) {
    X += vertex(score(value, bx - 1, by), best, score(value, bx + 1, by));
  }
  if (by > 0 && by < kCropHeight - 1) {
    Y += vertex(score(value, bx, by - 1), best, score(value, bx, by + 1));
  }
  result.found = true;
  result.offset = Eigen::Vector2d((X - kCropCx) / kNormWidth, (Y - kCropCy) / kNormWidth);
  result.pupil = origin + a * ((X - kCropCx) * u + (Y - kCropCy) * v);
  return result;
}

}  // namespace dde::eyes
