// Fuzz target: a user's YAML graph file through loadGraph (parsing, includes, parameter
// values, edges, validation). loadGraph reports every problem as a Diagnostic and never
// throws, so no exception may escape; a valid graph must also render as Graphviz text.
// Includes resolve next to the scratch file; sub.yaml there is a small valid subgraph.
#include "framework/graph.h"
#include "tests/fuzz/fuzz_targets.h"

namespace dde::fuzz {

int graphLoader(const std::uint8_t* data, std::size_t size) {
  static const bool subgraph = [] {
    const std::string text =
        "nodes:\n  - {name: inner, type: Add}\ninputs: {IN: inner.IN}\noutputs: {OUT: inner.OUT}\n";
    writeScratchFile("sub.yaml", reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    return true;
  }();
  (void)subgraph;
  const auto file = writeScratchFile("graph.yaml", data, size);
  const GraphLoadResult result = loadGraph(file, {"source.count=3"});
  for (const auto& error : result.errors) (void)error.format();
  if (result.ok()) (void)toDot(result.graph);
  return 0;
}

}  // namespace dde::fuzz
