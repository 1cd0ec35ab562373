// A drawn eye for the tests and the benchmark: skin, an almond-shaped lid opening of six
// iBUG-ordered landmarks, white sclera inside, a dark iris disc (with a darker pupil) clipped
// by the lids.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace dde::eyes::testing {

struct SyntheticEye {
  cv::Mat gray;
  Eigen::Matrix<double, 2, 6> landmarks;
  Eigen::Vector2d iris;  // the true centre
};

// Eye of `width` px with its corner midpoint at `centre`, turned by `roll` radians; the iris
// centre at (dx, dy) eye widths from the corner midpoint (along/across the corner line);
// `opening`: lid distance / width.
inline SyntheticEye drawEye(double width, double dx, double dy, double opening = 0.32,
                            double roll = 0, Eigen::Vector2d centre = {100, 75}) {
  SyntheticEye eye;
  const int scale = 8;  // drawn at 8x and shrunk: anti-aliased edges
  cv::Mat big(150 * scale, 200 * scale, CV_8UC1, cv::Scalar(150));
  const Eigen::Vector2d u(std::cos(roll), std::sin(roll)), v(-u.y(), u.x());
  auto at = [&](double a, double b) { return Eigen::Vector2d(centre + width * (a * u + b * v)); };
  // iBUG order: outer/inner corner, two upper-lid points, the other corner, two lower-lid points.
  const double up = -0.58 * opening, down = 0.42 * opening;
  eye.landmarks.col(0) = at(-0.5, 0);
  eye.landmarks.col(1) = at(-0.17, up);
  eye.landmarks.col(2) = at(0.17, up);
  eye.landmarks.col(3) = at(0.5, 0);
  eye.landmarks.col(4) = at(0.17, down);
  eye.landmarks.col(5) = at(-0.17, down);
  eye.iris = at(dx, dy);
  std::vector<cv::Point> poly;
  auto big_ = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround((p.x() + 0.5) * scale - 0.5)),
                     static_cast<int>(std::lround((p.y() + 0.5) * scale - 0.5)));
  };
  for (int k = 0; k < 6; ++k) poly.push_back(big_(eye.landmarks.col(k)));
  cv::Mat lids = cv::Mat::zeros(big.size(), CV_8UC1);
  cv::fillConvexPoly(lids, poly, cv::Scalar(255));
  cv::Mat inside(big.size(), CV_8UC1, cv::Scalar(215));
  cv::circle(inside, big_(eye.iris), static_cast<int>(0.2 * width * scale), cv::Scalar(70), cv::FILLED);
  cv::circle(inside, big_(eye.iris), static_cast<int>(0.08 * width * scale), cv::Scalar(25), cv::FILLED);
  inside.copyTo(big, lids);
  cv::resize(big, eye.gray, cv::Size(200, 150), 0, 0, cv::INTER_AREA);
  return eye;
}

}  // namespace dde::eyes::testing
