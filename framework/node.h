// Nodes: the units of work a graph wires together.
//
// A node type is a class derived from dde::Node with a static contract() that declares its
// ports, parameters and concurrency, registered under an UpperCamel name with DDE_NODE in its
// .cpp file. A complete node:
//
//   #include "framework/node.h"
//
//   // Multiplies integers by a factor.
//   //   in:  IN (Int)   out: OUT (Int)   params: factor (Int, default 2)
//   //   YAML: - {name: double, type: Scale, params: {factor: 2}}
//   class ScaleNode : public dde::Node {
//    public:
//     static void contract(dde::NodeContract& c) {
//       c.summary("multiplies integers by a factor")
//           .input<std::int64_t>("IN", "the numbers")
//           .output<std::int64_t>("OUT", "IN times factor")
//           .param<std::int64_t>("factor", 2, "the multiplier")
//           .parallel();                        // process() is thread-safe
//     }
//     void open(const dde::NodeParams& params) override {
//       factor_ = params.get<std::int64_t>("factor");
//     }
//     void process(dde::ProcessContext& ctx) override {
//       ctx.emit("OUT", ctx.get<std::int64_t>("IN") * factor_);  // timestamp of the input
//     }
//    private:
//     std::int64_t factor_ = 1;
//   };
//   DDE_NODE(Scale, ScaleNode);
//
// The contract, in full:
// - Ports have an UPPER_SNAKE tag and a packet type (packet.h; AnyPacket matches every type).
//   An input may be optional (it may stay unconnected, e.g. a feedback input).
// - Parameters have a snake_case name, a type (bool, integer, floating point, string), a
//   default (or none: required) and one line of documentation. `dde nodes` prints them all.
// - Concurrency: serial() (the default) means process() is never called from two threads at
//   once and, on the main path, sees timestamps in increasing order; parallel() means
//   process() may run on several packets at once (it must be thread-safe).
//
// Lifecycle: open(params) once, then process(ctx) once per timestamp, then close() once
// after end-of-stream (every input finished), also after an error elsewhere in the graph
// stopped the run. An exception thrown by open/process/close stops the graph cleanly; the
// run then fails with a message that names the node.
//
// Streams: a source (a node without inputs) is called repeatedly; each call may emit one
// packet per output at the timestamp it sets, and calls ctx.endOfStream() when it is done.
// Every other node is called once per timestamp with the packets of all its inputs at that
// timestamp (inputs from different nodes are joined by timestamp). Inputs a producer did not
// fill are empty: ctx.has(TAG) says whether one is present. process() is skipped when all
// main-path (non-back-edge) inputs are empty, unless the contract says everyFrame(). A node
// emits at most one packet per output per call, stamped with the current timestamp; outputs
// not emitted reach consumers as empty packets.
//
// A back edge (YAML `back:`) delivers the latest packet its producer emitted, whatever its
// timestamp, and never waits: a feedback input may be empty or old. An `async: true` node runs
// on its own thread with a small input queue; when it falls behind its oldest queued inputs
// are dropped (counted as drops), so it never slows the main path. Its outputs can only feed
// back edges.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "framework/packet.h"
#include "framework/params.h"

namespace dde {

struct PortSpec {
  std::string tag;  // UPPER_SNAKE
  const PacketType* type = nullptr;
  std::string doc;
  bool optional = false;  // inputs only
};

enum class Concurrency { Serial, Parallel };

// What a node type declares about itself. Filled by the type's static contract().
class NodeContract {
 public:
  NodeContract& summary(std::string text);

  template <class T>
  NodeContract& input(std::string tag, std::string doc) {
    return addInput({std::move(tag), &packetType<T>(), std::move(doc), false});
  }
  template <class T>
  NodeContract& optionalInput(std::string tag, std::string doc) {
    return addInput({std::move(tag), &packetType<T>(), std::move(doc), true});
  }
  template <class T>
  NodeContract& output(std::string tag, std::string doc) {
    return addOutput({std::move(tag), &packetType<T>(), std::move(doc), false});
  }
  template <class T>
  NodeContract& param(std::string name, T defaultValue, std::string doc) {
    return addParam({std::move(name), paramTypeFor<T>(), toParamValue(defaultValue), std::move(doc)});
  }
  template <class T>
  NodeContract& requiredParam(std::string name, std::string doc) {
    return addParam({std::move(name), paramTypeFor<T>(), std::nullopt, std::move(doc)});
  }
  // The last declared parameter's allowed values, checked before anything runs
  // (`dde validate`, `--set`): a numeric range (both ends included), or a string's choices.
  NodeContract& range(std::optional<double> min, std::optional<double> max);
  NodeContract& choices(std::vector<std::string> values);
  NodeContract& serial();
  NodeContract& parallel();
  // process() is called for every frame, even one whose main-path inputs are all empty
  // (a sink that must answer each frame, as AppSink does for the embedding API).
  NodeContract& everyFrame();

