// Tests of the face model (nodes/face_model): the model file built from ICT-FaceKit, the
// landmarks with the silhouette contour, the Jacobians and the ARKit mapping.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

#include "nodes/face_model/arkit.h"
#include "nodes/face_model/face_model.h"
#include "nodes/face_model/ict_folder.h"
#include "nodes/face_model/landmark_offsets.h"
#include "nodes/face_model/landmarks.h"
#include "tests/face_model/test_model.h"

namespace dde::face {
namespace {

using testing::testModel;

// The 68 Multi-PIE landmark vertices as printed in ICT-FaceKit-README.md.
constexpr std::array<int, 68> kReadmeLandmarks = {
    1225, 1888, 1052, 367,  1719, 1722, 2199, 1447, 966,  3661, 4390, 3927, 3924, 2608,
    3272, 4088, 3443, 268,  493,  1914, 2044, 1401, 3615, 4240, 4114, 2734, 2509, 978,
    4527, 4942, 4857, 1140, 2075, 1147, 4269, 3360, 1507, 1542, 1537, 1528, 1518, 1511,
    3742, 3751, 3756, 3721, 3725, 3732, 5708, 5695, 2081, 0,    4275, 6200, 6213, 6346,
    6461, 5518, 5957, 5841, 5702, 5711, 5533, 6216, 6207, 6470, 5517, 5966};

// An independent, plain reader of an OBJ's vertex lines (ICT space).
std::vector<Eigen::Vector3d> objVertices(const std::string& name) {
  std::ifstream in(defaultIctFolder() / name);
  EXPECT_TRUE(in) << name;
  std::vector<Eigen::Vector3d> vertices;
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream fields(line.substr(2));
    Eigen::Vector3d v;
    fields >> v.x() >> v.y() >> v.z();
    vertices.push_back(v);
  }
  return vertices;
}

// ICT space to model space (face_model.h, "Coordinates").
Eigen::Vector3d toModel(const Eigen::Vector3d& ict) { return {ict.x(), -ict.y(), -ict.z()}; }

Camera webcam() {
  Camera camera;
  camera.focal = 600;
  camera.principalPoint = {320, 240};
  return camera;
}

RigidPose headPose(double yawDegrees, double pitchDegrees = 0, double rollDegrees = 0,
                   Eigen::Vector3d translation = {0, 0, 60}) {
  constexpr double toRad = std::numbers::pi / 180.0;
  RigidPose pose;
  pose.rotation = Eigen::AngleAxisd(yawDegrees * toRad, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(pitchDegrees * toRad, Eigen::Vector3d::UnitX()) *
                  Eigen::AngleAxisd(rollDegrees * toRad, Eigen::Vector3d::UnitZ());
  pose.translation = translation;
  return pose;
}

TEST(FaceModelBuild, ExpressionAndIdentityDeltasEqualObjDifferences) {
  const FaceModel& model = testModel();
  const auto neutral = objVertices("generic_neutral_mesh.obj");
  ASSERT_EQ(neutral.size(), 26719u);
  ASSERT_EQ(model.vertexCount(), 9409);
  for (const auto& [name, column, isExpression] :
       {std::tuple<std::string, int, bool>{"jawOpen.obj", model.expressionIndex("jawOpen"), true},
        {"mouthSmile_L.obj", model.expressionIndex("mouthSmile_L"), true},
        {"identity003.obj", 3, false}}) {
    ASSERT_GE(column, 0) << name;
    const auto shape = objVertices(name);
    ASSERT_EQ(shape.size(), neutral.size()) << name;
    const Eigen::MatrixXf& basis = isExpression ? model.expressionBasis() : model.identityBasis();
    double largest = 0;
    for (int v = 0; v < model.vertexCount(); ++v) {
      const Eigen::Vector3d expected = toModel(shape[v]) - toModel(neutral[v]);
      const Eigen::Vector3d stored = basis.col(column).segment<3>(3 * v).cast<double>();
      ASSERT_NEAR((stored - expected).norm(), 0.0, 2e-5) << name << " vertex " << v;
      ASSERT_NEAR((model.neutral().col(v).cast<double>() - toModel(neutral[v])).norm(), 0.0, 2e-5);
      largest = std::max(largest, expected.norm());
    }
    EXPECT_GT(largest, 0.5) << name << " should move some vertex by more than 5 mm";
  }
}

TEST(FaceModelBuild, ExpressionNamesFollowVertexIndicesJson) {
  const FaceModel& model = testModel();
  ASSERT_EQ(model.expressionNames().size(), 53u);
  EXPECT_EQ(model.expressionNames().front(), "browDown_L");
  EXPECT_EQ(model.expressionNames().back(), "noseSneer_R");
  EXPECT_EQ(model.identityCount(), testing::kTestIdentityCount);
  for (int k = 0; k < kLandmarkCount; ++k) EXPECT_EQ(model.landmarkVertices()[k], kReadmeLandmarks[k]);
  // The identity variance table is cumulative and complete.
  const auto& explained = model.landmarkVarianceExplained();
  ASSERT_EQ(explained.size(), 100u);
  EXPECT_TRUE(std::is_sorted(explained.begin(), explained.end()));
  EXPECT_DOUBLE_EQ(explained.back(), 1.0);
}

TEST(FaceModelBuild, MeshEvaluationMatchesVerticesAndNormalsPointOut) {
  const FaceModel& model = testModel();
  Eigen::VectorXd u = Eigen::VectorXd::LinSpaced(model.identityCount(), -1.0, 1.0);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(53);
  e[model.expressionIndex("jawOpen")] = 0.8;
  e[model.expressionIndex("eyeBlink_R")] = 0.5;
  const Eigen::Matrix3Xd mesh = model.mesh(u, e);
  ASSERT_EQ(mesh.cols(), model.vertexCount());
  for (int v : {0, 966, 4857, 9408})
    EXPECT_NEAR((mesh.col(v) - model.vertex(v, u, e)).norm(), 0.0, 1e-4) << v;
  // Triangles are in range and normals face out of the face: the nose tip's towards the
  // camera (-z in model space), the chin's downwards (+y).
  EXPECT_GE(model.triangles().minCoeff(), 0);
  EXPECT_LT(model.triangles().maxCoeff(), model.vertexCount());
  const Eigen::Matrix3Xd normals = model.vertexNormals(model.mesh({}, {}));
  EXPECT_LT(normals(2, 4857), -0.8);
  EXPECT_GT(normals(1, 966), 0.3);
  EXPECT_THROW(model.mesh(Eigen::VectorXd::Zero(3), e), std::invalid_argument);
}

// ---- Eyeballs ----

TEST(Eyeballs, AreIctsEyeballShellsBehindTheEyeOpenings) {
  const FaceModel& model = testModel();
  const auto neutral = objVertices("generic_neutral_mesh.obj");
  for (EyeSide side : {EyeSide::kLeft, EyeSide::kRight}) {
    const Eyeball& eye = model.eyeball(side);
    const int first = ict::kEyeballParts[static_cast<int>(side)].firstVertex;
    ASSERT_EQ(eye.vertices.cols(), ict::kEyeballVertexCount);
    EXPECT_EQ(eye.triangles.cols(), 2 * 736 + 64);  // ICT's 800 polygons: 736 quads, 64 triangles
    EXPECT_GE(eye.triangles.minCoeff(), 0);
    EXPECT_LT(eye.triangles.maxCoeff(), eye.vertices.cols());
    for (int k : {0, 400, 769}) EXPECT_TRUE(eye.vertices.col(k).cast<double>().isApprox(toModel(neutral[first + k]), 1e-6));
    // A ball about 3 cm across whose cornea faces the camera (-z), within 15°.
    EXPECT_GT(eye.radius, 1.2f);
    EXPECT_LT(eye.radius, 1.7f);
    EXPECT_GT(eye.forward.dot(-Eigen::Vector3f::UnitZ()), std::cos(15 * std::numbers::pi / 180));
    // Every vertex lies near the sphere (the cornea bulges out a little).
    const Eigen::ArrayXf distance = (eye.vertices.colwise() - eye.centre).colwise().norm().array();
    EXPECT_GT(distance.minCoeff(), 0.9f * eye.radius);
    EXPECT_LT(distance.maxCoeff(), 1.2f * eye.radius);
    // Triangles wind outwards.
    int outward = 0;
    for (Eigen::Index t = 0; t < eye.triangles.cols(); ++t) {
      const Eigen::Vector3f a = eye.vertices.col(eye.triangles(0, t)), b = eye.vertices.col(eye.triangles(1, t)),
                            c = eye.vertices.col(eye.triangles(2, t));
      outward += (b - a).cross(c - a).dot((a + b + c) / 3 - eye.centre) > 0;
    }
    EXPECT_EQ(outward, eye.triangles.cols());
    // The centre sits behind the eye's landmarks (the subject's left eye: 42-47, +x).
    const int firstLandmark = side == EyeSide::kLeft ? 42 : 36;
    Eigen::Vector3f eyeLandmarks = Eigen::Vector3f::Zero();
    for (int k = firstLandmark; k < firstLandmark + 6; ++k)
      eyeLandmarks += model.neutral().col(model.landmarkVertices()[k]) / 6;
    EXPECT_LT((eye.centre.head<2>() - eyeLandmarks.head<2>()).norm(), 0.6f) << "x, y near the eye's middle";
    EXPECT_GT(eye.centre.z(), eyeLandmarks.z() + 0.5f) << "behind the eyelids";
    EXPECT_EQ(eye.centre.x() > 0, side == EyeSide::kLeft);
  }
  // Mirror images of each other.
  const Eyeball &left = model.eyeball(EyeSide::kLeft), &right = model.eyeball(EyeSide::kRight);
  EXPECT_NEAR(left.centre.x(), -right.centre.x(), 1e-3);
  EXPECT_NEAR(left.centre.y(), right.centre.y(), 1e-3);
  EXPECT_NEAR(left.forward.x(), -right.forward.x(), 1e-3);
}

TEST(Eyeballs, TurnAboutTheirCentresByTheGaze) {
  const FaceModel& model = testModel();
  // eyeRotation takes straight out (-z) to the documented gaze direction.
  for (const auto& [yaw, pitch] : {std::pair{0.3, 0.0}, {-0.3, 0.0}, {0.0, 0.3}, {0.25, -0.2}}) {
    const Eigen::Vector3d direction = eyeRotation(yaw, pitch) * -Eigen::Vector3d::UnitZ();
    EXPECT_TRUE(direction.isApprox(Eigen::Vector3d(std::sin(yaw) * std::cos(pitch), -std::sin(pitch),
                                                   -std::cos(yaw) * std::cos(pitch)), 1e-12));
  }
  for (EyeSide side : {EyeSide::kLeft, EyeSide::kRight}) {
    const Eyeball& eye = model.eyeball(side);
    EXPECT_TRUE(model.eyeballMesh(side, {}, 0, 0).isApprox(eye.vertices, 1e-6f));
    const Eigen::Matrix3Xf turned = model.eyeballMesh(side, {}, 0.3, 0.2);
    // Rigid about the centre: every vertex keeps its distance from it...
    const Eigen::ArrayXf before = (eye.vertices.colwise() - eye.centre).colwise().norm().array();
    const Eigen::ArrayXf after = (turned.colwise() - eye.centre).colwise().norm().array();
    EXPECT_LT((before - after).abs().maxCoeff(), 1e-5f);
    // ...and the cornea's apex moves towards the subject's left (+x) and up (-y).
    Eigen::Index apex;
    const Eigen::VectorXf along = (eye.vertices.colwise() - eye.centre).transpose() * eye.forward;
    along.maxCoeff(&apex);
    EXPECT_GT(turned(0, apex) - eye.vertices(0, apex), 0.3f);
    EXPECT_LT(turned(1, apex) - eye.vertices(1, apex), -0.2f);
    const Eigen::Vector3f expected =
        eyeRotation(0.3, 0.2).cast<float>() * (eye.vertices.col(apex) - eye.centre) + eye.centre;
    EXPECT_TRUE(turned.col(apex).isApprox(expected, 1e-5f));
  }
}

TEST(Eyeballs, MoveWithTheIdentityLikeTheirEyeSockets) {
  const FaceModel& model = testModel();
  // The shift per mode is the mean of ICT's identity deltas over the eyeball's vertices.
  const auto neutral = objVertices("generic_neutral_mesh.obj");
  const auto identity = objVertices("identity002.obj");
  for (EyeSide side : {EyeSide::kLeft, EyeSide::kRight}) {
    const int first = ict::kEyeballParts[static_cast<int>(side)].firstVertex;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int k = 0; k < ict::kEyeballVertexCount; ++k)
      mean += toModel(identity[first + k] - neutral[first + k]) / ict::kEyeballVertexCount;
    EXPECT_TRUE(model.eyeball(side).identityShift.col(2).cast<double>().isApprox(mean, 1e-4)) << mean.transpose();
  }
  // For a whole identity the eyeball follows its eye's landmarks (the eyelid ring) to within
  // a fraction of how far they move.
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.identityCount());
  u.head(4) << 2.0, -1.5, 1.0, 2.0;
  for (EyeSide side : {EyeSide::kLeft, EyeSide::kRight}) {
    const int firstLandmark = side == EyeSide::kLeft ? 42 : 36;
    Eigen::Vector3d ring = Eigen::Vector3d::Zero();
    for (int k = firstLandmark; k < firstLandmark + 6; ++k) {
      const int v = model.landmarkVertices()[k];
      ring += (model.vertex(v, u, {}) - model.vertex(v, {}, {})) / 6;
    }
    const Eigen::Vector3d shift = (model.eyeballCentre(side, u) - model.eyeballCentre(side, {})).cast<double>();
    EXPECT_GT(ring.norm(), 0.1) << "the identity should move the eye";
    EXPECT_LT((shift - ring).norm(), 0.5 * ring.norm()) << shift.transpose() << " vs " << ring.transpose();
    const Eigen::Matrix3Xf moved = model.eyeballMesh(side, u, 0, 0);
    EXPECT_TRUE(moved.isApprox((model.eyeball(side).vertices.colwise() + shift.cast<float>()), 1e-5f));
  }
  EXPECT_THROW(model.eyeballCentre(EyeSide::kLeft, Eigen::VectorXd::Zero(3)), std::invalid_argument);
}

