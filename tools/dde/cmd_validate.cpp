// `dde validate GRAPH`: checks a graph file (and its includes) and prints every error as
// `file:line:column: message`; exit status 1 when there is any.
#include <iostream>

#include "framework/graph.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

int runValidate(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde validate",
                             "Check a YAML graph before running it: node types, ports, port types, producers,\n"
                             "parameters, cycles and includes. Prints every error as file:line:column: message\n"
                             "and exits with status 1 if there is any.");
  parser.positional("GRAPH", "the YAML graph file");
  parser.option("set", "NODE.PARAM=VALUE", "override a parameter as 'dde run' would (repeatable)");
  if (auto status = parser.parse(args)) return *status;
  const auto loaded = dde::loadGraph(parser.get("GRAPH"), parser.all("set"));
  for (const auto& error : loaded.errors) std::cerr << error.format() << "\n";
  if (!loaded.ok()) {
    std::cerr << parser.get("GRAPH") << ": " << loaded.errors.size() << (loaded.errors.size() == 1 ? " error" : " errors") << "\n";
    return 1;
  }
  std::cout << parser.get("GRAPH") << ": ok (" << loaded.graph.nodes.size() << " nodes, " << loaded.graph.edges.size()
            << " edges)\n";
  return 0;
}

}  // namespace

DDE_COMMAND(validate, "check a graph file and print every error", runValidate);
