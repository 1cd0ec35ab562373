#include "nodes/fitting/fit_report.h"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace dde::fitting {

Percentiles percentiles(std::vector<double> values) {
  Percentiles result;
  if (values.empty()) return result;
  std::sort(values.begin(), values.end());
  auto at = [&](double fraction) {
    const double position = fraction * (values.size() - 1);
    const auto low = static_cast<std::size_t>(position);
    const auto high = std::min(low + 1, values.size() - 1);
    return values[low] + (position - low) * (values[high] - values[low]);
  };
  result.min = values.front();
  result.max = values.back();
  result.p10 = at(0.1);
  result.median = at(0.5);
  result.p90 = at(0.9);
  result.mean = std::accumulate(values.begin(), values.end(), 0.0) / values.size();
  return result;
}

FitStatistics fitStatistics(const std::vector<FittedFace>& faces) {
  FitStatistics statistics;
  statistics.faces = static_cast<int>(faces.size());
  std::vector<double> pixels, percent, facePercent, focal, distance, focalOverSize, internal, contour;
  for (const auto& face : faces) {
    const double iod = std::max(1e-9, dataset::interOcularDistance(face.points));
    double faceTotal = 0;
    for (int k = 0; k < dataset::kLandmarkCount; ++k) {
      const double d = face.displacement.row(k).norm();
      pixels.push_back(d);
      percent.push_back(100 * d / iod);
      (k < 17 ? contour : internal).push_back(100 * d / iod);
      faceTotal += d;
    }
    facePercent.push_back(100 * faceTotal / dataset::kLandmarkCount / iod);
    focal.push_back(face.focal);
    distance.push_back(face.translation.z());
    const Eigen::Vector2d extent = face.points.colwise().maxCoeff() - face.points.colwise().minCoeff();
    focalOverSize.push_back(face.focal / std::max(1.0, extent.maxCoeff()));
  }
  statistics.residualPixels = percentiles(pixels);
  statistics.residualPercentIod = percentiles(percent);
  statistics.faceMeanPercentIod = percentiles(facePercent);
  statistics.internalPercentIod = percentiles(internal);
  statistics.contourPercentIod = percentiles(contour);
  statistics.focal = percentiles(focal);
  statistics.distance = percentiles(distance);
  statistics.focalOverSize = percentiles(focalOverSize);
  return statistics;
}

std::string describe(const FitStatistics& s) {
  std::string text;
  char line[256];
  auto row = [&](const char* name, const Percentiles& p, const char* unit) {
    std::snprintf(line, sizeof line, "  %-26s mean %8.2f  median %8.2f  p10 %8.2f  p90 %8.2f  min %8.2f  max %8.2f %s\n",
                  name, p.mean, p.median, p.p10, p.p90, p.min, p.max, unit);
    text += line;
  };
  std::snprintf(line, sizeof line, "fits: %d\n", s.faces);
  text += line;
  row("|d_k|", s.residualPixels, "px");
  row("|d_k| / IOD(36-45)", s.residualPercentIod, "%");
  row("  internal points 17-67", s.internalPercentIod, "%");
  row("  contour points 0-16", s.contourPercentIod, "%");
  row("per-face mean |d_k| / IOD", s.faceMeanPercentIod, "%");
  row("focal length f", s.focal, "px");
  row("f / face size", s.focalOverSize, "");
  row("camera distance t_z", s.distance, "cm");
  return text;
}

