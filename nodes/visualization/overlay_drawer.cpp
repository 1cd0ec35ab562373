#include "nodes/visualization/overlay_drawer.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "nodes/visualization/posed_mesh.h"

namespace dde::visualization {

namespace {

face::Camera cameraFor(const tracking::FaceTrack& track, cv::Size size) {
  face::Camera camera;
  camera.focal = track.focal;
  camera.principalPoint = {0.5 * (size.width - 1), 0.5 * (size.height - 1)};
  return camera;
}

cv::Point2f project(const Eigen::Vector3f& p, const face::Camera& camera) {
  return {static_cast<float>(camera.focal * p.x() / p.z() + camera.principalPoint.x()),
          static_cast<float>(camera.focal * p.y() / p.z() + camera.principalPoint.y())};
}

Eigen::Matrix3Xf cameraMesh(const face::FaceModel& model, const face::ArkitMapping& arkit,
                            const tracking::FaceTrack& track) {
  return transformed(meanIdentityMesh(model, arkit.fromArkit(track.blendshapes)),
                     track.rotation.cast<float>().normalized(), track.translation.cast<float>());
}

constexpr float kAxisLength = 5.0f;  // cm: about the nose-to-cheek distance
constexpr int kNoseTipLandmark = 30;

}  // namespace

OverlayDrawer::OverlayDrawer(const face::FaceModel& model)
    : model_(&model), arkit_(model.expressionNames()) {
  std::map<std::pair<int, int>, int> index;
  const Eigen::Matrix3Xi& triangles = model.triangles();
  for (int t = 0; t < triangles.cols(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const int a = triangles(k, t), b = triangles((k + 1) % 3, t);
      const auto key = std::minmax(a, b);
      const auto [it, added] = index.try_emplace({key.first, key.second}, static_cast<int>(edges_.size()));
      if (added) edges_.push_back({key.first, key.second, {t, -1}});
      else edges_[it->second].triangles[1] = t;
    }
  }
}

Eigen::Matrix2Xf OverlayDrawer::projectedMesh(const tracking::FaceTrack& track, cv::Size size) const {
  const Eigen::Matrix3Xf points = cameraMesh(*model_, arkit_, track);
  const face::Camera camera = cameraFor(track, size);
  Eigen::Matrix2Xf image(2, points.cols());
  for (Eigen::Index v = 0; v < points.cols(); ++v) {
    const cv::Point2f p = project(points.col(v), camera);
    image.col(v) << p.x, p.y;
  }
  return image;
}

void OverlayDrawer::drawWireframe(cv::Mat& image, const tracking::FaceTrack& track) const {
  const Eigen::Matrix3Xf points = cameraMesh(*model_, arkit_, track);
  if ((points.row(2).array() <= 1.0f).any()) return;  // part of the face behind the camera
  const face::Camera camera = cameraFor(track, image.size());
  std::vector<cv::Point> screen(points.cols());
  for (Eigen::Index v = 0; v < points.cols(); ++v) screen[v] = project(points.col(v), camera);
  // A triangle faces the camera when its outward normal points against the view ray.
  const Eigen::Matrix3Xi& triangles = model_->triangles();
  std::vector<char> facing(triangles.cols());
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    const Eigen::Vector3f a = points.col(triangles(0, t));
    const Eigen::Vector3f n = (points.col(triangles(1, t)) - a).cross(points.col(triangles(2, t)) - a);
    facing[t] = n.dot(a) < 0;
  }
  cv::Rect box = cv::boundingRect(screen) & cv::Rect(0, 0, image.cols, image.rows);
  if (box.empty()) return;
  // Draw on a copy of the face's region and blend it back: the face stays visible under it.
  cv::Mat region = image(box);
  cv::Mat layer = region.clone();
  const cv::Point offset = box.tl();
  for (const Edge& edge : edges_) {
    const bool visible = facing[edge.triangles[0]] || (edge.triangles[1] >= 0 && facing[edge.triangles[1]]);
    if (visible) cv::line(layer, screen[edge.a] - offset, screen[edge.b] - offset, cv::Scalar(255, 200, 80), 1, cv::LINE_8);
  }
  cv::addWeighted(layer, 0.5, region, 0.5, 0, region);
}

