// The runtime's overhead per packet per node: a Counter feeding a chain of N PassThrough
// nodes (no work of their own) into a Count sink, 20000 packets per run. The counter
// `per_packet_node` is wall time / (packets x nodes in the graph); the difference between
// chain lengths gives the cost of one more node.
//
//   build/framework_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "framework/runtime.h"

namespace {

constexpr int kPackets = 20000;

std::filesystem::path writeChain(int relays) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("dde_bench_" + std::to_string(::getpid()) + "_" + std::to_string(relays) + ".yaml");
  std::ofstream out(file);
  out << "max_in_flight: 16\nnodes:\n  - {name: source, type: Counter, params: {count: " << kPackets << "}}\n";
  for (int i = 0; i < relays; ++i) out << "  - {name: r" << i << ", type: PassThrough}\n";
  out << "  - {name: sink, type: Count, params: {print: false}}\nedges:\n";
  std::string previous = "source";
  for (int i = 0; i < relays; ++i) {
    out << "  - " << previous << ".OUT -> r" << i << ".IN\n";
    previous = "r" + std::to_string(i);
  }
  out << "  - " << previous << ".OUT -> sink.IN\n";
  return file;
}

void BM_PassThroughChain(benchmark::State& state) {
  const int relays = static_cast<int>(state.range(0));
  const auto file = writeChain(relays);
  const auto loaded = dde::loadGraph(file);
  std::filesystem::remove(file);
  if (!loaded.ok()) {
    state.SkipWithError(loaded.errors.front().format().c_str());
    return;
  }
  for (auto _ : state) {
    dde::GraphRunner runner(loaded.graph);
    const dde::RunResult result = runner.run();
    if (!result.ok) state.SkipWithError(result.error.c_str());
  }
  const double nodes = relays + 2;  // source and sink included
  state.counters["per_packet_node"] = benchmark::Counter(
      kPackets * nodes, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["per_packet"] =
      benchmark::Counter(kPackets, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_PassThroughChain)->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
