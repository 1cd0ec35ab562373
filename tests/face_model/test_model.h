// The face model the tests and the benchmark share: built from the ICT data in
// dde::dataDir() once and kept as a file in the build tree, so each of the many test
// processes CTest starts only loads it. The file is rebuilt when the test program is newer
// (the model code may have changed).
#pragma once

#include <filesystem>
#include <string>
#include <unistd.h>

#include "nodes/face_model/face_model.h"

namespace dde::face::testing {

// Identity modes the test model keeps: enough to exercise the identity paths, few enough to
// keep the file small.
inline constexpr int kTestIdentityCount = 10;

inline const FaceModel& testModel() {
  static const FaceModel model = [] {
    const std::filesystem::path file =
        std::filesystem::path(DDE_BINARY_DIR) / "tests" / "face_model" /
        ("test_model_" + std::to_string(kTestIdentityCount) + ".ddem");
    std::error_code error;
    const auto self = std::filesystem::last_write_time("/proc/self/exe", error);
    if (!error && std::filesystem::exists(file) && std::filesystem::last_write_time(file) > self) {
      try {
        return FaceModel::load(file);
      } catch (const ModelError&) {
        // A stale or damaged cache: build it again below.
      }
    }
    FaceModel built = FaceModel::build(defaultIctFolder(), kTestIdentityCount);
    built.save(file);
    return built;
  }();
  return model;
}

}  // namespace dde::face::testing
