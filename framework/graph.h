// Graphs: the YAML files users run and edit, loaded and validated into a GraphSpec the
// runtime executes.
//
//   # graphs/example.yaml
//   max_in_flight: 4              # frames on the main path at once (default 4)
//   feedback_delay: 0             # back edges: 0 the latest value; N > 0 the value of frame t-N
//   nodes:
//     - {name: source, type: Counter, params: {count: 100, rate: 200}}
//     - {name: work, type: Sleep, concurrency: 2, params: {delay_ms: 2}}
//     - {name: tracker, include: subgraphs/chain.yaml, params: {inner.amount: 3}}
//     - {name: learn, type: Sleep, async: true, queue: 4}
//     - {name: sink, type: Print}
//   edges:
//     - source.OUT -> work.IN
//     - back: learn.OUT -> work.FEEDBACK    # latest value, never blocks
//     - loop: work.STATE -> work.PREVIOUS   # the value of the previous frame, waits for it
//
// A loop edge (MediaPipe's PreviousLoopbackCalculator) delivers at frame t the value its
// producer emitted for frame t-1, or nothing on the first frame or when it emitted nothing then,
// whatever the frames in flight: per-frame state passes between nodes deterministically. It
// comes from a main-path node; async results take back edges.
//
// `feedback_delay: N` (N >= 1) makes a run repeatable byte for byte: at frame t every back edge
// delivers the last value its producer emitted while processing frames up to t-N, waiting for
// the producer to get there, and async nodes drop no input. For video files; a live camera
// keeps the default 0 (the latest value, never waiting), so tracking never waits for a learner.
//
// A node entry has `name` (snake_case) and either `type` (a registered node type) or
// `include` (a subgraph file, relative to the including file). Node entries may also set
// `params`, `async: true` (own thread, never stalls the main path; its outputs feed back edges
// only), `queue` (an async node's input queue length, default 4) and `concurrency` (how many
// process() calls of a parallel node run at once; default: unlimited, bounded by
// max_in_flight).
//
// A subgraph file has the same form plus `inputs:` and `outputs:`, mapping the tags the
// includer sees to inner ports:  `inputs: {IN: first.IN}`, `outputs: {OUT: last.OUT}`
// (an input may map to a list of inner ports). Its nodes are named `<include name>/<name>`;
// the include entry's `params` set inner parameters as `inner_node.param: value`, and the
// command line as `--set <include name>/<name>.param=value`.
//
// Validation collects every error before anything runs, each as `file:line:column: message`.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "framework/node.h"

namespace dde {

struct SourceLocation {
  std::string file;  // or a pseudo-file such as "--set source.count=x"
  int line = 0;      // 1-based; 0 when the location has no line
  int column = 0;
};

struct Diagnostic {
  SourceLocation where;
  std::string message;
  // `file:line:column: message` (or `file: message` without a line).
  std::string format() const;
};

struct NodeSpec {
  std::string name;  // full name: include prefixes joined by '/'
  const NodeRegistry::Entry* type = nullptr;
  NodeParams params;  // every declared parameter, defaults filled in
  bool async = false;
  int concurrency = 1;  // 0: unlimited (parallel nodes only)
  // Async nodes: inputs waiting while the node is busy. 4: a few keyframes' worth for a slow
  // learner; anything older than that is stale by the time it would run.
  int queueSize = 4;
  SourceLocation where;
};

struct EdgeSpec {
  int fromNode = -1, fromPort = -1;  // node index in GraphSpec::nodes, output port index
  int toNode = -1, toPort = -1;      // node index, input port index
  bool back = false;  // back: or loop: (not on the main path)
  bool loop = false;  // loop: exactly the previous frame's value
  SourceLocation where;
};

struct GraphSpec {
  std::filesystem::path file;
  // 4: one frame per stage of the tracking pipeline in architecture.md (capture, detect,
  // regress, postprocess); graphs with wide parallel stages raise it.
  int maxInFlight = 4;
  int feedbackDelay = 0;  // frames; 0: back edges deliver the latest value (see the header)
  std::vector<NodeSpec> nodes;
  std::vector<EdgeSpec> edges;

  int findNode(const std::string& name) const;  // index or -1
  std::string portName(int node, int port, bool output) const;  // "node.TAG"

  // The files the graph writes: each non-source node whose String parameter `path` is set
  // (recorders, writers), in graph order. A path may be a pattern such as "shots/%05d.png".
  struct OutputFile {
    std::string node, path;
  };
  std::vector<OutputFile> outputFiles() const;
};

struct GraphLoadResult {
  GraphSpec graph;
  std::vector<Diagnostic> errors;  // sorted by file and position
  bool ok() const { return errors.empty(); }
};

// Reads FILE (and its includes), applies OVERRIDES ("node.param=value", as from --set) and
// validates the result against the node registry.
GraphLoadResult loadGraph(const std::filesystem::path& file,
                          const std::vector<std::string>& overrides = {});

// Graphviz text of a valid graph (back edges dashed, loop edges dotted, async nodes as boxes, subgraphs clustered).
std::string toDot(const GraphSpec& graph);

}  // namespace dde