TEST(Landmarks, NeutralLandmarksSitAtTheListedVertices) {
  const FaceModel& model = testModel();
  LandmarkEvaluator evaluator(model);
  const Camera camera = webcam();
  const RigidPose frontal = headPose(0);
  const Landmarks landmarks = evaluator.evaluate({}, frontal, camera);
  for (int k = 17; k < kLandmarkCount; ++k) {
    const Eigen::Vector3d expected = model.neutral().col(kReadmeLandmarks[k]).cast<double>() + frontal.translation;
    EXPECT_NEAR((landmarks.camera.col(k) - expected).norm(), 0.0, 1e-9) << k;
    EXPECT_EQ(landmarks.bindings[k].vertex[0], kReadmeLandmarks[k]);
  }
  // The frontal silhouette passes close to ICT's frontal contour vertices: within 6 px of a
  // face about 160 px wide (the silhouette is the true outline, ICT's list a hand choice;
  // measured: at most 5.0 px, beside the chin).
  for (int k = 0; k < kContourLandmarkCount; ++k) {
    const Eigen::Vector3d X = model.neutral().col(kReadmeLandmarks[k]).cast<double>() + frontal.translation;
    const Eigen::Vector2d listed = camera.focal * X.head<2>() / X.z() + camera.principalPoint;
    EXPECT_LT((landmarks.image.col(k) - listed).norm(), 6.0) << "contour landmark " << k;
  }
  // Image orientation: the subject's right (landmark 0) on the image's left, chin below eyes.
  EXPECT_LT(landmarks.image(0, 0), landmarks.image(0, 16));
  EXPECT_GT(landmarks.image(1, 8), landmarks.image(1, 27));
}

