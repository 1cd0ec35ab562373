#include "framework/runtime.h"

#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/global_control.h>
#include <oneapi/tbb/task_arena.h>

#include <chrono>
#include <condition_variable>
#include <algorithm>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

namespace dde {

namespace flow = tbb::flow;
using Clock = std::chrono::steady_clock;

namespace {

// Counts the terminal nodes still working on one frame; the last one frees the frame's
// slot in the limiter.
struct FrameToken {
  explicit FrameToken(int terminals) : remaining(terminals) {}
  std::atomic<int> remaining;
};

// What travels on main-path edges: one frame's packets from one producer (or, after a join,
// from several producers, concatenated in the consumer's producer order).
struct Frame {
  std::uint64_t seq = 0;
  Timestamp timestamp = 0;
  std::shared_ptr<FrameToken> token;
  std::vector<Packet> packets;
};

// Debian's oneTBB (libtbb.so) is not built with ThreadSanitizer, so the synchronisation with
// which its scheduler hands tasks between threads, and wakes the thread in wait_for_all(), is
// invisible to TSan: every frame would look raced. Under TSan (tools/tsan.sh) each task body
// therefore acquires a common sync object on entry and releases it on exit, as do the threads
// starting and awaiting the graph. Bodies that overlap in time stay unordered, so races
// between concurrently running nodes still report. Elsewhere this compiles to nothing.
#if defined(__SANITIZE_THREAD__)
#define DDE_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define DDE_TSAN 1
#endif
#endif
#ifdef DDE_TSAN
extern "C" void __tsan_acquire(void* address);
extern "C" void __tsan_release(void* address);
char tbbHandover;
void acquireTbbHandover() { __tsan_acquire(&tbbHandover); }
void releaseTbbHandover() { __tsan_release(&tbbHandover); }
#else
void acquireTbbHandover() {}
void releaseTbbHandover() {}
#endif
struct TaskBody {
  TaskBody() { acquireTbbHandover(); }
  ~TaskBody() { releaseTbbHandover(); }
  TaskBody(const TaskBody&) = delete;
  TaskBody& operator=(const TaskBody&) = delete;
};

std::uint64_t seqOf(const Frame& frame) {
  const TaskBody body;
  return frame.seq;
}

using Join = flow::join_node<std::tuple<Frame, Frame>, flow::key_matching<std::uint64_t>>;
using Overwrite = flow::overwrite_node<Packet>;
using AsyncNode = flow::async_node<Frame, flow::continue_msg>;

}  // namespace

class GraphRunner::Impl {
 public:
  explicit Impl(const GraphSpec& graph) : graph_(graph) {
    const int count = static_cast<int>(graph.nodes.size());
    for (int i = 0; i < count; ++i) {
      RuntimeNode& node = nodes_.emplace_back();
      node.spec = &graph.nodes[i];
      node.contract = &node.spec->type->contract;
      node.inputs.resize(node.contract->inputs().size());
      node.observers.resize(node.contract->inputs().size());
      node.backOutputs.resize(node.contract->outputs().size());
    }
  }

  ~Impl() { stopWorkers(); }

  void observeInput(const std::string& nodeName, const std::string& tag, Observer observer) {
    const int index = graph_.findNode(nodeName);
    if (index < 0) throw std::invalid_argument("no node named '" + nodeName + "'");
    const int port = nodes_[index].contract->inputIndex(tag);
    if (port < 0) throw std::invalid_argument("node '" + nodeName + "' has no input '" + tag + "'");
    nodes_[index].observers[port].push_back(std::move(observer));
    nodes_[index].observed = true;
  }

