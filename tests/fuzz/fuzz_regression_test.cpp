// Replays every input the fuzzers ever crashed on (tests/fuzz/regressions/<target>/, one file
// each, named after what it triggered) through the same target functions the fuzz programs
// run, so a fixed bug stays fixed in the normal and sanitizer builds. A target fails the test
// by throwing anything but its parser's documented error, by aborting, or (under ASan/UBSan)
// with a sanitizer report.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "framework/binary_io.h"
#include "framework/graph.h"
#include "nodes/capture/pixel_format.h"
#include "nodes/regression/landmark_model_2d.h"
#include "tests/fuzz/fuzz_targets.h"

namespace dde::fuzz {
namespace {

namespace fs = std::filesystem;

std::vector<std::uint8_t> readBytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Runs TARGET on every file under regressions/NAME; returns how many it ran.
int replay(const std::string& name, int (*target)(const std::uint8_t*, std::size_t)) {
  const fs::path folder = fs::path(DDE_SOURCE_DIR) / "tests" / "fuzz" / "regressions" / name;
  int count = 0;
  EXPECT_TRUE(fs::is_directory(folder)) << folder << " is missing: nothing to replay";
  if (!fs::is_directory(folder)) return count;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.is_regular_file()) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    const auto bytes = readBytes(file);
    EXPECT_NO_THROW(target(bytes.data(), bytes.size()));
    ++count;
  }
  return count;
}

TEST(FuzzRegressions, GraphLoader) { EXPECT_GE(replay("graph_loader", graphLoader), 1); }
// The .pts reader has no crash on record; malformed files of the kinds a fuzzer finds stand in.
TEST(FuzzRegressions, PtsReader) {
  using namespace std::string_literals;
  const std::vector<std::string> inputs{
      ""s,                                                      // empty
      "version: 1\nn_points: 68\n{\n1 2\n3 4\n"s,                 // truncated
      "version: 1\nn_points: 99999999999999999999\n{\n}\n"s,      // a count past int64
      "version: 1\nn_points: -3\n{\n}\n"s,                        // a negative count
      "version: 1\nn_points: 2\n{\n1e999 nan\n-inf 4\n}\n"s,      // non-finite numbers
      "version: 1\nn_points: 2\n{\n1 2 3\nx y\n}\n"s,             // not numbers
      "version: 1\n\0n_points: 1\n{\n1 2\n}\n"s,                   // a NUL byte
  };
  for (const auto& text : inputs) {
    SCOPED_TRACE(text);
    EXPECT_NO_THROW(ptsReader(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  }
}
TEST(FuzzRegressions, FaceModel) { EXPECT_GE(replay("face_model", faceModel), 1); }
TEST(FuzzRegressions, LandmarkModel) { EXPECT_GE(replay("landmark_model", landmarkModel), 1); }
TEST(FuzzRegressions, PixelFormat) { EXPECT_GE(replay("pixel_format", pixelFormat), 1); }

std::vector<std::uint8_t> regression(const std::string& target, const std::string& name) {
  return readBytes(fs::path(DDE_SOURCE_DIR) / "tests" / "fuzz" / "regressions" / target / name);
}

// What the fixes say instead of crashing.
TEST(FuzzFindings, AListAsAKeyIsAPositionedErrorNotAnEscapingException) {
  const std::string text = "nodes:\n  - {name: source, type: Counter, params: {[count]: 3}}\n";
  const auto file = writeScratchFile("key.yaml", reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  const GraphLoadResult result = loadGraph(file);
  ASSERT_EQ(result.errors.size(), 1u);
  EXPECT_EQ(result.errors[0].format(), file.string() + ":2:44: a key must be a plain name, not a list or a map");
}

TEST(FuzzFindings, AHugeMatrixInASmallModelFileIsTruncationNotAnAllocation) {
  const auto bytes = regression("landmark_model", "huge_basis_small_file");
  const auto file = writeScratchFile("huge.bin", nullptr, 0);
  writeBinaryFile(file, {regression::LandmarkModel2d::kMagic, regression::LandmarkModel2d::kFormatVersion, "DDECPR2D model", "retrain it"},
                  std::string(bytes.begin() + 1, bytes.end()));
  try {
    regression::LandmarkModel2d::load(file);
    FAIL() << "a 100000 x 100000 basis cannot be in a file of a few hundred bytes";
  } catch (const BinaryFileError& error) {
    EXPECT_EQ(std::string(error.what()), "model file " + file.string() +
                                             ": truncated while reading stage basis (the file is corrupt or was written by another version)");
  }
}

TEST(FuzzFindings, AnMjpegBufferWithoutAJpegMarkerNeverReachesOtherDecoders) {
  const auto bytes = regression("pixel_format", "dicom_signature_in_mjpeg");
  const std::vector<std::uint8_t> buffer(bytes.begin() + 7, bytes.end());
  EXPECT_THROW(capture::mjpegToBgr(buffer.data(), buffer.size(), 64, 48), capture::PixelFormatError);
}

}  // namespace
}  // namespace dde::fuzz