TEST(Landmarks, ContourIsMirrorSymmetricForMirroredYaw) {
  const FaceModel& model = testModel();
  LandmarkEvaluator evaluator(model);
  const Camera camera = webcam();
  for (double yaw : {10.0, 25.0, 40.0}) {
    for (double pitch : {0.0, 10.0}) {
      // Mirroring x maps yaw to -yaw and roll to -roll and keeps pitch.
      const Landmarks a = evaluator.evaluate({}, headPose(yaw, pitch, 5), camera);
      const Landmarks b = evaluator.evaluate({}, headPose(-yaw, pitch, -5), camera);
      for (int k = 0; k < kContourLandmarkCount; ++k) {
        const Eigen::Vector2d mirrored(2 * camera.principalPoint.x() - b.image(0, 16 - k), b.image(1, 16 - k));
        EXPECT_LT((a.image.col(k) - mirrored).norm(), 1.0) << "yaw " << yaw << " pitch " << pitch << " landmark " << k;
      }
    }
  }
}

// The outermost projected narrow-face vertex near image row y, on the left (-1) or right (+1).
double outermostX(const Eigen::Matrix2Xd& projected, double y, int side) {
  double best = side < 0 ? 1e9 : -1e9;
  for (Eigen::Index v = 0; v < projected.cols(); ++v)
    if (std::abs(projected(1, v) - y) < 3.0)
      best = side < 0 ? std::min(best, projected(0, v)) : std::max(best, projected(0, v));
  return best;
}

