// nodes/fitting/expression_synthesis.h: the fitted expression gives the photo back, a smile
// widens the landmarks' mouth and moves only the pixels of the face, and the random
// expressions stay in [0, 1], change only smiles (with the cheeks) and brows, and give an open
// mouth no smile.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "nodes/face_model/landmarks.h"
#include "nodes/fitting/expression_synthesis.h"
#include "tests/face_model/test_model.h"
#include "tests/fitting/fitted_photo.h"

namespace dde::fitting {
namespace {

using face::testing::testModel;

using Photo = testing::FittedPhoto;
Photo photo() { return testing::fittedPhoto(); }

double mouthWidth(const dataset::Landmarks& points) { return (points.row(54) - points.row(48)).norm(); }

TEST(ExpressionTransfer, TheFittedExpressionGivesThePhotoBack) {
  const Photo p = photo();
  const SynthesizedFace same = transferExpression(testModel(), p.face, p.gray, p.face.expression, 1);
  EXPECT_EQ(same.face.name, "synthetic/face_1#expression1");
  EXPECT_LT((same.face.points - p.face.points).cwiseAbs().maxCoeff(), 1e-6);
  cv::Mat difference;
  cv::absdiff(same.image, p.gray, difference);
  EXPECT_LE(cv::mean(difference)[0], 0.01);
}

TEST(ExpressionTransfer, ASmileWidensTheMouthAndMovesOnlyTheFace) {
  const face::FaceModel& model = testModel();
  const Photo p = photo();
  Eigen::VectorXd smile = p.face.expression;
  smile[model.expressionIndex("mouthSmile_L")] = 1;
  smile[model.expressionIndex("mouthSmile_R")] = 1;
  const SynthesizedFace smiling = transferExpression(model, p.face, p.gray, smile, 1);
  EXPECT_GT(mouthWidth(smiling.face.points), 1.1 * mouthWidth(p.face.points));
  EXPECT_EQ(smiling.face.expression, smile);
  EXPECT_EQ(smiling.face.displacement, p.face.displacement);
  // Pixels change around the mouth, never far from the face.
  cv::Mat difference;
  cv::absdiff(smiling.image, p.gray, difference);
  const Eigen::Vector2d corner = smiling.face.points.row(54).transpose();
  EXPECT_GT(cv::mean(difference(cv::Rect(static_cast<int>(corner.x()) - 10, static_cast<int>(corner.y()) - 10, 20, 20)))[0], 3);
  EXPECT_EQ(cv::countNonZero(difference(cv::Rect(0, 0, 640, 40))), 0);
  EXPECT_EQ(cv::countNonZero(difference(cv::Rect(0, 0, 60, 480))), 0);
}

TEST(ExpressionTransfer, RandomExpressionsChangeOnlySmilesAndBrows) {
  const face::FaceModel& model = testModel();
  Eigen::VectorXd fitted = Eigen::VectorXd::Constant(model.expressionCount(), 0.1);
  std::mt19937 random(7);
  int smiles = 0, brows = 0;
  for (int n = 0; n < 200; ++n) {
    const Eigen::VectorXd e = randomExpression(model, fitted, random);
    ASSERT_GE(e.minCoeff(), 0.0);
    ASSERT_LE(e.maxCoeff(), 1.0);
    bool changed = false;
    for (int j = 0; j < e.size(); ++j) {
      if (e[j] == fitted[j]) continue;
      changed = true;
      const std::string& name = model.expressionNames()[j];
      ASSERT_TRUE(name.starts_with("mouthSmile") || name.starts_with("cheekSquint") || name.starts_with("brow")) << name;
      smiles += name == "mouthSmile_L", brows += name == "browInnerUp_L" || name == "browDown_L";
    }
    EXPECT_TRUE(changed);
  }
  EXPECT_GT(smiles, 100);
  EXPECT_GT(brows, 70);
  Eigen::VectorXd open = fitted;
  open[model.expressionIndex("jawOpen")] = 0.5;
  for (int n = 0; n < 50; ++n) {
    const Eigen::VectorXd e = randomExpression(model, open, random);
    EXPECT_EQ(e[model.expressionIndex("mouthSmile_L")], open[model.expressionIndex("mouthSmile_L")]);
    EXPECT_NE(e, open);
  }
}

}  // namespace
}  // namespace dde::fitting
