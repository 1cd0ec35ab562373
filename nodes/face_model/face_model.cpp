#include "nodes/face_model/face_model.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <tuple>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <unordered_map>

#include "framework/paths.h"
#include "nodes/face_model/contour.h"
#include "framework/shared_file.h"
#include "nodes/face_model/ict_folder.h"
#include "nodes/face_model/landmarks.h"

namespace dde::face {

std::filesystem::path defaultModelPath() {
  if (const char* fromEnv = std::getenv("DDE_FACE_MODEL"); fromEnv && *fromEnv) return fromEnv;
  // The one installed next to libdde (share/dde/face_model.ddem), else the build's.
  const auto installed = dde::findResource("face_model.ddem");
  return installed.is_absolute() ? installed : std::filesystem::path(DDE_FACE_MODEL_DEFAULT_PATH);
}

std::filesystem::path defaultIctFolder() { return dde::dataDir() / "ict-face-model"; }

std::shared_ptr<const FaceModel> sharedFaceModel(const std::filesystem::path& path) {
  return sharedFile<FaceModel>(path.empty() ? defaultModelPath() : path, &FaceModel::load);
}

int FaceModel::expressionIndex(const std::string& name) const {
  const auto it = std::find(expressionNames_.begin(), expressionNames_.end(), name);
  return it == expressionNames_.end() ? -1 : static_cast<int>(it - expressionNames_.begin());
}

namespace {

// ICT space -> model space: 180° about x (see face_model.h, "Coordinates").
Eigen::Matrix3Xd toModelSpace(const Eigen::Matrix3Xd& ict) {
  Eigen::Matrix3Xd model = ict;
  model.row(1) *= -1.0;
  model.row(2) *= -1.0;
  return model;
}

// Area-weighted (unnormalised) vertex normals: the sum of the incident triangles' cross
// products.
Eigen::Matrix3Xd rawNormals(const Eigen::Matrix3Xd& vertices, const Eigen::Matrix3Xi& triangles) {
  Eigen::Matrix3Xd normals = Eigen::Matrix3Xd::Zero(3, vertices.cols());
  for (Eigen::Index t = 0; t < triangles.cols(); ++t) {
    const Eigen::Vector3d a = vertices.col(triangles(0, t)), b = vertices.col(triangles(1, t)),
                          c = vertices.col(triangles(2, t));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) normals.col(triangles(k, t)) += n;
  }
  return normals;
}

// For each vertex the vertex nearest to its mirror image (x -> -x), found on a grid.
std::vector<int> mirrorMap(const Eigen::Matrix3Xd& vertices) {
  constexpr double cell = 0.5;  // cm; ICT's face vertices are 0.2-1 cm apart
  auto key = [&](const Eigen::Vector3d& p, int dx, int dy, int dz) {
    const auto q = [&](double v, int d) { return static_cast<std::int64_t>(std::floor(v / cell)) + d; };
    return (q(p.x(), dx) * 73856093) ^ (q(p.y(), dy) * 19349663) ^ (q(p.z(), dz) * 83492791);
  };
  std::unordered_multimap<std::int64_t, int> grid;
  for (Eigen::Index v = 0; v < vertices.cols(); ++v) grid.emplace(key(vertices.col(v), 0, 0, 0), v);
  std::vector<int> mirror(vertices.cols());
  for (Eigen::Index v = 0; v < vertices.cols(); ++v) {
    Eigen::Vector3d target = vertices.col(v);
    target.x() = -target.x();
    int best = static_cast<int>(v);
    double bestDistance = std::numeric_limits<double>::infinity();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto [first, last] = grid.equal_range(key(target, dx, dy, dz));
          for (auto it = first; it != last; ++it) {
            const double d = (vertices.col(it->second) - target).squaredNorm();
            if (d < bestDistance) bestDistance = d, best = it->second;
          }
        }
    mirror[v] = best;
  }
  return mirror;
}

