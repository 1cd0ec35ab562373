// Triangle-indexed feature points (DDE paper §6): points sampled from a Gaussian on the unit
// square of the mean anchor shape, each attached by barycentric coordinates to the triangle
// (of the mean shape's Delaunay triangulation) whose centre is nearest, so the points follow
// the anchors through rotation and expression.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include <opencv2/core.hpp>

#include "framework/binary_io.h"
#include "nodes/regression/shape_placement.h"

namespace dde::regression {

using Triangle = std::array<int, 3>;

// Delaunay triangulation (cv::Subdiv2D) of a point set, as index triples.
std::vector<Triangle> delaunayTriangles(const AnchorPoints& points);

// The mean shape of a set of anchor shapes, each first mapped to the unit square by its own
// bounding box (the paper's "reference 2D facial shape").
AnchorPoints meanUnitSquareShape(const std::vector<AnchorPoints>& shapes);

class TriangleIndexedFeatures {
 public:
  struct Point {
    std::array<std::uint8_t, 3> vertex;  // anchor indices (anchors < 256)
    float weight1, weight2;              // barycentric weights of vertex[1], vertex[2]
  };

  TriangleIndexedFeatures() = default;
  // `sigma`: standard deviation of the Gaussian, in unit-square units, centred at (0.5, 0.5);
  // samples outside the square are redrawn.
  static TriangleIndexedFeatures sample(const AnchorPoints& unitMeanShape,
                                        const std::vector<Triangle>& triangles, int count,
                                        double sigma, std::mt19937_64& rng);

  int size() const { return static_cast<int>(points_.size()); }
  const std::vector<Point>& points() const { return points_; }
  // Pixel positions of the feature points for these anchors.
  void locate(const AnchorPoints& anchors, std::vector<cv::Point2f>& positions) const;
  // Grayscale intensities (CV_8UC1 image; positions clamped to the image) at the points.
  void read(const cv::Mat& gray, const AnchorPoints& anchors, float* intensities) const;

  void save(BinaryWriter& out) const;
  static TriangleIndexedFeatures load(BinaryReader& in, int anchorCount);

 private:
  std::vector<Point> points_;
};

}  // namespace dde::regression
