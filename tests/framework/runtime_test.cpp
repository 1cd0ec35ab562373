// The runtime on real graphs: ordering, joins, back edges, async nodes, errors, stopping,
// statistics and a long run without leaks. No tight timing: the machine may be loaded.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <set>
#include <thread>

#include "framework/runtime.h"
#include "tests/framework/test_helpers.h"
#include "tests/framework/test_nodes.h"

namespace dde {
namespace {

using test::TempDir;

GraphSpec mustLoad(const std::filesystem::path& file, const std::vector<std::string>& overrides = {}) {
  auto loaded = loadGraph(file, overrides);
  std::string errors;
  for (const auto& e : loaded.errors) errors += e.format() + "\n";
  EXPECT_TRUE(loaded.ok()) << errors;
  return std::move(loaded.graph);
}

const NodeStats& statsOf(const RunResult& result, const std::string& name) {
  for (const auto& s : result.stats)
    if (s.name == name) return s;
  throw std::invalid_argument("no stats for " + name);
}

// Records what one input of one node received.
struct Recorder {
  std::mutex mutex;
  std::vector<Packet> packets;
  GraphRunner::Observer observer() {
    return [this](const Packet& p) {
      std::lock_guard lock(mutex);
      packets.push_back(p);
    };
  }
  std::vector<std::int64_t> ints() {
    std::vector<std::int64_t> out;
    for (const auto& p : packets)
      if (!p.empty()) out.push_back(p.get<std::int64_t>());
    return out;
  }
};

TEST(Runtime, ExampleGraphRunsToTheEnd) {
  // Unthrottled and with a quick learner, so the test takes little time.
  const GraphSpec graph = mustLoad("graphs/example.yaml", {"source.rate=0", "learn.delay_ms=2", "print.every=1000"});
  GraphRunner runner(graph);
  Recorder atCount;
  runner.observeInput("count", "IN", atCount.observer());
  const RunResult result = runner.run();
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_EQ(result.frames, 200);
  std::vector<std::int64_t> expected;
  for (std::int64_t i = 0; i < 200; ++i) expected.push_back(i + 1000 + 1000000);
  EXPECT_EQ(atCount.ints(), expected);  // both stages applied, in order
  EXPECT_EQ(statsOf(result, "count").packetsIn, 200);
  EXPECT_EQ(statsOf(result, "stage1/work").packetsOut, 200);
}

TEST(Runtime, ANodeCanStopTheRunAndProgressCountsFinishedFrames) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 0}}\n"
                              "  - {name: stop, type: TestStopAt, params: {at: 50}}\n"
                              "  - {name: sink, type: Count, params: {expect: -1, print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> stop.IN\n"
                              "  - stop.OUT -> sink.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  Recorder atSink;
  runner.observeInput("sink", "IN", atSink.observer());
  const RunResult result = runner.run();
  ASSERT_TRUE(result.ok) << result.error;
  EXPECT_TRUE(result.stopped);
  EXPECT_EQ(result.stopReason, "node 'stop' (TestStopAt): reached 50");
  // Frames in flight when it asked still finish, every one of them reaches the sink.
  EXPECT_GE(result.frames, 51);
  EXPECT_LE(result.frames, 51 + graph.maxInFlight);
  EXPECT_EQ(static_cast<std::int64_t>(atSink.ints().size()), result.frames);
  EXPECT_EQ(runner.progress().done, result.frames);
  EXPECT_EQ(runner.progress().expected, 0);  // an endless counter

  const GraphSpec counted = mustLoad("graphs/example.yaml", {"source.rate=0", "source.count=120", "learn.delay_ms=1",
                                                             "print.every=1000", "count.expect=-1"});
  GraphRunner second(counted);
  ASSERT_TRUE(second.run().ok);
  EXPECT_EQ(second.progress().done, 120);
  EXPECT_EQ(second.progress().expected, 120);
}

