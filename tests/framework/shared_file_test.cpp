// framework/shared_file.h: one copy per file while anyone holds it, a fresh one when the file
// changes, nothing kept when the loader throws.
#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>

#include "framework/shared_file.h"
#include "tests/framework/test_helpers.h"

namespace dde {
namespace {

struct Text {
  std::string content;
  static inline int loads = 0;
  static Text load(const std::filesystem::path& file) {
    ++loads;
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot read " + file.string());
    return {std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>())};
  }
};

std::shared_ptr<const Text> shared(const std::filesystem::path& file) { return sharedFile<Text>(file, &Text::load); }

TEST(SharedFile, NodesNamingTheSameFileShareOneCopy) {
  test::TempDir dir;
  const auto file = dir.write("model.txt", "first");
  Text::loads = 0;
  const auto a = shared(file);
  const auto b = shared(dir.path() / "." / "model.txt");  // the same file by another name
  EXPECT_EQ(a.get(), b.get());
  EXPECT_EQ(Text::loads, 1);
  EXPECT_EQ(b->content, "first");

  std::ofstream(file) << "second, longer";  // rewritten: a new copy, the old one stays valid
  const auto c = shared(file);
  EXPECT_NE(c.get(), a.get());
  EXPECT_EQ(c->content, "second, longer");
  EXPECT_EQ(a->content, "first");
  EXPECT_EQ(Text::loads, 2);
}

TEST(SharedFile, ACopyNobodyHoldsIsLoadedAgainAndAFailedLoadKeepsNothing) {
  test::TempDir dir;
  const auto file = dir.write("model.txt", "text");
  Text::loads = 0;
  shared(file).reset();
  shared(file).reset();
  EXPECT_EQ(Text::loads, 2);
  EXPECT_THROW(shared(dir.path() / "missing.txt"), std::runtime_error);
  EXPECT_THROW(shared(dir.path() / "missing.txt"), std::runtime_error);
}

}  // namespace
}  // namespace dde
