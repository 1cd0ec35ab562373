// The framework's built-in, generic node types (module dde_core). They know nothing about
// faces: they make numbers, pass packets on, wait, fail on purpose and print, which is what
// the example graph, the framework's tests and its benchmark need.
//
//   Counter      source of integers 0, 1, 2, ... at a given rate
//   Add          adds a constant to integers
//   PassThrough  forwards any packet unchanged (shares the payload)
//   Sleep        forwards any packet after a delay (stands in for real work)
//   ToText       turns any packet into its text
//   FailAfter    forwards packets, then throws (to exercise error handling)
//   Print        prints packets, and optionally the latest value of a feedback input
//   Count        counts packets; can check the count at the end
#include <chrono>
#include <cstdint>
#include <iostream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "framework/node.h"

namespace dde::core {

namespace {
using Clock = std::chrono::steady_clock;

std::string describeTimestamp(Timestamp timestamp) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3fs", static_cast<double>(timestamp) / 1e6);
  return text;
}
}  // namespace

// Emits COUNT integers start, start+1, ...; at RATE per second when rate > 0 (timestamps
// i/rate seconds), else as fast as the graph takes them (timestamps 0, 1, 2 µs...).
//   YAML: - {name: source, type: Counter, params: {count: 100, rate: 30}}
class CounterNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("emits the integers start, start+1, ... (count of them) at a fixed rate")
        .output<std::int64_t>("OUT", "the integers")
        .param<std::int64_t>("count", 10, "how many integers to emit; 0 means no end (stop with Ctrl-C)")
        .range(0, std::nullopt)
        .param<double>("rate", 0.0, "integers per second; 0 means as fast as the graph takes them")
        .range(0, 1e6)
        .param<std::int64_t>("start", 0, "the first integer");
  }
  void open(const NodeParams& params) override {
    count_ = params.get<std::int64_t>("count");
    rate_ = params.get<double>("rate");
    next_ = params.get<std::int64_t>("start");
    if (count_ < 0) throw std::invalid_argument("count must be >= 0, got " + std::to_string(count_));
    if (rate_ < 0) throw std::invalid_argument("rate must be >= 0, got " + std::to_string(rate_));
  }
  void process(ProcessContext& ctx) override {
    if (count_ > 0 && emitted_ >= count_) return ctx.endOfStream();
    if (rate_ > 0) {
      const auto due = std::chrono::duration<double>(static_cast<double>(emitted_) / rate_);
      if (emitted_ == 0) start_ = Clock::now();
      std::this_thread::sleep_until(start_ + std::chrono::duration_cast<Clock::duration>(due));
      ctx.setTimestamp(static_cast<Timestamp>(static_cast<double>(emitted_) * 1e6 / rate_));
    } else {
      ctx.setTimestamp(emitted_);
    }
    ctx.emit("OUT", next_++);
    ++emitted_;
  }
  std::int64_t expectedFrames() const override { return count_; }

 private:
  std::int64_t count_ = 0, next_ = 0, emitted_ = 0;
  double rate_ = 0;
  Clock::time_point start_;
};
DDE_NODE(Counter, CounterNode);

// OUT = IN + amount.   YAML: - {name: offset, type: Add, params: {amount: 1000}}
class AddNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("adds a constant to integers")
        .input<std::int64_t>("IN", "integers")
        .output<std::int64_t>("OUT", "IN + amount")
        .param<std::int64_t>("amount", 1, "what to add")
        .parallel();
  }
  void open(const NodeParams& params) override { amount_ = params.get<std::int64_t>("amount"); }
  void process(ProcessContext& ctx) override { ctx.emit("OUT", ctx.get<std::int64_t>("IN") + amount_); }

 private:
  std::int64_t amount_ = 0;
};
DDE_NODE(Add, AddNode);

// Forwards every packet unchanged; the payload is shared, not copied.
//   YAML: - {name: relay, type: PassThrough}
class PassThroughNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("forwards any packet unchanged (the payload is shared, not copied)")
        .input<AnyPacket>("IN", "any packets")
        .output<AnyPacket>("OUT", "the same packets")
        .parallel();
  }
  void process(ProcessContext& ctx) override { ctx.emit("OUT", ctx.input("IN")); }
};
DDE_NODE(PassThrough, PassThroughNode);

// Forwards every packet after delay_ms plus up to jitter_ms more (the extra is a fixed
// function of the timestamp, so runs repeat). Stands in for real work in examples and tests.
//   YAML: - {name: work, type: Sleep, concurrency: 4, params: {delay_ms: 5, jitter_ms: 5}}
class SleepNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("forwards any packet after a delay (stands in for real work)")
        .input<AnyPacket>("IN", "any packets")
        .output<AnyPacket>("OUT", "the same packets, later")
        .param<double>("delay_ms", 10.0, "how long each packet waits, in milliseconds")
        .range(0, 60000)
        .param<double>("jitter_ms", 0.0, "up to this much more, varying with the timestamp, in milliseconds")
        .range(0, 60000)
        .parallel();
  }
  void open(const NodeParams& params) override {
    delayMs_ = params.get<double>("delay_ms");
    jitterMs_ = params.get<double>("jitter_ms");
    if (delayMs_ < 0 || jitterMs_ < 0) throw std::invalid_argument("delay_ms and jitter_ms must be >= 0");
  }
  void process(ProcessContext& ctx) override {
    // Knuth's multiplicative hash spreads consecutive timestamps over [0, 1).
    const double spread = static_cast<double>((static_cast<std::uint64_t>(ctx.timestamp()) * 2654435761u) % 1000) / 1000.0;
    std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(delayMs_ + jitterMs_ * spread));
    ctx.emit("OUT", ctx.input("IN"));
  }

 private:
  double delayMs_ = 0, jitterMs_ = 0;
};
DDE_NODE(Sleep, SleepNode);

