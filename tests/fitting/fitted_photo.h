// A fitted photo for the synthesis tests: a face of the test model (mean identity, no
// expression) 60 cm from the camera, turned by `yaw` about the camera's vertical axis, over a
// blurred random texture, with its fit (landmarks = the model's plus D = `displacement`).
#pragma once

#include <opencv2/imgproc.hpp>

#include "nodes/face_model/landmarks.h"
#include "nodes/fitting/fit_cache.h"
#include "tests/face_model/test_model.h"

namespace dde::fitting::testing {

struct FittedPhoto {
  FittedFace face;
  cv::Mat gray;
};

inline FittedPhoto fittedPhoto(int width = 640, int height = 480, double yaw = 0, double displacement = 0.5) {
  const face::FaceModel& model = face::testing::testModel();
  FittedPhoto p;
  p.gray = cv::Mat(height, width, CV_8UC1);
  cv::randu(p.gray, 40, 220);
  cv::GaussianBlur(p.gray, p.gray, cv::Size(7, 7), 2.0);
  FittedFace& f = p.face;
  f.name = "synthetic/face_1";
  f.imageWidth = width, f.imageHeight = height;
  f.principalPoint = {(width - 1) / 2.0, (height - 1) / 2.0};
  f.focal = width;
  f.identity = Eigen::VectorXd::Zero(model.identityCount());
  f.expression = Eigen::VectorXd::Zero(model.expressionCount());
  f.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()));  // the model looks into the camera
  f.translation = {0, 0, 60};
  const face::LandmarkEvaluator evaluator(model, f.identity);
  const face::RigidPose pose{f.rotation, f.translation};
  const face::Camera camera{f.focal, f.principalPoint};
  f.bindings = evaluator.bindings(f.expression, pose, camera);
  f.displacement = dataset::Landmarks::Constant(face::kLandmarkCount, 2, displacement);
  f.points = evaluator.evaluate(f.expression, pose, camera, &f.bindings).image.transpose() + f.displacement;
  return p;
}

}  // namespace dde::fitting::testing
