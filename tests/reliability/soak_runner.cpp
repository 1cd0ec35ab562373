// soak_runner: runs the main job (graphs/video.yaml) on the sample clip looped for a long
// time in one process and reports, per window of frames, the resident memory (VmRSS), the
// throughput and the latency between the source and the recorder (time a frame reaches the
// tracker's input to the time its result reaches the recorder's input, p50/p99). At the end
// it checks that the recorder saw every frame exactly once and in order, that the JSON-lines
// file holds exactly those frames, that memory grew by at most --max-rss-growth-mb after the
// first window (warm-up), and that the last window's p99 latency is at most --max-p99-ratio
// times the second's (the first holds the warm-up: model loading, first allocations). Exit status 0 when all hold. Run by tools/soak.sh (not a CTest test).
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <vector>

#include "framework/graph.h"
#include "framework/paths.h"
#include "framework/runtime.h"
#include "nodes/types/video_frame.h"
#include "nodes/types/face_track.h"

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double residentMegabytes() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::strtod(line.c_str() + 6, nullptr) / 1024.0;  // kB
  return -1;
}

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<std::size_t>(q * double(values.size())))];
}

struct Window {
  std::int64_t endFrame = 0;
  double seconds = 0, rssMb = 0, p50Ms = 0, p99Ms = 0, maxMs = 0;
};

struct Options {
  std::string graph = "graphs/video.yaml";
  std::string clip;
  std::int64_t frames = 50000, window = 5000;
  fs::path out = fs::temp_directory_path() / "dde_soak";
  double maxRssGrowthMb = 32, maxP99Ratio = 2.0;
};

