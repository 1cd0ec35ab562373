#include "nodes/regression/triangle_features.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

namespace dde::regression {

std::vector<Triangle> delaunayTriangles(const AnchorPoints& points) {
  const double minX = points.col(0).minCoeff(), maxX = points.col(0).maxCoeff();
  const double minY = points.col(1).minCoeff(), maxY = points.col(1).maxCoeff();
  const double margin = 1.0 + 0.1 * std::max(maxX - minX, maxY - minY);
  cv::Subdiv2D subdiv(cv::Rect2f(static_cast<float>(minX - margin), static_cast<float>(minY - margin),
                                 static_cast<float>(maxX - minX + 2 * margin),
                                 static_cast<float>(maxY - minY + 2 * margin)));
  for (int k = 0; k < points.rows(); ++k)
    subdiv.insert(cv::Point2f(static_cast<float>(points(k, 0)), static_cast<float>(points(k, 1))));
  std::vector<cv::Vec6f> list;
  subdiv.getTriangleList(list);
  auto indexOf = [&](float x, float y) {
    int best = -1;
    double bestDistance = 1e-6 * (1.0 + (maxX - minX) * (maxX - minX));
    for (int k = 0; k < points.rows(); ++k) {
      const double d = (points(k, 0) - x) * (points(k, 0) - x) + (points(k, 1) - y) * (points(k, 1) - y);
      if (d < bestDistance) bestDistance = d, best = k;
    }
    return best;  // -1 for Subdiv2D's virtual outer vertices
  };
  std::vector<Triangle> triangles;
  for (const auto& t : list) {
    Triangle tri{indexOf(t[0], t[1]), indexOf(t[2], t[3]), indexOf(t[4], t[5])};
    if (tri[0] >= 0 && tri[1] >= 0 && tri[2] >= 0) triangles.push_back(tri);
  }
  if (triangles.empty()) throw std::invalid_argument("Delaunay triangulation of the mean shape is empty");
  return triangles;
}

AnchorPoints meanUnitSquareShape(const std::vector<AnchorPoints>& shapes) {
  if (shapes.empty()) throw std::invalid_argument("mean shape of no shapes");
  AnchorPoints mean = AnchorPoints::Zero(shapes.front().rows(), 2);
  for (const auto& shape : shapes) {
    const Eigen::RowVector2d low = shape.colwise().minCoeff();
    const Eigen::RowVector2d size = (shape.colwise().maxCoeff() - low).cwiseMax(1e-9);
    mean += ((shape.rowwise() - low).array().rowwise() / size.array()).matrix();
  }
  return mean / static_cast<double>(shapes.size());
}

TriangleIndexedFeatures TriangleIndexedFeatures::sample(const AnchorPoints& unitMeanShape,
                                                        const std::vector<Triangle>& triangles,
                                                        int count, double sigma, std::mt19937_64& rng) {
  if (unitMeanShape.rows() > 256) throw std::invalid_argument("at most 256 anchor points");
  std::vector<Eigen::Vector2d> centres;
  for (const auto& t : triangles)
    centres.push_back((unitMeanShape.row(t[0]) + unitMeanShape.row(t[1]) + unitMeanShape.row(t[2])).transpose() / 3.0);
  std::normal_distribution<double> gauss(0.5, sigma);
  TriangleIndexedFeatures features;
  features.points_.reserve(count);
  while (static_cast<int>(features.points_.size()) < count) {
    const Eigen::Vector2d q(gauss(rng), gauss(rng));
    if (q.x() < 0 || q.x() > 1 || q.y() < 0 || q.y() > 1) continue;
    std::size_t best = 0;
    double bestDistance = std::numeric_limits<double>::max();
    for (std::size_t i = 0; i < centres.size(); ++i) {
      const double d = (centres[i] - q).squaredNorm();
      if (d < bestDistance) bestDistance = d, best = i;
    }
    const auto& t = triangles[best];
    const Eigen::Vector2d a = unitMeanShape.row(t[0]).transpose();
    Eigen::Matrix2d edges;
    edges.col(0) = unitMeanShape.row(t[1]).transpose() - a;
    edges.col(1) = unitMeanShape.row(t[2]).transpose() - a;
    const Eigen::Vector2d w = edges.inverse() * (q - a);
    features.points_.push_back({{static_cast<std::uint8_t>(t[0]), static_cast<std::uint8_t>(t[1]),
                                 static_cast<std::uint8_t>(t[2])},
                                static_cast<float>(w.x()), static_cast<float>(w.y())});
  }
  return features;
}

void TriangleIndexedFeatures::locate(const AnchorPoints& anchors, std::vector<cv::Point2f>& positions) const {
  positions.resize(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const auto& p = points_[i];
    const double w0 = 1.0 - p.weight1 - p.weight2;
    positions[i].x = static_cast<float>(w0 * anchors(p.vertex[0], 0) + p.weight1 * anchors(p.vertex[1], 0) +
                                        p.weight2 * anchors(p.vertex[2], 0));
    positions[i].y = static_cast<float>(w0 * anchors(p.vertex[0], 1) + p.weight1 * anchors(p.vertex[1], 1) +
                                        p.weight2 * anchors(p.vertex[2], 1));
  }
}

void TriangleIndexedFeatures::read(const cv::Mat& gray, const AnchorPoints& anchors, float* intensities) const {
  const int maxX = gray.cols - 1, maxY = gray.rows - 1;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const auto& p = points_[i];
    const double w0 = 1.0 - p.weight1 - p.weight2;
    const double x = w0 * anchors(p.vertex[0], 0) + p.weight1 * anchors(p.vertex[1], 0) + p.weight2 * anchors(p.vertex[2], 0);
    const double y = w0 * anchors(p.vertex[0], 1) + p.weight1 * anchors(p.vertex[1], 1) + p.weight2 * anchors(p.vertex[2], 1);
    // Clamp in double before converting: a wild estimate must not overflow the int cast.
    const int ix = static_cast<int>(std::clamp(x + 0.5, 0.0, static_cast<double>(maxX)));
    const int iy = static_cast<int>(std::clamp(y + 0.5, 0.0, static_cast<double>(maxY)));
    intensities[i] = gray.ptr<std::uint8_t>(iy)[ix];
  }
}

void TriangleIndexedFeatures::save(BinaryWriter& out) const {
  // Field by field: the struct's padding byte must not reach the file (deterministic bytes).
  out.put<std::uint64_t>(points_.size());
  for (const auto& p : points_) {
    for (auto v : p.vertex) out.put(v);
    out.put(p.weight1);
    out.put(p.weight2);
  }
}

TriangleIndexedFeatures TriangleIndexedFeatures::load(BinaryReader& in, int anchorCount) {
  TriangleIndexedFeatures features;
  const auto count = in.get<std::uint64_t>("feature point count");
  if (count > (1u << 16)) in.fail("implausible feature point count " + std::to_string(count));
  features.points_.resize(count);
  for (auto& p : features.points_) {
    for (auto& v : p.vertex) v = in.get<std::uint8_t>("feature anchor index");
    p.weight1 = in.get<float>("barycentric weight");
    p.weight2 = in.get<float>("barycentric weight");
  }
  for (const auto& p : features.points_)
    for (auto v : p.vertex)
      if (v >= anchorCount) in.fail("feature point attached to anchor " + std::to_string(v) + " of " + std::to_string(anchorCount));
  return features;
}

}  // namespace dde::regression