  RunResult run() {
    if (ran_) throw std::logic_error("GraphRunner::run() called twice; make a new runner");
    ran_ = true;
    const auto start = Clock::now();
    RunResult result;
    computeOrder();
    std::vector<int> opened;
    for (int index : order_) {
      RuntimeNode& node = nodes_[index];
      if (!guard(node, "open", [&] {
            node.impl = node.spec->type->create();
            node.impl->open(node.spec->params);
          }))
        break;
      opened.push_back(index);
      if (node.contract->isSource()) expected_.store(node.impl->expectedFrames());
    }
    {
      std::lock_guard lock(openMutex_);
      openState_ = failed_ ? OpenState::Failed : OpenState::Open;
    }
    openChanged_.notify_all();
    if (!failed_) {
      arena_.execute([&] {
        flowGraph_.emplace();  // in arena_, so every task of this graph runs there
        build();
        for (auto& node : nodes_)
          if (node.spec->async) node.worker = std::thread([this, &node] { asyncWorker(node); });
        if (!source_) throw std::logic_error("graph has no source");
        releaseTbbHandover();
        source_->activate();
        flowGraph_->wait_for_all();
        acquireTbbHandover();
      });
      stopWorkers();
    }
    for (int index : opened) guard(nodes_[index], "close", [&] { nodes_[index].impl->close(); });

    result.ok = !failed_;
    result.error = firstError_;
    result.stopped = stop_.load() && !failed_;
    if (result.stopped) {
      std::lock_guard lock(stopMutex_);
      result.stopReason = stopReason_;
    }
    result.frames = static_cast<std::int64_t>(nextSeq_);
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    for (const auto& node : nodes_)
      result.stats.push_back(NodeStats{node.spec->name, node.spec->type->name, node.packetsIn.load(),
                                       node.packetsOut.load(), node.drops.load(), node.calls.load(),
                                       node.latency.quantile(0.5) / 1e6, node.latency.quantile(0.99) / 1e6});
    return result;
  }

  void requestStop() noexcept { stop_.store(true); }

  bool waitUntilOpen() {
    std::unique_lock lock(openMutex_);
    openChanged_.wait(lock, [&] { return openState_ != OpenState::Opening; });
    return openState_ == OpenState::Open;
  }

  Progress progress() const noexcept { return {framesDone_.load(), expected_.load()}; }

 private:
  struct InputSlot {
    bool connected = false;
    bool back = false;
    bool loop = false;              // a loop edge: exactly the previous frame's value, joined in
    int offset = 0;                 // main path and loop: index in the (joined) frame's packets
    Overwrite* latest = nullptr;    // back edge: the producer's latest value
    int producer = -1, port = -1;   // back edge with feedback_delay: where it comes from
    int reader = -1;                // back edge: this slot's index among the port's readers
  };

  // With feedback_delay > 0, a producer of a back edge keeps what it emitted by frame and how
  // far it has got: every frame below `handled` is done.
  struct FeedbackHistory {
    std::mutex mutex;
    std::condition_variable advanced;
    std::uint64_t handled = 0;
    std::set<std::uint64_t> doneAhead;                       // frames done above `handled`
    std::vector<std::map<std::uint64_t, Packet>> emitted;     // per output port: frame -> value
    std::vector<std::vector<std::uint64_t>> lastRead;         // per output port and reader: frame read
  };

  struct RuntimeNode {
    const NodeSpec* spec = nullptr;
    const NodeContract* contract = nullptr;
    std::unique_ptr<Node> impl;
    std::vector<int> producers;      // distinct main-path producers, in join order
    std::vector<int> loopProducers;  // distinct producers of its loop edges, joined after them
    std::vector<InputSlot> inputs;
    std::vector<std::vector<Observer>> observers;
    bool observed = false;
    std::mutex observerMutex;
    std::vector<Overwrite*> backOutputs;  // per output port: the overwrite_node its back edges read
    std::unique_ptr<FeedbackHistory> feedback;  // the node feeds back edges with feedback_delay > 0
    bool terminal = false;
    bool onLoop = false;  // on a cycle a loop edge closes: runs first (each frame waits for the last)
    flow::receiver<Frame>* entry = nullptr;
    flow::sender<Frame>* exit = nullptr;
    AsyncNode::gateway_type* gateway = nullptr;

