// The fuzz targets: each takes arbitrary bytes, feeds them to one parser the way a user's
// file reaches it, and lets through only the parser's documented error (a clear message).
// Anything else escaping — another exception type, a crash, a sanitizer report, an
// allocation beyond libFuzzer's limit — is a bug. The same functions run in two places:
// the libFuzzer programs (tests/fuzz/CMakeLists.txt, DDE_FUZZ=ON, tools/fuzz.sh) and
// fuzz_regression_test, which replays every input in tests/fuzz/regressions/<target>/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace dde::fuzz {

int graphLoader(const std::uint8_t* data, std::size_t size);   // framework/graph.h loadGraph + validation
int ptsReader(const std::uint8_t* data, std::size_t size);     // nodes/dataset readPts
int faceModel(const std::uint8_t* data, std::size_t size);     // nodes/face_model FaceModel::load
int landmarkModel(const std::uint8_t* data, std::size_t size); // nodes/regression LandmarkModel2d::load
int pixelFormat(const std::uint8_t* data, std::size_t size);   // nodes/capture yuyvToBgr / mjpegToBgr

// Writes the bytes to NAME in this process's own temporary folder and returns its path.
std::filesystem::path writeScratchFile(const std::string& name, const std::uint8_t* data, std::size_t size);

}  // namespace dde::fuzz

// In a fuzz program (DDE_FUZZ_ENTRY names the target) the libFuzzer entry point.
#if defined(DDE_FUZZ_ENTRY) && !defined(DDE_FUZZ_NO_ENTRY)
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return dde::fuzz::DDE_FUZZ_ENTRY(data, size);
}
#endif