TEST(Landmarks, ContourFollowsTheVisibleSilhouetteAsTheHeadTurns) {
  const FaceModel& model = testModel();
  LandmarkEvaluator evaluator(model);
  const Camera camera = webcam();
  const Eigen::Matrix3Xd neutral = model.mesh({}, {});
  constexpr int kNarrowFace = 6706;  // ICT's narrow face area, vertices [0, 6705]
  double previousNearDepth = -1e9, previousFarDepth = 1e9;
  for (double yaw : {0.0, 10.0, 20.0, 30.0}) {
    const RigidPose pose = headPose(yaw);
    const Landmarks landmarks = evaluator.evaluate({}, pose, camera);
    const Eigen::Matrix3d R = pose.rotation.toRotationMatrix();
    Eigen::Matrix2Xd projected(2, kNarrowFace);
    for (int v = 0; v < kNarrowFace; ++v) {
      const Eigen::Vector3d X = R * neutral.col(v) + pose.translation;
      projected.col(v) = camera.focal * X.head<2>() / X.z() + camera.principalPoint;
    }
    // The cheek contour (landmarks 1-4 and 12-15, above the jaw's corner) is the outline of
    // the projected face on each side.
    for (int k : {1, 2, 3, 4, 12, 13, 14, 15}) {
      const int side = k < 8 ? -1 : 1;
      const double outline = outermostX(projected, landmarks.image(1, k), side);
      // 4 px of a face about 170 px wide: the band's vertices sample the outline coarsely.
      EXPECT_LT(std::abs(landmarks.image(0, k) - outline), 4.0) << "yaw " << yaw << " landmark " << k;
    }
    // Turning the head to positive yaw brings its left side (landmarks 9-16) towards the
    // camera: the left silhouette moves back towards the ear (deeper into the head, +z in
    // model space), the right one forwards onto the cheek.
    const Eigen::Matrix3Xd points = evaluator.modelPoints({}, landmarks.bindings);
    EXPECT_GE(points(2, 14), previousNearDepth - 1e-9) << "yaw " << yaw;
    EXPECT_LE(points(2, 2), previousFarDepth + 1e-9) << "yaw " << yaw;
    previousNearDepth = points(2, 14);
    previousFarDepth = points(2, 2);
  }
}