    // Async nodes: the queue between the main path and the node's own thread.
    std::thread worker;
    std::mutex queueMutex;
    std::condition_variable queueReady;
    std::deque<Frame> queue;
    bool shutdown = false;

    std::atomic<std::int64_t> packetsIn{0}, packetsOut{0}, drops{0}, calls{0};
    LatencyHistogram latency;
  };

  // SEQ: the frame being processed when it throws (0 outside a frame: open, close).
  template <class Function>
  bool guard(RuntimeNode& node, const char* phase, Function&& function, std::uint64_t seq = 0) {
    try {
      function();
      return true;
    } catch (const std::exception& error) {
      fail(node, phase, error.what(), seq);
    } catch (...) {
      fail(node, phase, "unknown exception", seq);
    }
    return false;
  }

  void fail(RuntimeNode& node, const char* phase, const std::string& what, std::uint64_t seq) {
    std::lock_guard lock(errorMutex_);
    if (seq < failedSeq_.load()) failedSeq_.store(seq);  // before failed_, which readers test first
    if (!failed_.exchange(true))
      firstError_ = "node '" + node.spec->name + "' (" + node.spec->type->name + ") failed in " + phase + ": " + what;
  }

  // After a failure the run ends, but frames older than the failing one still finish: what
  // the nodes before a recorder computed must reach the recording, not vanish with the error.
  bool abandoned(const Frame& frame) const { return failed_.load() && frame.seq >= failedSeq_.load(); }

  // Topological order over main-path edges (the graph is a validated DAG on them).
  void computeOrder() {
    const int count = static_cast<int>(nodes_.size());
    std::vector<int> indegree(count, 0);
    for (const auto& edge : graph_.edges)
      if (!edge.back) ++indegree[edge.toNode];
    std::vector<int> ready;
    for (int i = 0; i < count; ++i)
      if (indegree[i] == 0) ready.push_back(i);
    while (!ready.empty()) {
      const int node = ready.front();
      ready.erase(ready.begin());
      order_.push_back(node);
      for (const auto& edge : graph_.edges)
        if (!edge.back && edge.fromNode == node && --indegree[edge.toNode] == 0) ready.push_back(edge.toNode);
    }
  }

  template <class T, class... Args>
  T& own(Args&&... args) {
    auto node = std::make_unique<T>(std::forward<Args>(args)...);
    T& ref = *node;
    owned_.push_back(std::move(node));
    return ref;
  }

