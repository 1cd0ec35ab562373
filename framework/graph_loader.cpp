// Loads YAML graph files (with includes) into a GraphSpec and validates it, collecting every
// error with its position. See graph.h for the file format.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "framework/graph.h"
#include "framework/paths.h"
#include "framework/text.h"

namespace dde {

std::string Diagnostic::format() const {
  if (where.line <= 0) return where.file + ": " + message;
  return where.file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column) + ": " + message;
}

int GraphSpec::findNode(const std::string& name) const {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<GraphSpec::OutputFile> GraphSpec::outputFiles() const {
  std::vector<OutputFile> files;
  for (const auto& node : nodes) {
    const ParamSpec* spec = node.type->contract.findParam("path");
    if (node.type->contract.isSource() || !spec || spec->type != ParamType::String) continue;
    std::string path = node.params.get<std::string>("path");
    if (!path.empty()) files.push_back({node.name, std::move(path)});
  }
  return files;
}

std::string GraphSpec::portName(int node, int port, bool output) const {
  const NodeContract& contract = nodes[node].type->contract;
  return nodes[node].name + "." + (output ? contract.outputs() : contract.inputs())[port].tag;
}

namespace {

// Includes deeper than this are surely a mistake (real graphs nest two or three levels).
constexpr int kMaxIncludeDepth = 16;
// Graph files are a few kB; anything past this is not one (and may never end: /dev/zero).
constexpr std::size_t kMaxGraphFileBytes = std::size_t{16} << 20;

struct PortRef {
  std::string node, port;  // full node name
};

// The graph-level integer keys, as `key: N` in the top-level file or `--set key=N`.
struct GraphIntKey {
  const char* name;
  std::int64_t min, max;
  int GraphSpec::*field;
  const char* fileError;
};
const GraphIntKey kGraphIntKeys[] = {
    {"max_in_flight", 1, 100000, &GraphSpec::maxInFlight, "max_in_flight must be a positive integer"},
    {"feedback_delay", 0, 100000, &GraphSpec::feedbackDelay,
     "feedback_delay must be an integer in [0, 100000] (frames; 0: the latest value)"},
};

std::optional<int> graphIntValue(const GraphIntKey& key, const std::string& text) {
  const auto value = parseParamValue(text, ParamType::Int);
  if (!value) return std::nullopt;
  const std::int64_t number = std::get<std::int64_t>(*value);
  if (number < key.min || number > key.max) return std::nullopt;
  return static_cast<int>(number);
}

// What an included subgraph exposes to its includer.
struct Interface {
  std::map<std::string, std::vector<PortRef>> inputs;
  std::map<std::string, PortRef> outputs;
};

// A name visible in one file: a node or an include instance.
struct ScopeEntry {
  bool isInclude = false;
  std::string fullName;
  Interface interface;
  SourceLocation where;
};

struct PendingParam {
  std::string node, param, value;  // full node name
  bool valueIsList = false;        // a YAML sequence or map where a scalar belongs
  SourceLocation where;            // of the value
  SourceLocation keyWhere;         // of the parameter's name
};

struct PendingEdge {
  PortRef from, to;
  bool back = false, loop = false;
  SourceLocation where, fromWhere, toWhere;  // the edge; each side's port tag
};

class GraphLoader {
 public:
  GraphLoadResult load(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
    result_.graph.file = file;
    Interface ignored;
    loadFile(file, "", 0, std::nullopt, ignored, true);
    for (const auto& text : overrides) addOverride(text);
    applyParams();
    fillDefaultsAndCheckRequired();
    resolveEdges();
    checkInputsAndStructure();
    sortErrors();
    return std::move(result_);
  }

 private:
  void error(const SourceLocation& where, const std::string& message) {
    result_.errors.push_back({where, message});
  }

  SourceLocation at(const std::string& file, const YAML::Node& node, int offset = 0) const {
    const YAML::Mark mark = node.Mark();
    if (mark.line < 0) return {file, 1, 1};
    return {file, mark.line + 1, mark.column + 1 + offset};
  }

  static bool isQuoted(const YAML::Node& scalar) { return scalar.Tag() == "!"; }

  // A map key as text. YAML allows a list or a map as a key ("[a]: 1"); a graph never does.
  std::optional<std::string> keyText(const std::string& fileName, const YAML::Node& key) {
    if (key.IsScalar()) return key.Scalar();
    if (key.IsNull()) return std::string("null");
    error(at(fileName, key), "a key must be a plain name, not a list or a map");
    return std::nullopt;
  }

  // Loads one file's nodes into the graph under PREFIX. Returns false when it could not be read.
  bool loadFile(const std::filesystem::path& file, const std::string& prefix, int depth,
                std::optional<SourceLocation> includedFrom, Interface& interface, bool topLevel) {
    const std::string fileName = file.lexically_normal().string();
    if (std::find(includeStack_.begin(), includeStack_.end(), fileName) != includeStack_.end()) {
      error(*includedFrom, "include cycle: '" + fileName + "' includes itself");
      return false;
    }
    if (depth > kMaxIncludeDepth) {
      error(*includedFrom, "includes nested deeper than " + std::to_string(kMaxIncludeDepth) + " levels");
      return false;
    }
    std::ifstream in(file);
    std::string content;
    bool tooLarge = false;
    if (in && !std::filesystem::is_directory(file)) {
      // Bounded: a device such as /dev/zero named by mistake must not read forever.
      char chunk[65536];
      while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
        content.append(chunk, static_cast<std::size_t>(in.gcount()));
        if (content.size() > kMaxGraphFileBytes) {
          tooLarge = true;
          break;
        }
      }
      if (in.bad()) in.setstate(std::ios::failbit);
      else in.clear();
    }
    if (!in || tooLarge || std::filesystem::is_directory(file)) {
      const std::string why = tooLarge ? "it is larger than " + std::to_string(kMaxGraphFileBytes >> 20) + " MB, not a graph"
                              : std::filesystem::exists(file) ? "it is not a readable file"
                                                              : "no such file";
      if (includedFrom) error(*includedFrom, "cannot read included graph '" + fileName + "': " + why);
      else error({fileName, 1, 1}, "cannot read graph file: " + why);
      return false;
    }
    YAML::Node root;
    try {
      root = YAML::Load(content);
    } catch (const YAML::ParserException& e) {
      error({fileName, e.mark.line + 1, e.mark.column + 1}, "YAML syntax error: " + e.msg);
      return false;
    }
    if (!root.IsMap()) {
      error(at(fileName, root), "a graph file is a map with 'nodes:' and 'edges:'");
      return false;
    }
    includeStack_.push_back(fileName);
    std::map<std::string, ScopeEntry> scope;
    const std::vector<std::string> topKeys{"nodes", "edges", "max_in_flight", "feedback_delay", "inputs", "outputs"};
    for (auto it = root.begin(); it != root.end(); ++it) {
      const auto text = keyText(fileName, it->first);
      if (!text) continue;
      const std::string& key = *text;
      if (std::find(topKeys.begin(), topKeys.end(), key) == topKeys.end())
        error(at(fileName, it->first), "unknown key '" + key + "'" + text::didYouMean(key, topKeys) +
                                           "; a graph has " + text::join(topKeys, ", "));
    }
    for (const GraphIntKey& key : kGraphIntKeys) {
      const YAML::Node node = root[key.name];
      if (!node) continue;
      const auto value = node.IsScalar() ? graphIntValue(key, node.Scalar()) : std::nullopt;
      if (!value) error(at(fileName, node), key.fileError);
      else if (topLevel) result_.graph.*key.field = *value;
    }
    const YAML::Node nodes = root["nodes"];
    if (!nodes) error(at(fileName, root), "graph has no 'nodes:' list");
    else if (!nodes.IsSequence()) error(at(fileName, nodes), "'nodes:' must be a list of node entries");
    else
      for (const auto& entry : nodes) loadNode(fileName, file, entry, prefix, depth, scope);

    if (const YAML::Node edges = root["edges"]) {
      if (!edges.IsSequence()) error(at(fileName, edges), "'edges:' must be a list of 'a.OUT -> b.IN' entries");
      else
        for (const auto& entry : edges) loadEdge(fileName, entry, scope);
    }
    loadInterface(fileName, root, scope, interface);
    includeStack_.pop_back();
    return true;
  }

  void loadNode(const std::string& fileName, const std::filesystem::path& file, const YAML::Node& entry,
                const std::string& prefix, int depth, std::map<std::string, ScopeEntry>& scope) {
    if (!entry.IsMap()) {
      error(at(fileName, entry), "a node entry is a map with 'name' and 'type' (or 'include')");
      return;
    }
    const std::vector<std::string> keys{"name", "type", "include", "params", "async", "concurrency", "queue"};
    for (auto it = entry.begin(); it != entry.end(); ++it) {
      const auto text = keyText(fileName, it->first);
      if (!text) continue;
      const std::string& key = *text;
      if (std::find(keys.begin(), keys.end(), key) == keys.end())
        error(at(fileName, it->first), "unknown node key '" + key + "'" + text::didYouMean(key, keys));
    }
    const YAML::Node nameNode = entry["name"];
    if (!nameNode || !nameNode.IsScalar()) {
      error(at(fileName, entry), "node entry has no 'name'");
      return;
    }
    const std::string name = nameNode.Scalar();
    const SourceLocation where = at(fileName, nameNode);
    if (!text::isSnakeCase(name)) {
      error(where, "node name '" + name + "' must be snake_case (lower-case letters, digits, '_')");
      return;
    }
    if (auto previous = scope.find(name); previous != scope.end()) {
      error(where, "duplicate node name '" + name + "' (first defined at line " +
                       std::to_string(previous->second.where.line) + ")");
      return;
    }
    const std::string fullName = prefix.empty() ? name : prefix + "/" + name;
    failedNames_.insert(fullName);  // until its spec is complete
    ScopeEntry& scoped = scope[name];
    scoped.fullName = fullName;
    scoped.where = where;

    const YAML::Node typeNode = entry["type"], includeNode = entry["include"];
    if (includeNode) {
      scoped.isInclude = true;
      if (typeNode) error(at(fileName, typeNode), "node '" + name + "' has both 'type' and 'include'");
      for (const char* key : {"async", "concurrency", "queue"})
        if (entry[key]) error(at(fileName, entry[key]), std::string("'") + key + "' does not apply to an include; set it inside the subgraph");
      if (!includeNode.IsScalar()) {
        error(at(fileName, includeNode), "'include' must be a file path");
        return;
      }
      const auto path = file.parent_path() / includeNode.Scalar();
      if (loadFile(path, fullName, depth + 1, at(fileName, includeNode), scoped.interface, false))
        failedNames_.erase(fullName);
      if (const YAML::Node params = entry["params"]) {
        if (!params.IsMap()) {
          error(at(fileName, params), "'params' of include '" + name + "' must map 'inner_node.param' to values");
        } else {
          for (auto it = params.begin(); it != params.end(); ++it) {
            const auto text = keyText(fileName, it->first);
            if (!text) continue;
            const std::string& key = *text;
            const auto dot = key.rfind('.');
            if (dot == std::string::npos) {
              error(at(fileName, it->first), "include parameter '" + key + "' must be written 'inner_node.param'");
              continue;
            }
            pendingParams_.push_back({fullName + "/" + key.substr(0, dot), key.substr(dot + 1),
                                      it->second.IsScalar() ? it->second.Scalar() : "", !it->second.IsScalar(),
                                      at(fileName, it->second), at(fileName, it->first, static_cast<int>(dot) + 1)});
          }
        }
      }
      return;
    }
    if (!typeNode || !typeNode.IsScalar()) {
      error(where, "node '" + name + "' has no 'type' (or 'include')");
      return;
    }
    const std::string typeName = typeNode.Scalar();
    const NodeRegistry::Entry* type = NodeRegistry::instance().find(typeName);
    if (!type) {
      error(at(fileName, typeNode), "unknown node type '" + typeName + "'" +
                                        text::didYouMean(typeName, NodeRegistry::instance().names()) +
                                        " (see 'dde nodes')");
      return;
    }
    NodeSpec spec;
    spec.name = fullName;
    spec.type = type;
    spec.where = where;
    const bool parallel = type->contract.concurrency() == Concurrency::Parallel;
    spec.concurrency = parallel ? 0 : 1;
    auto readInt = [&](const char* key, int minimum, int& out) {
      const YAML::Node value = entry[key];
      if (!value) return false;
      auto parsed = value.IsScalar() ? parseParamValue(value.Scalar(), ParamType::Int) : std::nullopt;
      if (!parsed || std::get<std::int64_t>(*parsed) < minimum) {
        error(at(fileName, value), std::string("'") + key + "' of node '" + name + "' must be an integer >= " +
                                       std::to_string(minimum));
        return false;
      }
      out = static_cast<int>(std::get<std::int64_t>(*parsed));
      return true;
    };
    if (const YAML::Node async = entry["async"]) {
      auto parsed = async.IsScalar() ? parseParamValue(async.Scalar(), ParamType::Bool) : std::nullopt;
      if (!parsed) error(at(fileName, async), "'async' of node '" + name + "' must be true or false");
      else spec.async = std::get<bool>(*parsed);
    }
    if (readInt("concurrency", 1, spec.concurrency) && !parallel && spec.concurrency != 1)
      error(at(fileName, entry["concurrency"]), "node '" + name + "' (" + typeName +
                                                    ") is serial; its concurrency can only be 1");
    if (readInt("queue", 1, spec.queueSize) && !spec.async)
      error(at(fileName, entry["queue"]), "'queue' applies only to async nodes; node '" + name + "' is not async");
    if (spec.async && type->contract.isSource())
      error(at(fileName, entry["async"]), "node '" + name + "' (" + typeName + ") is a source and cannot be async");

    if (const YAML::Node params = entry["params"]) {
      if (!params.IsMap()) {
        error(at(fileName, params), "'params' of node '" + name + "' must be a map of name: value");
      } else {
        for (auto it = params.begin(); it != params.end(); ++it)
          if (const auto key = keyText(fileName, it->first))
            pendingParams_.push_back({fullName, *key, it->second.IsScalar() ? it->second.Scalar() : "",
                                      !it->second.IsScalar(), at(fileName, it->second), at(fileName, it->first)});
      }
    }
    failedNames_.erase(fullName);
    result_.graph.nodes.push_back(std::move(spec));
  }

  // Parses "a.OUT -> b.IN" starting at LOCATION; returns false (with an error) when malformed.
  bool parseEdgeText(const std::string& edgeText, const SourceLocation& where, PendingEdge& edge,
                     const std::map<std::string, ScopeEntry>& scope) {
    const auto arrow = edgeText.find("->");
    auto malformed = [&] {
      error(where, "edge '" + edgeText + "' must look like 'node.OUTPUT -> node.INPUT'");
      return false;
    };
    if (arrow == std::string::npos) return malformed();
    auto side = [&](std::size_t begin, std::size_t end, PortRef& ref, SourceLocation& sideWhere) {
      while (begin < end && edgeText[begin] == ' ') ++begin;
      while (end > begin && edgeText[end - 1] == ' ') --end;
      const std::string part = edgeText.substr(begin, end - begin);
      const auto dot = part.find('.');
      if (dot == std::string::npos || dot == 0 || dot + 1 == part.size()) return false;
      ref.node = part.substr(0, dot);
      ref.port = part.substr(dot + 1);
      sideWhere = where;
      sideWhere.column += static_cast<int>(begin);
      return true;
    };
    auto portColumn = [](SourceLocation sideWhere, const PortRef& ref) {
      sideWhere.column += static_cast<int>(ref.node.size()) + 1;
      return sideWhere;
    };
    SourceLocation fromNodeWhere, toNodeWhere;
    if (!side(0, arrow, edge.from, fromNodeWhere) || !side(arrow + 2, edgeText.size(), edge.to, toNodeWhere))
      return malformed();
    edge.fromWhere = portColumn(fromNodeWhere, edge.from);
    edge.toWhere = portColumn(toNodeWhere, edge.to);
    // Map local names (and include instances) to full node names.
    bool ok = true;
    auto resolve = [&](PortRef& ref, const SourceLocation& nodeWhere, const SourceLocation& portWhere, bool output) {
      auto it = scope.find(ref.node);
      if (it == scope.end()) {
        std::vector<std::string> names;
        for (const auto& [local, entry] : scope) names.push_back(local);
        error(nodeWhere, "unknown node '" + ref.node + "' in edge" + text::didYouMean(ref.node, names));
        ok = false;
        return std::vector<PortRef>{};
      }
      const ScopeEntry& entry = it->second;
      if (!entry.isInclude) return std::vector<PortRef>{{entry.fullName, ref.port}};
      std::vector<std::string> tags;
      if (output) {
        for (const auto& [tag, inner] : entry.interface.outputs) tags.push_back(tag);
        if (auto port = entry.interface.outputs.find(ref.port); port != entry.interface.outputs.end())
          return std::vector<PortRef>{port->second};
      } else {
        for (const auto& [tag, inner] : entry.interface.inputs) tags.push_back(tag);
        if (auto port = entry.interface.inputs.find(ref.port); port != entry.interface.inputs.end())
          return port->second;
        // The edge meant one of the subgraph's inputs: do not also report them as unfed.
        for (const auto& [tag, inner] : entry.interface.inputs)
          for (const auto& target : inner) brokenTargets_.insert(target.node + "." + target.port);
      }
      error(portWhere,
            "subgraph '" + ref.node + "' has no " + (output ? "output" : "input") + " '" + ref.port + "'" +
                text::didYouMean(ref.port, tags) + "; it has: " + (tags.empty() ? "none" : text::join(tags, ", ")));
      ok = false;
      return std::vector<PortRef>{};
    };
    const auto froms = resolve(edge.from, fromNodeWhere, edge.fromWhere, true);
    const auto tos = resolve(edge.to, toNodeWhere, edge.toWhere, false);
    if (!ok || froms.empty() || tos.empty()) {
      for (const auto& to : tos) brokenTargets_.insert(to.node + "." + to.port);  // reported above
      return false;
    }
    edge.from = froms.front();
    for (const auto& to : tos) {
      PendingEdge copy = edge;
      copy.to = to;
      pendingEdges_.push_back(copy);
    }
    return true;
  }

  void loadEdge(const std::string& fileName, const YAML::Node& entry, const std::map<std::string, ScopeEntry>& scope) {
    YAML::Node scalar = entry;
    bool back = false, loop = false;
    if (entry.IsMap()) {
      if (entry.size() != 1 || (!entry["back"] && !entry["loop"])) {
        error(at(fileName, entry), "an edge is 'a.OUT -> b.IN', 'back: a.OUT -> b.IN' or 'loop: a.OUT -> b.IN'");
        return;
      }
      loop = static_cast<bool>(entry["loop"]);
      scalar = loop ? entry["loop"] : entry["back"];
      back = true;
    }
    if (!scalar.IsScalar()) {
      error(at(fileName, entry), "an edge is 'a.OUT -> b.IN', 'back: a.OUT -> b.IN' or 'loop: a.OUT -> b.IN'");
      return;
    }
    PendingEdge edge;
    edge.back = back;
    edge.loop = loop;
    edge.where = at(fileName, scalar, isQuoted(scalar) ? 1 : 0);
    parseEdgeText(scalar.Scalar(), edge.where, edge, scope);
  }

  void loadInterface(const std::string& fileName, const YAML::Node& root,
                     const std::map<std::string, ScopeEntry>& scope, Interface& interface) {
    auto refOf = [&](const YAML::Node& value, PortRef& ref, bool output) {
      if (!value.IsScalar()) {
        error(at(fileName, value), "expected 'node.PORT'");
        return false;
      }
      const std::string text = value.Scalar();
      const auto dot = text.find('.');
      auto it = dot == std::string::npos ? scope.end() : scope.find(text.substr(0, dot));
      if (it == scope.end()) {
        error(at(fileName, value), "'" + text + "' does not name a port of a node in this subgraph");
        return false;
      }
      ref = {it->second.fullName, text.substr(dot + 1)};
      if (it->second.isInclude) {  // an include re-exported: look through it
        if (output) {
          auto port = it->second.interface.outputs.find(ref.port);
          if (port == it->second.interface.outputs.end()) {
            error(at(fileName, value), "subgraph '" + it->first + "' has no output '" + ref.port + "'");
            return false;
          }
          ref = port->second;
        }
      }
      return true;
    };
    if (const YAML::Node inputs = root["inputs"]; inputs && inputs.IsMap()) {
      for (auto it = inputs.begin(); it != inputs.end(); ++it) {
        const auto tag = keyText(fileName, it->first);
        if (!tag) continue;
        auto& refs = interface.inputs[*tag];
        const YAML::Node mapped = it->second;  // keep the node alive while iterating it
        std::vector<YAML::Node> values;
        if (mapped.IsSequence())
          for (const auto& v : mapped) values.push_back(v);
        else
          values.push_back(mapped);
        for (const auto& value : values) {
          PortRef ref;
          if (!refOf(value, ref, false)) continue;
          auto scoped = scope.find(value.Scalar().substr(0, value.Scalar().find('.')));
          if (scoped->second.isInclude) {
            auto port = scoped->second.interface.inputs.find(ref.port);
            if (port == scoped->second.interface.inputs.end()) {
              error(at(fileName, value), "subgraph '" + scoped->first + "' has no input '" + ref.port + "'");
              continue;
            }
            refs.insert(refs.end(), port->second.begin(), port->second.end());
          } else {
            refs.push_back(ref);
          }
        }
      }
    } else if (inputs) {
      error(at(fileName, inputs), "'inputs:' must map TAG to node.PORT");
    }
    if (const YAML::Node outputs = root["outputs"]; outputs && outputs.IsMap()) {
      for (auto it = outputs.begin(); it != outputs.end(); ++it) {
        PortRef ref;
        const auto tag = keyText(fileName, it->first);
        if (tag && refOf(it->second, ref, true)) interface.outputs[*tag] = ref;
      }
    } else if (outputs) {
      error(at(fileName, outputs), "'outputs:' must map TAG to node.PORT");
    }
  }

  void addOverride(const std::string& text) {
    const SourceLocation where{"--set " + text, 0, 0};
    const auto eq = text.find('=');
    const auto dot = eq == std::string::npos ? std::string::npos : text.rfind('.', eq);
    if (eq != std::string::npos && dot == std::string::npos) {
      // A graph-level key: max_in_flight=N or feedback_delay=N.
      const std::string name = text.substr(0, eq);
      const auto key = std::find_if(std::begin(kGraphIntKeys), std::end(kGraphIntKeys),
                                    [&](const GraphIntKey& k) { return name == k.name; });
      if (key == std::end(kGraphIntKeys)) {
        error(where, "expected NODE.PARAM=VALUE, max_in_flight=N or feedback_delay=N");
      } else if (const auto value = graphIntValue(*key, text.substr(eq + 1))) {
        result_.graph.*key->field = *value;
      } else {
        error(where, name + " expects an integer in [" + std::to_string(key->min) + ", " + std::to_string(key->max) + "]");
      }
      return;
    }
    if (eq == std::string::npos || dot == std::string::npos || dot == 0 || dot + 1 == eq) {
      error(where, "expected NODE.PARAM=VALUE, max_in_flight=N or feedback_delay=N");
      return;
    }
    pendingParams_.push_back({text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1), false, where, where});
  }

  std::vector<std::string> nodeNames() const {
    std::vector<std::string> names;
    for (const auto& node : result_.graph.nodes) names.push_back(node.name);
    return names;
  }

  void applyParams() {
    // A value set again later (by --set) replaces the earlier one, which is then not checked.
    std::map<std::pair<std::string, std::string>, std::size_t> last;
    for (std::size_t i = 0; i < pendingParams_.size(); ++i) last[{pendingParams_[i].node, pendingParams_[i].param}] = i;
    for (std::size_t i = 0; i < pendingParams_.size(); ++i) {
      const auto& param = pendingParams_[i];
      if (last[{param.node, param.param}] != i) continue;
      const int index = result_.graph.findNode(param.node);
      if (index < 0) {
        // A node with an unknown type was already reported; do not report its params again.
        if (!failedNodeName(param.node))
          error(param.where, "no node named '" + param.node + "'" + text::didYouMean(param.node, nodeNames()));
        continue;
      }
      NodeSpec& node = result_.graph.nodes[index];
      const NodeContract& contract = node.type->contract;
      const ParamSpec* spec = contract.findParam(param.param);
      const SourceLocation& keyWhere = param.keyWhere;
      if (!spec) {
        std::vector<std::string> names;
        for (const auto& p : contract.params()) names.push_back(p.name);
        error(keyWhere, "node '" + node.name + "' (" + node.type->name + ") has no parameter '" + param.param + "'" +
                            text::didYouMean(param.param, names) +
                            (names.empty() ? "; it takes none" : "; it takes " + text::join(names, ", ")));
        continue;
      }
      std::string expected;
      auto value = param.valueIsList ? std::nullopt : parseParamValue(param.value, spec->type, &expected);
      if (!value) {
        if (param.valueIsList) expected = expectedFor(spec->type);
        error(param.where, "parameter '" + param.param + "' of node '" + node.name + "' (" + node.type->name +
                               ") expects " + expected + ", got " +
                               (param.valueIsList ? std::string("a list or map") : "'" + param.value + "'"));
        continue;
      }
      if (const auto violation = spec->violation(*value)) {
        error(param.where, "parameter '" + param.param + "' of node '" + node.name + "' (" + node.type->name + ") " +
                               *violation);
      }
      values_[index][param.param] = *value;
    }
  }

  static std::string expectedFor(ParamType type) {
    std::string expected;
    parseParamValue("\x01", type, &expected);
    return expected.empty() ? "a string" : expected;
  }

  // A node declared in YAML whose entry was already reported as broken (e.g. unknown type).
  bool failedNodeName(const std::string& name) const {
    if (failedNames_.count(name)) return true;
    for (const auto& failed : failedNames_)  // a node inside a subgraph that failed to load
      if (name.rfind(failed + "/", 0) == 0) return true;
    return false;
  }

  void fillDefaultsAndCheckRequired() {
    for (std::size_t i = 0; i < result_.graph.nodes.size(); ++i) {
      NodeSpec& node = result_.graph.nodes[i];
      std::map<std::string, ParamValue> values = values_[static_cast<int>(i)];
      for (const auto& spec : node.type->contract.params()) {
        if (values.count(spec.name)) continue;
        if (spec.defaultValue) values[spec.name] = *spec.defaultValue;
        else
          error(node.where, "node '" + node.name + "' (" + node.type->name + ") is missing required parameter '" +
                                spec.name + "' (" + paramTypeName(spec.type) + ": " + spec.doc + ")");
      }
      node.params = NodeParams(node.name, node.type->name, std::move(values));
    }
  }

  void resolveEdges() {
    GraphSpec& graph = result_.graph;
    std::map<std::pair<int, int>, SourceLocation> producerOf;
    for (const auto& edge : pendingEdges_) {
      const int from = graph.findNode(edge.from.node), to = graph.findNode(edge.to.node);
      if (from < 0 || to < 0) {  // a node that failed to load: already reported
        brokenTargets_.insert(edge.to.node + "." + edge.to.port);
        continue;
      }
      const NodeContract& fromContract = graph.nodes[from].type->contract;
      const NodeContract& toContract = graph.nodes[to].type->contract;
      const int fromPort = fromContract.outputIndex(edge.from.port);
      const int toPort = toContract.inputIndex(edge.to.port);
      auto portError = [&](const NodeSpec& node, const NodeContract& contract, const PortRef& ref,
                           const SourceLocation& sideWhere, bool output) {
        std::vector<std::string> tags;
        for (const auto& port : output ? contract.outputs() : contract.inputs()) tags.push_back(port.tag);
        error(sideWhere, "node '" + node.name + "' (" + node.type->name + ") has no " + (output ? "output" : "input") +
                             " '" + ref.port + "'" + text::didYouMean(ref.port, tags) + "; its " +
                             (output ? "outputs" : "inputs") + ": " + (tags.empty() ? "none" : text::join(tags, ", ")));
      };
      bool ok = true;
      brokenTargets_.insert(edge.to.node + "." + edge.to.port);  // until the edge is accepted
      if (fromPort < 0) portError(graph.nodes[from], fromContract, edge.from, edge.fromWhere, true), ok = false;
      if (toPort < 0) portError(graph.nodes[to], toContract, edge.to, edge.toWhere, false), ok = false;
      if (!ok) continue;
      const PacketType* produced = fromContract.outputs()[fromPort].type;
      const PacketType* expected = toContract.inputs()[toPort].type;
      const PacketType* any = &packetType<AnyPacket>();
      if (produced != expected && produced != any && expected != any) {
        error(edge.where, "type mismatch: " + graph.portName(from, fromPort, true) + " produces " +
                              std::string(produced->name) + " but " + graph.portName(to, toPort, false) + " expects " +
                              std::string(expected->name));
        continue;
      }
      if (graph.nodes[from].async && edge.loop) {
        error(edge.where, "loop edge from async node '" + graph.nodes[from].name +
                              "': a loop waits for the previous frame's value, an async node's results take a back edge");
        continue;
      }
      if (graph.nodes[from].async && !edge.back) {
        error(edge.where, "edge from async node '" + graph.nodes[from].name +
                              "' must be a back edge ('back: ...'): async outputs arrive at their own pace");
        continue;
      }
      const auto key = std::make_pair(to, toPort);
      if (auto previous = producerOf.find(key); previous != producerOf.end()) {
        error(edge.where, "input " + graph.portName(to, toPort, false) + " already has a producer (edge at line " +
                              std::to_string(previous->second.line) + ")");
        continue;
      }
      producerOf[key] = edge.where;
      brokenTargets_.erase(edge.to.node + "." + edge.to.port);
      graph.edges.push_back({from, fromPort, to, toPort, edge.back, edge.loop, edge.where});
    }
  }

  void checkInputsAndStructure() {
    GraphSpec& graph = result_.graph;
    const int count = static_cast<int>(graph.nodes.size());
    std::vector<std::vector<bool>> connected(count);
    std::vector<int> mainInputs(count, 0);
    for (int i = 0; i < count; ++i) connected[i].assign(graph.nodes[i].type->contract.inputs().size(), false);
    for (const auto& edge : graph.edges) {
      connected[edge.toNode][edge.toPort] = true;
      if (!edge.back) ++mainInputs[edge.toNode];
    }
    std::string firstSource;
    for (int i = 0; i < count; ++i) {
      const NodeSpec& node = graph.nodes[i];
      const NodeContract& contract = node.type->contract;
      bool missingProducer = false;
      for (std::size_t p = 0; p < contract.inputs().size(); ++p)
        if (!connected[i][p] && !contract.inputs()[p].optional) {
          missingProducer = true;
          if (brokenTargets_.count(node.name + "." + contract.inputs()[p].tag)) continue;  // its edge was reported
          error(node.where, "input " + graph.portName(i, static_cast<int>(p), false) + " (" +
                                std::string(contract.inputs()[p].type->name) + ") has no producer");
        }
      if (contract.isSource()) {
        if (firstSource.empty()) firstSource = node.name;
        else
          error(node.where, "node '" + node.name + "' is a second source; a graph runs from one source (the first is '" +
                                firstSource + "')");
      } else if (mainInputs[i] == 0 && !missingProducer) {
        error(node.where, "node '" + node.name + "' has no input from the main path (only back edges or none), so nothing would run it");
      }
    }
    if (firstSource.empty() && count > 0 && failedNames_.empty())
      error({graph.file.lexically_normal().string(), 1, 1}, "graph has no source (a node without inputs)");
    findCycles();
  }

  void findCycles() {
    const GraphSpec& graph = result_.graph;
    const int count = static_cast<int>(graph.nodes.size());
    std::vector<std::vector<const EdgeSpec*>> out(count);
    for (const auto& edge : graph.edges)
      if (!edge.back) out[edge.fromNode].push_back(&edge);
    std::vector<int> state(count, 0);  // 0 unseen, 1 on the stack, 2 done
    std::vector<int> stack;
    std::function<void(int)> visit = [&](int node) {
      state[node] = 1;
      stack.push_back(node);
      for (const EdgeSpec* edge : out[node]) {
        if (state[edge->toNode] == 1) {
          std::string cycle;
          auto start = std::find(stack.begin(), stack.end(), edge->toNode);
          for (auto it = start; it != stack.end(); ++it) cycle += graph.nodes[*it].name + " -> ";
          cycle += graph.nodes[edge->toNode].name;
          error(edge->where, "cycle " + cycle + " is not marked as a back edge (write one of its edges as 'back: a.OUT -> b.IN')");
        } else if (state[edge->toNode] == 0) {
          visit(edge->toNode);
        }
      }
      stack.pop_back();
      state[node] = 2;
    };
    for (int i = 0; i < count; ++i)
      if (state[i] == 0) visit(i);
  }

  void sortErrors() {
    std::vector<std::string> fileOrder;
    auto rank = [&](const std::string& file) {
      auto it = std::find(fileOrder.begin(), fileOrder.end(), file);
      if (it != fileOrder.end()) return static_cast<int>(it - fileOrder.begin());
      fileOrder.push_back(file);
      return static_cast<int>(fileOrder.size() - 1);
    };
    for (const auto& e : result_.errors)
      if (e.where.line > 0) rank(e.where.file);
    std::stable_sort(result_.errors.begin(), result_.errors.end(), [&](const Diagnostic& a, const Diagnostic& b) {
      const bool aSet = a.where.line == 0, bSet = b.where.line == 0;
      if (aSet != bSet) return bSet;
      if (aSet) return false;
      const int ra = rank(a.where.file), rb = rank(b.where.file);
      if (ra != rb) return ra < rb;
      if (a.where.line != b.where.line) return a.where.line < b.where.line;
      return a.where.column < b.where.column;
    });
  }

  GraphLoadResult result_;
  std::vector<std::string> includeStack_;
  std::vector<PendingParam> pendingParams_;
  std::vector<PendingEdge> pendingEdges_;
  std::map<int, std::map<std::string, ParamValue>> values_;
  std::set<std::string> failedNames_;
  std::set<std::string> brokenTargets_;  // inputs of edges that were reported as wrong
};

}  // namespace

GraphLoadResult loadGraph(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return GraphLoader().load(findResource(file), overrides);
}

}  // namespace dde
