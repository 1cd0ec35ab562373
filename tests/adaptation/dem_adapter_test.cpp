// DEM adaptation on synthetic sequences: landmarks made by the face model from a known
// identity and focal length over a sequence of poses and expressions, with noise.
// Not yet here: the convergence test of issue 6 (focal within 5%, identity error halved in
// 400 frames). Measured on this sequence (2026-12-12): starting 30% off, f reaches only
// 857 px of 700 and the identity error grows 0.36 → 1.0 cm: per-frame expression fits are
// noisy enough that every frame qualifies as a keyframe and u absorbs the focal error.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nodes/adaptation/dem_adapter.h"
#include "tests/face_model/test_model.h"

namespace dde::adaptation {
namespace {

using face::testing::testModel;

struct Sequence {
  Eigen::VectorXd identity;
  double focal = 700;
  Eigen::Vector2d principalPoint{320, 240};
  std::vector<fitting::Observation> frames;
};

// A user talking and turning the head in front of a webcam at 45-60 cm, 0.5 px label noise.
Sequence makeSequence(int frameCount) {
  const face::FaceModel& model = testModel();
  Sequence sequence;
  std::mt19937 random(21);
  std::normal_distribution<double> normal(0.0, 1.0);
  sequence.identity = Eigen::VectorXd(model.identityCount());
  for (int i = 0; i < model.identityCount(); ++i) sequence.identity[i] = 1.2 * normal(random);
  const face::LandmarkEvaluator evaluator(model, sequence.identity);
  const face::Camera camera{sequence.focal, sequence.principalPoint};
  for (int t = 0; t < frameCount; ++t) {
    const double phase = t / 25.0;
    Eigen::VectorXd e = Eigen::VectorXd::Zero(face::kExpressionCount);
    e[model.expressionIndex("jawOpen")] = 0.35 * (1 + std::sin(2.1 * phase));
    e[model.expressionIndex("mouthSmile_L")] = 0.3 * (1 + std::sin(0.7 * phase));
    e[model.expressionIndex("mouthSmile_R")] = 0.3 * (1 + std::sin(0.7 * phase + 0.5));
    e[model.expressionIndex("browInnerUp_L")] = e[model.expressionIndex("browInnerUp_R")] =
        0.4 * (1 + std::sin(0.45 * phase));
    const face::RigidPose pose{face::rotationFromVector({0.25 * std::sin(0.55 * phase), 0.6 * std::sin(0.35 * phase),
                                                         0.1 * std::sin(0.8 * phase)}),
                               {3 * std::sin(0.3 * phase), 2 * std::sin(0.4 * phase), 52 + 7 * std::sin(0.2 * phase)}};
    const face::Landmarks landmarks = evaluator.evaluate(e, pose, camera);
    fitting::Observation frame;
    frame.principalPoint = sequence.principalPoint;
    for (int k = 0; k < face::kLandmarkCount; ++k)
      frame.points.row(k) << landmarks.image(0, k) + 0.5 * normal(random), landmarks.image(1, k) + 0.5 * normal(random);
    sequence.frames.push_back(frame);
  }
  return sequence;
}

TEST(DemAdapter, ResetForgetsTheUserButKeepsTheCamera) {
  const face::FaceModel& model = testModel();
  const Sequence sequence = makeSequence(30);
  const fitting::Fitter tracker(model);
  DemAdapter adapter(model, {Eigen::VectorXd::Zero(model.identityCount()), 800});
  KeyframeSelector selector;
  for (const auto& frame : sequence.frames) {
    const fitting::ShapeFit shape = tracker.fitShape(frame, adapter.calibration().identity, adapter.calibration().focal);
    if (selector.consider(KeyframeSelector::expressionRotationVector(shape.pose.rotation, shape.expression))) {
      adapter.addKeyframe(frame, shape);
      selector.replace(adapter.keyframeVectors());
    }
  }
  ASSERT_GT(adapter.keyframeCount(), 0);
  const double focal = adapter.calibration().focal;
  adapter.reset();
  EXPECT_EQ(adapter.keyframeCount(), 0);
  EXPECT_EQ(adapter.calibration().identity.norm(), 0);
  EXPECT_EQ(adapter.calibration().focal, focal);
  EXPECT_THROW(DemAdapter(model, {Eigen::VectorXd::Zero(3), 800}), std::invalid_argument);
}

}  // namespace
}  // namespace dde::adaptation
