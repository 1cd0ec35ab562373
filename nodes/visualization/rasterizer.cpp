#include "nodes/visualization/rasterizer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace dde::visualization {

Rasterizer::Rasterizer(cv::Size size)
    : image_(size, CV_8UC3, cv::Scalar::all(0)), inverseDepth_(size, CV_32F, cv::Scalar(0)) {}

void fill(cv::Mat& image, const cv::Vec3b& colour) {
  for (int y = 0; y < image.rows; ++y) {
    cv::Vec3b* row = image.ptr<cv::Vec3b>(y);
    std::fill(row, row + image.cols, colour);
  }
}

void Rasterizer::clear(const cv::Vec3b& background) {
  fill(image_, background);
  inverseDepth_.setTo(cv::Scalar(0));
}

float Rasterizer::depthAt(int x, int y) const {
  const float inverse = inverseDepth_.at<float>(y, x);
  return inverse > 0 ? 1.0f / inverse : std::numeric_limits<float>::infinity();
}

void Rasterizer::draw(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals,
                      const Eigen::Matrix3Xi& triangles, const face::Camera& camera,
                      const Material& material) {
  drawTriangles(points, normals, nullptr, triangles, camera, material);
}

void Rasterizer::draw(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals,
                      const Eigen::Matrix3Xf& colours, const Eigen::Matrix3Xi& triangles,
                      const face::Camera& camera, const Material& material) {
  if (colours.cols() != points.cols())
    throw std::invalid_argument("the rasterizer needs one colour per vertex");
  drawTriangles(points, normals, &colours, triangles, camera, material);
}

void Rasterizer::drawTriangles(const Eigen::Matrix3Xf& points, const Eigen::Matrix3Xf& normals,
                               const Eigen::Matrix3Xf* colours, const Eigen::Matrix3Xi& triangles,
                               const face::Camera& camera, const Material& material) {
  const Eigen::Index count = points.cols();
  const float f = static_cast<float>(camera.focal);
  const float cx = static_cast<float>(camera.principalPoint.x());
  const float cy = static_cast<float>(camera.principalPoint.y());
  // Per vertex: screen position, 1/Z and light intensity (two-sided: |n·l|).
  std::vector<float> sx(count), sy(count), iz(count), light(count);
  for (Eigen::Index v = 0; v < count; ++v) {
    const float z = points(2, v);
    iz[v] = z > kNearZ ? 1.0f / z : 0.0f;
    sx[v] = f * points(0, v) * iz[v] + cx;
    sy[v] = f * points(1, v) * iz[v] + cy;
    if (!std::isfinite(sx[v]) || !std::isfinite(sy[v])) iz[v] = 0;  // skipped below
    light[v] = material.ambient + material.diffuse * std::abs(normals.col(v).dot(material.toLight));
  }
  const int width = image_.cols, height = image_.rows;
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    const int a = triangles(0, t), b = triangles(1, t), c = triangles(2, t);
    if (iz[a] == 0 || iz[b] == 0 || iz[c] == 0) continue;
    const float area = (sx[b] - sx[a]) * (sy[c] - sy[a]) - (sy[b] - sy[a]) * (sx[c] - sx[a]);
    if (std::abs(area) < 1e-8f) continue;
    // Clamped in float first: a vertex just beyond the near plane can project very far out.
    const auto column = [&](float x) { return static_cast<int>(std::clamp(x, -1.0f, static_cast<float>(width))); };
    const auto row = [&](float y) { return static_cast<int>(std::clamp(y, -1.0f, static_cast<float>(height))); };
    const int x0 = std::max(0, column(std::ceil(std::min({sx[a], sx[b], sx[c]}))));
    const int x1 = std::min(width - 1, column(std::floor(std::max({sx[a], sx[b], sx[c]}))));
    const int y0 = std::max(0, row(std::ceil(std::min({sy[a], sy[b], sy[c]}))));
    const int y1 = std::min(height - 1, row(std::floor(std::max({sy[a], sy[b], sy[c]}))));
    if (x0 > x1 || y0 > y1) continue;
    // Barycentric weights as edge functions, normalised by the signed area so both
    // windings work; each steps linearly in x.
    const float inv = 1.0f / area;
    const float dwa = (sy[b] - sy[c]) * inv, dwb = (sy[c] - sy[a]) * inv;
    for (int y = y0; y <= y1; ++y) {
      const float py = static_cast<float>(y);
      float wa = ((sx[c] - sx[b]) * (py - sy[b]) - (sy[c] - sy[b]) * (x0 - sx[b])) * inv;
      float wb = ((sx[a] - sx[c]) * (py - sy[c]) - (sy[a] - sy[c]) * (x0 - sx[c])) * inv;
      float* depthRow = inverseDepth_.ptr<float>(y);
      cv::Vec3b* pixelRow = image_.ptr<cv::Vec3b>(y);
      for (int x = x0; x <= x1; ++x, wa += dwa, wb += dwb) {
        const float wc = 1.0f - wa - wb;
        if (wa < 0 || wb < 0 || wc < 0) continue;
        const float depth = wa * iz[a] + wb * iz[b] + wc * iz[c];
        if (depth <= depthRow[x]) continue;
        depthRow[x] = depth;
        const float shade = wa * light[a] + wb * light[b] + wc * light[c];
        if (colours) {
          for (int k = 0; k < 3; ++k) {
            const float colour = wa * (*colours)(k, a) + wb * (*colours)(k, b) + wc * (*colours)(k, c);
            pixelRow[x][k] = static_cast<unsigned char>(std::clamp(colour * shade, 0.0f, 255.0f));
          }
        } else {
          for (int k = 0; k < 3; ++k)
            pixelRow[x][k] = static_cast<unsigned char>(std::min(255.0f, material.color[k] * shade));
        }
      }
    }
  }
}

}  // namespace dde::visualization
