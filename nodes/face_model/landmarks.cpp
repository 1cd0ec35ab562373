#include "nodes/face_model/landmarks.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "nodes/face_model/contour.h"

namespace dde::face {

Eigen::Quaterniond rotationFromVector(const Eigen::Vector3d& omega) {
  const double angle = omega.norm();
  if (angle < 1e-12) return Eigen::Quaterniond(1, 0.5 * omega.x(), 0.5 * omega.y(), 0.5 * omega.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle));
}

Eigen::Quaterniond applyRotationUpdate(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& omega) {
  return (rotationFromVector(omega) * rotation).normalized();
}

LandmarkEvaluator::LandmarkEvaluator(const FaceModel& model, const Eigen::VectorXd& u) : model_(&model) {
  setIdentity(u);
}

void LandmarkEvaluator::setIdentity(const Eigen::VectorXd& u) {
  const FaceModel& m = *model_;
  m.checkSizes(u, {});
  identity_ = u.size() > 0 ? u : Eigen::VectorXd::Zero(m.identityCount());
  const int slots = static_cast<int>(m.landmarkSlotVertices_.size());
  Eigen::VectorXd positions = m.slotIdentityDeltas_ * identity_;
  slotPositions_.resize(3, slots);
  for (int s = 0; s < slots; ++s)
    slotPositions_.col(s) = m.neutral_.col(m.landmarkSlotVertices_[s]).cast<double>() + positions.segment<3>(3 * s);
  // The labelling convention of the internal landmarks (FaceModel::landmarkOffsets).
  for (int k = kContourLandmarkCount; k < kLandmarkCount; ++k)
    slotPositions_.col(m.slotOfVertex_[m.landmarkVertices_[k]]) += m.landmarkOffsets_.col(k);
  slotNormals_ = m.slotNeutralNormals_ + (m.slotIdentityNormalDeltas_ * identity_).reshaped(3, slots);
  slotSilhouetteState_.resize(6, slots);
  slotSilhouetteState_.topRows<3>() = slotPositions_.cast<float>();
  slotSilhouetteState_.bottomRows<3>() = slotNormals_.cast<float>();
}

Eigen::Vector3d LandmarkEvaluator::vertexPosition(int vertex, const Eigen::VectorXd& e) const {
  const FaceModel& m = *model_;
  if (vertex < 0 || vertex >= m.vertexCount())
    throw std::out_of_range("landmark binding uses vertex " + std::to_string(vertex) +
                            ", outside the face model.");
  if (const int slot = m.slotOfVertex_[vertex]; slot >= 0) {
    Eigen::Vector3d p = slotPositions_.col(slot);
    if (e.size() > 0) p.noalias() += m.slotExpressionDeltas_.middleRows<3>(3 * slot) * e;
    return p;
  }
  return m.vertex(vertex, identity_, e);
}

Eigen::Matrix<double, 3, Eigen::Dynamic> LandmarkEvaluator::expressionBlock(int vertex) const {
  const FaceModel& m = *model_;
  if (const int slot = m.slotOfVertex_[vertex]; slot >= 0) return m.slotExpressionDeltas_.middleRows<3>(3 * slot);
  return m.expressionBasis_.middleRows<3>(3 * vertex).cast<double>();
}

Eigen::Matrix<double, 3, Eigen::Dynamic> LandmarkEvaluator::identityBlock(int vertex) const {
  const FaceModel& m = *model_;
  if (const int slot = m.slotOfVertex_[vertex]; slot >= 0) return m.slotIdentityDeltas_.middleRows<3>(3 * slot);
  return m.identityBasis_.middleRows<3>(3 * vertex).cast<double>();
}

Eigen::Vector3d LandmarkEvaluator::bindingPoint(const LandmarkBinding& binding, const Eigen::VectorXd& e) const {
  if (binding.vertex[0] == binding.vertex[1] || binding.weight == 0.0) return vertexPosition(binding.vertex[0], e);
  return (1.0 - binding.weight) * vertexPosition(binding.vertex[0], e) +
         binding.weight * vertexPosition(binding.vertex[1], e);
}