TEST(Runtime, SerialSinkSeesTimestampsInOrderAfterParallelWork) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "max_in_flight: 16\n"
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 300}}\n"
                              "  - {name: work, type: Sleep, concurrency: 8, params: {delay_ms: 0.1, jitter_ms: 2}}\n"
                              "  - {name: sink, type: Count, params: {expect: 300, print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> work.IN\n"
                              "  - work.OUT -> sink.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  Recorder atSink;
  runner.observeInput("sink", "IN", atSink.observer());
  const RunResult result = runner.run();
  ASSERT_TRUE(result.ok) << result.error;
  ASSERT_EQ(atSink.packets.size(), 300u);
  for (std::size_t i = 0; i < atSink.packets.size(); ++i) {
    EXPECT_EQ(atSink.packets[i].timestamp(), static_cast<Timestamp>(i));
    EXPECT_EQ(atSink.packets[i].get<std::int64_t>(), static_cast<std::int64_t>(i));
  }
}

TEST(Runtime, FramesInFlightAreBoundedAndSerialNodesNeverOverlap) {
  TempDir dir;
  for (int limit : {1, 3}) {
    test::serialProbePeak() = 0;
    test::parallelProbePeak() = 0;
    const auto file = dir.write("g.yaml",
                                "max_in_flight: " + std::to_string(limit) + "\n"
                                "nodes:\n"
                                "  - {name: source, type: Counter, params: {count: 60}}\n"
                                "  - {name: wide, type: TestParallelProbe}\n"  // unlimited concurrency
                                "  - {name: narrow, type: TestSerialProbe}\n"
                                "  - {name: sink, type: Count, params: {expect: 60, print: false}}\n"
                                "edges:\n"
                                "  - source.OUT -> wide.IN\n"
                                "  - wide.OUT -> narrow.IN\n"
                                "  - narrow.OUT -> sink.IN\n");
    const GraphSpec graph = mustLoad(file);
    GraphRunner runner(graph);
    const RunResult result = runner.run();
    ASSERT_TRUE(result.ok) << result.error;
    EXPECT_GE(test::parallelProbePeak(), 1);
    EXPECT_LE(test::parallelProbePeak(), limit) << "max_in_flight " << limit;
    EXPECT_EQ(test::serialProbePeak(), 1);
  }
}

TEST(Runtime, InputsFromTwoNodesAreJoinedByTimestamp) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "max_in_flight: 8\n"
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 200}}\n"
                              "  - {name: slow, type: Sleep, concurrency: 4, params: {delay_ms: 0, jitter_ms: 1}}\n"
                              "  - {name: plus, type: Add, params: {amount: 100}}\n"
                              "  - {name: sum, type: TestSum}\n"
                              "  - {name: sink, type: Count, params: {expect: 200, print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> slow.IN\n"
                              "  - source.OUT -> plus.IN\n"
                              "  - slow.OUT -> sum.A\n"
                              "  - plus.OUT -> sum.B\n"
                              "  - sum.OUT -> sink.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  Recorder atSink;
  runner.observeInput("sink", "IN", atSink.observer());
  const RunResult result = runner.run();
  ASSERT_TRUE(result.ok) << result.error;
  std::vector<std::int64_t> expected;
  for (std::int64_t i = 0; i < 200; ++i) expected.push_back(2 * i + 100);
  EXPECT_EQ(atSink.ints(), expected);
}

TEST(Runtime, AnEveryFrameNodeIsCalledForFramesWithoutInput) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 10}}\n"
                              "  - {name: even, type: TestEvenOnly}\n"
                              "  - {name: every, type: TestEveryFrame}\n"
                              "  - {name: plain, type: Count, params: {expect: 5, print: false}}\n"
                              "  - {name: sink, type: Count, params: {expect: 10, print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> even.IN\n"
                              "  - even.OUT -> every.IN\n"
                              "  - even.OUT -> plain.IN\n"
                              "  - every.HAD_INPUT -> sink.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  std::vector<bool> hadInput;
  runner.observeInput("sink", "IN", [&](const Packet& p) { hadInput.push_back(p.get<bool>()); });
  const RunResult result = runner.run();
  ASSERT_TRUE(result.ok) << result.error;  // plain (a Count expecting 5) saw only the even ones
  EXPECT_EQ(hadInput, (std::vector<bool>{true, false, true, false, true, false, true, false, true, false}));
}