// Centre and radius of the sphere through the columns of points (linear least squares:
// |p|² = 2 c·p + (r² - |c|²)).
std::pair<Eigen::Vector3d, double> fitSphere(const Eigen::Matrix3Xd& points) {
  Eigen::MatrixXd a(points.cols(), 4);
  Eigen::VectorXd b(points.cols());
  for (Eigen::Index k = 0; k < points.cols(); ++k) {
    a.row(k) << 2 * points.col(k).transpose(), 1.0;
    b[k] = points.col(k).squaredNorm();
  }
  const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
  const Eigen::Vector3d centre = x.head<3>();
  return {centre, std::sqrt(std::max(0.0, x[3] + centre.squaredNorm()))};
}

// The unit direction from centre to the mean of the share of points farthest from it: the
// cornea's apex of an eyeball shell.
Eigen::Vector3d corneaDirection(const Eigen::Matrix3Xd& points, const Eigen::Vector3d& centre, double share) {
  std::vector<std::pair<double, int>> byDistance;
  for (Eigen::Index k = 0; k < points.cols(); ++k)
    byDistance.emplace_back(-(points.col(k) - centre).norm(), static_cast<int>(k));
  const auto count = std::max<std::size_t>(1, static_cast<std::size_t>(share * byDistance.size()));
  std::partial_sort(byDistance.begin(), byDistance.begin() + count, byDistance.end());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < count; ++k) sum += (points.col(byDistance[k].second) - centre).normalized();
  return sum.normalized();
}

// One eyeball shell of the neutral mesh (model space): its vertices, triangles wound
// outwards, and the centre and radius of the sclera, the shell without its cornea bulge.
Eyeball eyeballFrom(const Eigen::Matrix3Xd& neutral, const std::vector<std::vector<int>>& polygons,
                    const ict::EyeballPart& part) {
  using namespace ict;
  Eyeball eye;
  const Eigen::Matrix3Xd points = neutral.middleCols(part.firstVertex, kEyeballVertexCount);
  eye.vertices = points.cast<float>();
  // First guess over the whole shell, then refit to the vertices well away from the cornea.
  Eigen::Vector3d centre;
  double radius = 0;
  std::tie(centre, radius) = fitSphere(points);
  Eigen::Vector3d forward = corneaDirection(points, centre, 0.1);
  std::vector<int> sclera;
  for (int k = 0; k < kEyeballVertexCount; ++k)
    if ((points.col(k) - centre).normalized().dot(forward) < std::cos(45.0 * std::numbers::pi / 180)) sclera.push_back(k);
  std::tie(centre, radius) = fitSphere(points(Eigen::all, sclera));
  forward = corneaDirection(points, centre, 0.05);
  eye.centre = centre.cast<float>();
  eye.forward = forward.cast<float>();
  eye.radius = static_cast<float>(radius);
  std::vector<Eigen::Vector3i> triangles;
  for (int p = 0; p < kEyeballPolygonCount; ++p) {
    const auto& polygon = polygons[part.firstPolygon + p];
    for (int v : polygon)
      if (v < part.firstVertex || v >= part.firstVertex + kEyeballVertexCount)
        throw ModelError("an eyeball polygon of the ICT neutral mesh uses vertex " + std::to_string(v) +
                         " outside its eyeball (unexpected topology).");
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      Eigen::Vector3i t(polygon[0] - part.firstVertex, polygon[k] - part.firstVertex, polygon[k + 1] - part.firstVertex);
      const Eigen::Vector3d a = points.col(t[0]), b = points.col(t[1]), c = points.col(t[2]);
      if ((b - a).cross(c - a).dot((a + b + c) / 3 - centre) < 0) std::swap(t[1], t[2]);
      triangles.push_back(t);
    }
  }
  eye.triangles.resize(3, static_cast<Eigen::Index>(triangles.size()));
  for (std::size_t t = 0; t < triangles.size(); ++t) eye.triangles.col(t) = triangles[t];
  return eye;
}

}  // namespace

