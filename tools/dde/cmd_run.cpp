// `dde run GRAPH [--set node.param=value ...] [--stats] [--quiet]`: validates a graph, then
// runs it to the end of its stream with a progress line on stderr (framework/progress.h).
// Ctrl-C stops it cleanly (a second Ctrl-C kills it), as does a node that asks (a preview
// window closed). At the end a summary: frames, fps, the frames with a face and their mean
// confidence (from the faces the last output of the graph gets), the files written.
// `--summary FILE` also writes them as one JSON object, for `dde batch` (cmd_batch.cpp).
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <thread>

#include "framework/graph.h"
#include "framework/progress.h"
#include "framework/runtime.h"
#include "nodes/types/face_track.h"
#include "framework/text.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

std::atomic<dde::GraphRunner*> activeRunner{nullptr};

extern "C" void onInterrupt(int) {
  if (dde::GraphRunner* runner = activeRunner.load()) runner->requestStop();
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C ends the process at once
}

// Frames with a face and the faces' confidence, as one node's FaceTracks input sees them.
struct FaceCounts {
  std::atomic<std::int64_t> frames{0}, withFace{0}, faces{0};
  std::atomic<double> confidence{0};  // sum over faces; written by one thread only
};

// The input the counts come from: a FaceTracks input of a node no main-path edge leaves
// (an output: what is recorded or sent), else any FaceTracks input; the last one in the file.
const dde::EdgeSpec* facesEdge(const dde::GraphSpec& graph) {
  const dde::PacketType* tracks = &dde::packetType<dde::tracking::FaceTracks>();
  std::vector<bool> feeds(graph.nodes.size(), false);
  for (const auto& edge : graph.edges)
    if (!edge.back) feeds[edge.fromNode] = true;
  const dde::EdgeSpec* any = nullptr;
  const dde::EdgeSpec* output = nullptr;
  for (const auto& edge : graph.edges) {
    if (edge.back || graph.nodes[edge.toNode].type->contract.inputs()[edge.toPort].type != tracks) continue;
    any = &edge;
    if (!feeds[edge.toNode]) output = &edge;
  }
  return output ? output : any;
}

// "out/tracks.jsonl (1.2 MB)" for every file the graph writes (GraphSpec::outputFiles) that exists after the run
// (a pattern with %: as it is).
std::string filesWritten(const dde::GraphSpec& graph) {
  std::string out;
  for (const auto& output : graph.outputFiles()) {
    const std::string& path = output.path;
    std::error_code error;
    std::string item;
    if (path.find('%') != std::string::npos) {
      item = path;
    } else if (std::filesystem::is_regular_file(path, error)) {
      char size[32];
      std::snprintf(size, sizeof size, " (%.1f MB)", std::filesystem::file_size(path, error) / 1e6);
      item = path + size;
    } else {
      continue;
    }
    out += (out.empty() ? "" : ", ") + item;
  }
  return out;
}

// --summary: the run's outcome as one JSON object, written to FILE.tmp and renamed, so a
// reader finds the whole object or none. False when it cannot be written.
bool writeSummary(const std::string& file, const dde::RunResult& result, const FaceCounts& faces, bool counted) {
  char numbers[256];
  std::snprintf(numbers, sizeof numbers, "{\"ok\": %s, \"stopped\": %s, \"frames\": %lld, \"seconds\": %.3f, \"fps\": %.2f, ",
                result.ok ? "true" : "false", result.stopped ? "true" : "false", static_cast<long long>(result.frames),
                result.seconds, result.seconds > 0 ? result.frames / result.seconds : 0.0);
  std::string json = numbers;
  json += "\"faces_found\": " + (counted ? std::to_string(faces.withFace.load()) : std::string("null"));
  json += ", \"error\": " + (result.ok ? std::string("null") : dde::text::jsonString(result.error));
  json += ", \"stop_reason\": " + (result.stopped ? dde::text::jsonString(result.stopReason.empty() ? "Ctrl-C" : result.stopReason) : "null");
  json += "}\n";
  const std::string temporary = file + ".tmp";
  std::FILE* out = std::fopen(temporary.c_str(), "w");
  if (!out) return false;
  const bool written = std::fwrite(json.data(), 1, json.size(), out) == json.size();
  if (std::fclose(out) != 0 || !written) return false;
  std::error_code error;
  std::filesystem::rename(temporary, file, error);
  return !error;
}