// COUNT frames through fb to a sink; fb's output also feeds an async Sleep of DELAY_MS whose
// result comes back to fb.FEEDBACK over a back edge. HEADER holds graph-level keys.
RunResult runFeedbackGraph(const std::string& header, int count, int delayMs, Recorder& frames, Recorder& feedback) {
  TempDir dir;
  const std::string n = std::to_string(count);
  const auto file = dir.write("g.yaml",
                              header + "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: " + n + ", rate: 1000}}\n"
                              "  - {name: fb, type: TestFeedback}\n"
                              "  - {name: slow, type: Sleep, async: true, queue: 1, params: {delay_ms: " +
                                  std::to_string(delayMs) + "}}\n"
                              "  - {name: sink, type: Count, params: {expect: " + n + ", print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> fb.IN\n"
                              "  - fb.OUT -> sink.IN\n"
                              "  - fb.OUT -> slow.IN\n"
                              "  - back: slow.OUT -> fb.FEEDBACK\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  runner.observeInput("fb", "IN", frames.observer());
  runner.observeInput("fb", "FEEDBACK", feedback.observer());
  return runner.run();
}

TEST(Runtime, BackEdgeDeliversTheLatestValueWithoutBlocking) {
  Recorder frames, feedback;
  const RunResult result = runFeedbackGraph("", 400, 20, frames, feedback);
  ASSERT_TRUE(result.ok) << result.error;
  ASSERT_EQ(frames.packets.size(), 400u);
  ASSERT_EQ(feedback.packets.size(), 400u);  // one read per frame, present or not
  EXPECT_TRUE(feedback.packets.front().empty());  // nothing fed back yet at the start
  std::set<std::int64_t> distinct;
  Timestamp previous = -1;
  for (std::size_t i = 0; i < feedback.packets.size(); ++i) {
    const Packet& latest = feedback.packets[i];
    if (latest.empty()) {
      EXPECT_EQ(previous, -1) << "feedback disappeared at frame " << i;
      continue;
    }
    // The value is the slow node's latest result: from an earlier frame, never going back.
    EXPECT_LT(latest.timestamp(), frames.packets[i].timestamp());
    EXPECT_GE(latest.timestamp(), previous);
    EXPECT_EQ(latest.get<std::int64_t>(), latest.timestamp() / 1000);  // Counter's value at that time
    previous = latest.timestamp();
    distinct.insert(latest.get<std::int64_t>());
  }
  EXPECT_GE(distinct.size(), 2u);  // it kept updating
  EXPECT_EQ(statsOf(result, "sink").packetsIn, 400);
  EXPECT_GT(statsOf(result, "slow").drops, 0);
}

// A loop edge carries, at frame t, exactly what its producer emitted for frame t-1: from a
// parallel node finishing frames out of order with 8 in flight, and from a node to itself.
TEST(Runtime, LoopEdgeDeliversThePreviousFramesValue) {
  for (const std::string loop : {"work.OUT -> fb.FEEDBACK", "fb.OUT -> fb.FEEDBACK"}) {
    SCOPED_TRACE(loop);
    TempDir dir;
    const auto file = dir.write("g.yaml",
                                "max_in_flight: 8\n"
                                "nodes:\n"
                                "  - {name: source, type: Counter, params: {count: 80, rate: 1000}}\n"
                                "  - {name: work, type: Sleep, concurrency: 4, params: {delay_ms: 1, jitter_ms: 4}}\n"
                                "  - {name: fb, type: TestFeedback}\n"
                                "  - {name: sink, type: Count, params: {expect: 80, print: false}}\n"
                                "edges:\n"
                                "  - source.OUT -> work.IN\n"
                                "  - work.OUT -> fb.IN\n"
                                "  - fb.OUT -> sink.IN\n"
                                "  - loop: " + loop + "\n");
    const GraphSpec graph = mustLoad(file);
    GraphRunner runner(graph);
    Recorder frames, previous;
    runner.observeInput("fb", "IN", frames.observer());
    runner.observeInput("fb", "FEEDBACK", previous.observer());
    const RunResult result = runner.run();
    ASSERT_TRUE(result.ok) << result.error;
    ASSERT_EQ(frames.packets.size(), 80u);
    ASSERT_EQ(previous.packets.size(), 80u);
    EXPECT_TRUE(previous.packets.front().empty());
    for (std::size_t i = 1; i < previous.packets.size(); ++i) {
      ASSERT_FALSE(previous.packets[i].empty()) << "frame " << i;
      EXPECT_EQ(previous.packets[i].timestamp(), frames.packets[i - 1].timestamp()) << "frame " << i;
      EXPECT_EQ(previous.packets[i].get<std::int64_t>(), frames.packets[i - 1].get<std::int64_t>()) << "frame " << i;
    }
  }
}

TEST(Runtime, FeedbackDelayDeliversExactlyTheValueOfFrameTMinusN) {
  // A learner slower than the main path, 4 frames in flight: at frame t the back edge must
  // carry what the learner made of frame t-3, whatever the timing, and no input is dropped.
  Recorder frames, feedback;
  const RunResult result = runFeedbackGraph("max_in_flight: 4\nfeedback_delay: 3\n", 60, 5, frames, feedback);
  ASSERT_TRUE(result.ok) << result.error;
  ASSERT_EQ(frames.packets.size(), 60u);
  ASSERT_EQ(feedback.packets.size(), 60u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_TRUE(feedback.packets[i].empty()) << "frame " << i;
  for (std::size_t i = 3; i < feedback.packets.size(); ++i) {
    ASSERT_FALSE(feedback.packets[i].empty()) << "frame " << i;
    EXPECT_EQ(feedback.packets[i].timestamp(), frames.packets[i - 3].timestamp()) << "frame " << i;
  }
  EXPECT_EQ(statsOf(result, "slow").drops, 0);
  EXPECT_EQ(statsOf(result, "slow").calls, 60);
}

TEST(Runtime, SlowAsyncNodeDoesNotSlowTheMainPath) {
  TempDir dir;
  // 200 frames into a 50 ms async node: 10 s if it were in the way.
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 200}}\n"
                              "  - {name: relay, type: PassThrough}\n"
                              "  - {name: slow, type: Sleep, async: true, queue: 2, params: {delay_ms: 50}}\n"
                              "  - {name: sink, type: Count, params: {expect: 200, print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> relay.IN\n"
                              "  - relay.OUT -> sink.IN\n"
                              "  - relay.OUT -> slow.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  std::atomic<std::chrono::steady_clock::rep> lastAtSink{0};
  const auto start = std::chrono::steady_clock::now();
  runner.observeInput("sink", "IN", [&](const Packet&) {
    lastAtSink = (std::chrono::steady_clock::now() - start).count();
  });
  const RunResult result = runner.run();
  ASSERT_TRUE(result.ok) << result.error;
  const double mainPathSeconds = std::chrono::duration<double>(std::chrono::steady_clock::duration(lastAtSink.load())).count();
  EXPECT_LT(mainPathSeconds, 2.5);     // vs 10 s if the main path waited for the slow node
  EXPECT_LT(result.seconds, 5.0);      // the whole run, including draining the slow node's queue
  const NodeStats& slow = statsOf(result, "slow");
  EXPECT_LT(slow.calls, 100);
  EXPECT_EQ(slow.calls + slow.drops, 200);  // every frame either processed or dropped
  EXPECT_EQ(statsOf(result, "sink").packetsIn, 200);
}

