// `dde run GRAPH [--set node.param=value ...] [--stats]`: validates a graph, then runs it
// to the end of its stream. Ctrl-C stops it cleanly (a second Ctrl-C kills it).
#include <csignal>
#include <cstdio>
#include <iostream>

#include "framework/graph.h"
#include "framework/runtime.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

std::atomic<dde::GraphRunner*> activeRunner{nullptr};

extern "C" void onInterrupt(int) {
  if (dde::GraphRunner* runner = activeRunner.load()) runner->requestStop();
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

int runRun(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde run",
                             "Validate a YAML graph and run it until its source ends. Ctrl-C stops the run\n"
                             "cleanly: frames in flight finish and every node is closed (a second Ctrl-C\n"
                             "ends the process at once). Nodes inside an included subgraph are named\n"
                             "INCLUDE/NODE, e.g. --set stage1/work.delay_ms=2.");
  parser.positional("GRAPH", "the YAML graph file");
  parser.option("set", "NODE.PARAM=VALUE", "override a node parameter (repeatable), e.g. --set source.count=50, or a graph key: max_in_flight=N, feedback_delay=N (N >= 1: a repeatable run, see graphs/README.md)");
  parser.flag("stats", "print per-node statistics (packets, drops, process time p50/p99) at the end");
  if (auto status = parser.parse(args)) return *status;

  const auto loaded = dde::loadGraph(parser.get("GRAPH"), parser.all("set"));
  for (const auto& error : loaded.errors) std::cerr << error.format() << "\n";
  if (!loaded.ok()) return 1;

  dde::GraphRunner runner(loaded.graph);
  activeRunner.store(&runner);
  struct sigaction action {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  struct sigaction previous {};
  sigaction(SIGINT, &action, &previous);
  const dde::RunResult result = runner.run();
  sigaction(SIGINT, &previous, nullptr);
  activeRunner.store(nullptr);

  if (parser.has("stats")) std::cerr << dde::formatStats(result.stats);
  char summary[160];
  std::snprintf(summary, sizeof summary, "%lld frames in %.2f s", static_cast<long long>(result.frames), result.seconds);
  if (!result.ok) {
    std::cerr << "dde run: " << result.error << " (after " << summary << ")\n";
    return 1;
  }
  std::cerr << "dde run: " << summary << (result.stopped ? ", stopped by Ctrl-C" : "") << "\n";
  return 0;
}

}  // namespace

DDE_COMMAND(run, "run a graph", runRun);
