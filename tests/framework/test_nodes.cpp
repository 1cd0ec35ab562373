// Test-only node types (see test_nodes.h). Linked into the test program directly, so their
// registrations are kept.
#include "tests/framework/test_nodes.h"

#include <chrono>
#include <thread>

#include "framework/node.h"

namespace dde::test {

std::atomic<int>& closeProbeCount() {
  static std::atomic<int> count{0};
  return count;
}

std::atomic<int>& serialProbePeak() {
  static std::atomic<int> peak{0};
  return peak;
}

std::atomic<int>& parallelProbePeak() {
  static std::atomic<int> peak{0};
  return peak;
}

namespace {

// The example at the top of framework/node.h, verbatim, so it is known to compile and work.
class ScaleNode : public dde::Node {
 public:
  static void contract(dde::NodeContract& c) {
    c.summary("multiplies integers by a factor")
        .input<std::int64_t>("IN", "the numbers")
        .output<std::int64_t>("OUT", "IN times factor")
        .param<std::int64_t>("factor", 2, "the multiplier")
        .parallel();                        // process() is thread-safe
  }
  void open(const dde::NodeParams& params) override {
    factor_ = params.get<std::int64_t>("factor");
  }
  void process(dde::ProcessContext& ctx) override {
    ctx.emit("OUT", ctx.get<std::int64_t>("IN") * factor_);  // timestamp of the input
  }
 private:
  std::int64_t factor_ = 1;
};
DDE_NODE(Scale, ScaleNode);

// Forwards IN after 1 ms, recording how many calls overlap.
template <bool Parallel>
class ConcurrencyProbeNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: measures overlapping calls").input<AnyPacket>("IN", "anything").output<AnyPacket>("OUT", "IN");
    if (Parallel) c.parallel();
  }
  void process(ProcessContext& ctx) override {
    static std::atomic<int> running{0};
    const int now = ++running;
    std::atomic<int>& peak = Parallel ? parallelProbePeak() : serialProbePeak();
    for (int seen = peak.load(); now > seen && !peak.compare_exchange_weak(seen, now);) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    --running;
    ctx.emit("OUT", ctx.input("IN"));
  }
};
using SerialProbeNode = ConcurrencyProbeNode<false>;
using ParallelProbeNode = ConcurrencyProbeNode<true>;
DDE_NODE(TestSerialProbe, SerialProbeNode);
DDE_NODE(TestParallelProbe, ParallelProbeNode);

// OUT = A + B (two main-path inputs: joined by timestamp).
class SumNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: adds two integer streams")
        .input<std::int64_t>("A", "first")
        .input<std::int64_t>("B", "second")
        .output<std::int64_t>("OUT", "A + B");
  }
  void process(ProcessContext& ctx) override { ctx.emit("OUT", ctx.get<std::int64_t>("A") + ctx.get<std::int64_t>("B")); }
};
DDE_NODE(TestSum, SumNode);

// Forwards IN; reads the optional FEEDBACK (tests observe what it saw).
class FeedbackNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: forwards IN, reads FEEDBACK")
        .input<std::int64_t>("IN", "numbers")
        .optionalInput<std::int64_t>("FEEDBACK", "latest feedback")
        .output<std::int64_t>("OUT", "IN");
  }
  void process(ProcessContext& ctx) override { ctx.emit("OUT", ctx.get<std::int64_t>("IN")); }
};
DDE_NODE(TestFeedback, FeedbackNode);

// Emits `count` points (i, 2i).
class PointSourceNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: emits points").output<Point>("OUT", "points").param<std::int64_t>("count", 3, "how many");
  }
  void open(const NodeParams& params) override { count_ = params.get<std::int64_t>("count"); }
  void process(ProcessContext& ctx) override {
    if (next_ >= count_) return ctx.endOfStream();
    ctx.setTimestamp(next_ * 10);
    ctx.emit("OUT", Point{static_cast<int>(next_), static_cast<int>(2 * next_)});
    ++next_;
  }

 private:
  std::int64_t count_ = 0, next_ = 0;
};
DDE_NODE(TestPointSource, PointSourceNode);

class PointSinkNode : public Node {
 public:
  static void contract(NodeContract& c) { c.summary("test: takes points").input<Point>("IN", "points"); }
  void process(ProcessContext& ctx) override { (void)ctx.get<Point>("IN"); }
};
DDE_NODE(TestPointSink, PointSinkNode);

// A source whose timestamps stop increasing after two packets (a bug the runtime reports).
class StuckClockNode : public Node {
 public:
  static void contract(NodeContract& c) { c.summary("test: repeats a timestamp").output<std::int64_t>("OUT", "numbers"); }
  void process(ProcessContext& ctx) override {
    ctx.setTimestamp(next_ < 2 ? next_ : 1);
    ctx.emit("OUT", next_++);
  }

 private:
  std::int64_t next_ = 0;
};
DDE_NODE(TestStuckClock, StuckClockNode);

// Declares OUT as Int but emits a String (a bug the runtime reports).
class WrongTypeNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: emits the wrong type").input<AnyPacket>("IN", "anything").output<std::int64_t>("OUT", "claims Int");
  }
  void process(ProcessContext& ctx) override { ctx.emit("OUT", std::string("not a number")); }
};
DDE_NODE(TestWrongType, WrongTypeNode);

// A sink that counts its close() calls.
class CloseProbeNode : public Node {
 public:
  static void contract(NodeContract& c) { c.summary("test: counts closes").input<AnyPacket>("IN", "anything"); }
  void process(ProcessContext&) override {}
  void close() override { ++closeProbeCount(); }
};
DDE_NODE(TestCloseProbe, CloseProbeNode);

// Passes integers on and asks the run to stop at the first one >= at (as a closed preview
// window does).
class StopAtNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: stops the run at a value")
        .input<std::int64_t>("IN", "integers")
        .output<std::int64_t>("OUT", "IN")
        .param<std::int64_t>("at", 10, "the value that stops the run");
  }
  void open(const NodeParams& params) override { at_ = params.get<std::int64_t>("at"); }
  void process(ProcessContext& ctx) override {
    const std::int64_t value = ctx.get<std::int64_t>("IN");
    if (value >= at_) ctx.stopRun("reached " + std::to_string(value));
    ctx.emit("OUT", value);
  }

 private:
  std::int64_t at_ = 10;
};
DDE_NODE(TestStopAt, StopAtNode);

// Passes even integers on and emits nothing for odd ones.
class EvenOnlyNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: drops odd integers").input<std::int64_t>("IN", "integers").output<std::int64_t>("OUT", "the even ones");
  }
  void process(ProcessContext& ctx) override {
    if (ctx.get<std::int64_t>("IN") % 2 == 0) ctx.emit("OUT", ctx.get<std::int64_t>("IN"));
  }
};
DDE_NODE(TestEvenOnly, EvenOnlyNode);

// A sink called for every frame (everyFrame): OUT says whether IN held a packet.
class EveryFrameNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("test: called on every frame")
        .input<std::int64_t>("IN", "integers, or nothing")
        .output<bool>("HAD_INPUT", "whether IN held a packet")
        .everyFrame();
  }
  void process(ProcessContext& ctx) override { ctx.emit("HAD_INPUT", ctx.has("IN")); }
};
DDE_NODE(TestEveryFrame, EveryFrameNode);

}  // namespace
}  // namespace dde::test