TEST(Runtime, ANodeThatThrowsStopsTheGraphWithAMessageNamingIt) {
  TempDir dir;
  test::closeProbeCount() = 0;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 0}}\n"  // endless
                              "  - {name: broken, type: FailAfter, params: {after: 50}}\n"
                              "  - {name: sink, type: TestCloseProbe}\n"
                              "edges:\n"
                              "  - source.OUT -> broken.IN\n"
                              "  - broken.OUT -> sink.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  const RunResult result = runner.run();
  EXPECT_FALSE(result.ok);
  EXPECT_EQ(result.error, "node 'broken' (FailAfter) failed in process: failing on purpose after 50 packets");
  EXPECT_LE(statsOf(result, "sink").packetsIn, 50);
  EXPECT_EQ(test::closeProbeCount(), 1);  // closed even though the run failed
}

TEST(Runtime, ErrorsInOpenAndCloseAreReportedToo) {
  TempDir dir;
  for (const std::string phase : {"open", "close"}) {
    test::closeProbeCount() = 0;
    const auto file = dir.write("g.yaml",
                                "nodes:\n"
                                "  - {name: source, type: Counter, params: {count: 5}}\n"
                                "  - {name: sink, type: TestCloseProbe}\n"
                                "  - {name: broken, type: FailAfter, params: {after: 1, phase: " + phase + "}}\n"
                                "edges:\n"
                                "  - source.OUT -> broken.IN\n"
                                "  - source.OUT -> sink.IN\n");
    const GraphSpec graph = mustLoad(file);
    GraphRunner runner(graph);
    const RunResult result = runner.run();
    EXPECT_FALSE(result.ok) << phase;
    EXPECT_EQ(result.error, "node 'broken' (FailAfter) failed in " + phase + ": failing on purpose in " + phase);
    EXPECT_EQ(test::closeProbeCount(), phase == "close" ? 1 : 0) << "a node opened is closed, one never opened is not";
  }
}