TEST(Landmarks, ContourVerticesAreNearlyPerpendicularToTheView) {
  // Where the silhouette lies on the candidate lines (the whole contour of a frontal face,
  // the far side and the chin of a turned one) the chosen vertices are seen edge-on. (On the
  // near side of a turned head the silhouette moves past the narrow face area's border in
  // front of the ear, where the lines end; the outline test above covers that side.)
  const FaceModel& model = testModel();
  LandmarkEvaluator evaluator(model);
  const Camera camera = webcam();
  Eigen::VectorXd e = Eigen::VectorXd::Zero(53);
  e[model.expressionIndex("jawOpen")] = 0.6;
  for (double yaw : {-30.0, 0.0, 30.0}) {
    const RigidPose pose = headPose(yaw, 8);
    const Landmarks landmarks = evaluator.evaluate(e, pose, camera);
    const Eigen::Matrix3Xd mesh = (pose.rotation.toRotationMatrix() * model.mesh({}, e)).colwise() + pose.translation;
    const Eigen::Matrix3Xd normals = model.vertexNormals(mesh);
    for (int k = 0; k < kContourLandmarkCount; ++k) {
      const bool nearSide = (yaw > 0 && k > 8) || (yaw < 0 && k < 8);
      if (nearSide) continue;
      for (int v : landmarks.bindings[k].vertex) {
        const double cosine = normals.col(v).dot(mesh.col(v).normalized());
        EXPECT_LT(std::abs(cosine), 0.3) << "yaw " << yaw << " landmark " << k << " vertex " << v;
      }
    }
  }
}

TEST(Landmarks, ExpressionsMoveTheLandmarksTheyShouldAndFrozenBindingsStay) {
  const FaceModel& model = testModel();
  LandmarkEvaluator evaluator(model);
  const Camera camera = webcam();
  const RigidPose pose = headPose(0);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(53);
  const Landmarks neutral = evaluator.evaluate(e, pose, camera);
  e[model.expressionIndex("jawOpen")] = 1.0;
  const Landmarks open = evaluator.evaluate(e, pose, camera);
  EXPECT_GT(open.image(1, 8) - neutral.image(1, 8), 10.0) << "jawOpen lowers the chin";
  EXPECT_GT(open.image(1, 57) - neutral.image(1, 57), 5.0) << "jawOpen lowers the lower lip";
  EXPECT_NEAR(open.image(1, 27), neutral.image(1, 27), 0.5) << "jawOpen leaves the nose bridge";

  const LandmarkBindings turned = evaluator.bindings({}, headPose(35), camera);
  const Landmarks frozen = evaluator.evaluate(e, pose, camera, &turned);
  EXPECT_EQ(frozen.bindings, turned);
  EXPECT_NE(frozen.bindings, open.bindings);
}

TEST(Landmarks, IdentityChangesAgreeWithTheFullMesh) {
  const FaceModel& model = testModel();
  std::mt19937 random(7);
  std::normal_distribution<double> normal;
  Eigen::VectorXd u(model.identityCount());
  for (auto& x : u) x = normal(random);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(53);
  e[model.expressionIndex("mouthSmile_L")] = 0.7;
  LandmarkEvaluator evaluator(model);
  evaluator.setIdentity(u);
  const LandmarkEvaluator fresh(model, u);
  const Camera camera = webcam();
  const RigidPose pose = headPose(15, -5);
  const Landmarks a = evaluator.evaluate(e, pose, camera);
  const Landmarks b = fresh.evaluate(e, pose, camera);
  EXPECT_EQ(a.bindings, b.bindings);
  EXPECT_LT((a.image - b.image).norm(), 1e-9);
  const Eigen::Matrix3Xd mesh = model.mesh(u, e);
  const Eigen::Matrix3Xd points = evaluator.modelPoints(e, a.bindings);
  for (int k = 0; k < kLandmarkCount; ++k) {
    const auto& binding = a.bindings[k];
    const Eigen::Vector3d expected =
        (1 - binding.weight) * mesh.col(binding.vertex[0]) + binding.weight * mesh.col(binding.vertex[1]);
    EXPECT_LT((points.col(k) - expected).norm(), 1e-4) << k;
  }
}