  void build() {
    // Inputs: which producer feeds each port, and where its packet sits in the joined frame.
    std::map<std::pair<int, int>, Overwrite*> overwrites;
    for (const auto& edge : graph_.edges) {
      RuntimeNode& consumer = nodes_[edge.toNode];
      InputSlot& slot = consumer.inputs[edge.toPort];
      slot.connected = true;
      slot.loop = edge.loop;
      slot.back = edge.back && !edge.loop;
      if (edge.loop) {
        auto& loops = consumer.loopProducers;
        if (std::find(loops.begin(), loops.end(), edge.fromNode) == loops.end()) loops.push_back(edge.fromNode);
        continue;
      }
      if (edge.back) {
        auto key = std::make_pair(edge.fromNode, edge.fromPort);
        if (!overwrites.count(key)) {
          overwrites[key] = &own<Overwrite>(*flowGraph_);
          nodes_[edge.fromNode].backOutputs[edge.fromPort] = overwrites[key];
        }
        slot.latest = overwrites[key];
        if (graph_.feedbackDelay > 0) {
          RuntimeNode& producer = nodes_[edge.fromNode];
          if (!producer.feedback) {
            producer.feedback = std::make_unique<FeedbackHistory>();
            producer.feedback->emitted.resize(producer.contract->outputs().size());
            producer.feedback->lastRead.resize(producer.contract->outputs().size());
          }
          slot.producer = edge.fromNode;
          slot.port = edge.fromPort;
          auto& readers = producer.feedback->lastRead[edge.fromPort];
          slot.reader = static_cast<int>(readers.size());
          readers.push_back(0);
        }
        continue;
      }
      auto& producers = consumer.producers;
      if (std::find(producers.begin(), producers.end(), edge.fromNode) == producers.end())
        producers.push_back(edge.fromNode);
    }
    // The joined frame holds the main producers' packets, then the loop producers'.
    for (auto& consumer : nodes_) {
      for (const auto& edge : graph_.edges) {
        if ((edge.back && !edge.loop) || &nodes_[edge.toNode] != &consumer) continue;
        int offset = 0;
        if (edge.loop)
          for (int producer : consumer.producers) offset += static_cast<int>(nodes_[producer].contract->outputs().size());
        for (int producer : edge.loop ? consumer.loopProducers : consumer.producers) {
          if (producer == edge.fromNode) break;
          offset += static_cast<int>(nodes_[producer].contract->outputs().size());
        }
        consumer.inputs[edge.toPort].offset = offset + edge.fromPort;
      }
    }
    // Terminals: main-path nodes no main-path node consumes.
    std::vector<bool> consumed(nodes_.size(), false);
    for (const auto& edge : graph_.edges)
      if (!edge.back && !nodes_[edge.toNode].spec->async) consumed[edge.fromNode] = true;
    for (std::size_t i = 0; i < nodes_.size(); ++i)
      if (!nodes_[i].spec->async && !consumed[i]) {
        nodes_[i].terminal = true;
        ++terminalCount_;
      }

    markLoops();
    for (int index : order_) buildNode(nodes_[index]);
    for (int index : order_) connectInputs(nodes_[index]);

    auto& done = own<flow::function_node<Frame, flow::continue_msg>>(
        *flowGraph_, flow::unlimited, [this](const Frame& frame) {
          const TaskBody body;
          if (frame.token && frame.token->remaining.fetch_sub(1) == 1) {
            framesDone_.fetch_add(1);
            limiter_->decrementer().try_put(flow::continue_msg());
          }
          return flow::continue_msg();
        });
    for (auto& node : nodes_)
      if (node.terminal) flow::make_edge(*node.exit, done);
  }

  // A node on a loop's cycle (from the loop's consumer along main-path edges to its producer)
  // holds up the next frame while it works, so its tasks go before the others': a tracker's
  // chain must not wait behind the outputs of the frame before.
  void markLoops() {
    const int count = static_cast<int>(nodes_.size());
    std::vector<std::vector<bool>> reaches(count, std::vector<bool>(count, false));
    for (int from = 0; from < count; ++from) {
      std::vector<int> stack{from};
      reaches[from][from] = true;
      while (!stack.empty()) {
        const int node = stack.back();
        stack.pop_back();
        for (const auto& edge : graph_.edges)
          if (!edge.back && edge.fromNode == node && !reaches[from][edge.toNode]) {
            reaches[from][edge.toNode] = true;
            stack.push_back(edge.toNode);
          }
      }
    }
    for (const auto& edge : graph_.edges)
      if (edge.loop)
        for (int node = 0; node < count; ++node)
          if (reaches[edge.toNode][node] && reaches[node][edge.fromNode]) nodes_[node].onLoop = true;
  }

  static flow::node_priority_t priorityOf(const RuntimeNode& node) { return node.onLoop ? 1 : flow::no_priority; }

