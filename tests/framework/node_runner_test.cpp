// The node test runner, exercised on the built-in nodes.
#include <gtest/gtest.h>

#include "framework/testing/node_runner.h"
#include "tests/framework/test_nodes.h"

namespace dde {
namespace {

using testing::NodeRunner;

TEST(NodeRunner, AddKeepsTimestampsAndAddsTheAmount) {
  NodeRunner runner("Add", {{"amount", "3"}});
  runner.push<std::int64_t>("IN", 1, 0).push<std::int64_t>("IN", 5, 10).push<std::int64_t>("IN", -3, 20);
  runner.run();
  EXPECT_EQ(runner.values<std::int64_t>("OUT"), (std::vector<std::int64_t>{4, 8, 0}));
  EXPECT_EQ(runner.timestamps("OUT"), (std::vector<Timestamp>{0, 10, 20}));
  EXPECT_EQ(runner.processCalls(), 3);
}

TEST(NodeRunner, TheExampleInNodeHWorks) {
  NodeRunner runner("Scale", {{"factor", "3"}});
  runner.push<std::int64_t>("IN", 2, 0).push<std::int64_t>("IN", -1, 7);
  runner.run();
  EXPECT_EQ(runner.values<std::int64_t>("OUT"), (std::vector<std::int64_t>{6, -3}));
  EXPECT_EQ(runner.timestamps("OUT"), (std::vector<Timestamp>{0, 7}));
}

TEST(NodeRunner, ProcessesTimestampsInOrderWhateverThePushOrder) {
  NodeRunner runner("Add", {{"amount", "0"}});
  runner.push<std::int64_t>("IN", 30, 30).push<std::int64_t>("IN", 10, 10).push<std::int64_t>("IN", 20, 20);
  runner.run();
  EXPECT_EQ(runner.values<std::int64_t>("OUT"), (std::vector<std::int64_t>{10, 20, 30}));
}

TEST(NodeRunner, CounterEmitsCountIntegersThenEndsTheStream) {
  NodeRunner runner("Counter", {{"count", "4"}, {"start", "7"}});
  runner.run();
  EXPECT_EQ(runner.values<std::int64_t>("OUT"), (std::vector<std::int64_t>{7, 8, 9, 10}));
  EXPECT_EQ(runner.timestamps("OUT"), (std::vector<Timestamp>{0, 1, 2, 3}));
  EXPECT_EQ(runner.processCalls(), 5);  // the fifth call ends the stream
}

TEST(NodeRunner, CounterWithARateStampsMicrosecondsOfItsClock) {
  NodeRunner runner("Counter", {{"count", "3"}, {"rate", "1000"}});
  runner.run();
  EXPECT_EQ(runner.timestamps("OUT"), (std::vector<Timestamp>{0, 1000, 2000}));
}

TEST(NodeRunner, PassThroughAndSleepForwardTheSamePayload) {
  Packet big = Packet::make(test::Image{std::vector<unsigned char>(640 * 480 * 3, 1)}, 5);
  for (const char* type : {"PassThrough", "Sleep"}) {
    NodeRunner runner(type, std::string(type) == "Sleep" ? std::map<std::string, std::string>{{"delay_ms", "1"}}
                                                         : std::map<std::string, std::string>{});
    runner.push("IN", big);
    runner.run();
    ASSERT_EQ(runner.outputs("OUT").size(), 1u) << type;
    EXPECT_EQ(&runner.outputs("OUT")[0].get<test::Image>(), &big.get<test::Image>()) << type;
    EXPECT_EQ(runner.outputs("OUT")[0].timestamp(), 5) << type;
  }
}

TEST(NodeRunner, ToTextDescribesPackets) {
  NodeRunner runner("ToText");
  runner.push("IN", Packet::make(test::Point{3, 4}, 1)).push<std::int64_t>("IN", 12, 2);
  runner.run();
  EXPECT_EQ(runner.values<std::string>("OUT"), (std::vector<std::string>{"(3, 4)", "12"}));
}

TEST(NodeRunner, FailAfterThrowsOnThePacketAfterItsLimit) {
  NodeRunner runner("FailAfter", {{"after", "2"}});
  for (int i = 0; i < 5; ++i) runner.push<std::int64_t>("IN", i, i);
  EXPECT_THROW(runner.run(), std::runtime_error);
  EXPECT_EQ(runner.outputs("OUT").size(), 2u);
}

TEST(NodeRunner, CountChecksItsExpectation) {
  NodeRunner ok("Count", {{"expect", "2"}, {"print", "false"}});
  ok.push<std::int64_t>("IN", 1, 0).push<std::int64_t>("IN", 1, 1);
  EXPECT_NO_THROW(ok.run());
  NodeRunner wrong("Count", {{"expect", "3"}, {"print", "false"}});
  wrong.push<std::int64_t>("IN", 1, 0);
  try {
    wrong.run();
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "expected 3 packets, got 1");
  }
}

TEST(NodeRunner, JoinsInputsAtTheSameTimestamp) {
  NodeRunner runner("TestSum");
  runner.push<std::int64_t>("A", 1, 0).push<std::int64_t>("B", 10, 0).push<std::int64_t>("A", 2, 5).push<std::int64_t>("B", 20, 5);
  runner.run();
  EXPECT_EQ(runner.values<std::int64_t>("OUT"), (std::vector<std::int64_t>{11, 22}));
}

TEST(NodeRunner, RejectsBadSetUpWithClearMessages) {
  EXPECT_THROW(NodeRunner("Ad"), std::invalid_argument);
  EXPECT_THROW(NodeRunner("Add", {{"amont", "1"}}), std::invalid_argument);
  EXPECT_THROW(NodeRunner("Add", {{"amount", "x"}}), std::invalid_argument);
  EXPECT_THROW(NodeRunner("FailAfter"), std::invalid_argument);  // 'after' is required
  NodeRunner runner("Add");
  EXPECT_THROW(runner.push<std::int64_t>("INPUT", 1, 0), std::invalid_argument);
  runner.push<std::int64_t>("IN", 1, 0);
  EXPECT_THROW(runner.push<std::int64_t>("IN", 2, 0), std::invalid_argument);  // same timestamp twice
}

TEST(NodeRunner, ANodeEmittingTheWrongTypeIsCaught) {
  NodeRunner runner("TestWrongType");
  runner.push<std::int64_t>("IN", 1, 0);
  try {
    runner.run();
    FAIL() << "no exception";
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "node 'node' emits String on OUT, declared as Int");
  }
}

}  // namespace
}  // namespace dde
