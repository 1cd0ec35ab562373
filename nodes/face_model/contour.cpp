#include "nodes/face_model/contour.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace dde::face::contour {

namespace {
// Candidate filters, in model-space centimetres. A line is the band of vertices within
// kBandHalfWidth of its plane (about half the jaw's edge length, so each band holds a row of
// vertices), no farther than kReach from the frontal contour point (the silhouette of a
// head turned ±45° moves about 5 cm along the cheek: 7 cm radius × 45°) and whose neutral
// normal, within the plane, is at most kMaxNormalAngle from the frontal silhouette normal
// (vertices facing the camera or the back of the head never become silhouette).
constexpr double kBandHalfWidth = 0.3;
constexpr double kReach = 5.5;
constexpr double kMaxNormalAngle = 75.0 * std::numbers::pi / 180.0;
// At most this far inside the frontal contour (in the frontal image plane): a cheek turned
// 50° away moves its silhouette about 7 cm × (1 - cos 50°) = 2.5 cm inwards, and the lips and
// the nose, which can face sideways too, stay out (they are 3 cm or more inside).
constexpr double kMaxInside = 2.5;
}  // namespace

std::vector<ContourLine> buildLines(const Eigen::Matrix3Xd& neutral, const Eigen::Matrix3Xd& normals,
                                    const std::array<int, kLandmarkCount>& landmarkVertices,
                                    const std::vector<int>& mirrorVertex, int narrowVertexCount) {
  // The frontal jaw line through landmarks 0..8, continued past the chin by mirroring
  // landmarks 7, 6 (so the chin's tangent is horizontal by symmetry).
  std::vector<Eigen::Vector3d> reference;
  for (int k = 0; k <= 8; ++k) reference.push_back(neutral.col(landmarkVertices[k]));
  for (int k = 7; k >= 6; --k) {
    Eigen::Vector3d mirrored = neutral.col(landmarkVertices[k]);
    mirrored.x() = -mirrored.x();
    reference.push_back(mirrored);
  }
  auto at = [&](double s) {  // s in landmark units: 0 = landmark 0, 8 = chin, 10 = mirror of 6
    s = std::clamp(s, 0.0, static_cast<double>(reference.size() - 1));
    const int i = std::min(static_cast<int>(s), static_cast<int>(reference.size()) - 2);
    const double frac = s - i;
    return Eigen::Vector3d((1 - frac) * reference[i] + frac * reference[i + 1]);
  };
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (int v : landmarkVertices) centroid += neutral.col(v).head<2>();
  centroid /= kLandmarkCount;
  // A point inside the head (ICT's origin lies behind the nose, between the ears) at the
  // height of the landmarks' centre, from which the face surface is star-shaped.
  const Eigen::Vector3d headCentre(0, centroid.y(), 0);

  std::vector<ContourLine> right;
  for (int k = 0; k <= kLinesPerSide; ++k) {
    const double s = static_cast<double>(k) / kLinesPerGap;
    const Eigen::Vector3d centre = at(s);
    Eigen::Vector2d tangent = (at(s + 0.5) - at(s - 0.5)).head<2>().normalized();
    if (k == kLinesPerSide) tangent = Eigen::Vector2d(1, 0);
    Eigen::Vector2d outward(tangent.y(), -tangent.x());
    if (outward.dot(centre.head<2>() - centroid) < 0) outward = -outward;
    const Eigen::Vector3d planeNormal(tangent.x(), tangent.y(), 0);
    const Eigen::Vector3d out3(outward.x(), outward.y(), 0);

    std::vector<std::pair<double, int>> members;  // (position angle, vertex)
    for (int v = 0; v < narrowVertexCount; ++v) {
      const Eigen::Vector3d offset = neutral.col(v) - centre;
      if (std::abs(offset.dot(planeNormal)) > kBandHalfWidth || offset.norm() > kReach ||
          offset.dot(out3) < -kMaxInside)
        continue;
      const double a = normals.col(v).dot(out3), b = normals.col(v).z();
      if (a <= 0 || std::abs(std::atan2(b, a)) > kMaxNormalAngle) continue;
      // Order along the surface: the angle of the vertex seen from the head's centre, from
      // the front of the face (towards the camera, -z) outwards and on to the back.
      const Eigen::Vector3d fromCentre = neutral.col(v) - headCentre;
      members.emplace_back(std::atan2(fromCentre.dot(out3), -fromCentre.z()), v);
    }
    std::sort(members.begin(), members.end());
    ContourLine line;
    for (const auto& [angle, v] : members) line.vertices.push_back(v);
    right.push_back(std::move(line));
  }

  std::vector<ContourLine> lines = right;
  for (int k = kLinesPerSide - 1; k >= 0; --k) {
    ContourLine mirrored;
    for (int v : right[k].vertices) mirrored.vertices.push_back(mirrorVertex[v]);
    lines.push_back(std::move(mirrored));
  }
  return lines;
}

int silhouetteIndex(const std::vector<double>& cosines) {
  int best = 0;
  for (int i = 0; i < static_cast<int>(cosines.size()); ++i) {
    if (std::abs(cosines[i]) < std::abs(cosines[best])) best = i;
    if (cosines[i] > 0) break;  // first back-facing vertex: the front-facing region ends here
  }
  return best;
}

std::vector<double> arcFractions(const Eigen::Matrix2Xd& projected) {
  // Arc length along the curve smoothed by a 1-2-1 filter: neighbouring lines may pick
  // vertices at slightly different depths, and the zig-zag that makes in the image would
  // otherwise lengthen the curve where it happens and shift every later sample.
  const int count = static_cast<int>(projected.cols());
  std::vector<double> arc(count, 0.0);
  auto smoothed = [&](int i) -> Eigen::Vector2d {
    if (i == 0 || i == count - 1) return projected.col(i);
    return 0.25 * (projected.col(i - 1) + 2.0 * projected.col(i) + projected.col(i + 1));
  };
  Eigen::Vector2d previous = count > 0 ? smoothed(0) : Eigen::Vector2d::Zero();
  for (int i = 1; i < count; ++i) {
    const Eigen::Vector2d current = smoothed(i);
    arc[i] = arc[i - 1] + (current - previous).norm();
    previous = current;
  }
  const double total = count > 0 ? arc.back() : 0.0;
  for (double& a : arc) a = total > 0 ? a / total : 0.0;
  return arc;
}

void sampleCurve(const Eigen::Matrix2Xd& projected, const std::vector<int>& chosenVertices,
                 const std::array<double, kContourLandmarkCount>& fractions,
                 LandmarkBindings& bindings) {
  const std::vector<double> arc = arcFractions(projected);
  const int last = static_cast<int>(arc.size()) - 1;
  int segment = 0;
  for (int k = 0; k < kContourLandmarkCount; ++k) {
    const double target = std::clamp(fractions[k], 0.0, 1.0);
    // Fractions increase with k, so the segment search only moves forward.
    while (segment < last - 1 && arc[segment + 1] < target) ++segment;
    const double length = arc[segment + 1] - arc[segment];
    const double weight = length > 0 ? std::clamp((target - arc[segment]) / length, 0.0, 1.0) : 0.0;
    bindings[k] = {{chosenVertices[segment], chosenVertices[segment + 1]}, weight};
  }
}

}  // namespace dde::face::contour