int usage() {
  std::fprintf(stderr,
               "usage: soak_runner [--frames N (50000)] [--window N (5000)] [--graph FILE (graphs/video.yaml)]\n"
               "                   [--clip VIDEO (the graph's own)] [--out DIR] [--max-rss-growth-mb MB (32)]\n"
               "                   [--max-p99-ratio R (2.0)]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-h" || arg == "--help") return usage(), 0;
    if (i + 1 >= argc) return usage();
    const std::string value = argv[++i];
    if (arg == "--frames") options.frames = std::atoll(value.c_str());
    else if (arg == "--window") options.window = std::atoll(value.c_str());
    else if (arg == "--graph") options.graph = value;
    else if (arg == "--clip") options.clip = value;
    else if (arg == "--out") options.out = value;
    else if (arg == "--max-rss-growth-mb") options.maxRssGrowthMb = std::atof(value.c_str());
    else if (arg == "--max-p99-ratio") options.maxP99Ratio = std::atof(value.c_str());
    else return usage();
  }
  if (options.frames < 3 * options.window || options.window < 1) {
    std::fprintf(stderr, "soak_runner: --frames must be at least three windows\n");
    return 2;
  }
  fs::create_directories(options.out);
  const fs::path jsonl = options.out / "tracks.jsonl";
  // max_frames ends the run; loops is only there to be large enough for it.
  std::vector<std::string> overrides{"source.loops=1000000", "source.max_frames=" + std::to_string(options.frames),
                                     "record.path=" + jsonl.string(), "csv.path=" + (options.out / "tracks.csv").string(),
                                     "overlay.path=" + (options.out / "overlay.mp4").string()};
  if (!options.clip.empty()) overrides.push_back("source.path=" + options.clip);
  const dde::GraphLoadResult loaded = dde::loadGraph(options.graph, overrides);
  for (const auto& error : loaded.errors) std::fprintf(stderr, "%s\n", error.format().c_str());
  if (!loaded.ok()) return 1;

  // Preallocated before the first memory reading, so the measurement holds none of its own growth.
  const auto frames = static_cast<std::size_t>(options.frames);
  std::vector<Clock::time_point> entered(frames);
  std::vector<double> latencyMs(frames, -1);
  std::vector<std::int64_t> recordedOrder;
  recordedOrder.reserve(frames);
  std::vector<Window> windows;
  windows.reserve(static_cast<std::size_t>(options.frames / options.window) + 1);
  std::mutex mutex;
  const Clock::time_point start = Clock::now();
  Clock::time_point windowStart = start;
  const double startRss = residentMegabytes();
  bool outOfRange = false;

  dde::GraphRunner runner(loaded.graph);
  runner.observeInput("start", "FRAME", [&](const dde::Packet& packet) {
    if (packet.empty()) return;
    const auto index = packet.get<dde::capture::VideoFrame>().index;
    if (index >= 0 && static_cast<std::size_t>(index) < frames) entered[static_cast<std::size_t>(index)] = Clock::now();
  });
  runner.observeInput("record", "TRACKS", [&](const dde::Packet& packet) {
    if (packet.empty()) return;
    const Clock::time_point now = Clock::now();
    const auto index = packet.get<dde::tracking::FaceTracks>().frame;
    std::lock_guard lock(mutex);
    recordedOrder.push_back(index);
    if (index < 0 || static_cast<std::size_t>(index) >= frames) {
      outOfRange = true;
      return;
    }
    latencyMs[static_cast<std::size_t>(index)] =
        std::chrono::duration<double, std::milli>(now - entered[static_cast<std::size_t>(index)]).count();
    const auto seen = static_cast<std::int64_t>(recordedOrder.size());
    if (seen % options.window != 0) return;
    Window w;
    w.endFrame = seen;
    w.seconds = std::chrono::duration<double>(now - windowStart).count();
    windowStart = now;
    w.rssMb = residentMegabytes();
    std::vector<double> recent;
    for (auto i = seen - options.window; i < seen; ++i) {
      const auto frame = recordedOrder[static_cast<std::size_t>(i)];
      if (frame >= 0 && static_cast<std::size_t>(frame) < frames) recent.push_back(latencyMs[static_cast<std::size_t>(frame)]);
    }
    w.p50Ms = quantile(recent, 0.5);
    w.p99Ms = quantile(recent, 0.99);
    w.maxMs = recent.empty() ? 0 : *std::max_element(recent.begin(), recent.end());
    windows.push_back(w);
    std::fprintf(stderr, "soak: %7lld frames  %6.1f frames/s  latency p50 %6.1f ms  p99 %6.1f ms  max %6.1f ms  RSS %7.1f MB\n",
                 static_cast<long long>(w.endFrame), double(options.window) / w.seconds, w.p50Ms, w.p99Ms, w.maxMs,
                 w.rssMb);
  });
  const dde::RunResult result = runner.run();
  const double totalSeconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!result.ok) {
    std::fprintf(stderr, "soak: FAIL: the run stopped: %s\n", result.error.c_str());
    return 1;
  }

  bool ok = true;
  auto check = [&](bool holds, const std::string& what) {
    std::fprintf(stderr, "soak: %s: %s\n", holds ? "ok" : "FAIL", what.c_str());
    ok = ok && holds;
  };
  bool inOrder = !outOfRange && recordedOrder.size() == frames;
  for (std::size_t i = 0; inOrder && i < frames; ++i) inOrder = recordedOrder[i] == static_cast<std::int64_t>(i);
  check(result.frames == options.frames, "the source produced " + std::to_string(result.frames) + " of " +
                                             std::to_string(options.frames) + " frames");
  check(inOrder, "the recorder saw " + std::to_string(recordedOrder.size()) + " frames, every one once and in order");

  // The file: one line per frame, in order, each a JSON object (every 100th fully parsed).
  std::ifstream in(jsonl);
  std::int64_t lines = 0;
  bool fileOk = true;
  for (std::string line; std::getline(in, line); ++lines) {
    const std::string prefix = "{\"frame\": " + std::to_string(lines) + ",";
    if (line.rfind(prefix, 0) != 0 || line.back() != '}') fileOk = false;
    if (lines % 100 == 0) {
      try {
        if (YAML::Load(line)["frame"].as<std::int64_t>() != lines) fileOk = false;
      } catch (const YAML::Exception&) {
        fileOk = false;
      }
    }
  }
  check(fileOk && lines == options.frames,
        jsonl.string() + " holds " + std::to_string(lines) + " lines, frames 0.." + std::to_string(lines - 1) + " in order");

  if (windows.size() >= 3) {
    const Window& first = windows.front();
    const Window& baseline = windows[1];
    const Window& last = windows.back();
    char text[256];
    std::snprintf(text, sizeof text, "RSS %.1f MB at start, %.1f MB after the first window, %.1f MB at the end (growth %.1f MB, bound %.0f)",
                  startRss, first.rssMb, last.rssMb, last.rssMb - first.rssMb, options.maxRssGrowthMb);
    check(last.rssMb - first.rssMb <= options.maxRssGrowthMb, text);
    double lowest = baseline.p99Ms, highest = baseline.p99Ms;
    for (std::size_t i = 1; i < windows.size(); ++i) {
      lowest = std::min(lowest, windows[i].p99Ms);
      highest = std::max(highest, windows[i].p99Ms);
    }
    std::snprintf(text, sizeof text,
                  "latency p99 %.1f ms in the second window, %.1f ms in the last (ratio %.2f, bound %.1f; windows after warm-up %.1f..%.1f ms)",
                  baseline.p99Ms, last.p99Ms, last.p99Ms / baseline.p99Ms, options.maxP99Ratio, lowest, highest);
    check(last.p99Ms <= options.maxP99Ratio * baseline.p99Ms, text);
  }
  std::vector<double> all;
  for (double l : latencyMs)
    if (l >= 0) all.push_back(l);
  std::fprintf(stderr, "soak: %lld frames in %.1f s (%.1f frames/s); latency over the run p50 %.1f ms, p99 %.1f ms\n",
               static_cast<long long>(result.frames), totalSeconds, double(result.frames) / totalSeconds,
               quantile(all, 0.5), quantile(all, 0.99));
  std::fprintf(stderr, "soak: %s\n", ok ? "PASS" : "FAIL");
  return ok ? 0 : 1;
}