  void buildNode(RuntimeNode& node) {
    if (node.contract->isSource()) {
      source_ = &own<flow::input_node<Frame>>(*flowGraph_, [this, &node](tbb::flow_control& control) {
        const TaskBody body;
        return runSource(node, control);
      });
      limiter_ = &own<flow::limiter_node<Frame>>(*flowGraph_, static_cast<std::size_t>(graph_.maxInFlight));
      flow::make_edge(*source_, *limiter_);
      node.exit = limiter_;
      return;
    }
    const bool parallel = node.spec->concurrency != 1;
    flow::receiver<Frame>* body = nullptr;
    if (node.spec->async) {
      // Serial: the sequencer in front hands frames over in order, and they must reach the
      // queue in that order (with unlimited concurrency two frames were seen swapped).
      auto& async = own<AsyncNode>(*flowGraph_, flow::serial,
                                   [this, &node](const Frame& frame, AsyncNode::gateway_type&) {
                                     const TaskBody body;
                                     enqueue(node, frame);
                                   });
      node.gateway = &async.gateway();
      body = &async;
    } else {
      std::size_t concurrency = flow::serial;
      if (parallel) concurrency = node.spec->concurrency == 0 ? std::size_t(flow::unlimited) : std::size_t(node.spec->concurrency);
      auto& function = own<flow::function_node<Frame, Frame>>(
          *flowGraph_, concurrency,
          [this, &node](const Frame& frame) {
            const TaskBody body;
            return runNode(node, frame);
          },
          priorityOf(node));
      node.exit = &function;
      body = &function;
    }
    // oneTBB hands a node's outputs on through tasks that may run in any order, even between
    // two serial nodes (seen: a tracker's frames 0 and 1 reached the recorder swapped), so
    // every serial node gets a sequencer in front and sees its timestamps in order.
    if (!parallel) {
      auto& sequencer = own<flow::sequencer_node<Frame>>(*flowGraph_, [](const Frame& frame) {
        const TaskBody body;
        return static_cast<std::size_t>(frame.seq);
      });
      flow::make_edge(sequencer, *body);
      node.entry = &sequencer;
    } else {
      node.entry = body;
    }
  }

  // Joins the node's producers pairwise by sequence number into one frame stream, then each
  // loop producer's frames shifted one frame on (its frame t − 1 joins frame t; an empty
  // frame joins frame 0), so a loop edge waits in a join and holds no thread.
  void connectInputs(RuntimeNode& node) {
    if (node.producers.empty()) return;
    flow::sender<Frame>* stream = nodes_[node.producers[0]].exit;
    auto joinWith = [&](flow::sender<Frame>& more) -> Join& {
      auto& join = own<Join>(*flowGraph_, seqOf, seqOf);
      auto& merge = own<flow::function_node<std::tuple<Frame, Frame>, Frame>>(
          *flowGraph_, flow::unlimited,
          [](const std::tuple<Frame, Frame>& pair) {
            const TaskBody body;
            Frame merged = std::get<0>(pair);
            const auto& packets = std::get<1>(pair).packets;
            merged.packets.insert(merged.packets.end(), packets.begin(), packets.end());
            return merged;
          },
          priorityOf(node));
      flow::make_edge(*stream, flow::input_port<0>(join));
      flow::make_edge(more, flow::input_port<1>(join));
      flow::make_edge(join, merge);
      stream = &merge;
      return join;
    };
    for (std::size_t i = 1; i < node.producers.size(); ++i) joinWith(*nodes_[node.producers[i]].exit);
    for (int producer : node.loopProducers) {
      auto& shift = own<flow::function_node<Frame, Frame>>(
          *flowGraph_, flow::unlimited,
          [](const Frame& frame) {
            const TaskBody body;
            Frame next;
            next.seq = frame.seq + 1;
            next.timestamp = frame.timestamp;
            next.packets = frame.packets;
            return next;
          },
          priorityOf(node));
      flow::make_edge(*nodes_[producer].exit, shift);
      Join& join = joinWith(shift);
      Frame first;
      first.packets.resize(nodes_[producer].contract->outputs().size());
      flow::input_port<1>(join).try_put(first);
    }
    flow::make_edge(*stream, *node.entry);
  }

