// Graphviz rendering of a graph: `dde dot g.yaml | dot -Tsvg > g.svg`.
#include <functional>
#include <map>
#include <sstream>

#include "framework/graph.h"

namespace dde {

namespace {
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n') {  // a line break in a label
      out += "\\n";
      continue;
    }
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Subgraph instances form a tree by name prefix ("face0/track/regress").
struct Cluster {
  std::vector<int> nodes;
  std::map<std::string, Cluster> children;
};
}  // namespace

std::string toDot(const GraphSpec& graph) {
  std::ostringstream out;
  out << "digraph " << quoted(graph.file.stem().string()) << " {\n"
      << "  rankdir=LR;\n"
      << "  node [shape=box, style=rounded, fontname=\"Helvetica\"];\n"
      << "  edge [fontname=\"Helvetica\", fontsize=10];\n";
  Cluster root;
  for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
    Cluster* cluster = &root;
    std::string prefix;
    const std::string& name = graph.nodes[i].name;
    std::size_t begin = 0;
    for (std::size_t slash; (slash = name.find('/', begin)) != std::string::npos; begin = slash + 1) {
      prefix = name.substr(0, slash);
      cluster = &cluster->children[prefix];
    }
    cluster->nodes.push_back(static_cast<int>(i));
  }
  std::function<void(const Cluster&, const std::string&)> emit = [&](const Cluster& cluster, const std::string& indent) {
    for (int i : cluster.nodes) {
      const NodeSpec& node = graph.nodes[i];
      out << indent << quoted(node.name) << " [label=" << quoted(node.name + "\n" + node.type->name + (node.async ? " (async)" : ""));
      if (node.async) out << ", style=\"rounded,dashed\"";
      out << "];\n";
    }
    for (const auto& [prefix, child] : cluster.children) {
      out << indent << "subgraph " << quoted("cluster_" + prefix) << " {\n"
          << indent << "  label=" << quoted(prefix) << ";\n";
      emit(child, indent + "  ");
      out << indent << "}\n";
    }
  };
  emit(root, "  ");
  for (const auto& edge : graph.edges) {
    const NodeContract& from = graph.nodes[edge.fromNode].type->contract;
    const NodeContract& to = graph.nodes[edge.toNode].type->contract;
    out << "  " << quoted(graph.nodes[edge.fromNode].name) << " -> " << quoted(graph.nodes[edge.toNode].name)
        << " [label=" << quoted(from.outputs()[edge.fromPort].tag + " -> " + to.inputs()[edge.toPort].tag);
    if (edge.loop) out << ", style=dotted, constraint=false";
    else if (edge.back) out << ", style=dashed, constraint=false";
    out << "];\n";
  }
  out << "}\n";
  return out.str();
}

}  // namespace dde
