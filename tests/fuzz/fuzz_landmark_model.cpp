// Fuzz target: a 2D landmark regressor model file (DDECPR2D, framework/binary_io.h header +
// nodes/regression payload) through LandmarkModel2d::load. The first input byte picks the
// mode: even, the rest is the whole file as is (magic, version, size, checksum checks); odd,
// the rest is the payload and the target writes a correct header around it (the checksum
// would otherwise stop every random payload). Documented error: BinaryFileError.
#include "framework/binary_io.h"
#include "nodes/regression/landmark_model_2d.h"
#include "tests/fuzz/fuzz_targets.h"

namespace dde::fuzz {

int landmarkModel(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::filesystem::path path;
  if (data[0] % 2 == 0) {
    path = writeScratchFile("model.bin", reinterpret_cast<const std::uint8_t*>(rest.data()), rest.size());
  } else {
    path = writeScratchFile("model.bin", nullptr, 0);
    writeBinaryFile(path, {regression::LandmarkModel2d::kMagic, regression::LandmarkModel2d::kFormatVersion,
                           "DDECPR2D model", "retrain it"}, rest);
  }
  try {
    const regression::LandmarkModel2d model = regression::LandmarkModel2d::load(path);
    (void)model;
  } catch (const BinaryFileError&) {
  }
  return 0;
}

}  // namespace dde::fuzz