int runRun(const std::vector<std::string>& args) {
  dde::cli::ArgParser parser("dde run",
                             "Validate a YAML graph and run it until its source ends, with a progress line on\n"
                             "stderr (rewritten in place on a terminal, a plain line every 5 s otherwise).\n"
                             "Ctrl-C stops the run cleanly: frames in flight finish and every node is closed\n"
                             "(a second Ctrl-C ends the process at once). Nodes inside an included subgraph\n"
                             "are named INCLUDE/NODE, e.g. --set stage1/work.delay_ms=2.");
  parser.positional("GRAPH", "the YAML graph file");
  parser.option("set", "NODE.PARAM=VALUE", "override a node parameter (repeatable), e.g. --set source.count=50, or a graph key: max_in_flight=N, feedback_delay=N (N >= 1: a repeatable run, see graphs/README.md)");
  parser.flag("stats", "print per-node statistics (packets, drops, process time p50/p99) at the end");
  parser.flag("quiet", "no progress line (the summary at the end stays)");
  parser.option("progress-every", "SECONDS", "when stderr is not a terminal, a progress line every SECONDS (default 5)");
  parser.option("summary", "FILE", "also write the outcome to FILE as one JSON object (ok, stopped, frames, seconds, fps, "
                "faces_found, error, stop_reason)");
  if (auto status = parser.parse(args)) return *status;
  const bool quiet = parser.has("quiet");
  double every = 5;
  if (parser.has("progress-every")) {
    const std::string text = parser.get("progress-every");
    char* end = nullptr;
    every = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(every > 0) || !std::isfinite(every)) {
      std::cerr << "dde run: --progress-every expects a number of seconds > 0, got '" << text << "'\n";
      return 2;
    }
  }

  const auto loaded = dde::loadGraph(parser.get("GRAPH"), parser.all("set"));
  for (const auto& error : loaded.errors) std::cerr << error.format() << "\n";
  if (!loaded.ok()) return 1;

  dde::GraphRunner runner(loaded.graph);
  FaceCounts faces;
  const dde::EdgeSpec* counted = facesEdge(loaded.graph);
  if (counted) {
    const auto& node = loaded.graph.nodes[counted->toNode];
    runner.observeInput(node.name, node.type->contract.inputs()[counted->toPort].tag, [&faces](const dde::Packet& packet) {
      faces.frames.fetch_add(1);
      if (packet.empty()) return;
      const auto& tracks = packet.get<dde::tracking::FaceTracks>();
      if (tracks.faces.empty()) return;
      faces.withFace.fetch_add(1);
      double sum = faces.confidence.load();
      for (const auto& face : tracks.faces) sum += face.confidence;
      faces.confidence.store(sum);
      faces.faces.fetch_add(static_cast<std::int64_t>(tracks.faces.size()));
    });
  }

  // The progress line, from its own thread while run() blocks this one.
  std::mutex mutex;
  std::condition_variable finished;
  bool done = false;
  const auto start = std::chrono::steady_clock::now();
  std::thread progressThread;
  if (!quiet)
    progressThread = std::thread([&] {
      dde::ProgressPrinter printer(std::cerr, ::isatty(STDERR_FILENO) == 1, every);
      std::unique_lock lock(mutex);
      while (!finished.wait_for(lock, std::chrono::milliseconds(250), [&] { return done; })) {
        const auto progress = runner.progress();
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        printer.update({progress.done, progress.expected, counted ? faces.withFace.load() : -1, faces.frames.load()},
                       seconds);
      }
      printer.finish();
    });

  activeRunner.store(&runner);
  struct sigaction action {};
  action.sa_handler = onInterrupt;
  sigemptyset(&action.sa_mask);
  struct sigaction previous {};
  sigaction(SIGINT, &action, &previous);
  const dde::RunResult result = runner.run();
  sigaction(SIGINT, &previous, nullptr);
  activeRunner.store(nullptr);
  if (progressThread.joinable()) {
    {
      std::lock_guard lock(mutex);
      done = true;
    }
    finished.notify_one();
    progressThread.join();
  }

  if (parser.has("stats")) std::cerr << dde::formatStats(result.stats);
  // A summary that cannot be written fails the run; its sentence comes before the run's own
  // error, which is the one to read last.
  std::string summaryError;
  if (parser.has("summary") && !writeSummary(parser.get("summary"), result, faces, counted != nullptr))
    summaryError = "dde run: cannot write the summary " + parser.get("summary") + ": " + std::strerror(errno) + "\n";
  if (!result.ok) std::cerr << summaryError;
  char summary[160];
  std::snprintf(summary, sizeof summary, "%lld frames in %.2f s", static_cast<long long>(result.frames), result.seconds);
  if (!result.ok) {
    std::cerr << "dde run: " << result.error << " (after " << summary << ")\n";
    return 1;
  }
  std::string line = summary;
  if (result.seconds > 0) {
    char fps[48];
    std::snprintf(fps, sizeof fps, " (%.1f fps)", result.frames / result.seconds);
    line += fps;
  }
  if (counted && faces.frames.load() > 0) {
    char text[128];
    std::snprintf(text, sizeof text, ", a face on %lld frames (%.1f%%)", static_cast<long long>(faces.withFace.load()),
                  100.0 * faces.withFace.load() / faces.frames.load());
    line += text;
    if (faces.faces.load() > 0) {
      std::snprintf(text, sizeof text, ", mean confidence %.2f", faces.confidence.load() / faces.faces.load());
      line += text;
    }
  }
  if (result.stopped) line += result.stopReason.empty() ? ", stopped by Ctrl-C" : ", stopped by " + result.stopReason;
  std::cerr << "dde run: " << line << "\n";
  const std::string files = filesWritten(loaded.graph);
  if (!files.empty()) std::cerr << "dde run: wrote " << files << "\n";
  if (!summaryError.empty()) {
    std::cerr << summaryError;
    return 1;
  }
  return 0;
}

}  // namespace

DDE_COMMAND(run, "run a graph", runRun);
