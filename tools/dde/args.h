// A small command-line parser shared by the `dde` sub-commands, so every command spells
// options, errors and --help the same way.
//
//   ArgParser parser("dde validate", "Check a graph file and print every error.");
//   parser.positional("GRAPH", "the YAML graph file");
//   parser.option("set", "NODE.PARAM=VALUE", "override a parameter (repeatable)");
//   parser.flag("stats", "print per-node statistics at the end");
//   if (auto status = parser.parse(args)) return *status;   // --help or a usage error
//   parser.get("GRAPH"); parser.all("set"); parser.has("stats");
//   int jobs = parser.integer("jobs", 1, 1024);              // a bad value throws UsageError
#pragma once

#include <climits>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace dde::cli {

// A bad option value found after parse(); `dde` prints "dde CMD: MESSAGE (see 'dde CMD --help')"
// and exits with 2, as for the errors parse() finds.
struct UsageError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

class ArgParser {
 public:
  ArgParser(std::string usageName, std::string description);

  // A required positional argument, in declaration order.
  void positional(const std::string& name, const std::string& help);
  // `--name VALUE` (also `--name=VALUE`); may repeat. An empty default means "not given".
  void option(const std::string& name, const std::string& valueName, const std::string& help,
              const std::string& defaultValue = "");
  // `--name` with no value.
  void flag(const std::string& name, const std::string& help);

  // Returns an exit status to return at once (0 after --help, 2 after a usage error, both
  // printed), or nothing when the command should go on.
  std::optional<int> parse(const std::vector<std::string>& args);

  std::string help() const;
  bool has(const std::string& name) const;                     // flag or option given
  std::string get(const std::string& name) const;              // last value or default
  std::vector<std::string> all(const std::string& name) const; // every value given
  // get(NAME) as a whole number in [min, max]; throws UsageError ("--NAME expects an integer
  // of at least 1, got 'x'") for anything else, an empty value included.
  long long integer(const std::string& name, long long min, long long max = LLONG_MAX) const;

 private:
  struct Spec {
    std::string name, valueName, help, defaultValue;
    bool isFlag = false;
  };
  const Spec* findOption(const std::string& name) const;

  std::string usageName_, description_;
  std::vector<Spec> positionals_, options_;
  std::map<std::string, std::vector<std::string>> values_;
};

}  // namespace dde::cli
