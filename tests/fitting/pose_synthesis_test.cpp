// nodes/fitting/pose_synthesis.h: a face turned through its 3D fit faces where it was asked
// to, its landmarks follow the mesh (contour from the new silhouette), the image changes on
// the face and its surroundings but not at the border, no turn gives the photo back, and the
// random poses turn further the way a face already looks.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "nodes/face_model/landmarks.h"
#include "nodes/fitting/pose_synthesis.h"
#include "tests/face_model/test_model.h"
#include "tests/fitting/fitted_photo.h"

namespace dde::fitting {
namespace {

using face::testing::testModel;
constexpr double kDegree = M_PI / 180;

using Photo = testing::FittedPhoto;
Photo photo(double yaw = 0) { return testing::fittedPhoto(640, 480, yaw); }

TEST(PoseSynthesis, HeadAnglesOfAFrontalAndATurnedFace) {
  // The model's own pose looks into the camera: its nose tip is nearer than its eye corners.
  const Photo p = photo();
  const face::Landmarks seen = face::LandmarkEvaluator(testModel(), p.face.identity)
                                   .evaluate(p.face.expression, {p.face.rotation, p.face.translation}, {p.face.focal, p.face.principalPoint});
  EXPECT_LT(seen.camera(2, 30), seen.camera(2, 36));
  EXPECT_LT(seen.camera(2, 30), seen.camera(2, 45));
  EXPECT_LT(seen.image(1, 27), seen.image(1, 8)) << "upright: the nose bridge above the chin";
  const HeadAngles frontal = headAngles(p.face.rotation);
  EXPECT_NEAR(frontal.yaw, 0, 1e-9);
  EXPECT_NEAR(frontal.pitch, 0, 1e-9);
  EXPECT_NEAR(std::abs(headAngles(photo(20 * kDegree).face.rotation).yaw), 20 * kDegree, 1e-9);
}

TEST(PoseSynthesis, NoTurnGivesThePhotoBack) {
  const Photo p = photo();
  const SynthesizedFace same = rotateFace(testModel(), p.face, p.gray, {0, 0}, 1);
  EXPECT_EQ(same.face.name, "synthetic/face_1#pose1");
  // The internal points stay; the contour is the silhouette's, without the photo's D.
  const auto internal = face::kLandmarkCount - face::kContourLandmarkCount;
  EXPECT_LT((same.face.points.bottomRows(internal) - p.face.points.bottomRows(internal)).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT((same.face.points.topRows(face::kContourLandmarkCount).array() + 0.5 -
             p.face.points.topRows(face::kContourLandmarkCount).array()).abs().maxCoeff(), 1e-6);
  cv::Mat difference;
  cv::absdiff(same.image, p.gray, difference);
  EXPECT_LE(cv::mean(difference)[0], 0.05);
}

TEST(PoseSynthesis, ATurnedFaceLooksWhereItWasAskedAndItsLandmarksFollow) {
  const face::FaceModel& model = testModel();
  const Photo p = photo();
  const HeadAngles target{30 * kDegree, -10 * kDegree};
  const SynthesizedFace turned = rotateFace(model, p.face, p.gray, target, 2);
  const HeadAngles now = headAngles(turned.face.rotation);
  EXPECT_NEAR(now.yaw, target.yaw, 1e-6);
  EXPECT_NEAR(now.pitch, target.pitch, 1e-6);
  // The landmarks are the model's under the new pose: internal points plus the photo's D,
  // the contour from the new silhouette without it.
  const face::LandmarkEvaluator evaluator(model, p.face.identity);
  const face::Landmarks expected =
      evaluator.evaluate(p.face.expression, {turned.face.rotation, turned.face.translation}, {p.face.focal, p.face.principalPoint});
  for (int k = 0; k < face::kLandmarkCount; ++k) {
    const double d = k < face::kContourLandmarkCount ? 0.0 : 0.5;
    EXPECT_NEAR(turned.face.points(k, 0), expected.image(0, k) + d, 1e-6) << k;
  }
  EXPECT_EQ(turned.face.bindings, expected.bindings);
  // The nose tip (30) moves sideways with the turn; the image changes on the face, not at the border.
  EXPECT_GT(std::abs(turned.face.points(30, 0) - p.face.points(30, 0)), 10);
  cv::Mat difference;
  cv::absdiff(turned.image, p.gray, difference);
  const Eigen::Vector2d nose = turned.face.points.row(30).transpose();
  EXPECT_GT(cv::mean(difference(cv::Rect(static_cast<int>(nose.x()) - 10, static_cast<int>(nose.y()) - 10, 20, 20)))[0], 3);
  EXPECT_EQ(cv::countNonZero(difference.row(0)), 0);
  EXPECT_EQ(cv::countNonZero(difference.col(0)), 0);
}

TEST(PoseSynthesis, RandomPosesTurnFurtherTheWayTheFaceLooks) {
  const Photo left = photo(20 * kDegree);
  const double side = headAngles(left.face.rotation).yaw > 0 ? 1 : -1;
  std::mt19937 random(3);
  const ProfileRange range;
  int bothSides[2] = {0, 0};
  for (int n = 0; n < 200; ++n) {
    const HeadAngles a = randomProfile(left.face, random, range);
    EXPECT_GE(side * a.yaw, 20 * kDegree - 1e-9);
    EXPECT_LE(side * a.yaw, range.maxYaw + 1e-9);
    EXPECT_LE(std::abs(a.pitch), range.maxPitch + 1e-9);
    ++bothSides[randomProfile(photo().face, random, range).yaw > 0];
  }
  EXPECT_GT(bothSides[0], 50);  // a frontal face turns either way
  EXPECT_GT(bothSides[1], 50);
}

}  // namespace
}  // namespace dde::fitting