void OverlayDrawer::drawAxes(cv::Mat& image, const tracking::FaceTrack& track) const {
  const Eigen::VectorXd e = arkit_.fromArkit(track.blendshapes);
  const int nose = model_->landmarkVertices()[kNoseTipLandmark];
  const Eigen::Vector3f origin = model_->vertex(nose, {}, e).cast<float>();
  const Eigen::Matrix3f rotation = track.rotation.cast<float>().normalized().toRotationMatrix();
  const Eigen::Vector3f t = track.translation.cast<float>();
  const face::Camera camera = cameraFor(track, image.size());
  const Eigen::Vector3f start = rotation * origin + t;
  const Eigen::Vector3f axes[3] = {Eigen::Vector3f::UnitX(), Eigen::Vector3f::UnitY(), -Eigen::Vector3f::UnitZ()};
  const cv::Scalar colours[3] = {{0, 0, 255}, {0, 255, 0}, {255, 0, 0}};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3f end = start + kAxisLength * (rotation * axes[k]);
    if (start.z() <= 1 || end.z() <= 1) continue;
    cv::arrowedLine(image, project(start, camera), project(end, camera), colours[k], 2, cv::LINE_AA, 0, 0.15);
  }
}

void OverlayDrawer::drawBlendshapeBars(cv::Mat& image, const tracking::FaceTrack& track) const {
  std::array<int, face::kArkitCount> order;
  std::iota(order.begin(), order.end(), 0);
  std::partial_sort(order.begin(), order.begin() + kBarCount, order.end(),
                    [&](int a, int b) { return track.blendshapes[a] > track.blendshapes[b]; });
  constexpr int kLeft = 8, kTop = 8, kRow = 18, kNameWidth = 150, kBarWidth = 100;
  cv::Mat panel = image(cv::Rect(0, 0, std::min(image.cols, kLeft + kNameWidth + kBarWidth + 50),
                                 std::min(image.rows, kTop + kBarCount * kRow + 4)));
  panel *= 0.4;  // darken behind the chart so the text reads on any image
  for (int i = 0; i < kBarCount; ++i) {
    const int shape = order[i];
    const double weight = std::clamp(track.blendshapes[shape], 0.0, 1.0);
    const int y = kTop + i * kRow;
    cv::putText(image, std::string(face::arkitNames()[shape]), {kLeft, y + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    const int x = kLeft + kNameWidth;
    cv::rectangle(image, cv::Rect(x, y + 3, kBarWidth, kRow - 6), cv::Scalar(90, 90, 90), cv::FILLED);
    cv::rectangle(image, cv::Rect(x, y + 3, static_cast<int>(weight * kBarWidth), kRow - 6), cv::Scalar(80, 200, 255), cv::FILLED);
    char value[16];
    std::snprintf(value, sizeof value, "%.2f", track.blendshapes[shape]);
    cv::putText(image, value, {x + kBarWidth + 6, y + 12}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

void OverlayDrawer::draw(cv::Mat& image, const tracking::FaceTracks& tracks, double fps) const {
  for (const tracking::FaceTrack& track : tracks.faces) {
    if (track.focal > 0 && track.translation.z() > 0) {
      drawWireframe(image, track);
      drawAxes(image, track);
    }
    for (int k = 0; k < tracking::kLandmarkCount; ++k)
      cv::circle(image, cv::Point2d(track.landmarks(k, 0), track.landmarks(k, 1)), 2, cv::Scalar(0, 255, 0), cv::FILLED, cv::LINE_AA);
    const Eigen::Vector2d top = track.landmarks.colwise().minCoeff().transpose();
    cv::putText(image, "id " + std::to_string(track.id), cv::Point2d(top.x(), std::max(12.0, top.y() - 10)),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  if (!tracks.faces.empty()) drawBlendshapeBars(image, tracks.faces.front());
  if (fps > 0) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f fps", fps);
    cv::putText(image, text, {image.cols - 100, 20}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
}

}  // namespace dde::visualization