TEST(Landmarks, JacobiansMatchFiniteDifferences) {
  const FaceModel& model = testModel();
  std::mt19937 random(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> normal;
  Eigen::VectorXd u(model.identityCount()), e(53);
  for (auto& x : u) x = normal(random);
  for (auto& x : e) x = unit(random) < 0.3 ? unit(random) : 0.0;
  const LandmarkEvaluator evaluator(model, u);
  Camera camera = webcam();
  const RigidPose pose = headPose(25, -10, 8, {3, -2, 55});
  const LandmarkBindings bindings = evaluator.bindings(e, pose, camera);
  const LandmarkJacobians J = evaluator.jacobians(e, pose, camera, bindings);
  ASSERT_EQ(J.expression.rows(), 136);
  ASSERT_EQ(J.expression.cols(), 53);
  ASSERT_EQ(J.identity.cols(), model.identityCount());

  auto image = [&](const Eigen::VectorXd& uu, const Eigen::VectorXd& ee, const RigidPose& p, const Camera& c) {
    const LandmarkEvaluator at(model, uu);
    return Eigen::VectorXd(at.evaluate(ee, p, c, &bindings).image.reshaped());
  };
  auto expectColumn = [&](const Eigen::VectorXd& analytic, const Eigen::VectorXd& plus,
                          const Eigen::VectorXd& minus, double step, const std::string& what) {
    const Eigen::VectorXd numeric = (plus - minus) / (2 * step);
    const double error = (analytic - numeric).cwiseAbs().maxCoeff();
    EXPECT_LT(error, 1e-4 * (1.0 + numeric.cwiseAbs().maxCoeff())) << what;
  };
  const double h = 1e-5;
  for (int j = 0; j < 53; ++j) {
    Eigen::VectorXd plus = e, minus = e;
    plus[j] += h, minus[j] -= h;
    expectColumn(J.expression.col(j), image(u, plus, pose, camera), image(u, minus, pose, camera), h,
                 "expression " + std::to_string(j));
  }
  for (int i = 0; i < model.identityCount(); ++i) {
    Eigen::VectorXd plus = u, minus = u;
    plus[i] += h, minus[i] -= h;
    expectColumn(J.identity.col(i), image(plus, e, pose, camera), image(minus, e, pose, camera), h,
                 "identity " + std::to_string(i));
  }
  for (int a = 0; a < 3; ++a) {
    RigidPose plus = pose, minus = pose;
    plus.translation[a] += h, minus.translation[a] -= h;
    expectColumn(J.translation.col(a), image(u, e, plus, camera), image(u, e, minus, camera), h,
                 "translation " + std::to_string(a));
    const Eigen::Vector3d omega = Eigen::Vector3d::Unit(a) * h;
    plus = pose, minus = pose;
    plus.rotation = applyRotationUpdate(pose.rotation, omega);
    minus.rotation = applyRotationUpdate(pose.rotation, -omega);
    expectColumn(J.rotation.col(a), image(u, e, plus, camera), image(u, e, minus, camera), h,
                 "rotation " + std::to_string(a));
  }
  Camera plus = camera, minus = camera;
  plus.focal += 1e-3, minus.focal -= 1e-3;
  expectColumn(J.focal, image(u, e, pose, plus), image(u, e, pose, minus), 1e-3, "focal");

  // Without identity the rest is unchanged.
  const LandmarkJacobians noIdentity = evaluator.jacobians(e, pose, camera, bindings, false);
  EXPECT_EQ(noIdentity.identity.cols(), 0);
  EXPECT_LT((noIdentity.expression - J.expression).norm(), 1e-12);
}

TEST(Rotation, UpdateIsTheExponentialOfTheRotationVector) {
  const Eigen::Vector3d omega(0.1, -0.2, 0.3);
  const Eigen::Quaterniond q = rotationFromVector(omega);
  EXPECT_NEAR(Eigen::AngleAxisd(q).angle(), omega.norm(), 1e-12);
  EXPECT_LT((Eigen::AngleAxisd(q).axis() - omega.normalized()).norm(), 1e-12);
  const Eigen::Quaterniond start(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY()));
  EXPECT_TRUE(applyRotationUpdate(start, omega).isApprox(q * start, 1e-12));
  EXPECT_TRUE(rotationFromVector(Eigen::Vector3d::Zero()).isApprox(Eigen::Quaterniond::Identity()));
}

class ModelFileTest : public ::testing::Test {
 protected:
  std::filesystem::path file(const std::string& name) {
    const auto folder = std::filesystem::path(DDE_BINARY_DIR) / "tests" / "face_model" /
                        ("files_" + std::to_string(::getpid()));
    std::filesystem::create_directories(folder);
    folder_ = folder;
    return folder / name;
  }
  void TearDown() override {
    std::error_code error;
    if (!folder_.empty()) std::filesystem::remove_all(folder_, error);
  }
  std::filesystem::path folder_;
};

std::string readBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
}

std::string loadError(const std::filesystem::path& file) {
  try {
    FaceModel::load(file);
  } catch (const ModelError& error) {
    return error.what();
  }
  return "";
}

TEST_F(ModelFileTest, RoundTripKeepsEverything) {
  const FaceModel& model = testModel();
  const auto path = file("model.ddem");
  model.save(path);
  const FaceModel loaded = FaceModel::load(path);
  EXPECT_EQ(loaded.vertexCount(), model.vertexCount());
  EXPECT_EQ(loaded.identityCount(), model.identityCount());
  EXPECT_EQ(loaded.expressionNames(), model.expressionNames());
  EXPECT_EQ(loaded.neutral(), model.neutral());
  EXPECT_EQ(loaded.triangles(), model.triangles());
  EXPECT_EQ(loaded.identityBasis(), model.identityBasis());
  EXPECT_EQ(loaded.expressionBasis(), model.expressionBasis());
  EXPECT_EQ(loaded.landmarkVertices(), model.landmarkVertices());
  EXPECT_EQ(loaded.contourFractions(), model.contourFractions());
  EXPECT_EQ(loaded.mirrorVertex(), model.mirrorVertex());
  EXPECT_EQ(loaded.landmarkVarianceExplained(), model.landmarkVarianceExplained());
  ASSERT_EQ(loaded.contourLines().size(), model.contourLines().size());
  for (std::size_t l = 0; l < model.contourLines().size(); ++l)
    EXPECT_EQ(loaded.contourLines()[l].vertices, model.contourLines()[l].vertices);
  for (EyeSide side : {EyeSide::kLeft, EyeSide::kRight}) {
    const Eyeball &a = model.eyeball(side), &b = loaded.eyeball(side);
    EXPECT_EQ(b.vertices, a.vertices);
    EXPECT_EQ(b.triangles, a.triangles);
    EXPECT_EQ(b.centre, a.centre);
    EXPECT_EQ(b.forward, a.forward);
    EXPECT_EQ(b.radius, a.radius);
    EXPECT_EQ(b.identityShift, a.identityShift);
    EXPECT_EQ(loaded.eyeballMesh(side, {}, 0.3, -0.1), model.eyeballMesh(side, {}, 0.3, -0.1));
  }
  const Landmarks a = LandmarkEvaluator(model).evaluate({}, headPose(20), webcam());
  const Landmarks b = LandmarkEvaluator(loaded).evaluate({}, headPose(20), webcam());
  EXPECT_EQ(a.image, b.image);
}