  const std::string& summaryText() const { return summary_; }
  const std::vector<PortSpec>& inputs() const { return inputs_; }
  const std::vector<PortSpec>& outputs() const { return outputs_; }
  const std::vector<ParamSpec>& params() const { return params_; }
  Concurrency concurrency() const { return concurrency_; }
  bool wantsEveryFrame() const { return everyFrame_; }
  bool isSource() const { return inputs_.empty(); }

  // Index of the port with TAG, or -1.
  int inputIndex(std::string_view tag) const;
  int outputIndex(std::string_view tag) const;
  const ParamSpec* findParam(std::string_view name) const;

 private:
  NodeContract& addInput(PortSpec port);
  NodeContract& addOutput(PortSpec port);
  NodeContract& addParam(ParamSpec param);

  std::string summary_;
  std::vector<PortSpec> inputs_, outputs_;
  std::vector<ParamSpec> params_;
  Concurrency concurrency_ = Concurrency::Serial;
  bool everyFrame_ = false;
};

// What process() sees: the inputs at one timestamp, and where its outputs go.
// Built by the runtime (and by testing::NodeRunner); nodes only use it.
class ProcessContext {
 public:
  ProcessContext(const NodeContract& contract, std::string_view nodeName, Timestamp timestamp,
                 std::span<const Packet> inputs, std::span<Packet> outputs);

  std::string_view nodeName() const { return nodeName_; }
  Timestamp timestamp() const { return timestamp_; }

  // Whether input TAG holds a packet at this call.
  bool has(std::string_view tag) const { return !input(tag).empty(); }
  // The packet on input TAG (possibly empty).
  const Packet& input(std::string_view tag) const;
  // The payload on input TAG; throws when it is empty or of another type.
  template <class T>
  const T& get(std::string_view tag) const {
    const Packet& packet = input(tag);
    if (packet.empty()) throw std::runtime_error("input " + std::string(tag) + " is empty");
    return packet.get<T>();
  }

  // Emits VALUE on output TAG at the current timestamp.
  template <class T>
  void emit(std::string_view tag, T value) {
    emit(tag, Packet::make(std::move(value), timestamp_));
  }
  // Emits an existing packet's payload (shared, not copied) at the current timestamp.
  void emit(std::string_view tag, const Packet& packet);

  // Sources only: the timestamp of what this call emits. Timestamps must increase; a
  // source that sets none gets its call number (0, 1, 2, ...).
  void setTimestamp(Timestamp timestamp);
  // Sources only: no more packets; process() is not called again.
  void endOfStream() { endOfStream_ = true; }

  bool endOfStreamRequested() const { return endOfStream_; }
  bool timestampWasSet() const { return timestampSet_; }

  // Any node: asks the whole run to finish as Ctrl-C does (the source is not called again,
  // frames in flight complete, every node is closed). WHY says what ended it, e.g. "the
  // preview window was closed"; RunResult::stopReason names the node with it.
  void stopRun(std::string why) { stopRun_ = std::move(why); }
  const std::optional<std::string>& stopRunRequested() const { return stopRun_; }

 private:
  const NodeContract& contract_;
  std::string_view nodeName_;
  Timestamp timestamp_;
  std::span<const Packet> inputs_;
  std::span<Packet> outputs_;
  bool endOfStream_ = false;
  bool timestampSet_ = false;
  std::optional<std::string> stopRun_;
};

// Base class of every node type. See the top of this file.
class Node {
 public:
  virtual ~Node() = default;
  virtual void open(const NodeParams& /*params*/) {}
  virtual void process(ProcessContext& ctx) = 0;
  virtual void close() {}
  // Sources: how many frames the stream will have, once open (a video file's frame count);
  // 0: unknown or endless. For progress lines only.
  virtual std::int64_t expectedFrames() const { return 0; }
};

// Every registered node type, by UpperCamel name.
class NodeRegistry {
 public:
  struct Entry {
    std::string name;
    NodeContract contract;
    std::function<std::unique_ptr<Node>()> create;
  };

  static NodeRegistry& instance();

  // Aborts the program with a message on a malformed or duplicate name, or a malformed
  // contract: these are programming errors found at start-up, before any graph runs.
  void add(Entry entry);
  const Entry* find(std::string_view name) const;
  std::vector<std::string> names() const;  // sorted

 private:
  std::map<std::string, Entry, std::less<>> entries_;
};

namespace detail {
template <class NodeClass>
struct NodeRegistrar {
  explicit NodeRegistrar(const char* name) {
    NodeContract contract;
    NodeClass::contract(contract);
    NodeRegistry::instance().add({name, std::move(contract), [] { return std::make_unique<NodeClass>(); }});
  }
};
}  // namespace detail

}  // namespace dde

// Registers node class CLASS under the UpperCamel type name NAME (an identifier, used in
// YAML as `type: NAME`). Put it in the node's .cpp file, at global or namespace scope; the
// module must be linked whole-archive (dde_link_modules) so the registration is kept.
#define DDE_NODE(NAME, CLASS) \
  static const ::dde::detail::NodeRegistrar<CLASS> ddeNodeRegistrar_##NAME{#NAME}