Eigen::Matrix3d eyeRotation(double yaw, double pitch) {
  return (Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-pitch, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Vector3f FaceModel::eyeballCentre(EyeSide side, const Eigen::VectorXd& u) const {
  checkSizes(u, {});
  const Eyeball& eye = eyeball(side);
  Eigen::Vector3f centre = eye.centre;
  if (u.size() > 0) centre += eye.identityShift * u.cast<float>();
  return centre;
}

Eigen::Matrix3Xf FaceModel::eyeballMesh(EyeSide side, const Eigen::VectorXd& u, double yaw, double pitch) const {
  const Eyeball& eye = eyeball(side);
  const Eigen::Matrix3f rotation = eyeRotation(yaw, pitch).cast<float>();
  return (rotation * (eye.vertices.colwise() - eye.centre)).colwise() + eyeballCentre(side, u);
}

FaceModel FaceModel::build(const std::filesystem::path& ictFolder, int identityCount,
                           const Progress& progress) {
  using namespace ict;
  if (identityCount < 1 || identityCount > kMaxIdentityCount)
    throw ModelError("the identity count must be between 1 and " +
                     std::to_string(kMaxIdentityCount) + ", not " + std::to_string(identityCount) + ".");
  if (!std::filesystem::is_directory(ictFolder))
    throw ModelError("ICT-FaceKit folder '" + ictFolder.string() + "' does not exist.");
  const VertexIndices indices = readVertexIndices(ictFolder / "vertex_indices.json");
  if (static_cast<int>(indices.expressions.size()) != kExpressionCount)
    throw ModelError("'" + (ictFolder / "vertex_indices.json").string() + "' lists " +
                     std::to_string(indices.expressions.size()) + " expressions, expected " +
                     std::to_string(kExpressionCount) + ".");
  if (static_cast<int>(indices.landmarkVertices.size()) != kLandmarkCount)
    throw ModelError("'" + (ictFolder / "vertex_indices.json").string() + "' lists " +
                     std::to_string(indices.landmarkVertices.size()) + " landmark vertices, expected 68.");

  // Every identity file is read (for the variance figure); the first identityCount are kept.
  int availableIdentities = 0;
  while (availableIdentities < kMaxIdentityCount &&
         std::filesystem::exists(ictFolder / identityFileName(availableIdentities)))
    ++availableIdentities;
  if (availableIdentities < identityCount)
    throw ModelError("ICT-FaceKit folder '" + ictFolder.string() + "' has " +
                     std::to_string(availableIdentities) + " identity files, " +
                     std::to_string(identityCount) + " asked for.");
  const int total = 1 + kExpressionCount + availableIdentities;
  int done = 0;
  auto step = [&] {
    if (progress) progress(++done, total);
  };

  FaceModel model;
  // The face area and, further on in the same file, the eyeball shells.
  const ObjGeometry neutral = readObj(ictFolder / "generic_neutral_mesh.obj", kEyeballVertexEnd, kEyeballPolygonEnd);
  step();
  const Eigen::Matrix3Xd neutralAll = toModelSpace(neutral.vertices);
  model.neutral_ = neutralAll.leftCols(kFaceVertexCount).cast<float>();
  std::vector<Eigen::Vector3i> triangles;
  for (int p = 0; p < kFacePolygonCount; ++p) {
    const auto& polygon = neutral.polygons[p];
    for (int v : polygon)
      if (v < 0 || v >= kFaceVertexCount)
        throw ModelError("'" + (ictFolder / "generic_neutral_mesh.obj").string() +
                         "': a face-area polygon uses vertex " + std::to_string(v) +
                         " outside the face area.");
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)  // fan split; ICT's quads are convex
      triangles.emplace_back(polygon[0], polygon[k], polygon[k + 1]);
  }
  model.triangles_.resize(3, static_cast<Eigen::Index>(triangles.size()));
  for (std::size_t t = 0; t < triangles.size(); ++t) model.triangles_.col(t) = triangles[t];

  const Eigen::Matrix3Xd neutralModel = neutralAll.leftCols(kFaceVertexCount);
  // The shape's deltas of the first vertexCount vertices (3·vertexCount rows).
  auto readDelta = [&](const std::string& fileName, int vertexCount = kFaceVertexCount) {
    const auto file = ictFolder / fileName;
    const ObjGeometry shape = readObj(file, vertexCount, 0);
    if (shape.totalVertexCount != neutral.totalVertexCount)
      throw ModelError("OBJ file '" + file.string() + "' has " + std::to_string(shape.totalVertexCount) +
                       " vertices, but the neutral mesh has " + std::to_string(neutral.totalVertexCount) + ".");
    step();
    const Eigen::Matrix3Xd delta = toModelSpace(shape.vertices) - neutralAll.leftCols(vertexCount);
    return Eigen::VectorXd(delta.reshaped());
  };

  model.expressionNames_ = indices.expressions;
  model.expressionBasis_.resize(3 * kFaceVertexCount, kExpressionCount);
  for (int j = 0; j < kExpressionCount; ++j)
    model.expressionBasis_.col(j) = readDelta(indices.expressions[j] + ".obj").cast<float>();

  for (int k = 0; k < kLandmarkCount; ++k) {
    const int v = indices.landmarkVertices[k];
    if (v < 0 || v >= kNarrowFaceVertexCount)
      throw ModelError("'" + (ictFolder / "vertex_indices.json").string() + "': landmark vertex " +
                       std::to_string(v) + " is outside the narrow face area.");
    model.landmarkVertices_[k] = v;
  }

  for (int side = 0; side < 2; ++side) {
    model.eyeballs_[side] = eyeballFrom(neutralAll, neutral.polygons, kEyeballParts[side]);
    model.eyeballs_[side].identityShift.resize(3, identityCount);
  }
  model.identityBasis_.resize(3 * kFaceVertexCount, identityCount);
  std::vector<double> landmarkVariance;
  for (int i = 0; i < availableIdentities; ++i) {
    const Eigen::VectorXd all = readDelta(identityFileName(i), kEyeballVertexEnd);
    const auto delta = all.head(3 * kFaceVertexCount);
    if (i < identityCount) {
      model.identityBasis_.col(i) = delta.cast<float>();
      for (int side = 0; side < 2; ++side)
        model.eyeballs_[side].identityShift.col(i) =
            all.segment(3 * kEyeballParts[side].firstVertex, 3 * kEyeballVertexCount)
                .reshaped(3, kEyeballVertexCount).rowwise().mean().cast<float>();
    }
    // u_i ~ N(0,1): mode i adds |I_i|² (restricted to the landmarks) to the total variance.
    double variance = 0;
    for (int v : model.landmarkVertices_) variance += delta.segment<3>(3 * v).squaredNorm();
    landmarkVariance.push_back(variance);
  }
  double totalVariance = 0;
  for (double v : landmarkVariance) totalVariance += v;
  double cumulative = 0;
  for (double v : landmarkVariance)
    model.landmarkVarianceExplained_.push_back((cumulative += v) / totalVariance);

  // Normals point out of the face: flip the winding if ICT's points inwards.
  Eigen::Matrix3Xd normals = model.vertexNormals(neutralModel);
  if (normals(2, model.landmarkVertices_[30]) > 0) {  // nose tip must face the camera (-z)
    model.triangles_.row(1).swap(model.triangles_.row(2));
    normals = -normals;
  }
  model.mirrorVertex_ = mirrorMap(neutralModel);
  model.contourLines_ = contour::buildLines(neutralModel, normals, model.landmarkVertices_,
                                            model.mirrorVertex_, kNarrowFaceVertexCount);
  for (std::size_t l = 0; l < model.contourLines_.size(); ++l)
    if (model.contourLines_[l].vertices.empty())
      throw ModelError("ICT-FaceKit folder '" + ictFolder.string() + "': contour line " +
                       std::to_string(l) + " found no candidate vertices (unexpected topology).");
  model.prepareLandmarkData();
  model.measureContourFractions();
  return model;
}

std::string FaceModel::identityFileName(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "identity%03d.obj", index);
  return name;
}