// Offsets that look like a labelling convention: internal landmarks moved by up to 3 mm.
Eigen::Matrix3Xd someOffsets() {
  Eigen::Matrix3Xd offsets = Eigen::Matrix3Xd::Zero(3, kLandmarkCount);
  for (int k = kContourLandmarkCount; k < kLandmarkCount; ++k)
    offsets.col(k) << 0.3 * std::sin(k), 0.2 * std::cos(3.0 * k), 0.05 * std::sin(7.0 * k);
  return offsets;
}

TEST_F(ModelFileTest, LandmarkOffsetsMoveTheLandmarksAndRoundTrip) {
  FaceModel model = testModel();
  const RigidPose pose = headPose(20, 5);
  const Landmarks before = LandmarkEvaluator(model).evaluate({}, pose, webcam());
  model.setLandmarkOffsets(someOffsets());
  const Landmarks after = LandmarkEvaluator(model).evaluate({}, pose, webcam());
  for (int k = kContourLandmarkCount; k < kLandmarkCount; ++k) {
    // Each internal landmark is the projection of its vertex moved by the offset; the mesh stays.
    const Eigen::Vector3d moved = before.camera.col(k) + pose.rotation * someOffsets().col(k);
    const Eigen::Vector2d expected = webcam().focal * moved.head<2>() / moved.z() + webcam().principalPoint;
    EXPECT_LT((after.image.col(k) - expected).norm(), 1e-6) << "landmark " << k;
  }
  EXPECT_EQ(model.neutral(), testModel().neutral());

  const auto path = file("offsets.ddem");
  model.save(path);
  EXPECT_EQ(FaceModel::load(path).landmarkOffsets(), model.landmarkOffsets());

  Eigen::Matrix3Xd onTheContour = someOffsets();
  onTheContour(0, 3) = 0.1;
  EXPECT_THROW(model.setLandmarkOffsets(onTheContour), ModelError);
  EXPECT_THROW(model.setLandmarkOffsets(Eigen::Matrix3Xd::Zero(3, 5)), ModelError);
}

TEST_F(ModelFileTest, LandmarkOffsetsFileRoundTripsAndNamesABadLine) {
  const auto path = file("offsets.txt");
  writeLandmarkOffsets(path, someOffsets(), "a test\nof two lines");
  EXPECT_LT((readLandmarkOffsets(path) - someOffsets()).cwiseAbs().maxCoeff(), 1e-5);

  std::string text = readBytes(path);
  text.replace(text.find("\n20 "), 5, "\n20 x ");
  writeBytes(path, text);
  try {
    readLandmarkOffsets(path);
    FAIL() << "a damaged line was read";
  } catch (const ModelError& error) {
    EXPECT_NE(std::string(error.what()).find(path.string() + "', line"), std::string::npos) << error.what();
  }
  writeBytes(path, "# nothing but a comment\n0 0 0 0\n");
  EXPECT_THROW(readLandmarkOffsets(path), ModelError);  // 67 landmarks missing
}

TEST_F(ModelFileTest, TruncatedCorruptMissingAndForeignFilesAreRejectedClearly) {
  const auto path = file("model.ddem");
  testModel().save(path);
  const std::string bytes = readBytes(path);

  const auto truncated = file("truncated.ddem");
  writeBytes(truncated, bytes.substr(0, bytes.size() / 2));
  std::string message = loadError(truncated);
  EXPECT_NE(message.find(truncated.string()), std::string::npos) << message;
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;

  const auto tiny = file("tiny.ddem");
  writeBytes(tiny, bytes.substr(0, 5));
  message = loadError(tiny);
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;

  const auto corrupt = file("corrupt.ddem");
  std::string flipped = bytes;
  flipped[flipped.size() / 3] ^= 0x40;
  writeBytes(corrupt, flipped);
  message = loadError(corrupt);
  EXPECT_NE(message.find(corrupt.string()), std::string::npos) << message;
  EXPECT_NE(message.find("corrupt"), std::string::npos) << message;

  const auto foreign = file("foreign.ddem");
  writeBytes(foreign, "this is not a face model, just some text that is long enough");
  message = loadError(foreign);
  EXPECT_NE(message.find("not a DDE face model"), std::string::npos) << message;

  // A file of an older format version (1, without eyeballs) names both versions.
  const auto old = file("old.ddem");
  std::string older = bytes;
  const std::uint32_t one = 1;
  std::memcpy(older.data() + 8, &one, sizeof one);
  writeBytes(old, older);
  message = loadError(old);
  EXPECT_NE(message.find(old.string()), std::string::npos) << message;
  EXPECT_NE(message.find("format version 1, this program reads version 3"), std::string::npos) << message;
  EXPECT_NE(message.find("dde model build"), std::string::npos) << message;

  const auto missing = file("missing.ddem");
  message = loadError(missing);
  EXPECT_NE(message.find(missing.string()), std::string::npos) << message;
  EXPECT_NE(message.find("dde model build"), std::string::npos) << message;
}

