// `dde dot GRAPH`: prints the graph in Graphviz's language (`dde dot g.yaml | dot -Tsvg > g.svg`).
#include <iostream>

#include "framework/graph.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

int runDot(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde dot",
                             "Print a graph in Graphviz's dot language: main-path edges solid, back edges\n"
                             "dashed, async nodes dashed, subgraphs boxed. Render with: dot -Tsvg > graph.svg");
  parser.positional("GRAPH", "the YAML graph file");
  parser.option("set", "NODE.PARAM=VALUE", "override a parameter as 'dde run' would (repeatable)");
  if (auto status = parser.parse(args)) return *status;
  const auto loaded = dde::loadGraph(parser.get("GRAPH"), parser.all("set"));
  for (const auto& error : loaded.errors) std::cerr << error.format() << "\n";
  if (!loaded.ok()) return 1;
  std::cout << dde::toDot(loaded.graph);
  return 0;
}

}  // namespace

DDE_COMMAND(dot, "print a graph for Graphviz", runDot);
