#include "tools/dde/args.h"

#include <iostream>
#include <sstream>

namespace dde::cli {

ArgParser::ArgParser(std::string usageName, std::string description)
    : usageName_(std::move(usageName)), description_(std::move(description)) {}

void ArgParser::positional(const std::string& name, const std::string& help) {
  positionals_.push_back({name, "", help, "", false});
}

void ArgParser::option(const std::string& name, const std::string& valueName,
                       const std::string& help, const std::string& defaultValue) {
  options_.push_back({name, valueName, help, defaultValue, false});
}

void ArgParser::flag(const std::string& name, const std::string& help) {
  options_.push_back({name, "", help, "", true});
}

const ArgParser::Spec* ArgParser::findOption(const std::string& name) const {
  for (const auto& spec : options_)
    if (spec.name == name) return &spec;
  return nullptr;
}

std::optional<int> ArgParser::parse(const std::vector<std::string>& args) {
  auto usageError = [&](const std::string& message) {
    std::cerr << usageName_ << ": " << message << " (see '" << usageName_ << " --help')\n";
    return std::optional<int>(2);
  };
  std::size_t nextPositional = 0;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << help();
      return 0;
    }
    if (arg.rfind("--", 0) == 0 && arg.size() > 2) {
      std::string name = arg.substr(2), value;
      const auto eq = name.find('=');
      const bool inlineValue = eq != std::string::npos;
      if (inlineValue) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
      }
      const Spec* spec = findOption(name);
      if (!spec) return usageError("unknown option '--" + name + "'");
      if (spec->isFlag) {
        if (inlineValue) return usageError("option '--" + name + "' takes no value");
      } else if (!inlineValue) {
        if (i + 1 >= args.size())
          return usageError("option '--" + name + "' needs a value " + spec->valueName);
        value = args[++i];
      }
      values_[name].push_back(value);
      continue;
    }
    if (nextPositional >= positionals_.size())
      return usageError("unexpected argument '" + arg + "'");
    values_[positionals_[nextPositional++].name].push_back(arg);
  }
  if (nextPositional < positionals_.size())
    return usageError("missing argument " + positionals_[nextPositional].name);
  return std::nullopt;
}

std::string ArgParser::help() const {
  std::ostringstream out;
  out << "Usage: " << usageName_;
  for (const auto& p : positionals_) out << ' ' << p.name;
  if (!options_.empty()) out << " [options]";
  out << "\n\n" << description_ << "\n";
  if (!positionals_.empty()) {
    out << "\nArguments:\n";
    for (const auto& p : positionals_) out << "  " << p.name << "\n      " << p.help << "\n";
  }
  out << "\nOptions:\n";
  for (const auto& o : options_) {
    out << "  --" << o.name;
    if (!o.isFlag) out << ' ' << o.valueName;
    out << "\n      " << o.help;
    if (!o.defaultValue.empty()) out << " (default: " << o.defaultValue << ")";
    out << "\n";
  }
  out << "  --help\n      show this help and exit\n";
  return out.str();
}

bool ArgParser::has(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::get(const std::string& name) const {
  if (auto it = values_.find(name); it != values_.end()) return it->second.back();
  if (const Spec* spec = findOption(name)) return spec->defaultValue;
  return "";
}

long long ArgParser::integer(const std::string& name, long long min, long long max) const {
  const std::string text = get(name);
  try {
    std::size_t used = 0;
    const long long value = std::stoll(text, &used);
    if (used == text.size() && value >= min && value <= max) return value;
  } catch (const std::exception&) {
  }
  const std::string range = max == LLONG_MAX ? "of at least " + std::to_string(min)
                                             : "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  throw UsageError("--" + name + " expects an integer " + range + ", got '" + text + "'");
}

std::vector<std::string> ArgParser::all(const std::string& name) const {
  if (auto it = values_.find(name); it != values_.end()) return it->second;
  return {};
}

}  // namespace dde::cli
