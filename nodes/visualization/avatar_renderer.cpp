#include "nodes/visualization/avatar_renderer.h"

#include <algorithm>
#include <cmath>

#include "nodes/visualization/posed_mesh.h"

namespace dde::visualization {

namespace {
// Share of the image height the head's bounding sphere spans: a margin around the head.
constexpr float kHeadShareOfHeight = 0.9f;

// Eyeball colouring by the angle from the cornea's axis (degrees). ICT's cornea spans about
// 28° around it; a human iris is about 11.7 mm across, the pupil 3-4 mm.
constexpr float kPupilDegrees = 9.0f, kIrisRimDegrees = 23.0f, kIrisDegrees = 27.0f;
const Eigen::Vector3f kPupilColour(20, 20, 20), kIrisColour(45, 80, 120), kIrisRimColour(30, 45, 60),
    kScleraColour(225, 232, 240);  // BGR

std::array<double, 2> gazeOf(const tracking::EyeGaze& eye) {
  if (!eye.found) return {0, 0};
  return {eye.yaw, eye.pitch};
}

}  // namespace

Eigen::Matrix3Xf eyeballColours(const face::Eyeball& eye) {
  Eigen::Matrix3Xf colours(3, eye.vertices.cols());
  for (Eigen::Index v = 0; v < eye.vertices.cols(); ++v) {
    const Eigen::Vector3f direction = (eye.vertices.col(v) - eye.centre).normalized();
    const float degrees = std::acos(std::clamp(direction.dot(eye.forward), -1.0f, 1.0f)) * 57.29578f;
    colours.col(v) = degrees < kPupilDegrees     ? kPupilColour
                     : degrees < kIrisRimDegrees ? kIrisColour
                     : degrees < kIrisDegrees    ? kIrisRimColour
                                                 : kScleraColour;
  }
  return colours;
}

AvatarRenderer::AvatarRenderer(const face::FaceModel& model)
    : model_(&model), arkit_(model.expressionNames()) {
  const Eigen::Matrix3Xf& neutral = model.neutral();
  centre_ = 0.5f * (neutral.rowwise().minCoeff() + neutral.rowwise().maxCoeff());
  radius_ = (neutral.colwise() - centre_).colwise().norm().maxCoeff();
  for (int side = 0; side < 2; ++side) eyeColours_[side] = eyeballColours(model.eyeball(static_cast<face::EyeSide>(side)));
}

AvatarRenderer::View AvatarRenderer::view(const tracking::FaceTrack& track, cv::Size size) const {
  View result;
  result.camera.focal = 2.0 * size.height;
  result.camera.principalPoint = {0.5 * (size.width - 1), 0.5 * (size.height - 1)};
  // Distance at which the bounding sphere spans kHeadShareOfHeight of the height.
  const float distance =
      static_cast<float>(result.camera.focal) * 2 * radius_ / (kHeadShareOfHeight * size.height);
  const Eigen::Matrix3Xf model = meanIdentityMesh(*model_, arkit_.fromArkit(track.blendshapes));
  const Eigen::Quaternionf rotation = track.rotation.cast<float>().normalized();
  result.points = transformed(model.colwise() - centre_, rotation, Eigen::Vector3f(0, 0, distance));
  const tracking::EyeGaze* gazes[2] = {&track.leftEye, &track.rightEye};
  for (int side = 0; side < 2; ++side) {
    const auto [yaw, pitch] = gazeOf(*gazes[side]);
    const Eigen::Matrix3Xf eye = model_->eyeballMesh(static_cast<face::EyeSide>(side), {}, yaw, pitch);
    result.eyes[side] = transformed(eye.colwise() - centre_, rotation, Eigen::Vector3f(0, 0, distance));
  }
  return result;
}

void AvatarRenderer::render(const tracking::FaceTrack* track, Rasterizer& rasterizer,
                            const cv::Vec3b& background) const {
  rasterizer.clear(background);
  if (!track) return;
  const View posed = view(*track, rasterizer.image().size());
  rasterizer.draw(posed.points, vertexNormals(posed.points, model_->triangles()),
                  model_->triangles(), posed.camera, material_);
  for (int side = 0; side < 2; ++side) {
    const Eigen::Matrix3Xi& triangles = model_->eyeball(static_cast<face::EyeSide>(side)).triangles;
    rasterizer.draw(posed.eyes[side], vertexNormals(posed.eyes[side], triangles), eyeColours_[side], triangles,
                    posed.camera, material_);
  }
}

}  // namespace dde::visualization