TEST_F(ModelFileTest, BuildNamesTheMissingOrBrokenInput) {
  try {
    FaceModel::build(file("no-such-folder"), 5);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& error) {
    EXPECT_NE(std::string(error.what()).find("no-such-folder"), std::string::npos) << error.what();
  }
  // A folder whose neutral mesh stops early.
  const auto folder = file("ict");
  std::filesystem::create_directories(folder);
  std::filesystem::copy_file(defaultIctFolder() / "vertex_indices.json", folder / "vertex_indices.json");
  std::ofstream(folder / "generic_neutral_mesh.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  std::ofstream(folder / "identity000.obj") << "v 0 0 0\n";
  try {
    FaceModel::build(folder, 1);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("generic_neutral_mesh.obj"), std::string::npos) << message;
    EXPECT_NE(message.find("vertices"), std::string::npos) << message;
  }
  EXPECT_THROW(FaceModel::build(defaultIctFolder(), 0), ModelError);
}

TEST_F(ModelFileTest, ObjReaderTakesOriginalIctFilesWithUvsAndNormals) {
  // ICT's original FaceXModel OBJs carry vt/vn lines and v/vt/vn faces; this project's
  // shape files only v lines. Both must read the same.
  const auto path = file("original.obj");
  std::ofstream(path) << "# comment\nv 1 2 3\nvt 0.5 0.5\nv 4 5 6\r\nvn 0 0 1\nv -1 -2 -3.5e-1\nv 0 0 1\n"
                         "f 1/1/1 2/2/1 3/3/1 4/4/1\nf -1//1 -2//1 -3//1\ng part\nf 1 2 3\n";
  const ict::ObjGeometry geometry = ict::readObj(path, 3, 2);
  EXPECT_EQ(geometry.totalVertexCount, 4);
  ASSERT_EQ(geometry.vertices.cols(), 3);
  EXPECT_EQ(geometry.vertices.col(1), Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(geometry.vertices.col(2), Eigen::Vector3d(-1, -2, -0.35));
  ASSERT_EQ(geometry.polygons.size(), 2u);
  EXPECT_EQ(geometry.polygons[0], (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(geometry.polygons[1], (std::vector<int>{3, 2, 1}));
  // A malformed vertex line is named with its line number.
  const auto broken = file("broken.obj");
  std::ofstream(broken) << "v 1 2 3\nv 1 x 3\n";
  try {
    ict::readObj(broken, 2, 0);
    FAIL() << "expected a ModelError";
  } catch (const ModelError& error) {
    EXPECT_NE(std::string(error.what()).find("broken.obj' line 2"), std::string::npos) << error.what();
  }
}

TEST(Arkit, MapsTheModelsExpressionsToTheFiftyTwoNames) {
  const auto& names = arkitNames();
  EXPECT_EQ(std::set<std::string_view>(names.begin(), names.end()).size(), 52u);
  const FaceModel& model = testModel();
  const ArkitMapping mapping(model.expressionNames());
  auto arkitIndex = [&](std::string_view name) {
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  Eigen::VectorXd e = Eigen::VectorXd::Zero(53);
  e[model.expressionIndex("eyeBlink_L")] = 0.7;
  e[model.expressionIndex("jawOpen")] = 0.4;
  e[model.expressionIndex("browInnerUp_L")] = 0.4;
  e[model.expressionIndex("browInnerUp_R")] = 0.8;
  e[model.expressionIndex("cheekPuff_R")] = 1.0;
  const auto arkit = mapping.toArkit(e);
  EXPECT_DOUBLE_EQ(arkit[arkitIndex("eyeBlinkLeft")], 0.7);
  EXPECT_DOUBLE_EQ(arkit[arkitIndex("eyeBlinkRight")], 0.0);
  EXPECT_DOUBLE_EQ(arkit[arkitIndex("jawOpen")], 0.4);
  EXPECT_DOUBLE_EQ(arkit[arkitIndex("browInnerUp")], 0.6);
  EXPECT_DOUBLE_EQ(arkit[arkitIndex("cheekPuff")], 0.5);
  EXPECT_DOUBLE_EQ(arkit[arkitIndex("tongueOut")], 0.0);
  // Every ARKit shape but tongueOut is fed by the model.
  std::array<double, kArkitCount> ones{};
  ones.fill(1.0);
  const auto all = mapping.toArkit(Eigen::VectorXd::Ones(53));
  for (int a = 0; a < kArkitCount; ++a)
    EXPECT_DOUBLE_EQ(all[a], names[a] == "tongueOut" ? 0.0 : 1.0) << names[a];
  EXPECT_EQ(mapping.fromArkit(ones), Eigen::VectorXd::Ones(53));
  EXPECT_THROW(ArkitMapping({"notAShape"}), std::invalid_argument);
}

}  // namespace
}  // namespace dde::face
