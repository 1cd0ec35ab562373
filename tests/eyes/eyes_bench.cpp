// The pupil locator's, the gaze's and the eyelid model's cost per eye, one core (the tracker
// runs ~200 frames/s, two eyes each): drawn eyes as wide as the sample clips' (~18 px) and
// twice that; and the mouth-shape reader's per face.
#include <benchmark/benchmark.h>

#include <cmath>

#include <opencv2/core.hpp>

#include "nodes/eyes/eyelid.h"
#include "nodes/eyes/gaze.h"
#include "nodes/eyes/mouth_shape.h"
#include "nodes/eyes/pupil.h"
#include "tests/eyes/synthetic_eye.h"

namespace {

void BM_LocatePupil(benchmark::State& state) {
  const auto eye = dde::eyes::testing::drawEye(static_cast<double>(state.range(0)), 0.08, -0.02);
  for (auto _ : state) {
    auto seen = dde::eyes::locatePupil(eye.gray, eye.landmarks);
    benchmark::DoNotOptimize(seen);
  }
}
BENCHMARK(BM_LocatePupil)->Arg(18)->Arg(40)->Unit(benchmark::kMicrosecond);

void BM_LocateGaze(benchmark::State& state) {
  const auto eye = dde::eyes::testing::drawEye(static_cast<double>(state.range(0)), 0.08, -0.02);
  Eigen::Matrix2Xd landmarks = Eigen::Matrix2Xd::Zero(2, 68);
  landmarks.middleCols<6>(42) = eye.landmarks;
  Eigen::Matrix3Xd model = Eigen::Matrix3Xd::Zero(3, 68);
  model.col(42) << 1.844, -3.252, -9.196;
  model.col(45) << 4.459, -3.432, -8.603;
  dde::face::RigidPose pose;
  dde::face::Camera camera;
  camera.principalPoint = {100, 75};
  for (auto _ : state) {
    auto gaze = dde::eyes::locateGaze(eye.gray, landmarks, true, pose, camera, model);
    benchmark::DoNotOptimize(gaze);
  }
}
BENCHMARK(BM_LocateGaze)->Arg(18)->Unit(benchmark::kMicrosecond);

void BM_EyelidReading(benchmark::State& state) {
  const auto eye = dde::eyes::testing::drawEye(static_cast<double>(state.range(0)), 0.08, -0.02);
  const auto model = dde::eyes::EyelidModel::load(DDE_SOURCE_DIR "/models/eyelids.bin");
  for (auto _ : state) {
    auto reading = model.read(eye.gray, eye.landmarks, true);
    benchmark::DoNotOptimize(reading);
  }
}
BENCHMARK(BM_EyelidReading)->Arg(18)->Arg(40)->Unit(benchmark::kMicrosecond);

// The mouth-shape reader (nodes/eyes/mouth_shape.h) on a random-textured frame, per face: a
// mouth ARG px wide (the sample clips' are ~45 px).
void BM_MouthShape(benchmark::State& state) {
  cv::Mat gray(300, 300, CV_8UC1);
  cv::randu(gray, 0, 255);
  const double width = static_cast<double>(state.range(0));
  dde::eyes::MouthPoints mouth;
  for (int i = 0; i < 20; ++i)
    mouth.col(i) = Eigen::Vector2d(150 + width * std::cos(i * 0.3) / 2, 150 + width * std::sin(i * 0.3) / 4);
  mouth.col(0) = Eigen::Vector2d(150 - width / 2, 150), mouth.col(6) = Eigen::Vector2d(150 + width / 2, 150);
  const auto model = dde::eyes::MouthShapeModel::load(DDE_SOURCE_DIR "/models/mouth_shape.bin");
  for (auto _ : state) {
    auto read = model.read(gray, mouth);
    benchmark::DoNotOptimize(read);
  }
}
BENCHMARK(BM_MouthShape)->Arg(45)->Arg(120)->Unit(benchmark::kMicrosecond);

}  // namespace
