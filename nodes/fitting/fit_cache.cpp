#include "nodes/fitting/fit_cache.h"

#include "framework/binary_io.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <string_view>

namespace dde::fitting {

namespace fs = std::filesystem;

namespace {

// The fit cache as a binary file (framework/binary_io.h).
const BinaryFormat kFormat{std::string_view("DDEFIT\0\0", 8), kFitCacheVersion, "fit cache", "re-run `dde fit` to make it"};

void getDoubles(BinaryReader& in, double* values, std::size_t count, const char* what) {
  const std::vector<double> read = in.getVector<double>(what, count);
  if (read.size() != count) in.fail(std::string("wrong number of values for ") + what);
  std::copy(read.begin(), read.end(), values);
}

}  // namespace

cv::Mat fittedImage(const FittedFace& face, const std::string& cacheName) {
  cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
  if (gray.empty()) throw std::runtime_error("cannot read image " + face.image.string() + " (named by " + cacheName + ")");
  if (gray.cols != face.imageWidth || gray.rows != face.imageHeight)
    throw std::runtime_error(face.image.string() + ": the image is not the size it was fitted at; re-run `dde fit`");
  if (face.mirrored) cv::flip(gray, gray, 1);
  return gray;
}

void saveFitCache(const fs::path& file, const FitCache& cache) {
  BinaryWriter payload;
  payload.put<std::int32_t>(cache.identityCount);
  payload.put<std::int32_t>(cache.expressionCount);
  payload.put<std::uint64_t>(cache.faces.size());
  for (const auto& face : cache.faces) {
    if (face.identity.size() != cache.identityCount || face.expression.size() != cache.expressionCount)
      throw FitCacheError(file.string() + ": face '" + face.name +
                          "' has identity/expression sizes that differ from the cache's");
    payload.putString(face.name);
    payload.put<std::uint8_t>(face.mirrored ? 1 : 0);
    payload.putString(face.image.string());
    payload.put<std::int32_t>(face.imageWidth);
    payload.put<std::int32_t>(face.imageHeight);
    payload.putArray(face.points.data(), face.points.size());
    payload.putArray(face.principalPoint.data(), 2);
    payload.put<double>(face.focal);
    payload.putArray(face.identity.data(), face.identity.size());
    payload.putArray(face.expression.data(), face.expression.size());
    payload.putArray(face.rotation.coeffs().data(), 4);
    payload.putArray(face.translation.data(), 3);
    payload.putArray(face.displacement.data(), face.displacement.size());
    for (const auto& binding : face.bindings) {
      payload.put<std::int32_t>(binding.vertex[0]);
      payload.put<std::int32_t>(binding.vertex[1]);
      payload.put<double>(binding.weight);
    }
    payload.put<double>(face.meanResidual);
  }
  try {
    writeBinaryFile(file, kFormat, payload.bytes());
  } catch (const BinaryFileError& error) {
    throw FitCacheError(error.what());
  }
}

FitCache loadFitCache(const fs::path& file) {
  try {
    const std::string payload = readBinaryFile(file, kFormat);
    BinaryReader reader(payload, file.string());
    FitCache cache;
    cache.identityCount = reader.get<std::int32_t>("identity count");
    cache.expressionCount = reader.get<std::int32_t>("expression count");
    if (cache.identityCount < 0 || cache.identityCount > 1000 || cache.expressionCount < 0 ||
        cache.expressionCount > 1000)
      reader.fail("implausible identity/expression counts");
    const auto count = reader.get<std::uint64_t>("face count");
    if (count > payload.size()) reader.fail("implausible face count");
    cache.faces.resize(count);
    for (auto& face : cache.faces) {
      face.name = reader.getString("name");
      face.mirrored = reader.get<std::uint8_t>("mirrored flag") != 0;
      face.image = reader.getString("image path");
      face.imageWidth = reader.get<std::int32_t>("image width");
      face.imageHeight = reader.get<std::int32_t>("image height");
      getDoubles(reader, face.points.data(), face.points.size(), "landmarks");
      getDoubles(reader, face.principalPoint.data(), 2, "principal point");
      face.focal = reader.get<double>("focal length");
      face.identity.resize(cache.identityCount);
      getDoubles(reader, face.identity.data(), face.identity.size(), "identity");
      face.expression.resize(cache.expressionCount);
      getDoubles(reader, face.expression.data(), face.expression.size(), "expression");
      getDoubles(reader, face.rotation.coeffs().data(), 4, "rotation");
      getDoubles(reader, face.translation.data(), 3, "translation");
      getDoubles(reader, face.displacement.data(), face.displacement.size(), "displacements");
      for (auto& binding : face.bindings) {
        binding.vertex[0] = reader.get<std::int32_t>("landmark vertices");
        binding.vertex[1] = reader.get<std::int32_t>("landmark vertices");
        binding.weight = reader.get<double>("landmark weights");
      }
      face.meanResidual = reader.get<double>("residual");
    }
    if (!reader.atEnd()) reader.fail("unexpected bytes after the last face");
    return cache;
  } catch (const BinaryFileError& error) {
    throw FitCacheError(error.what());
  }
}

Eigen::Matrix3Xd medianLandmarkOffsets(const face::FaceModel& model, const FitCache& cache) {
  if (cache.faces.empty()) throw FitCacheError("landmark offsets: the fit cache has no faces");
  constexpr int kFirst = face::kContourLandmarkCount;
  std::vector<std::array<std::vector<double>, 3>> increments(face::kLandmarkCount);
  const Eigen::VectorXd noExpression = Eigen::VectorXd::Zero(model.expressionCount());
  for (const FittedFace& face : cache.faces) {
    const face::LandmarkEvaluator user(model, face.identity);
    const face::RigidPose pose{face.rotation, face.translation};
    const auto projected = user.evaluate(noExpression, pose, {face.focal, face.principalPoint}, &face.bindings);
    for (int k = kFirst; k < face::kLandmarkCount; ++k) {
      const Eigen::Vector2d image = face.points.row(k).transpose() - projected.image.col(k);
      const double depth = projected.camera(2, k);
      const Eigen::Vector3d offset = face.rotation.conjugate() * Eigen::Vector3d(image.x(), image.y(), 0) * (depth / face.focal);
      for (int axis = 0; axis < 3; ++axis) increments[k][axis].push_back(offset[axis]);
    }
  }
  Eigen::Matrix3Xd offsets = model.landmarkOffsets();
  for (int k = kFirst; k < face::kLandmarkCount; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double>& v = increments[k][axis];
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      offsets(axis, k) += v[v.size() / 2];
    }
  }
  return offsets;
}

}  // namespace dde::fitting