  // Calls the source until it emits (a frame), ends its stream, fails or a stop is asked for.
  // A call that emits nothing is no frame: a camera waiting for its next frame, or for its
  // device to come back, returns empty-handed and is called again.
  Frame runSource(RuntimeNode& node, tbb::flow_control& control) {
    for (;;) {
      if (sourceEnded_ || stop_.load() || failed_.load()) {
        control.stop();
        return {};
      }
      Frame frame;
      frame.seq = nextSeq_;
      frame.packets.resize(node.contract->outputs().size());
      ProcessContext context(*node.contract, node.spec->name, static_cast<Timestamp>(nextSeq_), {}, frame.packets);
      auto emitted = [&] { return std::any_of(frame.packets.begin(), frame.packets.end(), [](const Packet& p) { return !p.empty(); }); };
      const bool ok = guard(node, "process", [&] {
        const auto begin = Clock::now();
        node.impl->process(context);
        node.latency.record(static_cast<std::uint64_t>((Clock::now() - begin).count()));
        node.calls.fetch_add(1, std::memory_order_relaxed);
        if (context.stopRunRequested()) stopFrom(node, *context.stopRunRequested());
        if (!emitted()) return;  // nothing sent: no timestamp to check
        if (nextSeq_ > 0 && context.timestamp() <= lastSourceTimestamp_)
          throw std::runtime_error("timestamps must increase, got " + std::to_string(context.timestamp()) + " after " +
                                   std::to_string(lastSourceTimestamp_));
      }, nextSeq_);
      const bool anyOutput = emitted();
      if (!ok || (context.endOfStreamRequested() && !anyOutput)) {
        control.stop();
        return {};
      }
      if (!anyOutput) continue;
      sourceEnded_ = context.endOfStreamRequested();
      frame.timestamp = context.timestamp();
      lastSourceTimestamp_ = frame.timestamp;
      for (auto& packet : frame.packets)
        if (!packet.empty()) packet = packet.at(frame.timestamp);
      finishOutputs(node, frame.packets, frame.seq);
      frame.token = std::make_shared<FrameToken>(terminalCount_);
      ++nextSeq_;
      return frame;
    }
  }

  // Gathers the node's inputs for one frame: main-path packets from the frame, back edges'
  // latest values.
  std::vector<Packet> gatherInputs(RuntimeNode& node, const Frame& frame, bool& anyMainInput) {
    std::vector<Packet> inputs(node.inputs.size());
    anyMainInput = false;
    for (std::size_t p = 0; p < node.inputs.size(); ++p) {
      const InputSlot& slot = node.inputs[p];
      if (!slot.connected) continue;
      if (slot.loop) {
        inputs[p] = frame.packets[slot.offset];
      } else if (slot.back && graph_.feedbackDelay > 0) {
        inputs[p] = delayedFeedback(slot, frame.seq, static_cast<std::uint64_t>(graph_.feedbackDelay));
      } else if (slot.back) {
        Packet latest;
        if (slot.latest->try_get(latest)) inputs[p] = latest;
      } else {
        inputs[p] = frame.packets[slot.offset];
        anyMainInput = anyMainInput || !inputs[p].empty();
      }
      if (!inputs[p].empty()) node.packetsIn.fetch_add(1, std::memory_order_relaxed);
    }
    if (node.observed) {
      std::lock_guard lock(node.observerMutex);
      for (std::size_t p = 0; p < inputs.size(); ++p)
        for (const auto& observer : node.observers[p]) observer(inputs[p]);
    }
    return inputs;
  }

  void processOne(RuntimeNode& node, const Frame& frame, std::vector<Packet>& outputs) {
    bool anyMainInput = false;
    std::vector<Packet> inputs = gatherInputs(node, frame, anyMainInput);
    if ((!anyMainInput && !node.contract->wantsEveryFrame()) || abandoned(frame)) {
      finishOutputs(node, {}, frame.seq);
      return;
    }
    ProcessContext context(*node.contract, node.spec->name, frame.timestamp, inputs, outputs);
    guard(node, "process", [&] {
      const auto begin = Clock::now();
      node.impl->process(context);
      node.latency.record(static_cast<std::uint64_t>((Clock::now() - begin).count()));
      node.calls.fetch_add(1, std::memory_order_relaxed);
    }, frame.seq);
    if (context.stopRunRequested()) stopFrom(node, *context.stopRunRequested());
    finishOutputs(node, outputs, frame.seq);
  }

