// Every graph shipped in graphs/ validates against the registered nodes (the deliberately
// broken example excepted, which must not).
#include <gtest/gtest.h>

#include <filesystem>

#include "framework/graph.h"

namespace dde {
namespace {

TEST(ShippedGraphs, EveryGraphValidates) {
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator("graphs")) {
    if (entry.path().extension() != ".yaml") continue;
    const GraphLoadResult loaded = loadGraph(entry.path());
    if (entry.path().filename() == "broken_example.yaml") {
      EXPECT_FALSE(loaded.ok());
      continue;
    }
    std::string errors;
    for (const auto& error : loaded.errors) errors += error.message + "\n";
    EXPECT_TRUE(loaded.ok()) << entry.path() << ":\n" << errors;
    ++checked;
  }
  EXPECT_GE(checked, 4);  // example, video, webcam, avatar
}

}  // namespace
}  // namespace dde