namespace {
Eigen::Vector2d project(const Eigen::Vector3d& X, const Camera& camera) {
  return camera.focal * X.head<2>() / X.z() + camera.principalPoint;
}
}  // namespace

Eigen::Matrix2Xd LandmarkEvaluator::silhouetteCurve(const Eigen::VectorXd& e, const RigidPose& pose,
                                                    const Camera& camera, std::vector<int>& chosenVertices) const {
  const FaceModel& m = *model_;
  m.checkSizes({}, e);
  const int slots = static_cast<int>(m.landmarkSlotVertices_.size());
  // Positions and normals at every cached vertex for this expression, in model space; the
  // camera centre in model space turns N·V into a model-space product.
  Eigen::MatrixXf state = slotSilhouetteState_;
  // A sparse e (most weights at their bound 0) goes column by column, skipping the zeros; a
  // dense one through one matrix-vector product (measured faster beyond about a third).
  const Eigen::Index nonZero = (e.array() != 0.0).count();
  if (nonZero * 3 > e.size()) {
    state.reshaped() += m.slotExpressionSilhouetteRows_ * e.cast<float>();
  } else {
    for (Eigen::Index j = 0; j < e.size(); ++j)
      if (e[j] != 0.0) state.reshaped() += static_cast<float>(e[j]) * m.slotExpressionSilhouetteRows_.col(j);
  }
  const Eigen::Matrix3d R = pose.rotation.normalized().toRotationMatrix();
  const Eigen::Vector3f cameraCentre = (-R.transpose() * pose.translation).cast<float>();

  const auto& lines = m.contourLines_;
  chosenVertices.resize(lines.size());
  Eigen::Matrix2Xd curve(2, static_cast<Eigen::Index>(lines.size()));
  std::vector<double> cosines;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    cosines.clear();
    for (int v : lines[l].vertices) {
      const auto column = state.col(m.slotOfVertex_[v]);
      const Eigen::Vector3f view = column.head<3>() - cameraCentre;
      const Eigen::Vector3f n = column.tail<3>();
      cosines.push_back(n.dot(view) / std::sqrt(n.squaredNorm() * view.squaredNorm()));
    }
    const int best = lines[l].vertices[contour::silhouetteIndex(cosines)];
    chosenVertices[l] = best;
    curve.col(l) = project(R * vertexPosition(best, e) + pose.translation, camera);
  }
  return curve;
}

LandmarkBindings LandmarkEvaluator::bindings(const Eigen::VectorXd& e, const RigidPose& pose,
                                             const Camera& camera) const {
  LandmarkBindings result;
  const auto& vertices = model_->landmarkVertices();
  for (int k = 0; k < kLandmarkCount; ++k) result[k] = {{vertices[k], vertices[k]}, 0.0};
  std::vector<int> chosen;
  const Eigen::Matrix2Xd curve = silhouetteCurve(e, pose, camera, chosen);
  contour::sampleCurve(curve, chosen, model_->contourFractions(), result);
  return result;
}

Eigen::Matrix3Xd LandmarkEvaluator::modelPoints(const Eigen::VectorXd& e, const LandmarkBindings& bindings) const {
  model_->checkSizes({}, e);
  Eigen::Matrix3Xd points(3, kLandmarkCount);
  for (int k = 0; k < kLandmarkCount; ++k) points.col(k) = bindingPoint(bindings[k], e);
  return points;
}

LandmarkEvaluator::LinearLandmarks LandmarkEvaluator::linearLandmarks(const LandmarkBindings& bindings) const {
  LinearLandmarks linear;
  linear.neutral.resize(3 * kLandmarkCount);
  linear.expressions.resize(3 * kLandmarkCount, model_->expressionCount());
  for (int k = 0; k < kLandmarkCount; ++k) {
    const LandmarkBinding& b = bindings[k];
    const bool single = b.vertex[0] == b.vertex[1] || b.weight == 0.0;
    linear.neutral.segment<3>(3 * k) = bindingPoint(b, {}).cast<float>();
    linear.expressions.middleRows<3>(3 * k) =
        (single ? expressionBlock(b.vertex[0])
                : ((1.0 - b.weight) * expressionBlock(b.vertex[0]) + b.weight * expressionBlock(b.vertex[1])).eval())
            .cast<float>();
  }
  return linear;
}