void FaceModel::measureContourFractions() {
  // Frontal neutral at a typical webcam distance; landmark k's fraction is where the
  // silhouette passes its line, symmetrised between the two sides.
  LandmarkEvaluator evaluator(*this);
  RigidPose frontal;
  Camera camera;
  std::vector<int> chosen;
  const Eigen::Matrix2Xd curve = evaluator.silhouetteCurve({}, frontal, camera, chosen);
  const std::vector<double> arc = contour::arcFractions(curve);
  std::array<double, kContourLandmarkCount> measured{};
  for (int k = 0; k < kContourLandmarkCount; ++k) measured[k] = arc[contour::lineOfLandmark(k)];
  for (int k = 0; k < kContourLandmarkCount; ++k)
    contourFractions_[k] = 0.5 * (measured[k] + 1.0 - measured[kContourLandmarkCount - 1 - k]);
  std::sort(contourFractions_.begin(), contourFractions_.end());
}

void FaceModel::setLandmarkOffsets(const Eigen::Matrix3Xd& offsets) {
  if (offsets.cols() != kLandmarkCount || !offsets.allFinite())
    throw ModelError("landmark offsets: expected 68 finite 3D offsets, got " + std::to_string(offsets.cols()));
  if (!offsets.leftCols<kContourLandmarkCount>().isZero(0))
    throw ModelError("landmark offsets: the contour landmarks 0-16 slide along the silhouette and take none");
  landmarkOffsets_ = offsets;
}