// Describes any packet as text (its type's operator<<, else "<TypeName>").
//   YAML: - {name: text, type: ToText}
class ToTextNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("turns any packet into its text")
        .input<AnyPacket>("IN", "any packets")
        .output<std::string>("OUT", "the packet as text")
        .parallel();
  }
  void process(ProcessContext& ctx) override { ctx.emit("OUT", ctx.input("IN").describe()); }
};
DDE_NODE(ToText, ToTextNode);

// Forwards `after` packets, then throws; with phase "open" or "close" it throws there
// instead. Exists to exercise (and demonstrate) how a graph stops on an error.
//   YAML: - {name: broken, type: FailAfter, params: {after: 10}}
class FailAfterNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("forwards packets, then throws on purpose (to test error handling)")
        .input<AnyPacket>("IN", "any packets")
        .output<AnyPacket>("OUT", "the packets before the failure")
        .requiredParam<std::int64_t>("after", "packets forwarded before process() throws")
        .range(0, std::nullopt)
        .param<std::string>("phase", "process", "where to throw: open, process or close")
        .choices({"open", "process", "close"});
  }
  void open(const NodeParams& params) override {
    after_ = params.get<std::int64_t>("after");
    phase_ = params.get<std::string>("phase");
    if (phase_ != "open" && phase_ != "process" && phase_ != "close")
      throw std::invalid_argument("phase must be open, process or close, got '" + phase_ + "'");
    if (phase_ == "open") throw std::runtime_error("failing on purpose in open");
  }
  void process(ProcessContext& ctx) override {
    if (phase_ == "process" && seen_ >= after_)
      throw std::runtime_error("failing on purpose after " + std::to_string(after_) + " packets");
    ++seen_;
    ctx.emit("OUT", ctx.input("IN"));
  }
  void close() override {
    if (phase_ == "close") throw std::runtime_error("failing on purpose in close");
  }

 private:
  std::int64_t after_ = 0, seen_ = 0;
  std::string phase_;
};
DDE_NODE(FailAfter, FailAfterNode);

// Prints every `every`-th packet to standard output as "prefix t=1.234s value", with the
// latest packet of the optional LATEST input (a back edge, say) and how old it is.
//   YAML: - {name: print, type: Print, params: {every: 10, prefix: "out"}}
class PrintNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("prints packets to standard output")
        .input<AnyPacket>("IN", "what to print")
        .optionalInput<AnyPacket>("LATEST", "a value printed alongside, e.g. the latest feedback")
        .param<std::int64_t>("every", 1, "print one packet in this many")
        .range(1, std::nullopt)
        .param<std::string>("prefix", "", "text printed before each line (default: the node's name)");
  }
  void open(const NodeParams& params) override {
    every_ = params.get<std::int64_t>("every");
    if (every_ < 1) throw std::invalid_argument("every must be >= 1, got " + std::to_string(every_));
    prefix_ = params.get<std::string>("prefix");
    if (prefix_.empty()) prefix_ = params.nodeName();
  }
  void process(ProcessContext& ctx) override {
    if (seen_++ % every_ != 0 || !ctx.has("IN")) return;
    std::string line = prefix_ + " t=" + describeTimestamp(ctx.timestamp()) + " " + ctx.input("IN").describe();
    if (const Packet& latest = ctx.input("LATEST"); !latest.empty())
      line += "  (latest " + latest.describe() + " from t=" + describeTimestamp(latest.timestamp()) + ")";
    std::cout << line << std::endl;
  }

 private:
  std::int64_t every_ = 1, seen_ = 0;
  std::string prefix_;
};
DDE_NODE(Print, PrintNode);

// Counts packets. At the end prints "<name>: N packets" (print: true) and fails the run when
// `expect` >= 0 and the count differs.
//   YAML: - {name: sink, type: Count, params: {expect: 100}}
class CountNode : public Node {
 public:
  static void contract(NodeContract& c) {
    c.summary("counts packets; optionally checks the count at the end")
        .input<AnyPacket>("IN", "what to count")
        .param<std::int64_t>("expect", -1, "fail at the end unless exactly this many arrived; -1: no check")
        .range(-1, std::nullopt)
        .param<bool>("print", true, "print the count at the end");
  }
  void open(const NodeParams& params) override {
    expect_ = params.get<std::int64_t>("expect");
    print_ = params.get<bool>("print");
    name_ = params.nodeName();
  }
  void process(ProcessContext&) override { ++count_; }
  void close() override {
    if (print_) std::cout << name_ << ": " << count_ << " packets" << std::endl;
    if (expect_ >= 0 && count_ != expect_)
      throw std::runtime_error("expected " + std::to_string(expect_) + " packets, got " + std::to_string(count_));
  }

 private:
  std::int64_t expect_ = -1, count_ = 0;
  bool print_ = true;
  std::string name_;
};
DDE_NODE(Count, CountNode);

}  // namespace dde::core