Eigen::Matrix3Xd LandmarkEvaluator::LinearLandmarks::points(const Eigen::VectorXd& e) const {
  if (e.size() != expressions.cols()) throw std::invalid_argument("expression vector of the wrong size");
  const Eigen::VectorXf flat = neutral + expressions * e.cast<float>();
  return Eigen::Map<const Eigen::Matrix3Xf>(flat.data(), 3, kLandmarkCount).cast<double>();
}

Landmarks LandmarkEvaluator::evaluate(const Eigen::VectorXd& e, const RigidPose& pose, const Camera& camera,
                                      const LandmarkBindings* frozen) const {
  Landmarks result;
  result.bindings = frozen ? *frozen : bindings(e, pose, camera);
  const Eigen::Matrix3d R = pose.rotation.normalized().toRotationMatrix();
  result.camera = (R * modelPoints(e, result.bindings)).colwise() + pose.translation;
  result.image.resize(2, kLandmarkCount);
  for (int k = 0; k < kLandmarkCount; ++k) result.image.col(k) = project(result.camera.col(k), camera);
  return result;
}

LandmarkJacobians LandmarkEvaluator::jacobians(const Eigen::VectorXd& e, const RigidPose& pose, const Camera& camera,
                                               const LandmarkBindings& bindings, bool withIdentity) const {
  const FaceModel& m = *model_;
  const int rows = 2 * kLandmarkCount;
  const int identityCount = withIdentity ? m.identityCount() : 0;
  LandmarkJacobians J;
  J.expression.resize(rows, kExpressionCount);
  J.rotation.resize(rows, 3);
  J.translation.resize(rows, 3);
  J.identity.resize(rows, identityCount);
  J.focal.resize(rows);

  const Eigen::Matrix3d R = pose.rotation.normalized().toRotationMatrix();
  const Eigen::Matrix3Xd model = modelPoints(e, bindings);
  for (int k = 0; k < kLandmarkCount; ++k) {
    const Eigen::Vector3d rotated = R * model.col(k);
    const Eigen::Vector3d X = rotated + pose.translation;
    const double invZ = 1.0 / X.z();
    // d(image point)/d(camera point) of x = f·X/Z + cx, y = f·Y/Z + cy.
    Eigen::Matrix<double, 2, 3> projection;
    projection << camera.focal * invZ, 0, -camera.focal * X.x() * invZ * invZ,
                  0, camera.focal * invZ, -camera.focal * X.y() * invZ * invZ;
    const Eigen::Matrix<double, 2, 3> projectionR = projection * R;

    const LandmarkBinding& b = bindings[k];
    const bool single = b.vertex[0] == b.vertex[1] || b.weight == 0.0;
    auto blend = [&](auto block) {  // (1-w)·block(v0) + w·block(v1)
      Eigen::Matrix<double, 3, Eigen::Dynamic> result = block(b.vertex[0]);
      if (!single) result = (1.0 - b.weight) * result + b.weight * block(b.vertex[1]);
      return result;
    };
    J.expression.middleRows<2>(2 * k) = projectionR * blend([&](int v) { return expressionBlock(v); });
    if (identityCount > 0)
      J.identity.middleRows<2>(2 * k) = projectionR * blend([&](int v) { return identityBlock(v); });
    J.translation.middleRows<2>(2 * k) = projection;
    // d/dω of exp([ω]×)·R·M + t at ω = 0 is -[R·M]×.
    Eigen::Matrix3d minusSkew;
    minusSkew << 0, rotated.z(), -rotated.y(),
                 -rotated.z(), 0, rotated.x(),
                 rotated.y(), -rotated.x(), 0;
    J.rotation.middleRows<2>(2 * k) = projection * minusSkew;
    J.focal.segment<2>(2 * k) = X.head<2>() * invZ;
  }
  return J;
}

}  // namespace dde::face
