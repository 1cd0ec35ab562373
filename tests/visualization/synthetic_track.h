// A synthetic tracking result for the visualisation tests and benchmark: landmarks are the
// test model's own projection for the given pose and expression, so everything drawn from
// the track (mesh, axes, landmarks) agrees, as it does for a real tracker's output.
#pragma once

#include <filesystem>
#include <string>

#include "nodes/face_model/landmarks.h"
#include "nodes/types/face_track.h"
#include "tests/face_model/test_model.h"

namespace dde::visualization::testing {

inline constexpr int kWidth = 640, kHeight = 480;
inline constexpr double kFocal = 600;  // pixels: a typical webcam at 640x480

// The test model's file, for the nodes' face_model parameter.
inline std::string testModelPath() {
  face::testing::testModel();  // builds or refreshes the file
  return (std::filesystem::path(DDE_BINARY_DIR) / "tests" / "face_model" /
          ("test_model_" + std::to_string(face::testing::kTestIdentityCount) + ".ddem"))
      .string();
}

inline face::Camera testCamera() {
  face::Camera camera;
  camera.focal = kFocal;
  camera.principalPoint = {0.5 * (kWidth - 1), 0.5 * (kHeight - 1)};
  return camera;
}

// A face 60 cm in front of the camera (or at TRANSLATION, cm), turned by yaw (radians, about
// the camera's y axis), with ARKit weights (name, value) applied.
inline tracking::FaceTrack syntheticTrack(double yaw = 0.2,
                                          std::initializer_list<std::pair<std::string_view, double>> weights = {},
                                          int id = 3, const Eigen::Vector3d& translation = {1, -1, 60}) {
  const face::FaceModel& model = face::testing::testModel();
  tracking::FaceTrack track;
  track.id = id;
  track.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()));
  track.translation = translation;
  track.focal = kFocal;
  for (const auto& [name, value] : weights) {
    for (int k = 0; k < face::kArkitCount; ++k)
      if (face::arkitNames()[k] == name) track.blendshapes[k] = value;
  }
  const face::ArkitMapping arkit(model.expressionNames());
  const face::LandmarkEvaluator evaluator(model);
  const face::Landmarks landmarks =
      evaluator.evaluate(arkit.fromArkit(track.blendshapes), {track.rotation, track.translation}, testCamera());
  track.landmarks = landmarks.image.transpose();
  return track;
}

}  // namespace dde::visualization::testing
