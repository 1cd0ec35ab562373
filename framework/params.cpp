#include "framework/params.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace dde {

std::string paramTypeName(ParamType type) {
  switch (type) {
    case ParamType::Bool: return "Bool";
    case ParamType::Int: return "Int";
    case ParamType::Double: return "Double";
    case ParamType::String: return "String";
  }
  return "?";
}

ParamType paramTypeOf(const ParamValue& value) { return static_cast<ParamType>(value.index()); }

std::string formatParamValue(const ParamValue& value) {
  switch (paramTypeOf(value)) {
    case ParamType::Bool: return std::get<bool>(value) ? "true" : "false";
    case ParamType::Int: return std::to_string(std::get<std::int64_t>(value));
    case ParamType::Double: {
      std::ostringstream out;
      out << std::get<double>(value);
      return out.str();
    }
    case ParamType::String: return "\"" + std::get<std::string>(value) + "\"";
  }
  return "?";
}

namespace {
std::string number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}
}  // namespace

std::string ParamSpec::allowedText() const {
  if (!choices.empty()) {
    std::string text = "one of ";
    for (std::size_t i = 0; i < choices.size(); ++i) text += (i ? ", " : "") + choices[i];
    return text;
  }
  if (min && max) return "in [" + number(*min) + ", " + number(*max) + "]";
  if (min) return ">= " + number(*min);
  if (max) return "<= " + number(*max);
  return "";
}

std::optional<std::string> ParamSpec::violation(const ParamValue& value) const {
  const ParamType kind = paramTypeOf(value);
  if (kind == ParamType::String && !choices.empty()) {
    const std::string& text = std::get<std::string>(value);
    for (const auto& choice : choices)
      if (choice == text) return std::nullopt;
    return "expects " + allowedText() + ", got '" + text + "'";
  }
  if (kind != ParamType::Int && kind != ParamType::Double) return std::nullopt;
  const double x = kind == ParamType::Int ? static_cast<double>(std::get<std::int64_t>(value)) : std::get<double>(value);
  if ((min && !(x >= *min)) || (max && !(x <= *max))) return "expects a value " + allowedText() + ", got " + formatParamValue(value);
  return std::nullopt;
}

std::optional<ParamValue> parseParamValue(const std::string& text, ParamType type,
                                          std::string* expected) {
  auto fail = [&](const char* what) -> std::optional<ParamValue> {
    if (expected) *expected = what;
    return std::nullopt;
  };
  switch (type) {
    case ParamType::Bool:
      if (text == "true" || text == "True" || text == "yes" || text == "on") return true;
      if (text == "false" || text == "False" || text == "no" || text == "off") return false;
      return fail("true or false");
    case ParamType::Int: {
      if (text.empty()) return fail("an integer");
      errno = 0;
      char* end = nullptr;
      const long long value = std::strtoll(text.c_str(), &end, 10);
      if (errno != 0 || *end != '\0') return fail("an integer");
      return static_cast<std::int64_t>(value);
    }
    case ParamType::Double: {
      if (text.empty()) return fail("a number");
      errno = 0;
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (errno != 0 || *end != '\0' || !std::isfinite(value)) return fail("a number");
      return value;
    }
    case ParamType::String: return text;
  }
  return fail("a value");
}

const ParamValue& NodeParams::find(const std::string& key, ParamType wanted) const {
  auto it = values_.find(key);
  if (it == values_.end())
    throw std::invalid_argument("node '" + nodeName_ + "' (" + typeName_ +
                                ") reads parameter '" + key + "' that its contract does not declare");
  if (paramTypeOf(it->second) != wanted)
    throw std::invalid_argument("node '" + nodeName_ + "' (" + typeName_ + ") reads parameter '" +
                                key + "' as " + paramTypeName(wanted) + " but it is declared " +
                                paramTypeName(paramTypeOf(it->second)));
  return it->second;
}

}  // namespace dde
