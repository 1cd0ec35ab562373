#include <unistd.h>

#include <fstream>

#define DDE_FUZZ_NO_ENTRY  // the entry point belongs to the target's own source
#include "tests/fuzz/fuzz_targets.h"

namespace dde::fuzz {
namespace {

// The folder lives as long as the process and is removed at exit.
struct ScratchFolder {
  std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("dde_fuzz_" + std::to_string(::getpid()));
  ScratchFolder() { std::filesystem::create_directories(path); }
  ~ScratchFolder() {
    std::error_code error;
    std::filesystem::remove_all(path, error);
  }
};

}  // namespace

std::filesystem::path writeScratchFile(const std::string& name, const std::uint8_t* data, std::size_t size) {
  static const ScratchFolder folder;
  const auto file = folder.path / name;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return file;
}

}  // namespace dde::fuzz