namespace {

void drawCell(const face::FaceModel& model, const FittedFace& face, cv::Mat cell) {
  cell.setTo(cv::Scalar(64, 64, 64));
  cv::Mat image = cv::imread(face.image.string(), cv::IMREAD_COLOR);
  const int textHeight = 30;
  const int side = cell.cols;
  if (!image.empty()) {
    if (face.mirrored) cv::flip(image, image, 1);
    const double scale = std::min(double(side) / image.cols, double(side - textHeight) / image.rows);
    cv::Mat shown;
    cv::resize(image, shown, cv::Size(), scale, scale, cv::INTER_AREA);
    const cv::Point offset((side - shown.cols) / 2, (side - textHeight - shown.rows) / 2);
    // The mesh: camera-space vertices, projected; triangles painted far to near, shaded by
    // how much they face the camera, then blended over the photo.
    Eigen::Matrix3Xd vertices = model.mesh(face.identity, face.expression);
    Eigen::Matrix3Xd camera = (face.rotation.toRotationMatrix() * vertices).colwise() + face.translation;
    std::vector<cv::Point> projected(camera.cols());
    for (int v = 0; v < camera.cols(); ++v) {
      const double z = std::max(1e-6, camera(2, v));
      projected[v] = cv::Point(cvRound(((face.focal * camera(0, v) / z + face.principalPoint.x()) * scale) * 16),
                               cvRound(((face.focal * camera(1, v) / z + face.principalPoint.y()) * scale) * 16));
    }
    const auto& triangles = model.triangles();
    std::vector<std::pair<double, int>> order;
    order.reserve(triangles.cols());
    for (int t = 0; t < triangles.cols(); ++t)
      order.emplace_back(-(camera(2, triangles(0, t)) + camera(2, triangles(1, t)) + camera(2, triangles(2, t))), t);
    std::sort(order.begin(), order.end());
    cv::Mat overlay = shown.clone();
    for (const auto& [depth, t] : order) {
      const Eigen::Vector3d a = camera.col(triangles(0, t)), b = camera.col(triangles(1, t)), c = camera.col(triangles(2, t));
      const Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
      const Eigen::Vector3d view = ((a + b + c) / 3).normalized();
      const double light = 0.25 + 0.75 * std::abs(normal.dot(view));
      const cv::Point corners[3] = {projected[triangles(0, t)], projected[triangles(1, t)], projected[triangles(2, t)]};
      cv::fillConvexPoly(overlay, corners, 3, cv::Scalar(255 * light, 200 * light, 150 * light), cv::LINE_8, 4);
    }
    cv::addWeighted(overlay, 0.45, shown, 0.55, 0, shown);
    // Labelled landmarks (green) and the fitted mesh's landmarks = labelled − D (red).
    for (int k = 0; k < dataset::kLandmarkCount; ++k) {
      const Eigen::Vector2d labelled = face.points.row(k).transpose();
      const Eigen::Vector2d fitted = labelled - face.displacement.row(k).transpose();
      const cv::Point p(cvRound(labelled.x() * scale), cvRound(labelled.y() * scale));
      const cv::Point q(cvRound(fitted.x() * scale), cvRound(fitted.y() * scale));
      cv::line(shown, p, q, cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
      cv::circle(shown, p, 2, cv::Scalar(0, 220, 0), cv::FILLED, cv::LINE_AA);
      cv::circle(shown, q, 1, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA);
    }
    shown.copyTo(cell(cv::Rect(offset, shown.size())));
  }
  char caption[160];
  const double iod = std::max(1e-9, dataset::interOcularDistance(face.points));
  std::snprintf(caption, sizeof caption, "%s%s", face.name.c_str(), face.mirrored ? " (m)" : "");
  cv::putText(cell, caption, cv::Point(3, side - 18), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  std::snprintf(caption, sizeof caption, "%.2f px %.1f%% IOD  f %.0f", face.meanResidual, 100 * face.meanResidual / iod, face.focal);
  cv::putText(cell, caption, cv::Point(3, side - 5), cv::FONT_HERSHEY_SIMPLEX, 0.35, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

cv::Mat contactSheet(const face::FaceModel& model, const std::vector<FittedFace>& faces, int columns, int cellSize) {
  columns = std::max(1, std::min<int>(columns, std::max<std::size_t>(1, faces.size())));
  const int rows = std::max<int>(1, (static_cast<int>(faces.size()) + columns - 1) / columns);
  cv::Mat sheet(rows * cellSize, columns * cellSize, CV_8UC3, cv::Scalar(32, 32, 32));
  for (std::size_t i = 0; i < faces.size(); ++i) {
    cv::Rect area(static_cast<int>(i % columns) * cellSize, static_cast<int>(i / columns) * cellSize, cellSize, cellSize);
    drawCell(model, faces[i], sheet(area));
  }
  return sheet;
}

}  // namespace dde::fitting
