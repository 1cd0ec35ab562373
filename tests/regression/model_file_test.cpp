// The model file: a round trip reproduces the predictions; corrupt, truncated, foreign and
// other-version files are rejected with a message naming the problem; quantised outputs
// cost little.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "framework/paths.h"
#include "nodes/training/landmark_metrics.h"
#include "tests/regression/test_faces.h"

namespace dde::regression::testing {
namespace {

#define REQUIRE_DATA()                                                            \
  if (!std::filesystem::exists(dataDir() / "faces")) GTEST_SKIP() << "no data folder " << dataDir()

std::string readBytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void writeBytes(const std::filesystem::path& file, const std::string& bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::string loadError(const std::filesystem::path& file) {
  try {
    LandmarkModel2d::load(file);
  } catch (const BinaryFileError& e) {
    return e.what();
  }
  return "";
}

TEST(ModelFile, RoundTripGivesTheSamePredictions) {
  REQUIRE_DATA();
  const auto& model = tinyModel();
  const auto file = temporaryPath("roundtrip.bin");
  model.save(file);
  const auto loaded = LandmarkModel2d::load(file);
  EXPECT_EQ(loaded.trainingFingerprint, model.trainingFingerprint);
  EXPECT_EQ(loaded.regressor.stages.size(), model.regressor.stages.size());
  for (const auto& face : loadFaces(dataset::Split::Validation, 5, false)) {
    const auto box = boundingBox(face.points);
    EXPECT_TRUE(loaded.predict(face.gray, box).isApprox(model.predict(face.gray, box), 1e-9));
  }
  const auto again = temporaryPath("roundtrip_again.bin");
  loaded.save(again);
  EXPECT_EQ(readBytes(file), readBytes(again));
}

TEST(ModelFile, RejectsCorruptTruncatedForeignAndOtherVersionFiles) {
  REQUIRE_DATA();
  const auto file = temporaryPath("good.bin");
  tinyModel().save(file);
  const std::string good = readBytes(file);
  const auto bad = temporaryPath("bad.bin");

  std::string flipped = good;
  flipped[good.size() / 2] ^= 0x40;
  writeBytes(bad, flipped);
  EXPECT_NE(loadError(bad).find("checksum"), std::string::npos) << loadError(bad);

  writeBytes(bad, good.substr(0, good.size() - 100));
  EXPECT_NE(loadError(bad).find("truncated"), std::string::npos) << loadError(bad);

  std::string foreign = good;
  foreign.replace(0, 8, "NOTAMODL");
  writeBytes(bad, foreign);
  EXPECT_NE(loadError(bad).find("not a DDECPR2D model"), std::string::npos) << loadError(bad);

  std::string otherVersion = good;
  otherVersion[8] = 99;  // the version field follows the 8-byte magic
  writeBytes(bad, otherVersion);
  EXPECT_NE(loadError(bad).find("version 99"), std::string::npos) << loadError(bad);

  EXPECT_NE(loadError(temporaryPath("missing.bin")).find("does not exist"), std::string::npos);
  EXPECT_NE(loadError(bad).find(bad.string()), std::string::npos) << "the message names the file";
}

TEST(ModelFile, EightBitOutputsCostLittleAccuracy) {
  REQUIRE_DATA();
  auto config = tinyConfig();
  const auto faces = loadFaces(dataset::Split::Train, config.maxImages, config.mirror);
  const auto validation = loadFaces(dataset::Split::Validation, 15, false);
  auto meanNme = [&](const LandmarkModel2d& model) {
    double sum = 0;
    for (const auto& face : validation)
      sum += normalisedMeanError(model.predict(face.gray, boundingBox(face.points)), face.points);
    return sum / static_cast<double>(validation.size());
  };
  config.regressor.coding = OutputCoding::Float32;
  const auto floats = LandmarkTrainer2d(config).train(faces);
  config.regressor.coding = OutputCoding::Int8;
  const auto bytes = LandmarkTrainer2d(config).train(faces);
  const auto floatFile = temporaryPath("float.bin"), byteFile = temporaryPath("int8.bin");
  floats.save(floatFile);
  bytes.save(byteFile);
  EXPECT_LT(std::filesystem::file_size(byteFile), std::filesystem::file_size(floatFile) / 2);
  EXPECT_NEAR(meanNme(bytes), meanNme(floats), 0.1 * meanNme(floats));
  // What training applied is exactly what the file stores.
  const auto reloaded = LandmarkModel2d::load(byteFile);
  EXPECT_TRUE(reloaded.regressor.stages[0].outputs.isApprox(bytes.regressor.stages[0].outputs));
}

}  // namespace
}  // namespace dde::regression::testing