void FaceModel::prepareLandmarkData() {
  // The landmark fits' view of the expressions (landmark_expressions.h).
  landmarkExpressionBounds_ = Eigen::VectorXd::Ones(expressionCount());
  for (int j = 0; j < expressionCount(); ++j)
    if (expressionNames_[j].starts_with("eyeLook") || expressionNames_[j].starts_with("cheekPuff"))
      landmarkExpressionBounds_[j] = 0;
  expressionLandmarkMotion_ = Eigen::VectorXd::Zero(expressionCount());
  Eigen::Matrix2Xd frontal(2, kLandmarkCount);
  for (int k = 0; k < kLandmarkCount; ++k) {
    const int vertex = landmarkVertices_[k];
    frontal.col(k) = neutral_.col(vertex).head<2>().cast<double>();
    for (int axis = 0; axis < 2; ++axis)
      expressionLandmarkMotion_ += expressionBasis_.row(3 * vertex + axis).transpose().cast<double>().cwiseAbs2();
  }
  expressionLandmarkMotion_ = expressionLandmarkMotion_.cwiseSqrt();
  frontalLandmarkSize_ = (frontal.rowwise().maxCoeff() - frontal.rowwise().minCoeff()).maxCoeff();

  const int vertexCount = this->vertexCount();
  slotOfVertex_.assign(vertexCount, -1);
  landmarkSlotVertices_.clear();
  auto addVertex = [&](int v) {
    if (slotOfVertex_[v] >= 0) return;
    slotOfVertex_[v] = static_cast<int>(landmarkSlotVertices_.size());
    landmarkSlotVertices_.push_back(v);
  };
  for (int v : landmarkVertices_) addVertex(v);
  for (const auto& line : contourLines_)
    for (int v : line.vertices) addVertex(v);

  const int slots = static_cast<int>(landmarkSlotVertices_.size());
  slotIdentityDeltas_.resize(3 * slots, identityCount());
  slotExpressionDeltas_.resize(3 * slots, kExpressionCount);
  for (int s = 0; s < slots; ++s) {
    const int v = landmarkSlotVertices_[s];
    slotIdentityDeltas_.middleRows<3>(3 * s) = identityBasis_.middleRows<3>(3 * v).cast<double>();
    slotExpressionDeltas_.middleRows<3>(3 * s) = expressionBasis_.middleRows<3>(3 * v).cast<double>();
  }

  // Each slot vertex's incident triangles, flattened: (slot, a, b, c).
  std::vector<std::array<int, 4>> incident;
  for (Eigen::Index t = 0; t < triangles_.cols(); ++t)
    for (int k = 0; k < 3; ++k)
      if (const int slot = slotOfVertex_[triangles_(k, t)]; slot >= 0)
        incident.push_back({slot, triangles_(0, t), triangles_(1, t), triangles_(2, t)});

  // Raw normal of each slot vertex for positions neutral + delta (delta: one basis column),
  // in single precision: it runs 1 + N + 53 times at every load.
  const float* neutral = neutral_.data();
  auto slotNormals = [&](const float* delta) {
    Eigen::Matrix3Xf normals = Eigen::Matrix3Xf::Zero(3, slots);
    auto position = [&](int v) {
      Eigen::Vector3f p(neutral[3 * v], neutral[3 * v + 1], neutral[3 * v + 2]);
      if (delta) p += Eigen::Vector3f(delta[3 * v], delta[3 * v + 1], delta[3 * v + 2]);
      return p;
    };
    for (const auto& [slot, a, b, c] : incident) {
      const Eigen::Vector3f pa = position(a);
      normals.col(slot) += (position(b) - pa).cross(position(c) - pa);
    }
    return Eigen::Matrix3Xd(normals.cast<double>());
  };
  slotNeutralNormals_ = slotNormals(nullptr);
  slotIdentityNormalDeltas_.resize(3 * slots, identityCount());
  for (int i = 0; i < identityCount(); ++i)
    slotIdentityNormalDeltas_.col(i) = (slotNormals(identityBasis_.col(i).data()) - slotNeutralNormals_).reshaped();
  slotExpressionSilhouetteRows_.resize(6 * slots, kExpressionCount);
  for (int j = 0; j < kExpressionCount; ++j) {
    const Eigen::Matrix3Xd normalDelta = slotNormals(expressionBasis_.col(j).data()) - slotNeutralNormals_;
    for (int s = 0; s < slots; ++s) {
      slotExpressionSilhouetteRows_.block<3, 1>(6 * s, j) = slotExpressionDeltas_.block<3, 1>(3 * s, j).cast<float>();
      slotExpressionSilhouetteRows_.block<3, 1>(6 * s + 3, j) = normalDelta.col(s).cast<float>();
    }
  }
}

