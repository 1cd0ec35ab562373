// The 68 2D landmarks of the DDE model (paper Eq. 1, 3, 4 and §6 "Vertex index update"):
//
//   camera point  X_k = R · (B(u)·e)[v_k] + t        (centimetres, OpenCV camera axes)
//   image point   s_k = (f·X/Z + cx, f·Y/Z + cy)      (pixels; the displacement d_k is the
//                                                      caller's: DDE adds it to s_k)
//
// The internal landmarks 17-67 sit at fixed vertices. The contour landmarks 0-16 follow the
// silhouette: each candidate line (FaceModel::contourLines, vertices ordered from the front
// of the face outwards) contributes the vertex with the smallest |N·V| (N the vertex normal,
// V the view ray from the camera centre) among those up to and including its first
// back-facing vertex, so a hidden fold farther out (under the jaw, towards the neck) is
// never taken. The chosen vertices joined in line order form the silhouette curve, which is
// projected and sampled at the model's fixed arc-length fractions (arc length measured on
// the curve smoothed 1-2-1, so a zig-zag between neighbouring lines does not shift the
// samples). A sample falls between two chosen vertices: it is bound to both with an
// interpolation weight (LandmarkBinding). Normals under identity/expression use the
// linearised normal of each shape (exact for the neutral and each single shape; they only
// decide the vertex choice). Where the true silhouette lies beyond a line's last candidate
// (the near side of a head turned more than about 25°: ICT's narrow face area ends in front
// of the ear) the line gives its last candidate.
//
// The vertex choice can be frozen: pass the LandmarkBindings of an earlier evaluate() (the
// regressor's training pairs keep theirs). Jacobians are always taken with the bindings held
// fixed: the contour's re-selection is piecewise constant in the parameters and has no
// derivative, so for contour landmarks they are the derivative of the frozen choice.
//
// Rotation: R is a unit quaternion; its Jacobian is for the 3-parameter left update
// R' = exp([ω]×)·R (ω a rotation vector in camera axes, at ω = 0); applyRotationUpdate()
// performs that update so Gauss-Newton style solvers stay consistent with the Jacobian.
//
// A LandmarkEvaluator holds a reference to its FaceModel (which must outlive it) and caches
// B(u) at the vertices the landmarks can use, so per-call work never touches the whole mesh.
// Its const methods are safe to call from several threads at once.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <vector>

#include "nodes/face_model/face_model.h"

namespace dde::face {

// Ideal pinhole camera (paper Eq. 4): focal length and principal point in pixels.
struct Camera {
  double focal = 500.0;
  Eigen::Vector2d principalPoint = Eigen::Vector2d::Zero();
};

// Rigid head pose: model space -> camera space, X = R·M + t (t in centimetres).
struct RigidPose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d(0, 0, 60);
};

// exp([ω]×) as a quaternion (ω: rotation vector, radians).
Eigen::Quaterniond rotationFromVector(const Eigen::Vector3d& omega);
// The update the rotation Jacobians refer to: exp([ω]×)·q, normalised.
Eigen::Quaterniond applyRotationUpdate(const Eigen::Quaterniond& rotation,
                                       const Eigen::Vector3d& omega);

// Which mesh point a landmark uses: (1 - weight)·vertex[0] + weight·vertex[1]. The internal
// landmarks have vertex[0] == vertex[1] and weight 0.
struct LandmarkBinding {
  std::array<int, 2> vertex{};
  double weight = 0.0;
  bool operator==(const LandmarkBinding&) const = default;
};
using LandmarkBindings = std::array<LandmarkBinding, kLandmarkCount>;

struct Landmarks {
  Eigen::Matrix2Xd image;     // 2 x 68, pixels
  Eigen::Matrix3Xd camera;    // 3 x 68 camera-space points, centimetres
  LandmarkBindings bindings;  // the vertex choice used (frozen or recomputed)
};

