// Node parameters: the typed, documented settings a node type declares in its contract and
// a graph sets in YAML (`params: {count: 100}`) or on the command line
// (`dde run g.yaml --set source.count=100`).
//
// Four value types cover the settings of a graph node: Bool, Int (64-bit), Double, String.
// A node reads its values in open():   int64_t n = params.get<std::int64_t>("count");
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>
#include <type_traits>
#include <variant>

namespace dde {

enum class ParamType { Bool, Int, Double, String };

using ParamValue = std::variant<bool, std::int64_t, double, std::string>;

std::string paramTypeName(ParamType type);
ParamType paramTypeOf(const ParamValue& value);
std::string formatParamValue(const ParamValue& value);

// Parses text (a YAML scalar or the right side of --set) as TYPE. On failure returns nothing
// and sets `expected` to what the text should look like, e.g. "an integer".
std::optional<ParamValue> parseParamValue(const std::string& text, ParamType type,
                                          std::string* expected = nullptr);

// One declared parameter. No default means the graph must set it.
struct ParamSpec {
  std::string name;  // snake_case
  ParamType type = ParamType::Int;
  std::optional<ParamValue> defaultValue;
  std::string doc;  // one line
  std::optional<double> min, max;    // numbers: the allowed range, both ends included
  std::vector<std::string> choices;  // strings: the allowed values (empty: any)

  // What a value breaks ("expects a value in [1, 16], got 0"), or nothing when it is allowed.
  std::optional<std::string> violation(const ParamValue& value) const;
  // "in [1, 16]", ">= 0", "one of dde, cpr2d", or "" when any value goes.
  std::string allowedText() const;
};

template <class T>
constexpr ParamType paramTypeFor() {
  if constexpr (std::is_same_v<T, bool>) return ParamType::Bool;
  else if constexpr (std::is_integral_v<T>) return ParamType::Int;
  else if constexpr (std::is_floating_point_v<T>) return ParamType::Double;
  else {
    static_assert(std::is_convertible_v<T, std::string>, "parameters are bool, integer, floating point or string");
    return ParamType::String;
  }
}

template <class T>
ParamValue toParamValue(T value) {
  if constexpr (std::is_same_v<T, bool>) return value;
  else if constexpr (std::is_integral_v<T>) return static_cast<std::int64_t>(value);
  else if constexpr (std::is_floating_point_v<T>) return static_cast<double>(value);
  else return std::string(value);
}

// The resolved parameters of one node instance, as open() sees them: every declared
// parameter has a value (the graph's or the default).
class NodeParams {
 public:
  NodeParams() = default;
  NodeParams(std::string nodeName, std::string typeName, std::map<std::string, ParamValue> values)
      : nodeName_(std::move(nodeName)), typeName_(std::move(typeName)), values_(std::move(values)) {}

  const std::string& nodeName() const { return nodeName_; }
  const std::string& typeName() const { return typeName_; }
  const std::map<std::string, ParamValue>& values() const { return values_; }

  // The value of KEY as T (an Int parameter may be read as any integer type, a Double as
  // float or double). Throws std::invalid_argument naming the node and key when KEY was not
  // declared or was declared with another type: a bug in the node, not in the graph.
  template <class T>
  T get(const std::string& key) const {
    const ParamValue& value = find(key, paramTypeFor<T>());
    if constexpr (std::is_same_v<T, bool>) return std::get<bool>(value);
    else if constexpr (std::is_integral_v<T>) return static_cast<T>(std::get<std::int64_t>(value));
    else if constexpr (std::is_floating_point_v<T>) return static_cast<T>(std::get<double>(value));
    else return std::get<std::string>(value);
  }

 private:
  const ParamValue& find(const std::string& key, ParamType wanted) const;

  std::string nodeName_, typeName_;
  std::map<std::string, ParamValue> values_;
};

}  // namespace dde