void FaceModel::checkSizes(const Eigen::VectorXd& u, const Eigen::VectorXd& e) const {
  if (u.size() != 0 && u.size() != identityCount())
    throw std::invalid_argument("identity vector has " + std::to_string(u.size()) +
                                " entries, the face model " + std::to_string(identityCount()) + ".");
  if (e.size() != 0 && e.size() != kExpressionCount)
    throw std::invalid_argument("expression vector has " + std::to_string(e.size()) +
                                " entries, expected 53.");
}

Eigen::Vector3d FaceModel::vertex(int index, const Eigen::VectorXd& u, const Eigen::VectorXd& e) const {
  checkSizes(u, e);
  if (index < 0 || index >= vertexCount())
    throw std::out_of_range("vertex index " + std::to_string(index) + " is outside the face model.");
  Eigen::Vector3d p = neutral_.col(index).cast<double>();
  if (u.size() > 0) p += identityBasis_.middleRows<3>(3 * index).cast<double>() * u;
  if (e.size() > 0) p += expressionBasis_.middleRows<3>(3 * index).cast<double>() * e;
  return p;
}

Eigen::Matrix3Xd FaceModel::mesh(const Eigen::VectorXd& u, const Eigen::VectorXd& e) const {
  checkSizes(u, e);
  Eigen::VectorXf flat = neutral_.reshaped();
  if (u.size() > 0) flat.noalias() += identityBasis_ * u.cast<float>();
  if (e.size() > 0) flat.noalias() += expressionBasis_ * e.cast<float>();
  return flat.cast<double>().reshaped(3, vertexCount());
}

Eigen::Matrix3Xd FaceModel::vertexNormals(const Eigen::Matrix3Xd& vertices) const {
  Eigen::Matrix3Xd normals = rawNormals(vertices, triangles_);
  for (Eigen::Index v = 0; v < normals.cols(); ++v) {
    const double length = normals.col(v).norm();
    if (length > 0) normals.col(v) /= length;
  }
  return normals;
}

}  // namespace dde::face
