// Fuzz target: a hand-edited iBUG .pts landmark file through readPts. Its documented error is
// DatasetError ("file:line: message"); what it returns must be 68 finite points.
#include <cmath>
#include <cstdlib>

#include "nodes/dataset/dataset.h"
#include "tests/fuzz/fuzz_targets.h"

namespace dde::fuzz {

int ptsReader(const std::uint8_t* data, std::size_t size) {
  const auto file = writeScratchFile("face.pts", data, size);
  try {
    const dataset::Landmarks points = dataset::readPts(file);
    if (!points.allFinite()) std::abort();  // the reader promises finite coordinates
  } catch (const dataset::DatasetError&) {
  }
  return 0;
}

}  // namespace dde::fuzz
