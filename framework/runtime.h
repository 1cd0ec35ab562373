// The runtime: executes a validated GraphSpec on a oneTBB flow graph.
//
//   GraphLoadResult loaded = loadGraph("graphs/example.yaml");
//   GraphRunner runner(loaded.graph);
//   RunResult result = runner.run();          // blocks until end-of-stream, stop or error
//   if (!result.ok) std::cerr << result.error << "\n";
//
// Mapping onto oneTBB (see README's design section):
// - the source is an input_node followed by a limiter_node that bounds the frames on the
//   main path (max_in_flight); a frame's slot is released when every terminal node (one
//   with no main-path consumer) has finished with it;
// - every other node is a function_node with the node's concurrency (serial or N);
// - a node with inputs from several nodes gets key_matching join_nodes keyed by the frame's
//   sequence number; every serial node gets a sequencer_node in front (oneTBB may deliver
//   messages out of order even between serial nodes), so it sees timestamps in order;
// - a back edge is an overwrite_node read with try_get: the latest value, never waiting;
// - an async node is an async_node handing frames to the node's own thread through a
//   bounded drop-oldest queue; the gateway's reserve_wait keeps the graph alive until
//   that queue drains at end-of-stream.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "framework/graph.h"
#include "framework/stats.h"

namespace dde {

struct RunResult {
  bool ok = true;
  std::string error;          // "node 'x' (Type): what went wrong" when !ok
  bool stopped = false;       // requestStop() or a node's stopRun() ended the run early
  std::string stopReason;     // a node's: "node 'x' (Type): why"; empty for requestStop() (Ctrl-C)
  std::int64_t frames = 0;    // frames the source produced
  double seconds = 0;         // wall time of the run (open to close)
  std::vector<NodeStats> stats;  // one per node, in graph order
};

class GraphRunner {
 public:
  // GRAPH must be valid (loadGraph(...).ok()) and outlive the runner.
  explicit GraphRunner(const GraphSpec& graph);
  ~GraphRunner();
  GraphRunner(const GraphRunner&) = delete;
  GraphRunner& operator=(const GraphRunner&) = delete;

  // Calls OBSERVER with every packet (empty ones included) node NODE receives on input TAG,
  // in the order process() sees them. Set before run(); throws std::invalid_argument for an
  // unknown node or tag. For tests and tools.
  using Observer = std::function<void(const Packet&)>;
  void observeInput(const std::string& node, const std::string& tag, Observer observer);

  // Opens every node, runs the stream to its end (or a stop or an error), closes every node.
  // Call once.
  RunResult run();

  // Asks the run to finish: the source is not called again, frames in flight complete, every
  // node is closed. Safe from any thread and from a signal handler.
  void requestStop() noexcept;

  // Blocks until run() has opened every node (true: the stream is starting) or one failed to
  // open (false: run() returns that error). From another thread while run() runs.
  bool waitUntilOpen();

  // How far a run has got: frames every terminal node has finished, and the frames the
  // source expects (Node::expectedFrames; 0: unknown). Safe from any thread during run().
  struct Progress {
    std::int64_t done = 0, expected = 0;
  };
  Progress progress() const noexcept;

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dde
