// `dde nodes`: every registered node type with its ports, parameters and concurrency.
#include <iostream>

#include "framework/node.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

void printPorts(const char* title, const std::vector<dde::PortSpec>& ports) {
  if (ports.empty()) return;
  std::cout << "  " << title << ":\n";
  for (const auto& port : ports)
    std::cout << "    " << port.tag << " (" << port.type->name << (port.optional ? ", optional" : "") << ")  " << port.doc
              << "\n";
}

int runNodes(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde nodes", "List every registered node type with its ports, parameters and concurrency.");
  parser.option("type", "TYPE", "show only this node type");
  if (auto status = parser.parse(args)) return *status;
  const auto& registry = dde::NodeRegistry::instance();
  std::vector<std::string> names = registry.names();
  if (parser.has("type")) {
    if (!registry.find(parser.get("type"))) {
      std::cerr << "dde nodes: unknown node type '" << parser.get("type") << "'\n";
      return 1;
    }
    names = {parser.get("type")};
  }
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto& entry = *registry.find(names[i]);
    const auto& contract = entry.contract;
    if (i) std::cout << "\n";
    std::cout << entry.name << ": " << contract.summaryText() << "\n";
    printPorts("inputs", contract.inputs());
    printPorts("outputs", contract.outputs());
    if (!contract.params().empty()) {
      std::cout << "  params:\n";
      for (const auto& param : contract.params())
        std::cout << "    " << param.name << " (" << dde::paramTypeName(param.type) << ", "
                  << (param.defaultValue ? "default " + dde::formatParamValue(*param.defaultValue) : std::string("required"))
                  << (param.allowedText().empty() ? std::string() : ", " + param.allowedText()) << ")  " << param.doc << "\n";
    }
    std::cout << "  concurrency: "
              << (contract.concurrency() == dde::Concurrency::Serial ? "serial" : "parallel (set 'concurrency: N' in the graph)")
              << "\n";
  }
  return 0;
}

}  // namespace

DDE_COMMAND(nodes, "list the node types with their ports and parameters", runNodes);