  // A node's ctx.stopRun(WHY): the first reason is kept.
  void stopFrom(const RuntimeNode& node, const std::string& why) {
    {
      std::lock_guard lock(stopMutex_);
      if (stopReason_.empty()) stopReason_ = "node '" + node.spec->name + "' (" + node.spec->type->name + "): " + why;
    }
    stop_.store(true);
  }

  // Hands a node's outputs for frame SEQ to its back edges; called once for every frame the
  // node handles, with or without outputs.
  void finishOutputs(RuntimeNode& node, const std::vector<Packet>& outputs, std::uint64_t seq) {
    for (std::size_t p = 0; p < outputs.size(); ++p) {
      if (outputs[p].empty()) continue;
      node.packetsOut.fetch_add(1, std::memory_order_relaxed);
      if (node.backOutputs[p]) node.backOutputs[p]->try_put(outputs[p]);
    }
    if (!node.feedback) return;
    FeedbackHistory& history = *node.feedback;
    {
      std::lock_guard lock(history.mutex);
      for (std::size_t p = 0; p < outputs.size(); ++p)
        if (node.backOutputs[p] && !outputs[p].empty()) history.emitted[p][seq] = outputs[p];
      history.doneAhead.insert(seq);
      while (!history.doneAhead.empty() && *history.doneAhead.begin() == history.handled) {
        history.doneAhead.erase(history.doneAhead.begin());
        ++history.handled;
      }
    }
    history.advanced.notify_all();
  }

  // The last value the slot's producer emitted for a frame up to SEQ - DELAY, once the
  // producer has handled every frame up to there (a failed or stopped run stops waiting).
  Packet delayedFeedback(const InputSlot& slot, std::uint64_t seq, std::uint64_t delay) {
    if (seq < delay) return {};
    const std::uint64_t target = seq - delay;
    FeedbackHistory& history = *nodes_[slot.producer].feedback;
    std::unique_lock lock(history.mutex);
    while (history.handled <= target && !stop_.load() && !failed_.load())
      history.advanced.wait_for(lock, std::chrono::milliseconds(20));
    auto& emitted = history.emitted[slot.port];
    const auto after = emitted.upper_bound(target);
    const bool found = after != emitted.begin();
    Packet value = found ? std::prev(after)->second : Packet{};
    // Forget what no reader can ask for again: reads of frames still in flight reach back at
    // most max_in_flight frames before the oldest frame read last.
    auto& lastRead = history.lastRead[slot.port];
    lastRead[slot.reader] = target;
    const std::uint64_t oldest = *std::min_element(lastRead.begin(), lastRead.end());
    const auto margin = static_cast<std::uint64_t>(graph_.maxInFlight);
    if (oldest > margin) {
      auto keep = emitted.upper_bound(oldest - margin);
      if (keep != emitted.begin()) emitted.erase(emitted.begin(), std::prev(keep));
    }
    return value;
  }

  Frame runNode(RuntimeNode& node, const Frame& frame) {
    Frame out;
    out.seq = frame.seq;
    out.timestamp = frame.timestamp;
    out.token = frame.token;
    out.packets.resize(node.contract->outputs().size());
    processOne(node, frame, out.packets);
    return out;
  }

  static bool hasMainInput(const RuntimeNode& node, const Frame& frame) {
    for (const InputSlot& slot : node.inputs)
      if (slot.connected && !slot.back && !slot.loop && !frame.packets[slot.offset].empty()) return true;
    return false;
  }

  void enqueue(RuntimeNode& node, const Frame& frame) {
    // A frame with nothing for the node would be skipped anyway; queued, it could push out
    // one that has something (a tracker's rare keyframes among empty frames).
    // With feedback_delay, every frame goes through the queue, none is dropped: readers of the
    // node's back edges wait for it to have handled each frame in turn.
    const bool repeatable = graph_.feedbackDelay > 0;
    if (!repeatable && !hasMainInput(node, frame)) return;
    Frame copy = frame;
    copy.token.reset();  // async work never holds the main path's frame slot
    std::lock_guard lock(node.queueMutex);
    if (!repeatable && static_cast<int>(node.queue.size()) >= node.spec->queueSize) {
      // Busy: drop the oldest waiting frame so the node works on fresh data.
      node.queue.pop_front();
      node.drops.fetch_add(1, std::memory_order_relaxed);
      node.gateway->release_wait();
    }
    node.gateway->reserve_wait();
    node.queue.push_back(std::move(copy));
    node.queueReady.notify_one();
  }