// Derivatives of the 136 image coordinates; row 2k is landmark k's x, row 2k+1 its y.
struct LandmarkJacobians {
  Eigen::MatrixXd expression;   // 136 x 53
  Eigen::MatrixXd rotation;     // 136 x 3, w.r.t. ω of applyRotationUpdate at ω = 0
  Eigen::MatrixXd translation;  // 136 x 3
  Eigen::MatrixXd identity;     // 136 x identityCount() (0 columns when not requested)
  Eigen::VectorXd focal;        // 136
};

class LandmarkEvaluator {
 public:
  // u: identity coefficients (size model.identityCount(), or empty for the mean face).
  explicit LandmarkEvaluator(const FaceModel& model, const Eigen::VectorXd& u = {});

  // Changes the identity (recomputes the cache: a few hundred microseconds).
  void setIdentity(const Eigen::VectorXd& u);
  const Eigen::VectorXd& identity() const { return identity_; }
  const FaceModel& model() const { return *model_; }

  // The vertex choice for a pose: fixed internal vertices, silhouette contour.
  // e has 53 entries (empty means neutral).
  LandmarkBindings bindings(const Eigen::VectorXd& e, const RigidPose& pose,
                            const Camera& camera) const;

  // Landmarks for (u, e, R, t, f, principal point); the contour is recomputed for this pose
  // unless frozen bindings are given.
  Landmarks evaluate(const Eigen::VectorXd& e, const RigidPose& pose, const Camera& camera,
                     const LandmarkBindings* frozen = nullptr) const;

  // Model-space landmark positions B(u)·e (3 x 68) for given bindings.
  Eigen::Matrix3Xd modelPoints(const Eigen::VectorXd& e, const LandmarkBindings& bindings) const;

  // The same as an affine map of e for fixed bindings, for many evaluations under one vertex
  // choice (the regressor's stages): points(e) = neutral + expressions·e, one product (in
  // single precision: 1e-7 of a face is far below a pixel, and it takes half the time).
  struct LinearLandmarks {
    Eigen::VectorXf neutral;      // 204: x, y, z per landmark
    Eigen::MatrixXf expressions;  // 204 x 53
    Eigen::Matrix3Xd points(const Eigen::VectorXd& e) const;
  };
  LinearLandmarks linearLandmarks(const LandmarkBindings& bindings) const;

  // The projected silhouette curve: per contour line (in line order) the image point of its
  // chosen vertex, which is written to chosenVertices. For drawing and for the model build.
  Eigen::Matrix2Xd silhouetteCurve(const Eigen::VectorXd& e, const RigidPose& pose,
                                   const Camera& camera, std::vector<int>& chosenVertices) const;

  // Analytic Jacobians of the projected landmarks with the bindings held fixed.
  LandmarkJacobians jacobians(const Eigen::VectorXd& e, const RigidPose& pose,
                              const Camera& camera, const LandmarkBindings& bindings,
                              bool withIdentity = true) const;

 private:
  // Model-space position B(u)·e of a vertex, and its expression and identity delta blocks
  // (3 x 53, 3 x N), from the cache when the vertex is cached.
  Eigen::Vector3d vertexPosition(int vertex, const Eigen::VectorXd& e) const;
  Eigen::Matrix<double, 3, Eigen::Dynamic> expressionBlock(int vertex) const;
  Eigen::Matrix<double, 3, Eigen::Dynamic> identityBlock(int vertex) const;
  Eigen::Vector3d bindingPoint(const LandmarkBinding& binding, const Eigen::VectorXd& e) const;

  const FaceModel* model_;
  Eigen::VectorXd identity_;
  Eigen::Matrix3Xd slotPositions_;  // neutral + I·u at the model's landmark slots
  Eigen::Matrix3Xd slotNormals_;    // linearised raw normal of neutral + I·u there
  Eigen::MatrixXf slotSilhouetteState_;  // 6 x slots: both of the above, single precision
};

}  // namespace dde::face