TEST(Runtime, WaitUntilOpenSaysWhetherEveryNodeOpened) {
  TempDir dir;
  for (const std::string phase : {"open", "process"}) {
    const auto file = dir.write("g.yaml",
                                "nodes:\n"
                                "  - {name: source, type: Counter, params: {count: 5}}\n"
                                "  - {name: broken, type: FailAfter, params: {after: 1, phase: " + phase + "}}\n"
                                "edges:\n"
                                "  - source.OUT -> broken.IN\n");
    const GraphSpec graph = mustLoad(file);
    GraphRunner runner(graph);
    RunResult result;
    std::thread running([&] { result = runner.run(); });
    EXPECT_EQ(runner.waitUntilOpen(), phase == "process") << phase;
    running.join();
    EXPECT_FALSE(result.ok) << phase;
    EXPECT_TRUE(runner.waitUntilOpen() == (phase == "process")) << "the answer stays after the run";
  }
}

TEST(Runtime, SourceBugsAndWrongTypesStopTheRun) {
  TempDir dir;
  const auto stuck = dir.write("stuck.yaml",
                               "nodes:\n  - {name: clock, type: TestStuckClock}\n  - {name: sink, type: Count, params: {print: false}}\n"
                               "edges:\n  - clock.OUT -> sink.IN\n");
  const GraphSpec stuckGraph = mustLoad(stuck);
  GraphRunner stuckRunner(stuckGraph);
  const RunResult stuckResult = stuckRunner.run();
  EXPECT_FALSE(stuckResult.ok);
  EXPECT_EQ(stuckResult.error, "node 'clock' (TestStuckClock) failed in process: timestamps must increase, got 1 after 1");

  const auto wrong = dir.write("wrong.yaml",
                               "nodes:\n  - {name: source, type: Counter}\n  - {name: liar, type: TestWrongType}\n"
                               "  - {name: sink, type: Count, params: {print: false}}\n"
                               "edges:\n  - source.OUT -> liar.IN\n  - liar.OUT -> sink.IN\n");
  const GraphSpec wrongGraph = mustLoad(wrong);
  GraphRunner wrongRunner(wrongGraph);
  const RunResult wrongResult = wrongRunner.run();
  EXPECT_FALSE(wrongResult.ok);
  EXPECT_EQ(wrongResult.error, "node 'liar' (TestWrongType) failed in process: node 'liar' emits String on OUT, declared as Int");
}