  void asyncWorker(RuntimeNode& node) {
    for (;;) {
      Frame frame;
      {
        std::unique_lock lock(node.queueMutex);
        node.queueReady.wait(lock, [&] { return node.shutdown || !node.queue.empty(); });
        if (node.queue.empty()) return;
        frame = std::move(node.queue.front());
        node.queue.pop_front();
      }
      std::vector<Packet> outputs(node.contract->outputs().size());
      processOne(node, frame, outputs);
      node.gateway->release_wait();
    }
  }

  static int waitingReaders(const GraphSpec& graph) {
    const bool delayed = graph.feedbackDelay > 0;
    return static_cast<int>(std::count_if(graph.edges.begin(), graph.edges.end(),
                                          [&](const EdgeSpec& e) { return delayed && e.back && !e.loop; }));
  }

  void stopWorkers() {
    for (auto& node : nodes_) {
      if (!node.worker.joinable()) continue;
      {
        std::lock_guard lock(node.queueMutex);
        node.shutdown = true;
      }
      node.queueReady.notify_all();
      node.worker.join();
    }
  }

  const GraphSpec& graph_;
  // One thread more than the cores: a source waiting for its next frame (a camera, a paced
  // Counter) holds a thread while it blocks, and must not leave a core idle.
  // oneTBB keeps its worker pool at cores - 1 unless told otherwise (and warns when an arena
  // asks for more), so lift the limit for as long as this runner lives.
  // With feedback_delay, each reader of a back edge may hold a thread while it waits.
  const int threads_ = static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) + 1 + waitingReaders(graph_);
  tbb::global_control workerLimit_{tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads_)};
  tbb::task_arena arena_{threads_};
  std::optional<flow::graph> flowGraph_;  // built in run(), inside arena_; outlives owned_
  std::vector<std::unique_ptr<flow::graph_node>> owned_;
  std::deque<RuntimeNode> nodes_;  // stable addresses: TBB bodies hold references
  std::vector<int> order_;
  flow::input_node<Frame>* source_ = nullptr;
  flow::limiter_node<Frame>* limiter_ = nullptr;
  int terminalCount_ = 0;
  bool ran_ = false;
  enum class OpenState { Opening, Open, Failed };
  OpenState openState_ = OpenState::Opening;  // waitUntilOpen()'s answer once it is not Opening
  std::mutex openMutex_;
  std::condition_variable openChanged_;

  // The source runs serially (input_node), so these need no lock.
  std::uint64_t nextSeq_ = 0;
  Timestamp lastSourceTimestamp_ = 0;
  bool sourceEnded_ = false;

  std::atomic<bool> stop_{false}, failed_{false};
  std::atomic<std::int64_t> framesDone_{0}, expected_{0};
  std::mutex stopMutex_;
  std::string stopReason_;
  std::atomic<std::uint64_t> failedSeq_{std::numeric_limits<std::uint64_t>::max()};  // the first failing frame
  std::mutex errorMutex_;
  std::string firstError_;
};

GraphRunner::GraphRunner(const GraphSpec& graph) : impl_(std::make_unique<Impl>(graph)) {}
GraphRunner::~GraphRunner() = default;

void GraphRunner::observeInput(const std::string& node, const std::string& tag, Observer observer) {
  impl_->observeInput(node, tag, std::move(observer));
}

RunResult GraphRunner::run() { return impl_->run(); }

void GraphRunner::requestStop() noexcept { impl_->requestStop(); }

GraphRunner::Progress GraphRunner::progress() const noexcept { return impl_->progress(); }

bool GraphRunner::waitUntilOpen() { return impl_->waitUntilOpen(); }

}  // namespace dde
