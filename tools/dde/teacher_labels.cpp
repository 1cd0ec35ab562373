#include "tools/dde/teacher_labels.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace dde::teacher {

namespace fs = std::filesystem;

Region regionOf(int point) {
  if (point < 17) return Region::Jaw;
  if (point < 27) return Region::Brows;
  if (point < 36) return Region::Nose;
  if (point < 48) return Region::Eyes;
  return Region::Mouth;
}

const char* regionName(Region region) {
  static constexpr const char* kNames[kRegionCount] = {"jaw", "brows", "nose", "eyes", "mouth"};
  return kNames[static_cast<int>(region)];
}

Landmarks MeshMap::apply(const mediapipe::MeshPoints& mesh) const {
  if (mesh.rows() < kMeshVertices)
    throw std::invalid_argument("a MediaPipe mesh of " + std::to_string(mesh.rows()) + " points, expected at least " +
                                std::to_string(kMeshVertices));
  Landmarks points = Landmarks::Zero();
  for (int k = 0; k < dataset::kLandmarkCount; ++k)
    for (std::size_t i = 0; i < vertices[k].size(); ++i) points.row(k) += weights[k][i] * mesh.row(vertices[k][i]);
  return points;
}

MeshMap learnMeshMap(const std::vector<mediapipe::MeshPoints>& meshes, const std::vector<Landmarks>& labels,
                     int neighbours, double ridge) {
  if (meshes.size() != labels.size()) throw std::invalid_argument("learnMeshMap: as many meshes as labelled faces expected");
  if (neighbours < 1 || neighbours > kMeshVertices || static_cast<int>(meshes.size()) < neighbours)
    throw std::invalid_argument("learnMeshMap: at least " + std::to_string(neighbours) + " faces expected, got " +
                                std::to_string(meshes.size()));
  for (const auto& mesh : meshes)
    if (mesh.rows() < kMeshVertices) throw std::invalid_argument("learnMeshMap: a mesh of fewer than 468 points");
  const std::size_t faces = meshes.size();
  std::vector<double> iod(faces);
  for (std::size_t s = 0; s < faces; ++s) iod[s] = std::max(1e-9, dataset::interOcularDistance(labels[s]));

  MeshMap map;
  for (int k = 0; k < dataset::kLandmarkCount; ++k) {
    // The vertices nearest to this point on average.
    std::vector<double> distance(kMeshVertices, 0);
    for (std::size_t s = 0; s < faces; ++s)
      for (int v = 0; v < kMeshVertices; ++v) distance[v] += (meshes[s].row(v) - labels[s].row(k)).norm() / iod[s];
    std::vector<int> order(kMeshVertices);
    std::iota(order.begin(), order.end(), 0);
    std::partial_sort(order.begin(), order.begin() + neighbours, order.end(),
                      [&](int a, int b) { return distance[a] < distance[b]; });
    const std::vector<int> chosen(order.begin(), order.begin() + neighbours);

    // w_0 = 1 − Σ_{i≥1} w_i: Σ_{i≥1} w_i (v_i − v_0) ≈ p − v_0, x and y rows, each face over its IOD.
    const int unknowns = neighbours - 1;
    Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(unknowns, unknowns);
    Eigen::VectorXd right = Eigen::VectorXd::Zero(unknowns);
    Eigen::VectorXd row(unknowns);
    for (std::size_t s = 0; s < faces; ++s) {
      const Eigen::RowVector2d origin = meshes[s].row(chosen[0]);
      for (int axis = 0; axis < 2; ++axis) {
        for (int i = 0; i < unknowns; ++i) row[i] = (meshes[s](chosen[i + 1], axis) - origin[axis]) / iod[s];
        const double target = (labels[s](k, axis) - origin[axis]) / iod[s];
        normal.noalias() += row * row.transpose();
        right += target * row;
      }
    }
    Eigen::VectorXd w = Eigen::VectorXd::Zero(unknowns);
    if (unknowns > 0) {
      normal.diagonal().array() += ridge * std::max(1e-12, normal.trace() / unknowns);
      w = normal.ldlt().solve(right);
    }
    map.vertices[k] = chosen;
    map.weights[k].assign(neighbours, 0);
    map.weights[k][0] = 1 - w.sum();
    for (int i = 0; i < unknowns; ++i) map.weights[k][i + 1] = w[i];
  }
  return map;
}

