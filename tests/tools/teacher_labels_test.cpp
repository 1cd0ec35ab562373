// Teacher labels (tools/dde/teacher_labels.h): the mesh -> 68-point map learnt from synthetic
// faces whose labels are a known affine combination of mesh vertices, the per-region errors,
// the combination of two teachers and its confidence, and the recipe and pool files.
#include "tools/dde/teacher_labels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

namespace {

using namespace dde::teacher;
namespace fs = std::filesystem;

fs::path tempFile(const std::string& name) {
  return fs::temp_directory_path() / ("dde_teacher_" + std::to_string(::getpid()) + "_" + name);
}

// A base mesh of random vertices in a 2 x 2 square; each face is it deformed by a little noise,
// then turned, scaled and moved. Label k is (2 vertex 6k + its nearest neighbour) / 3: an affine
// combination of two near vertices, so it follows the face through any similarity.
struct Faces {
  std::vector<dde::mediapipe::MeshPoints> meshes;
  std::vector<Landmarks> labels;
};
Faces makeFaces(int count, unsigned seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  dde::mediapipe::MeshPoints base(kMeshVertices, 2);
  std::mt19937 baseRandom(7);
  for (int v = 0; v < kMeshVertices; ++v) base.row(v) << unit(baseRandom), unit(baseRandom);
  std::vector<int> partner(dde::dataset::kLandmarkCount);
  for (int k = 0; k < dde::dataset::kLandmarkCount; ++k) {
    double nearest = 1e9;
    for (int v = 0; v < kMeshVertices; ++v)
      if (v != 6 * k && (base.row(v) - base.row(6 * k)).norm() < nearest) nearest = (base.row(v) - base.row(6 * k)).norm(), partner[k] = v;
  }
  Faces faces;
  for (int f = 0; f < count; ++f) {
    dde::mediapipe::MeshPoints mesh = base;
    for (int v = 0; v < kMeshVertices; ++v) mesh.row(v) += 0.01 * Eigen::RowVector2d(unit(random), unit(random));
    const double angle = 0.3 * unit(random), scale = 100 * (1.5 + unit(random));
    Eigen::Matrix2d turn;
    turn << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
    const Eigen::RowVector2d shift(300 + 100 * unit(random), 200 + 100 * unit(random));
    mesh = ((mesh * turn.transpose()) * scale).rowwise() + shift;
    Landmarks label;
    for (int k = 0; k < dde::dataset::kLandmarkCount; ++k) label.row(k) = (2 * mesh.row(6 * k) + mesh.row(partner[k])) / 3;
    faces.meshes.push_back(mesh);
    faces.labels.push_back(label);
  }
  return faces;
}

TEST(TeacherLabels, TheMapRecoversAnAffineCombinationOnNewFaces) {
  const Faces train = makeFaces(300, 1), test = makeFaces(50, 2);
  const MeshMap map = learnMeshMap(train.meshes, train.labels, 16);
  for (int k = 0; k < dde::dataset::kLandmarkCount; ++k) {
    double sum = 0;
    for (double w : map.weights[k]) sum += w;
    EXPECT_NEAR(sum, 1.0, 1e-9) << "point " << k;
  }
  std::vector<Landmarks> predicted;
  for (const auto& mesh : test.meshes) predicted.push_back(map.apply(mesh));
  const RegionErrors errors = regionErrors(predicted, test.labels);
  EXPECT_LT(errors.mean, 1e-3);
  for (double e : errors.region) EXPECT_LT(e, 1e-3);
  EXPECT_THROW(map.apply(dde::mediapipe::MeshPoints::Zero(100, 2)), std::invalid_argument);
  EXPECT_THROW(learnMeshMap(std::vector(train.meshes.begin(), train.meshes.begin() + 10),
                            std::vector(train.labels.begin(), train.labels.begin() + 10), 16),
               std::invalid_argument);
}

TEST(TeacherLabels, RegionErrorsAreOverTheEyeCornerDistance) {
  const Faces faces = makeFaces(3, 3);
  std::vector<Landmarks> moved = faces.labels;
  for (std::size_t s = 0; s < moved.size(); ++s) {
    const double iod = dde::dataset::interOcularDistance(faces.labels[s]);
    for (int k = 48; k < 68; ++k) moved[s](k, 0) += 0.1 * iod;  // the mouth only, by 10%
  }
  const RegionErrors errors = regionErrors(moved, faces.labels);
  EXPECT_NEAR(errors.region[static_cast<int>(Region::Mouth)], 0.1, 1e-9);
  EXPECT_NEAR(errors.region[static_cast<int>(Region::Jaw)], 0.0, 1e-12);
  EXPECT_NEAR(errors.mean, 0.1 * 20 / 68, 1e-9);
  EXPECT_NEAR(errors.median, 0.1 * 20 / 68, 1e-9);
  EXPECT_EQ(regionOf(16), Region::Jaw);
  EXPECT_EQ(regionOf(17), Region::Brows);
  EXPECT_EQ(regionOf(35), Region::Nose);
  EXPECT_EQ(regionOf(47), Region::Eyes);
  EXPECT_EQ(regionOf(48), Region::Mouth);
}

TEST(TeacherLabels, CombineAveragesTheChosenRegionsAndScoresAgreement) {
  const Faces faces = makeFaces(1, 4);
  Recipe recipe;
  recipe.averageWithRegressor[static_cast<int>(Region::Jaw)] = true;
  recipe.agreementScale.fill(0.05);
  const Landmarks& mapped = faces.labels[0];
  Landmarks other = mapped;
  const double iod = dde::dataset::interOcularDistance(mapped);
  other(0, 0) += 0.05 * iod;   // a jaw point one scale away: averaged, confidence exp(-1/2)
  other(60, 1) += 0.10 * iod;  // a mouth point two scales away: the map's, confidence exp(-2)
  const Label label = combine(recipe, mapped, other);
  EXPECT_NEAR(label.points(0, 0), mapped(0, 0) + 0.025 * iod, 1e-9);
  EXPECT_EQ(label.points(60, 1), mapped(60, 1));
  EXPECT_NEAR(label.confidence[0], std::exp(-0.5), 1e-9);
  EXPECT_NEAR(label.confidence[60], std::exp(-2.0), 1e-9);
  EXPECT_DOUBLE_EQ(label.confidence[30], 1.0);
  EXPECT_NEAR(label.meanConfidence(), (66 + std::exp(-0.5) + std::exp(-2.0)) / 68, 1e-12);
}

TEST(TeacherLabels, RecipeFilesRoundTripAndBrokenOnesNameTheLine) {
  const Faces train = makeFaces(60, 5);
  Recipe recipe;
  recipe.map = learnMeshMap(train.meshes, train.labels, 4);
  recipe.averageWithRegressor = {true, false, false, true, false};
  recipe.agreementScale = {0.05, 0.04, 0.03, 0.02, 0.01};
  const fs::path file = tempFile("recipe.txt");
  saveRecipe(file, recipe);
  const Recipe loaded = loadRecipe(file);
  EXPECT_EQ(loaded.averageWithRegressor, recipe.averageWithRegressor);
  for (int r = 0; r < kRegionCount; ++r) EXPECT_NEAR(loaded.agreementScale[r], recipe.agreementScale[r], 1e-9);
  EXPECT_LT((loaded.map.apply(train.meshes[0]) - recipe.map.apply(train.meshes[0])).cwiseAbs().maxCoeff(), 1e-5);

  std::ofstream(file) << "dde-teacher 1\nregion jaw mediapipe 0.05\nregion chin mediapipe 0.05\n";
  try {
    loadRecipe(file);
    ADD_FAILURE() << "a region that does not exist was read";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), file.string() + ":3: no region 'chin' (jaw, brows, nose, eyes, mouth)");
  }
  std::ofstream(file) << "dde-teacher 1\n";
  EXPECT_THROW(loadRecipe(file), std::runtime_error);  // no regions, no points
  fs::remove(file);
  EXPECT_THROW(loadRecipe(file), std::runtime_error);
}

TEST(TeacherLabels, ThePoolKeepsChecksOutOfTraining) {
  const fs::path file = tempFile("pool.yaml");
  std::ofstream(file) << "every: 3\nclips:\n  train: [a/x.mp4, b/y.mov]\n  check: [c/z.mp4]\n";
  const PoolSettings pool = readSettings(file);
  EXPECT_EQ(pool.every, 3);
  EXPECT_EQ(pool.train.size(), 2u);
  EXPECT_EQ(clipKey(pool.train[1]), "b__y");
  std::ofstream(file) << "clips:\n  train: [a/x.mp4]\n  check: [a/x.mp4]\n";
  try {
    readSettings(file);
    ADD_FAILURE() << "a clip both trained on and checked was accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_EQ(std::string(error.what()), file.string() + ": the clip a/x.mp4 is both a training clip and a check");
  }
  std::ofstream(file) << "every: 0\nclips:\n  train: []\n  check: []\n";
  EXPECT_THROW(readSettings(file), std::runtime_error);
  fs::remove(file);
}

}  // namespace
