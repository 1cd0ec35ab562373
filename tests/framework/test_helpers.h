// Helpers shared by the framework tests: temporary graph files and loading them.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "framework/graph.h"

namespace dde::test {

// A fresh folder for this test's files, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("dde_fw_" + std::to_string(::getpid()) + "_" + info->test_suite_name() + "_" + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  // Writes TEXT to NAME inside the folder and returns its path.
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    const auto file = path_ / name;
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file) << text;
    return file;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// Error lines of a load, each as `file:line:column: message` with the folder stripped.
inline std::vector<std::string> errorLines(const GraphLoadResult& result, const std::filesystem::path& folder) {
  std::vector<std::string> lines;
  const std::string prefix = folder.string() + "/";
  for (const auto& error : result.errors) {
    std::string line = error.format();
    if (line.rfind(prefix, 0) == 0) line = line.substr(prefix.size());
    lines.push_back(line);
  }
  return lines;
}

}  // namespace dde::test
