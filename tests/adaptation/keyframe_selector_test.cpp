// Representative-frame selection (paper §5.1).
#include <gtest/gtest.h>

#include <random>

#include "nodes/adaptation/keyframe_selector.h"

namespace dde::adaptation {
namespace {

Eigen::VectorXd frame(double yaw, double jawOpen, double smile) {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(53);
  e[0] = jawOpen;
  e[1] = smile;
  return KeyframeSelector::expressionRotationVector(
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY())), e);
}

TEST(KeyframeSelector, TheVectorIsTheRotationVectorThenTheExpression) {
  const Eigen::VectorXd v = frame(0.5, 0.25, 0);
  ASSERT_EQ(v.size(), 56);
  EXPECT_NEAR(v[1], 0.5, 1e-12);
  EXPECT_NEAR(v[3], 0.25, 1e-12);
  // q and -q are the same rotation and give the same vector.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(KeyframeSelector::expressionRotationVector(q, Eigen::VectorXd::Zero(53))
                  .isApprox(KeyframeSelector::expressionRotationVector(Eigen::Quaterniond(-q.coeffs()),
                                                                       Eigen::VectorXd::Zero(53))));
}

TEST(KeyframeSelector, TheFirstFramesAlwaysEnterThenOnlyNewDirections) {
  KeyframeSelector selector({.initialFrames = 3});
  EXPECT_TRUE(selector.consider(frame(0, 0, 0)));
  EXPECT_TRUE(selector.consider(frame(0, 0, 0)));  // a repeat still enters: one of the first L
  EXPECT_TRUE(selector.consider(frame(0.2, 0, 0)));
  // Now the set spans yaw only: more yaw is explained, a repeat is explained.
  EXPECT_NEAR(selector.reconstructionError(frame(0.9, 0, 0)), 0, 1e-12);
  EXPECT_FALSE(selector.consider(frame(0.9, 0, 0)));
  EXPECT_FALSE(selector.consider(frame(0, 0, 0)));
  // An open jaw is a new direction: error 0.5² = 0.25 > 0.1 enters; 0.3² = 0.09 does not.
  EXPECT_FALSE(selector.consider(frame(0, 0.3, 0)));
  EXPECT_TRUE(selector.consider(frame(0, 0.5, 0)));
  EXPECT_EQ(selector.size(), 4);
  EXPECT_EQ(selector.pcaDimension(), 2);
  EXPECT_LT(selector.reconstructionError(frame(0.4, 0.8, 0)), 1e-12);
  EXPECT_TRUE(selector.consider(frame(0, 0, 0.7)));
}

TEST(KeyframeSelector, AStreamOfSimilarFramesAddsFewKeyframes) {
  KeyframeSelector selector;
  std::mt19937 random(5);
  std::normal_distribution<double> small(0.0, 0.02);
  int accepted = 0;
  for (int t = 0; t < 1000; ++t) accepted += selector.consider(frame(0.1 + small(random), 0.2 + small(random), small(random)));
  EXPECT_EQ(accepted, 5) << "only the initial frames: the rest lie within 0.1 of their span";
}

TEST(KeyframeSelector, ReplaceUpdatesTheSpaceAndTheSizeIsBounded) {
  KeyframeSelector selector({.initialFrames = 1, .maxFrames = 3});
  selector.consider(frame(0, 0, 0));
  selector.consider(frame(0, 1, 0));
  EXPECT_GT(selector.reconstructionError(frame(1, 0, 0)), 0.5);
  selector.replace({frame(0, 0, 0), frame(1, 0, 0)});
  EXPECT_LT(selector.reconstructionError(frame(2, 0, 0)), 1e-12);
  EXPECT_TRUE(selector.consider(frame(0, 0, 1)));
  EXPECT_FALSE(selector.consider(frame(0, 1, 1))) << "the set is full";
  EXPECT_THROW(selector.reconstructionError(Eigen::VectorXd::Zero(4)), std::invalid_argument);
}

}  // namespace
}  // namespace dde::adaptation
