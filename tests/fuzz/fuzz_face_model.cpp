// Fuzz target: a face model file (.ddem, nodes/face_model/model_file.cpp) through
// FaceModel::load. The file ends with a checksum of everything before it, which random bytes
// never match; so the input is the file without its checksum and the target appends the right
// one, letting the fuzzer reach the structure behind it (counts, names, bases, indices). The
// checksum's own rejection is covered by tests/face_model. Documented error: ModelError.
#include <cstring>

#include "nodes/face_model/face_model.h"
#include "tests/fuzz/fuzz_targets.h"

namespace dde::fuzz {
namespace {

// The file's checksum (model_file.cpp): FNV-1a over 64-bit little-endian words, then bytes.
std::uint64_t faceModelChecksum(const std::string& data) {
  std::uint64_t hash = 14695981039346656037ull;
  std::size_t i = 0;
  for (; i + 8 <= data.size(); i += 8) {
    std::uint64_t word;
    std::memcpy(&word, data.data() + i, 8);
    hash = (hash ^ word) * 1099511628211ull;
  }
  for (; i < data.size(); ++i) hash = (hash ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
  return hash;
}

}  // namespace

int faceModel(const std::uint8_t* data, std::size_t size) {
  std::string file(reinterpret_cast<const char*>(data), size);
  const std::uint64_t checksum = faceModelChecksum(file);
  file.append(reinterpret_cast<const char*>(&checksum), sizeof checksum);
  const auto path = writeScratchFile("model.ddem", reinterpret_cast<const std::uint8_t*>(file.data()), file.size());
  try {
    const face::FaceModel model = face::FaceModel::load(path);
    (void)model.vertexCount();
  } catch (const face::ModelError&) {
  }
  return 0;
}

}  // namespace dde::fuzz
