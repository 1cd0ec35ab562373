// `dde`: the command line of the face tracker. Dispatches to the sub-commands that
// tools/dde/cmd_*.cpp register (see command.h).
#include <algorithm>
#include <iostream>
#include <map>

#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace dde::cli {

namespace {
std::map<std::string_view, Command>& registry() {
  static std::map<std::string_view, Command> commands;
  return commands;
}
}  // namespace

CommandRegistrar::CommandRegistrar(Command command) { registry()[command.name] = command; }

const std::vector<Command>& commands() {
  static const std::vector<Command> sorted = [] {
    std::vector<Command> list;
    for (const auto& [name, command] : registry()) list.push_back(command);
    return list;
  }();
  return sorted;
}

}  // namespace dde::cli

namespace {
void printUsage(std::ostream& out) {
  out << "Usage: dde COMMAND [ARGS...]\n\n"
         "Real-time single-camera 3D face tracker after Displaced Dynamic Expression regression\n"
         "(Cao et al. 2014): graphs of capture, tracking and output nodes, and the tools that\n"
         "build, train and evaluate its models.\n\n"
         "Commands:\n";
  for (const auto& command : dde::cli::commands())
    out << "  " << command.name << std::string(12 - std::min<std::size_t>(11, command.name.size()), ' ')
        << command.summary << "\n";
  out << "\nRun 'dde COMMAND --help' for a command's arguments and options.\n";
}
}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    printUsage(std::cerr);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    printUsage(std::cout);
    return 0;
  }
  if (args[0] == "--version") {
    std::cout << "dde " << DDE_VERSION << "\n";
    return 0;
  }
  for (const auto& command : dde::cli::commands()) {
    if (command.name == args[0]) {
      try {
        return command.main({args.begin() + 1, args.end()});
      } catch (const dde::cli::UsageError& error) {
        std::cerr << "dde " << command.name << ": " << error.what() << " (see 'dde " << command.name << " --help')\n";
        return 2;
      } catch (const std::exception& error) {
        std::cerr << "dde " << command.name << ": " << error.what() << "\n";
        return 1;
      }
    }
  }
  std::cerr << "dde: unknown command '" << args[0] << "' (see 'dde --help')\n";
  return 2;
}
