// Appearance features of a small gray crop, shared by the eyelid regressor (nodes/eyes/eyelid.h)
// and the face check (face_check.h): the crop's gray levels at a lower resolution, zero mean and
// unit spread (light and skin do not matter), then a histogram of unsigned gradient
// orientations per square cell, the whole histogram scaled to unit length per cell on average.
#pragma once

#include <Eigen/Core>

#include <opencv2/core.hpp>

namespace dde::appearance {

struct CropFeatureLayout {
  int width = 0, height = 0;  // crop pixels
  int thumbDivisor = 2;       // gray levels at width/thumbDivisor x height/thumbDivisor
  int cell = 6;               // histogram cell, crop pixels
  int bins = 8;               // orientations over 180 degrees

  int count() const { return (width / thumbDivisor) * (height / thumbDivisor) + (width / cell) * (height / cell) * bins; }
};

// The features of a CV_8UC1 crop of the layout's size (count() values).
Eigen::VectorXf cropFeatures(const cv::Mat& crop, const CropFeatureLayout& layout);

// The SIZE crop of a CV_8UC1 frame whose pixel (X, Y) is the frame point origin + scale × (X u + Y v)
// (bilinear); false, and no crop, when one of its corners lies outside the frame. The eyelid
// and mouth readers place their crops so.
bool frameCrop(const cv::Mat& gray, const Eigen::Vector2d& origin, const Eigen::Vector2d& u, const Eigen::Vector2d& v,
               double scale, cv::Size size, cv::Mat& crop);

// The gradient's orientation in [0, pi) (unsigned), within 0.3 degrees of atan2 at a fraction of
// its cost (a polynomial for atan on [0, 1], then the octant).
double orientation(double gx, double gy);

}  // namespace dde::appearance
