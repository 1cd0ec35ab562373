#include "nodes/visualization/avatar_renderer.h"

#include "nodes/visualization/posed_mesh.h"

namespace dde::visualization {

namespace {
// Share of the image height the head's bounding sphere spans: a margin around the head.
constexpr float kHeadShareOfHeight = 0.9f;
}  // namespace

AvatarRenderer::AvatarRenderer(const face::FaceModel& model)
    : model_(&model), arkit_(model.expressionNames()) {
  const Eigen::Matrix3Xf& neutral = model.neutral();
  centre_ = 0.5f * (neutral.rowwise().minCoeff() + neutral.rowwise().maxCoeff());
  radius_ = (neutral.colwise() - centre_).colwise().norm().maxCoeff();
}

AvatarRenderer::View AvatarRenderer::view(const tracking::FaceTrack& track, cv::Size size) const {
  View result;
  result.camera.focal = 2.0 * size.height;
  result.camera.principalPoint = {0.5 * (size.width - 1), 0.5 * (size.height - 1)};
  // Distance at which the bounding sphere spans kHeadShareOfHeight of the height.
  const float distance =
      static_cast<float>(result.camera.focal) * 2 * radius_ / (kHeadShareOfHeight * size.height);
  const Eigen::Matrix3Xf model = meanIdentityMesh(*model_, arkit_.fromArkit(track.blendshapes));
  const Eigen::Quaternionf rotation = track.rotation.cast<float>().normalized();
  result.points = transformed(model.colwise() - centre_, rotation, Eigen::Vector3f(0, 0, distance));
  return result;
}

void AvatarRenderer::render(const tracking::FaceTrack* track, Rasterizer& rasterizer,
                            const cv::Vec3b& background) const {
  rasterizer.clear(background);
  if (!track) return;
  const View posed = view(*track, rasterizer.image().size());
  rasterizer.draw(posed.points, vertexNormals(posed.points, model_->triangles()),
                  model_->triangles(), posed.camera, material_);
}

}  // namespace dde::visualization
