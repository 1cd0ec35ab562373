#include "nodes/fitting/face_warp.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace dde::fitting {

void projectMesh(const Eigen::Matrix3Xd& mesh, const FittedFace& face, const Eigen::Quaterniond& rotation,
                 const Eigen::Vector3d& translation, Eigen::Matrix2Xd& image, Eigen::VectorXd& depth) {
  const Eigen::Matrix3Xd camera = (rotation.toRotationMatrix() * mesh).colwise() + translation;
  depth = camera.row(2).transpose();
  image.resize(2, camera.cols());
  for (Eigen::Index v = 0; v < camera.cols(); ++v)
    image.col(v) = face.focal * camera.col(v).head<2>() / camera(2, v) + face.principalPoint;
}

FaceWarp warpThroughMesh(const Eigen::Matrix2Xd& before, const Eigen::Matrix2Xd& after, const Eigen::VectorXd& depth,
                         const Eigen::Matrix3Xi& triangles, cv::Size size) {
  FaceWarp warp;
  warp.mapX.create(size, CV_32F);
  warp.mapY.create(size, CV_32F);
  warp.covered = cv::Mat::zeros(size, CV_8U);
  for (int y = 0; y < size.height; ++y) {
    float* mx = warp.mapX.ptr<float>(y);
    float* my = warp.mapY.ptr<float>(y);
    for (int x = 0; x < size.width; ++x) mx[x] = static_cast<float>(x), my[x] = static_cast<float>(y);
  }
  cv::Mat nearest(size, CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    const int i = triangles(0, t), j = triangles(1, t), k = triangles(2, t);
    if (depth[i] < 1 || depth[j] < 1 || depth[k] < 1) continue;
    const Eigen::Vector2d a = after.col(i), b = after.col(j), c = after.col(k);
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-9) continue;
    const int x0 = std::max(0, static_cast<int>(std::ceil(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(size.width - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::ceil(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(size.height - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p(x, y);
        const double wa = ((b - p).x() * (c - p).y() - (b - p).y() * (c - p).x()) / area;
        const double wb = ((c - p).x() * (a - p).y() - (c - p).y() * (a - p).x()) / area;
        const double wc = 1 - wa - wb;
        if (wa < -1e-9 || wb < -1e-9 || wc < -1e-9) continue;
        const auto z = static_cast<float>(wa * depth[i] + wb * depth[j] + wc * depth[k]);
        float& best = nearest.at<float>(y, x);
        if (z >= best) continue;
        best = z;
        const Eigen::Vector2d source = wa * before.col(i) + wb * before.col(j) + wc * before.col(k);
        warp.mapX.at<float>(y, x) = static_cast<float>(source.x());
        warp.mapY.at<float>(y, x) = static_cast<float>(source.y());
        warp.covered.at<std::uint8_t>(y, x) = 255;
      }
    }
  }
  return warp;
}

void smoothBackground(FaceWarp& warp) {
  const cv::Size size = warp.mapX.size();
  // The membrane is solved on a grid of ~64 cells across (it is smooth), then sampled back;
  // the cells on the image's edge hold zero unless the face covers them.
  const int step = std::max(1, std::max(size.width, size.height) / 64);
  const int W = (size.width + step - 1) / step, H = (size.height + step - 1) / step;
  if (W < 3 || H < 3) return;
  cv::Mat dx = cv::Mat::zeros(H, W, CV_64F), dy = cv::Mat::zeros(H, W, CV_64F), count = cv::Mat::zeros(H, W, CV_64F);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      if (!warp.covered.at<std::uint8_t>(y, x)) continue;
      dx.at<double>(y / step, x / step) += warp.mapX.at<float>(y, x) - x;
      dy.at<double>(y / step, x / step) += warp.mapY.at<float>(y, x) - y;
      count.at<double>(y / step, x / step) += 1;
    }
  cv::Mat fixed = cv::Mat::zeros(H, W, CV_8U);
  for (int gy = 0; gy < H; ++gy)
    for (int gx = 0; gx < W; ++gx) {
      if (count.at<double>(gy, gx) > 0) {
        dx.at<double>(gy, gx) /= count.at<double>(gy, gx);
        dy.at<double>(gy, gx) /= count.at<double>(gy, gx);
        fixed.at<std::uint8_t>(gy, gx) = 1;
      } else if (gx == 0 || gy == 0 || gx == W - 1 || gy == H - 1) {
        fixed.at<std::uint8_t>(gy, gx) = 1;  // zero displacement
      }
    }
  // Successive over-relaxation of the Laplace equation on the free cells.
  const double omega = 1.9;
  for (int iteration = 0; iteration < 4 * std::max(W, H); ++iteration)
    for (int gy = 1; gy < H - 1; ++gy)
      for (int gx = 1; gx < W - 1; ++gx) {
        if (fixed.at<std::uint8_t>(gy, gx)) continue;
        for (cv::Mat* d : {&dx, &dy}) {
          const double mean = 0.25 * (d->at<double>(gy - 1, gx) + d->at<double>(gy + 1, gx) + d->at<double>(gy, gx - 1) +
                                      d->at<double>(gy, gx + 1));
          d->at<double>(gy, gx) += omega * (mean - d->at<double>(gy, gx));
        }
      }
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) {
      if (warp.covered.at<std::uint8_t>(y, x)) continue;
      // Bilinear between the cell centres (cell g's centre is at pixel (g + 0.5)·step − 0.5).
      const double fx = std::clamp((x + 0.5) / step - 0.5, 0.0, W - 1.0), fy = std::clamp((y + 0.5) / step - 0.5, 0.0, H - 1.0);
      const int x0 = std::min(static_cast<int>(fx), W - 2), y0 = std::min(static_cast<int>(fy), H - 2);
      const double ax = fx - x0, ay = fy - y0;
      auto sample = [&](const cv::Mat& d) {
        return (1 - ay) * ((1 - ax) * d.at<double>(y0, x0) + ax * d.at<double>(y0, x0 + 1)) +
               ay * ((1 - ax) * d.at<double>(y0 + 1, x0) + ax * d.at<double>(y0 + 1, x0 + 1));
      };
      warp.mapX.at<float>(y, x) = static_cast<float>(x + sample(dx));
      warp.mapY.at<float>(y, x) = static_cast<float>(y + sample(dy));
    }
}

}  // namespace dde::fitting