RegionErrors regionErrors(const std::vector<Landmarks>& predicted, const std::vector<Landmarks>& truth) {
  if (predicted.size() != truth.size() || truth.empty())
    throw std::invalid_argument("regionErrors: as many predictions as labelled faces expected, and at least one");
  RegionErrors errors;
  std::array<int, kRegionCount> counts{};
  for (int k = 0; k < dataset::kLandmarkCount; ++k) ++counts[static_cast<int>(regionOf(k))];
  std::vector<double> perFace;
  for (std::size_t s = 0; s < truth.size(); ++s) {
    const double iod = std::max(1e-9, dataset::interOcularDistance(truth[s]));
    const Eigen::VectorXd distance = (predicted[s] - truth[s]).rowwise().norm() / iod;
    for (int k = 0; k < dataset::kLandmarkCount; ++k)
      errors.region[static_cast<int>(regionOf(k))] += distance[k] / counts[static_cast<int>(regionOf(k))];
    perFace.push_back(distance.mean());
  }
  for (double& e : errors.region) e /= static_cast<double>(truth.size());
  errors.mean = std::accumulate(perFace.begin(), perFace.end(), 0.0) / static_cast<double>(perFace.size());
  std::sort(perFace.begin(), perFace.end());
  const std::size_t n = perFace.size();
  errors.median = n % 2 ? perFace[n / 2] : (perFace[n / 2 - 1] + perFace[n / 2]) / 2;
  return errors;
}

double Label::meanConfidence() const {
  return std::accumulate(confidence.begin(), confidence.end(), 0.0) / static_cast<double>(confidence.size());
}

Label combine(const Recipe& recipe, const Landmarks& mapped, const Landmarks& regressor) {
  Label label;
  label.points = mapped;
  const double iod = std::max(1e-9, dataset::interOcularDistance(mapped));
  for (int k = 0; k < dataset::kLandmarkCount; ++k) {
    const int region = static_cast<int>(regionOf(k));
    if (recipe.averageWithRegressor[region]) label.points.row(k) = (mapped.row(k) + regressor.row(k)) / 2;
    const double d = (mapped.row(k) - regressor.row(k)).norm() / iod / std::max(1e-9, recipe.agreementScale[region]);
    label.confidence[k] = std::exp(-0.5 * d * d);
  }
  return label;
}

void saveRecipe(const std::filesystem::path& file, const Recipe& recipe) {
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  const std::filesystem::path partial = file.string() + ".partial";
  {
    std::ofstream out(partial);
    out.precision(10);
    out << "dde-teacher 1\n";
    for (int r = 0; r < kRegionCount; ++r)
      out << "region " << regionName(static_cast<Region>(r)) << ' '
          << (recipe.averageWithRegressor[r] ? "mediapipe+regressor" : "mediapipe") << ' ' << recipe.agreementScale[r] << '\n';
    for (int k = 0; k < dataset::kLandmarkCount; ++k) {
      out << "point " << k << ' ' << recipe.map.vertices[k].size();
      for (std::size_t i = 0; i < recipe.map.vertices[k].size(); ++i)
        out << ' ' << recipe.map.vertices[k][i] << ' ' << recipe.map.weights[k][i];
      out << '\n';
    }
    if (!out.flush()) throw std::runtime_error("cannot write the teacher file " + partial.string());
  }
  std::filesystem::rename(partial, file);
}

