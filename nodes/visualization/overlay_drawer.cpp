#include "nodes/visualization/overlay_drawer.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>
#include <opencv2/imgproc.hpp>

#include "nodes/types/finite_face.h"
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

// The panel at scale 1: a margin, 8 bars and the fps, one row each; names, bars, values.
constexpr int kMargin = 8, kRow = 18, kNameWidth = 150, kBarWidth = 100, kValueWidth = 50;
constexpr int kPanelWidth = kMargin + kNameWidth + kBarWidth + kValueWidth;
constexpr int kPanelHeight = kMargin + (OverlayDrawer::kBarCount + 1) * kRow + 4;
const cv::Scalar kStrip(35, 35, 35);  // the strip beside the frame

// TRACKS with every non-finite number replaced by its neutral value.
tracking::FaceTracks finiteCopy(const tracking::FaceTracks& tracks) {
  tracking::FaceTracks safe = tracks;
  tracking::FiniteFaces().apply(safe);
  return safe;
}

}  // namespace

OverlayDrawer::OverlayDrawer(const face::FaceModel& model, PanelPlacement placement)
    : model_(&model), placement_(placement), arkit_(model.expressionNames()) {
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

double OverlayDrawer::panelScale(cv::Size frame) const {
  // Beside: readable on a small frame (the canvas grows), as tall as the frame at most.
  // Away: at most 45% of the frame's width and height, to leave room for the faces.
  if (placement_ == PanelPlacement::Beside)
    return std::min(std::clamp(frame.height / 400.0, 0.6, 2.0), frame.height / double(kPanelHeight));
  return std::min({frame.width * 0.45 / kPanelWidth, frame.height * 0.45 / kPanelHeight, 2.0});
}

cv::Size OverlayDrawer::canvasSize(cv::Size frame) const {
  if (placement_ == PanelPlacement::Away) return frame;
  return {frame.width + static_cast<int>(std::lround(kPanelWidth * panelScale(frame))), frame.height};
}

cv::Rect OverlayDrawer::faceBox(const tracking::FaceTrack& track, cv::Size frame) const {
  const Eigen::Vector2d low = track.landmarks.colwise().minCoeff().transpose();
  const Eigen::Vector2d high = track.landmarks.colwise().maxCoeff().transpose();
  const double labelTop = std::max(12.0, low.y() - 10) - 14;  // the id's text above the landmarks
  cv::Rect2d box(cv::Point2d(low.x(), std::min(low.y(), labelTop)), cv::Point2d(std::max(high.x(), low.x() + 40), high.y()));
  if (track.focal > 0 && track.translation.z() > 0) {
    const Eigen::Matrix2Xf mesh = projectedMesh(track, frame);
    if (mesh.allFinite()) {
      const cv::Rect2d meshBox(cv::Point2d(mesh.row(0).minCoeff(), mesh.row(1).minCoeff()),
                               cv::Point2d(mesh.row(0).maxCoeff(), mesh.row(1).maxCoeff()));
      box |= meshBox;
    }
  }
  const double growX = 0.1 * box.width, growY = 0.1 * box.height;
  const cv::Rect grown(cv::Point(static_cast<int>(std::floor(box.x - growX)), static_cast<int>(std::floor(box.y - growY))),
                       cv::Point(static_cast<int>(std::ceil(box.br().x + growX)), static_cast<int>(std::ceil(box.br().y + growY))));
  return grown & cv::Rect(0, 0, frame.width, frame.height);
}

cv::Rect OverlayDrawer::panelRect(cv::Size frame, const tracking::FaceTracks& tracks) const {
  const double scale = panelScale(frame);
  auto sized = [&](double s) {
    return cv::Size(static_cast<int>(std::lround(kPanelWidth * s)),
                    std::min(frame.height, static_cast<int>(std::lround(kPanelHeight * s))));
  };
  if (placement_ == PanelPlacement::Beside) return {cv::Point(frame.width, 0), sized(scale)};
  // Away: in each corner the largest panel down to half that scale that meets no face; the
  // corner whose panel is largest (the first of equals).
  std::vector<cv::Rect> faces;
  for (const tracking::FaceTrack& track : tracks.faces) faces.push_back(faceBox(track, frame));
  auto at = [&](int corner, cv::Size size) {
    return cv::Rect(cv::Point(corner % 2 ? frame.width - size.width : 0, corner / 2 ? frame.height - size.height : 0), size);
  };
  cv::Rect best;
  for (int corner = 0; corner < 4; ++corner)
    for (double s = scale; s >= 0.5 * scale && s * kPanelWidth > best.width; s -= 0.05 * scale) {
      const cv::Rect panel = at(corner, sized(s));
      if (std::none_of(faces.begin(), faces.end(), [&](const cv::Rect& face) { return (panel & face).area() > 0; })) {
        best = panel;
        break;
      }
    }
  return best;
}

void OverlayDrawer::drawPanel(cv::Mat& image, cv::Rect rect, const tracking::FaceTrack* track, double fps) const {
  cv::Mat panel = image(rect & cv::Rect(0, 0, image.cols, image.rows));  // all drawing stays inside it
  if (placement_ == PanelPlacement::Away) panel *= 0.4;  // darken behind the chart so the text reads on any image
  const double scale = rect.height / double(kPanelHeight);
  auto at = [&](double x, double y) { return cv::Point(static_cast<int>(std::lround(x * scale)), static_cast<int>(std::lround(y * scale))); };
  const double font = 0.4 * scale;
  const int thickness = std::max(1, static_cast<int>(std::lround(scale * 0.8)));
  const cv::Scalar white(255, 255, 255);
  if (track) {
    std::array<int, face::kArkitCount> order;
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + kBarCount, order.end(),
                      [&](int a, int b) { return track->blendshapes[a] > track->blendshapes[b]; });
    for (int i = 0; i < kBarCount; ++i) {
      const int shape = order[i];
      const double weight = std::clamp(track->blendshapes[shape], 0.0, 1.0);
      const double y = kMargin + i * kRow, x = kMargin + kNameWidth;
      cv::putText(panel, std::string(face::arkitNames()[shape]), at(kMargin, y + 12), cv::FONT_HERSHEY_SIMPLEX, font, white,
                  thickness, cv::LINE_AA);
      cv::rectangle(panel, cv::Rect(at(x, y + 3), at(x + kBarWidth, y + kRow - 3)), cv::Scalar(90, 90, 90), cv::FILLED);
      if (weight > 0)
        cv::rectangle(panel, cv::Rect(at(x, y + 3), at(x + weight * kBarWidth, y + kRow - 3)), cv::Scalar(80, 200, 255),
                      cv::FILLED);
      char value[16];
      std::snprintf(value, sizeof value, "%.2f", track->blendshapes[shape]);
      cv::putText(panel, value, at(x + kBarWidth + 6, y + 12), cv::FONT_HERSHEY_SIMPLEX, font, white, thickness, cv::LINE_AA);
    }
  }
  if (fps > 0) {
    char text[32];
    std::snprintf(text, sizeof text, "%.1f fps", fps);
    cv::putText(panel, text, at(kMargin, kMargin + kBarCount * kRow + 13), cv::FONT_HERSHEY_SIMPLEX, 1.25 * font, white,
                thickness, cv::LINE_AA);
  }
}

void OverlayDrawer::drawFace(cv::Mat& image, const tracking::FaceTrack& track) const {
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

void OverlayDrawer::drawFaces(cv::Mat& image, const tracking::FaceTracks& tracks) const {
  for (const tracking::FaceTrack& track : finiteCopy(tracks).faces) drawFace(image, track);
}

void OverlayDrawer::draw(cv::Mat& image, const tracking::FaceTracks& tracks, double fps) const {
  const tracking::FaceTracks safe = finiteCopy(tracks);
  for (const tracking::FaceTrack& track : safe.faces) drawFace(image, track);
  const cv::Rect panel = panelRect(image.size(), safe);
  if (placement_ == PanelPlacement::Beside) {
    cv::Mat canvas(canvasSize(image.size()), CV_8UC3, kStrip);
    image.copyTo(canvas(cv::Rect(0, 0, image.cols, image.rows)));
    image = canvas;
  }
  if (!panel.empty()) drawPanel(image, panel, safe.faces.empty() ? nullptr : &safe.faces.front(), fps);
}

}  // namespace dde::visualization
