// Sub-commands of the `dde` tool. Each tools/dde/cmd_*.cpp defines one and registers it:
//
//   static int runValidate(const std::vector<std::string>& args);
//   DDE_COMMAND(validate, "check a graph file and print every error", runValidate);
//
// `args` holds the words after the sub-command's name. A command returns the process exit
// status: 0 success, 1 failure of the job, 2 bad usage.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace dde::cli {

using CommandMain = int (*)(const std::vector<std::string>& args);

struct Command {
  std::string_view name;
  std::string_view summary;
  CommandMain main;
};

// Registered commands sorted by name.
const std::vector<Command>& commands();

struct CommandRegistrar {
  explicit CommandRegistrar(Command command);
};

}  // namespace dde::cli

#define DDE_COMMAND(name, summary, function) \
  static const ::dde::cli::CommandRegistrar ddeCommand_##name{{#name, summary, function}}
