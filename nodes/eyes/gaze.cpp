#include "nodes/eyes/gaze.h"

#include <algorithm>
#include <cmath>
#include <string_view>

namespace dde::eyes {

namespace {

// The rest direction of each eye: outwards is +yaw for the left eye, -yaw for the right.
double restYaw(bool leftEye) { return leftEye ? kRestYaw : -kRestYaw; }

Eigen::Vector2d project(const Eigen::Vector3d& X, const face::Camera& camera) {
  return camera.focal * X.head<2>() / X.z() + camera.principalPoint;
}

}  // namespace

EyeballPlacement placeEyeball(const Eigen::Matrix3Xd& modelLandmarks, bool leftEye) {
  const int first = leftEye ? 42 : 36;
  const Eigen::Vector3d a = modelLandmarks.col(first), b = modelLandmarks.col(first + 3);
  const double scale = (b - a).norm() / kCornerWidth;
  const Eigen::Vector3d offset(leftEye ? kCentreOffset[0] : -kCentreOffset[0], kCentreOffset[1],
                               kCentreOffset[2]);
  EyeballPlacement placement;
  placement.centre = 0.5 * (a + b) + scale * offset;
  placement.pupilRadius = scale * kPupilRadius;
  return placement;
}

tracking::EyeGaze gazeFromPupil(const Eigen::Vector2d& pupil, bool leftEye,
                                const face::RigidPose& pose, const face::Camera& camera,
                                const Eigen::Matrix3Xd& modelLandmarks,
                                const Eigen::Matrix2Xd* landmarks) {
  const EyeballPlacement eye = placeEyeball(modelLandmarks, leftEye);
  const Eigen::Matrix3d R = pose.rotation.normalized().toRotationMatrix();
  Eigen::Vector3d C = R * eye.centre + pose.translation;  // camera space
  if (landmarks) {
    // Slide the eyeball parallel to the image plane so that the model's corner midpoint
    // projects onto the observed one.
    const int first = leftEye ? 42 : 36;
    Eigen::Vector2d miss = Eigen::Vector2d::Zero();
    for (const int k : {first, first + 3}) {
      miss += 0.5 * (landmarks->col(k) - project(R * modelLandmarks.col(k) + pose.translation, camera));
    }
    C.head<2>() += (C.z() / camera.focal) * miss;
  }
  const Eigen::Vector3d d =
      Eigen::Vector3d((pupil.x() - camera.principalPoint.x()) / camera.focal,
                      (pupil.y() - camera.principalPoint.y()) / camera.focal, 1.0).normalized();
  const double r = eye.pupilRadius;
  const double along = d.dot(C);
  const double disc = along * along - C.squaredNorm() + r * r;
  Eigen::Vector3d g;
  if (disc >= 0) {
    g = (along - std::sqrt(disc)) * d - C;  // the near intersection
  } else {
    g = along * d - C;  // the sphere's point closest to the ray
  }
  g = R.transpose() * g.normalized();  // head frame
  tracking::EyeGaze gaze;
  gaze.found = true;
  gaze.pupil = pupil;
  gaze.yaw = std::atan2(g.x(), -g.z()) - restYaw(leftEye);
  gaze.pitch = std::atan2(-g.y(), std::hypot(g.x(), g.z())) - kRestPitch;
  return gaze;
}

Eigen::Vector2d pupilFromGaze(double yaw, double pitch, bool leftEye, const face::RigidPose& pose,
                              const face::Camera& camera, const Eigen::Matrix3Xd& modelLandmarks) {
  const EyeballPlacement eye = placeEyeball(modelLandmarks, leftEye);
  const double y = yaw + restYaw(leftEye), p = pitch + kRestPitch;
  const Eigen::Vector3d g(std::sin(y) * std::cos(p), -std::sin(p), -std::cos(y) * std::cos(p));
  const Eigen::Vector3d X =
      pose.rotation.normalized() * (eye.centre + eye.pupilRadius * g) + pose.translation;
  return project(X, camera);
}

tracking::EyeGaze locateGaze(const cv::Mat& gray, const Eigen::Matrix2Xd& landmarks, bool leftEye,
                             const face::RigidPose& pose, const face::Camera& camera,
                             const Eigen::Matrix3Xd& modelLandmarks, EyeObservation* observation,
                             const PupilOptions& options) {
  const EyeObservation seen = locatePupil(gray, eyeLandmarks(landmarks, leftEye), options);
  if (observation) *observation = seen;
  if (!seen.found) return {};
  return gazeFromPupil(seen.pupil, leftEye, pose, camera, modelLandmarks, &landmarks);
}

tracking::EyeGaze locateGaze(const cv::Mat& gray, const tracking::Landmarks2d& landmarks, bool leftEye,
                             const face::RigidPose& pose, const face::Camera& camera,
                             const Eigen::Matrix3Xd& modelLandmarks, EyeObservation* observation,
                             const PupilOptions& options) {
  const Eigen::Matrix2Xd points = landmarks.transpose();
  return locateGaze(gray, points, leftEye, pose, camera, modelLandmarks, observation, options);
}

EyeLookRange defaultEyeLookRange() {
  constexpr double kDegree = 3.14159265358979323846 / 180.0;
  return {20 * kDegree, 20 * kDegree, 15 * kDegree, 15 * kDegree};  // see gaze.h
}

void eyeLookWeights(const tracking::EyeGaze& left, const tracking::EyeGaze& right,
                    std::array<double, face::kArkitCount>& arkit, const EyeLookRange& range) {
  using face::arkitIndex;
  static const int inLeft = arkitIndex("eyeLookInLeft"), outLeft = arkitIndex("eyeLookOutLeft"),
                   upLeft = arkitIndex("eyeLookUpLeft"), downLeft = arkitIndex("eyeLookDownLeft"),
                   inRight = arkitIndex("eyeLookInRight"), outRight = arkitIndex("eyeLookOutRight"),
                   upRight = arkitIndex("eyeLookUpRight"), downRight = arkitIndex("eyeLookDownRight");
  for (const int k : {inLeft, outLeft, upLeft, downLeft, inRight, outRight, upRight, downRight}) {
    arkit[k] = 0;
  }
  const int count = int(left.found) + int(right.found);
  if (count == 0) return;
  const double yaw = ((left.found ? left.yaw : 0) + (right.found ? right.yaw : 0)) / count;
  const double pitch = ((left.found ? left.pitch : 0) + (right.found ? right.pitch : 0)) / count;
  auto ramp = [](double angle, double full) { return std::clamp(angle / full, 0.0, 1.0); };
  arkit[outLeft] = ramp(yaw, range.out);
  arkit[inLeft] = ramp(-yaw, range.in);
  arkit[inRight] = ramp(yaw, range.in);
  arkit[outRight] = ramp(-yaw, range.out);
  arkit[upLeft] = arkit[upRight] = ramp(pitch, range.up);
  arkit[downLeft] = arkit[downRight] = ramp(-pitch, range.down);
}

}  // namespace dde::eyes