Recipe loadRecipe(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error("cannot read the teacher file " + file.string() + " (make it with `dde label map`)");
  Recipe recipe;
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(file.string() + ":" + std::to_string(number) + ": " + what);
  };
  if (!std::getline(in, line) || (++number, line != "dde-teacher 1")) fail("expected the header 'dde-teacher 1'");
  std::array<bool, kRegionCount> regionSeen{};
  std::array<bool, dataset::kLandmarkCount> pointSeen{};
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string kind;
    fields >> kind;
    if (kind == "region") {
      std::string name, source;
      double scale = 0;
      if (!(fields >> name >> source >> scale) || scale <= 0) fail("expected 'region NAME mediapipe|mediapipe+regressor SCALE>0'");
      int r = 0;
      while (r < kRegionCount && name != regionName(static_cast<Region>(r))) ++r;
      if (r == kRegionCount) fail("no region '" + name + "' (jaw, brows, nose, eyes, mouth)");
      if (source != "mediapipe" && source != "mediapipe+regressor") fail("source '" + source + "': expected mediapipe or mediapipe+regressor");
      recipe.averageWithRegressor[r] = source == "mediapipe+regressor";
      recipe.agreementScale[r] = scale;
      regionSeen[r] = true;
    } else if (kind == "point") {
      int k = -1, count = 0;
      if (!(fields >> k >> count) || k < 0 || k >= dataset::kLandmarkCount || count < 1 || count > kMeshVertices)
        fail("expected 'point K<68 COUNT VERTEX WEIGHT ...'");
      auto& vertices = recipe.map.vertices[k];
      auto& weights = recipe.map.weights[k];
      vertices.resize(count), weights.resize(count);
      for (int i = 0; i < count; ++i)
        if (!(fields >> vertices[i] >> weights[i]) || vertices[i] < 0 || vertices[i] >= kMeshVertices || !std::isfinite(weights[i]))
          fail("point " + std::to_string(k) + ": expected " + std::to_string(count) + " vertex (< 468) and weight pairs");
      pointSeen[k] = true;
    } else {
      fail("expected a 'region' or 'point' line");
    }
  }
  for (int r = 0; r < kRegionCount; ++r)
    if (!regionSeen[r]) fail(std::string("no line for region ") + regionName(static_cast<Region>(r)));
  for (int k = 0; k < dataset::kLandmarkCount; ++k)
    if (!pointSeen[k]) fail("no line for point " + std::to_string(k));
  return recipe;
}

PoolSettings readSettings(const fs::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const std::exception& error) {
    throw std::runtime_error("cannot read the teacher config " + file.string() + ": " + error.what());
  }
  PoolSettings settings;
  auto number = [&](const char* key, double fallback, double minimum) {
    if (!root[key]) return fallback;
    double value = 0;
    try {
      value = root[key].as<double>();
    } catch (const std::exception&) {
      value = minimum - 1;
    }
    if (value < minimum) throw std::runtime_error(file.string() + ": " + key + ": expected a number of at least " + std::to_string(static_cast<int>(minimum)));
    return value;
  };
  settings.every = static_cast<int>(number("every", 1, 1));
  settings.faceSize = number("face_size", settings.faceSize, 32);
  settings.minConfidence = number("min_confidence", settings.minConfidence, 0);
  const YAML::Node clips = root["clips"];
  if (!clips || !clips.IsMap()) throw std::runtime_error(file.string() + ": clips: expected a map with the lists train and check");
  for (const char* key : {"train", "check"}) {
    const YAML::Node list = clips[key];
    if (!list || !list.IsSequence()) throw std::runtime_error(file.string() + ": clips." + key + ": expected a list of clips");
    for (const auto& clip : list) (std::string(key) == "train" ? settings.train : settings.check).push_back(clip.as<std::string>());
  }
  for (const auto& clip : settings.train)
    if (std::find(settings.check.begin(), settings.check.end(), clip) != settings.check.end())
      throw std::runtime_error(file.string() + ": the clip " + clip + " is both a training clip and a check");
  return settings;
}

std::string clipKey(const std::string& clip) {
  const fs::path path(clip);
  return path.parent_path().generic_string() + "__" + path.stem().string();
}

}  // namespace dde::teacher