TEST(Runtime, RequestStopEndsAnEndlessRunCleanly) {
  TempDir dir;
  test::closeProbeCount() = 0;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 0, rate: 1000}}\n"
                              "  - {name: slow, type: Sleep, async: true, params: {delay_ms: 5}}\n"
                              "  - {name: sink, type: TestCloseProbe}\n"
                              "edges:\n"
                              "  - source.OUT -> sink.IN\n"
                              "  - source.OUT -> slow.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  // Stop once frames flow (a fixed delay can pass before a cold start under ThreadSanitizer
  // has produced the first frame).
  std::atomic<int> seen{0};
  runner.observeInput("sink", "IN", [&](const Packet& packet) { seen += packet.empty() ? 0 : 1; });
  std::thread stopper([&] {
    while (seen.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    runner.requestStop();
  });
  const RunResult result = runner.run();
  stopper.join();
  EXPECT_TRUE(result.ok) << result.error;
  EXPECT_TRUE(result.stopped);
  EXPECT_GT(result.frames, 0);
  EXPECT_EQ(statsOf(result, "sink").packetsIn, result.frames);  // frames in flight completed
  EXPECT_EQ(test::closeProbeCount(), 1);
}

TEST(Runtime, StatisticsCountPacketsAndTimeProcess) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 40}}\n"
                              "  - {name: work, type: Sleep, params: {delay_ms: 2}}\n"
                              "  - {name: sink, type: Count, params: {print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> work.IN\n"
                              "  - work.OUT -> sink.IN\n");
  const GraphSpec graph = mustLoad(file);
  GraphRunner runner(graph);
  const RunResult result = runner.run();
  ASSERT_TRUE(result.ok) << result.error;
  const NodeStats& work = statsOf(result, "work");
  EXPECT_EQ(work.type, "Sleep");
  EXPECT_EQ(work.packetsIn, 40);
  EXPECT_EQ(work.packetsOut, 40);
  EXPECT_EQ(work.calls, 40);
  EXPECT_EQ(work.drops, 0);
  EXPECT_GE(work.p50Ms, 1.9);  // sleeps at least 2 ms (bucket resolution 1/64)
  EXPECT_GE(work.p99Ms, work.p50Ms);
  EXPECT_EQ(statsOf(result, "source").packetsOut, 40);
  const std::string table = formatStats(result.stats);
  EXPECT_NE(table.find("p50 ms"), std::string::npos);
  EXPECT_NE(table.find("work"), std::string::npos);
}

TEST(Runtime, OneHundredThousandPacketsThroughFiveNodesLeaveNothingBehind) {
  TempDir dir;
  const auto file = dir.write("g.yaml",
                              "max_in_flight: 16\n"
                              "nodes:\n"
                              "  - {name: source, type: Counter, params: {count: 100000}}\n"
                              "  - {name: a, type: Add, params: {amount: 1}}\n"
                              "  - {name: b, type: Add, params: {amount: 2}}\n"
                              "  - {name: relay, type: PassThrough}\n"
                              "  - {name: sink, type: Count, params: {expect: 100000, print: false}}\n"
                              "edges:\n"
                              "  - source.OUT -> a.IN\n"
                              "  - a.OUT -> b.IN\n"
                              "  - b.OUT -> relay.IN\n"
                              "  - relay.OUT -> sink.IN\n");
  const std::int64_t before = Packet::liveCount();
  {
    const GraphSpec graph = mustLoad(file);
    GraphRunner runner(graph);
    std::int64_t sum = 0;
    runner.observeInput("sink", "IN", [&](const Packet& p) { sum += p.get<std::int64_t>(); });
    const RunResult result = runner.run();
    ASSERT_TRUE(result.ok) << result.error;
    EXPECT_EQ(result.frames, 100000);
    EXPECT_EQ(sum, 99999LL * 100000 / 2 + 3LL * 100000);
    EXPECT_EQ(statsOf(result, "relay").packetsOut, 100000);
  }
  EXPECT_EQ(Packet::liveCount(), before);  // every payload freed (ASan's leak check covers the rest)
}

}  // namespace
}  // namespace dde
