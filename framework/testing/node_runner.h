// A test runner for one node, in the spirit of MediaPipe's CalculatorRunner: push
// timestamped packets into a node's inputs, run it, and read what it emitted. Usable from
// any module's tests (link dde_framework and the node's module).
//
//   dde::testing::NodeRunner runner("Add", {{"amount", "3"}});   // params as in --set
//   runner.push<std::int64_t>("IN", 1, /*timestamp=*/0).push<std::int64_t>("IN", 5, 10);
//   runner.run();                                    // open, process per timestamp, close
//   EXPECT_EQ(runner.values<std::int64_t>("OUT"), (std::vector<std::int64_t>{4, 8}));
//
// process() is called once per distinct timestamp, in increasing order, with every packet
// pushed at that timestamp (inputs without one are empty), as the runtime would. A source
// (no inputs) is called until it signals end-of-stream, at most maxSourceCalls times.
// Whatever the node throws propagates out of run().
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "framework/node.h"

namespace dde::testing {

class NodeRunner {
 public:
  // Throws std::invalid_argument for an unknown type, an unknown parameter, a value of the
  // wrong type or a missing required parameter.
  explicit NodeRunner(const std::string& type, const std::map<std::string, std::string>& params = {},
                      std::string nodeName = "node");

  template <class T>
  NodeRunner& push(const std::string& tag, T value, Timestamp timestamp) {
    return push(tag, Packet::make(std::move(value), timestamp));
  }
  NodeRunner& push(const std::string& tag, Packet packet);

  void run(int maxSourceCalls = 1'000'000);

  // Every packet emitted on output TAG, in order.
  const std::vector<Packet>& outputs(const std::string& tag) const;
  template <class T>
  std::vector<T> values(const std::string& tag) const {
    std::vector<T> out;
    for (const auto& packet : outputs(tag)) out.push_back(packet.get<T>());
    return out;
  }
  std::vector<Timestamp> timestamps(const std::string& tag) const;
  int processCalls() const { return processCalls_; }
  // The WHY of the node's ctx.stopRun(WHY), if it asked; run() stops calling it then.
  const std::optional<std::string>& stopRequested() const { return stopRun_; }

 private:
  const NodeRegistry::Entry* entry_ = nullptr;
  NodeParams params_;
  std::map<Timestamp, std::vector<Packet>> inputs_;  // per timestamp, one slot per input port
  std::vector<std::vector<Packet>> outputs_;
  int processCalls_ = 0;
  std::optional<std::string> stopRun_;
};

}  // namespace dde::testing
