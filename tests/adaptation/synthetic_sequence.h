// A synthetic face-tracking sequence for the adaptation tests and benchmark: landmarks the
// face model makes from a known identity and focal length over a sequence of poses and
// expressions, with label noise.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "nodes/face_model/landmarks.h"
#include "nodes/fitting/fitting.h"

namespace dde::adaptation::testing {

inline constexpr double kLabelNoise = 0.5;  // pixels

struct Sequence {
  Eigen::VectorXd identity;
  double focal = 700;
  Eigen::Vector2d principalPoint{320, 240};
  std::vector<fitting::Observation> frames;
};

// A user talking and turning the head in front of a webcam at 45-60 cm (yaw ±34°, one
// swing each way in 400 frames), 0.5 px label noise.
inline Sequence makeSequence(const face::FaceModel& model, int frameCount, unsigned seed = 21) {
  Sequence sequence;
  std::mt19937 random(seed);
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
      frame.points.row(k) << landmarks.image(0, k) + kLabelNoise * normal(random),
          landmarks.image(1, k) + kLabelNoise * normal(random);
    sequence.frames.push_back(frame);
  }
  return sequence;
}

}  // namespace dde::adaptation::testing
