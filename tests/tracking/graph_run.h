// Runs a shipped graph to the end of its source with `--set` style overrides, for the
// end-to-end tests: success, or the load or run error as the assertion's message.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "framework/graph.h"
#include "framework/runtime.h"

namespace dde {

inline ::testing::AssertionResult runGraph(const std::string& file, const std::vector<std::string>& overrides) {
  const GraphLoadResult loaded = loadGraph(file, overrides);
  if (!loaded.ok())
    return ::testing::AssertionFailure() << file << ": " << (loaded.errors.empty() ? "" : loaded.errors.front().message);
  GraphRunner runner(loaded.graph);
  const RunResult result = runner.run();
  if (!result.ok) return ::testing::AssertionFailure() << file << ": " << result.error;
  return ::testing::AssertionSuccess();
}

}  // namespace dde
