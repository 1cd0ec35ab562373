// Per-frame cost of the output nodes: VmcSender (build + send one 54-message bundle over
// loopback UDP, with and without a receiver) and CsvRecorder (format + write(2) one row).
#include <benchmark/benchmark.h>
#include <lo/lo.h>

#include <filesystem>

#include "framework/testing/node_runner.h"
#include "nodes/output/live_link_csv.h"
#include "nodes/output/vmc.h"

namespace dde::output {
namespace {

tracking::FaceTracks sampleFrame(std::int64_t index) {
  tracking::FaceTrack face;
  face.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d(1, 2, 3).normalized()));
  face.translation = {1.5, -2, 55};
  for (int i = 0; i < face::kArkitCount; ++i) face.blendshapes[i] = (i % 7) / 7.0;
  return {index, index / 30.0, {face}};
}

// Frames per run() of the node runner (Time is per run; items_per_second is frames per second).
constexpr int kFrames = 300;

void runFrames(benchmark::State& state, const std::string& type, const std::map<std::string, std::string>& params) {
  for (auto _ : state) {
    state.PauseTiming();
    testing::NodeRunner runner(type, params);
    for (int i = 0; i < kFrames; ++i) runner.push("TRACKS", sampleFrame(i), i);
    state.ResumeTiming();
    runner.run();
  }
  state.SetItemsProcessed(state.iterations() * kFrames);  // frames/s; per frame = 1 / that
}

// A receiver drained by nobody: the kernel keeps or drops the datagrams; the sender's
// cost is what is measured.
void BM_VmcSenderToReceiver(benchmark::State& state) {
  lo_server server = lo_server_new_with_proto(nullptr, LO_UDP, nullptr);
  runFrames(state, "VmcSender", {{"port", std::to_string(lo_server_get_port(server))}});
  lo_server_free(server);
}
BENCHMARK(BM_VmcSenderToReceiver)->Unit(benchmark::kMillisecond);

void BM_VmcSenderNobodyListening(benchmark::State& state) {
  lo_server server = lo_server_new_with_proto(nullptr, LO_UDP, nullptr);
  const int port = lo_server_get_port(server);
  lo_server_free(server);
  runFrames(state, "VmcSender", {{"port", std::to_string(port)}});
}
BENCHMARK(BM_VmcSenderNobodyListening)->Unit(benchmark::kMillisecond);

void BM_CsvRecorder(benchmark::State& state) {
  const auto file = std::filesystem::temp_directory_path() / "dde_output_bench.csv";
  runFrames(state, "CsvRecorder", {{"path", file.string()}});
  std::filesystem::remove(file);
}
BENCHMARK(BM_CsvRecorder)->Unit(benchmark::kMillisecond);

void BM_LiveLinkRow(benchmark::State& state) {
  const auto frame = sampleFrame(42);
  for (auto _ : state) benchmark::DoNotOptimize(liveLinkRow(frame.faces[0], frame.seconds, 30));
}
BENCHMARK(BM_LiveLinkRow);

}  // namespace
}  // namespace dde::output
