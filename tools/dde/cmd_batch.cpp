// `dde batch GRAPH --inputs DIR|GLOB|FILE --out DIR [-j N] [--set NODE.PARAM=VALUE ...]`: runs
// a graph once per input file, N at a time, each run a child `dde run` (so a crash fails one
// file alone) with the source's path set to the file and every output node's path pointed
// into OUT/<file stem>/.
//
//   OUT/.<stem>.partial/   while a file runs: its outputs, the child's log (dde_run.log)
//   OUT/<stem>/            once the run reached the file's end: the same folder renamed, with
//                          done.json (its manifest record); a re-run skips the file
//   OUT/.<stem>.failed.log the child's log when the file failed (its outputs are removed)
//   OUT/manifest.jsonl     one JSON line per file and batch run (done, failed or skipped),
//                          appended under a lock, so Slurm tasks or hosts sharing OUT can add
//                          theirs (docs/cluster.md)
//
// The source is the graph's VideoFile (inputs: video files) or ImageSequence (inputs: folders
// of images); the outputs are the other nodes with a `path` parameter (recorders, the
// overlay's MP4, frame writers). Ctrl-C (or SIGTERM) stops the children, removes their partial
// folders and says what finished.
#include <fcntl.h>
#include <glob.h>
#include <poll.h>
#include <sched.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "framework/graph.h"
#include "framework/progress.h"
#include "framework/text.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace fs = std::filesystem;

namespace {

std::atomic<int> stopSignal{0};

extern "C" void onStopSignal(int signal) { stopSignal.store(signal); }

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// One input and what became of it: a manifest line.
struct Record {
  std::string file;    // absolute
  std::string folder;  // its output folder's name under OUT (the stem)
  std::string status;  // done, failed, skipped
  std::int64_t frames = 0;
  double fps = 0, seconds = 0;
  std::int64_t facesFound = -1;  // < 0: not counted (null)
  std::string error;             // empty: null
  std::string log;               // the failed run's log, relative to OUT

  std::string json() const {
    char numbers[160];
    std::snprintf(numbers, sizeof numbers, ", \"frames\": %lld, \"fps\": %.2f, \"seconds\": %.2f",
                  static_cast<long long>(frames), fps, seconds);
    std::string line = "{\"file\": " + dde::text::jsonString(file) + ", \"folder\": " + dde::text::jsonString(folder) +
                       ", \"status\": " + dde::text::jsonString(status) + numbers;
    line += ", \"faces_found\": " + (facesFound < 0 ? std::string("null") : std::to_string(facesFound));
    line += ", \"error\": " + (error.empty() ? std::string("null") : dde::text::jsonString(error));
    if (!log.empty()) line += ", \"log\": " + dde::text::jsonString(log);
    return line + "}";
  }
};

// A flat JSON object (dde run --summary, done.json) read with yaml-cpp, which reads JSON;
// nothing when the file is missing or not one.
std::optional<YAML::Node> readJsonObject(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  try {
    YAML::Node node = YAML::Load(text.str());
    if (node.IsMap()) return node;
  } catch (const YAML::Exception&) {
  }
  return std::nullopt;
}

template <class T>
T field(const YAML::Node& node, const char* key, T fallback) {
  try {
    if (node[key] && !node[key].IsNull()) return node[key].as<T>();
  } catch (const YAML::Exception&) {
  }
  return fallback;
}

// The manifest, appended one whole line at a time under a POSIX lock (which NFS honours), so
// several batch processes can share it.
class Manifest {
 public:
  bool open(const fs::path& file, std::string* error) {
    path_ = file;
    fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd_ < 0) *error = "cannot write the manifest " + file.string() + ": " + std::strerror(errno);
    return fd_ >= 0;
  }
  ~Manifest() {
    if (fd_ >= 0) ::close(fd_);
  }
  // False (and a sentence in ERROR) when the line could not be written whole.
  bool append(const Record& record, std::string* error) {
    const std::string line = record.json() + "\n";
    struct flock lock {};
    lock.l_type = F_WRLCK;
    lock.l_whence = SEEK_SET;
    while (::fcntl(fd_, F_SETLKW, &lock) != 0 && errno == EINTR) {
    }
    const ssize_t written = ::write(fd_, line.data(), line.size());
    const int writeError = errno;
    lock.l_type = F_UNLCK;
    ::fcntl(fd_, F_SETLK, &lock);
    if (written == static_cast<ssize_t>(line.size())) return true;
    *error = "cannot write the manifest " + path_.string() + ": " +
             (written < 0 ? std::strerror(writeError) : std::string("short write"));
    return false;
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

// The node whose `path` is each input, and the outputs' paths inside a file's folder.
struct GraphPlan {
  std::string sourceNode;
  bool folders = false;  // ImageSequence: each input is a folder of images
  std::map<std::string, std::string> outputs;  // node -> path relative to the file's folder
};

// Sources: a VideoFile or an ImageSequence. Outputs: every other node with a non-empty String
// `path`, written as its file name (a pattern keeps its folder's name: out/avatar/%05d.png ->
// avatar/%05d.png), prefixed with the node's name where two would collide.
std::optional<GraphPlan> planGraph(const dde::GraphSpec& graph, const std::string& file, std::string* error) {
  GraphPlan plan;
  std::map<std::string, std::vector<std::string>> byName;
  for (const auto& node : graph.nodes) {
    if (node.type->name != "VideoFile" && node.type->name != "ImageSequence") continue;
    if (!plan.sourceNode.empty()) {
      *error = "graph " + file + " has two sources a file can go to ('" + plan.sourceNode + "' and '" + node.name +
               "'); dde batch needs one";
      return std::nullopt;
    }
    plan.sourceNode = node.name;
    plan.folders = node.type->name == "ImageSequence";
  }
  for (const auto& output : graph.outputFiles()) {
    const fs::path path = output.path;
    std::string name = path.filename().string();
    if (name.find('%') != std::string::npos && path.has_parent_path() && path.parent_path().filename() != "")
      name = (path.parent_path().filename() / name).string();
    plan.outputs[output.node] = name;
    byName[name].push_back(output.node);
  }
  if (plan.sourceNode.empty()) {
    *error = "graph " + file + " has no VideoFile or ImageSequence source to point at each input";
    return std::nullopt;
  }
  if (plan.outputs.empty()) {
    *error = "graph " + file + " has no output node with a path (JsonlRecorder, CsvRecorder, Overlay, FrameWriter): "
             "nothing would be written";
    return std::nullopt;
  }
  for (const auto& [name, nodes] : byName)
    if (nodes.size() > 1)
      for (const auto& node : nodes) {
        std::string safe = node;
        std::replace(safe.begin(), safe.end(), '/', '_');
        plan.outputs[node] = safe + "_" + name;
      }
  return plan;
}

bool isVideoFile(const fs::path& path) {
  static const std::set<std::string> extensions = {".mp4", ".m4v", ".mov", ".avi", ".mkv", ".webm", ".mpg",
                                                   ".mpeg", ".wmv", ".flv", ".ogv", ".3gp", ".ts", ".mts"};
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return extensions.count(ext) > 0;
}

// The inputs one --inputs names: a file as it is; a folder's video files (by extension,
// hidden ones left out); or what a glob pattern matches. For an ImageSequence each input is a
// folder of images: a folder with sub-folders names those, one without is the input itself.
// Sorted; an error sentence when there are none.
std::vector<fs::path> findInputs(const std::string& spec, bool folders, std::string* error) {
  std::vector<fs::path> found;
  std::error_code code;
  const fs::path path = spec;
  if (fs::is_directory(path, code)) {
    for (const auto& entry : fs::directory_iterator(path, code)) {
      const std::string name = entry.path().filename().string();
      if (name.empty() || name[0] == '.') continue;
      if (folders ? entry.is_directory() : entry.is_regular_file() && isVideoFile(entry.path())) found.push_back(entry.path());
    }
    if (code) {
      *error = "cannot read the folder " + spec + ": " + code.message();
      return {};
    }
    if (folders && found.empty()) found.push_back(path);
    if (found.empty()) *error = "folder " + spec + " holds no video files (.mp4, .mov, .avi, .mkv, .webm, ...)";
  } else if (fs::is_regular_file(path, code)) {
    if (folders) *error = "--inputs " + spec + " is a file, but each input of an ImageSequence graph is a folder of images";
    else found.push_back(path);
  } else if (spec.find_first_of("*?[") != std::string::npos) {
    glob_t matches{};
    if (::glob(spec.c_str(), 0, nullptr, &matches) == 0)
      for (std::size_t i = 0; i < matches.gl_pathc; ++i)
        if (folders ? fs::is_directory(matches.gl_pathv[i], code) : fs::is_regular_file(matches.gl_pathv[i], code))
          found.push_back(matches.gl_pathv[i]);
    ::globfree(&matches);
    if (found.empty()) *error = "--inputs '" + spec + "' matches no " + (folders ? "folders" : "files");
  } else {
    *error = "--inputs " + spec + ": no such file or folder";
  }
  std::sort(found.begin(), found.end());
  return found;
}

// A child `dde run` on one input.
struct Job {
  Record record;
  fs::path input, partial, final;
  pid_t pid = -1;
  int pipe = -1;          // the child's stdout and stderr, read end
  std::string buffer;     // a line not yet ended
  std::string lastLine;   // the last line that was not a progress line
  std::ofstream log;
  std::int64_t done = 0, total = 0;  // frames, from its progress lines
  std::chrono::steady_clock::time_point start;
  int status = 0;
  bool exited = false;
};

std::string signalName(int signal) {
  const char* name = ::strsignal(signal);
  return name ? name : "signal " + std::to_string(signal);
}

// Forks and execs `EXE run ...` for JOB, its output into a pipe; false with ERROR when it
// cannot start.
bool startJob(Job& job, const std::string& exe, const std::vector<std::string>& args, std::string* error) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    *error = std::string("cannot make a pipe: ") + std::strerror(errno);
    return false;
  }
  std::vector<char*> argv;
  std::vector<std::string> copies = args;
  copies.insert(copies.begin(), exe);
  for (auto& arg : copies) argv.push_back(arg.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("cannot start dde run: ") + std::strerror(errno);
    ::close(fds[0]);
    ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    // Its own process group: a terminal's Ctrl-C reaches the batch alone, which stops the
    // children; killed with the batch (even by SIGKILL), so no orphan writes on.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(1);
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, 0);
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::execv(exe.c_str(), argv.data());
    const std::string message = "dde batch: cannot run " + exe + ": " + std::strerror(errno) + "\n";
    if (::write(2, message.data(), message.size()) < 0) { /* nothing more to say */ }
    ::_exit(127);
  }
  ::close(fds[1]);
  ::fcntl(fds[0], F_SETFL, O_NONBLOCK);
  job.pid = pid;
  job.pipe = fds[0];
  return true;
}

// Reads what JOB's child wrote; false at the end of its output.
bool readJob(Job& job) {
  char chunk[4096];
  while (true) {
    const ssize_t got = ::read(job.pipe, chunk, sizeof chunk);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return errno == EAGAIN || errno == EWOULDBLOCK;
    if (got == 0) break;
    job.buffer.append(chunk, static_cast<std::size_t>(got));
    std::size_t end;
    while ((end = job.buffer.find('\n')) != std::string::npos) {
      const std::string line = job.buffer.substr(0, end);
      job.buffer.erase(0, end + 1);
      if (job.log) job.log << line << '\n';
      long long done = 0, total = 0;
      if (std::sscanf(line.c_str(), "frame %lld/%lld", &done, &total) >= 1 && line.rfind("frame ", 0) == 0) {
        job.done = done;
        job.total = total;
      } else if (!line.empty()) {
        job.lastLine = line;
      }
    }
  }
  if (!job.buffer.empty()) {
    if (job.log) job.log << job.buffer << '\n';
    job.lastLine = job.buffer;
    job.buffer.clear();
  }
  return false;
}

// The total line: files finished / all, the frames over all, ETA from the share done.
std::string totalLine(std::size_t finished, std::size_t all, std::size_t failed, std::size_t running, std::int64_t frames,
                      double fraction, std::size_t toRun, double seconds) {
  char text[256];
  std::snprintf(text, sizeof text, "files %zu/%zu", finished, all);
  std::string line = text;
  if (failed > 0) line += " (" + std::to_string(failed) + " failed)";
  std::snprintf(text, sizeof text, ", %zu running, %lld frames, %.1f frames/s", running, static_cast<long long>(frames),
                seconds > 0 ? frames / seconds : 0.0);
  line += text;
  if (fraction > 0 && toRun > 0) line += ", ETA " + dde::formatDuration(seconds * (toRun - fraction) / fraction);
  return line;
}

int defaultJobs() {
  cpu_set_t cpus;
  if (::sched_getaffinity(0, sizeof cpus, &cpus) == 0) return std::max(1, CPU_COUNT(&cpus));
  return std::max(1u, std::thread::hardware_concurrency());
}

int runBatch(const std::vector<std::string>& rawArgs) {
  // -j N / -jN as --jobs.
  std::vector<std::string> args;
  for (std::size_t i = 0; i < rawArgs.size(); ++i) {
    if (rawArgs[i] == "-j") args.push_back("--jobs");
    else if (rawArgs[i].rfind("-j", 0) == 0 && rawArgs[i].size() > 2 && rawArgs[i][2] != '-') args.push_back("--jobs=" + rawArgs[i].substr(2));
    else args.push_back(rawArgs[i]);
  }
  const int cores = defaultJobs();
  dde::cli::ArgParser parser(
      "dde batch",
      "Run a graph once per input file, N files at a time, each in a child 'dde run' (a crash fails\n"
      "that file alone). The graph's VideoFile (or ImageSequence: each input a folder of images)\n"
      "reads the file; every other node with a path (recorders, the overlay's MP4, frame writers)\n"
      "writes into OUT/<file stem>/ under the same file name. A file's outputs are written in\n"
      "OUT/.<stem>.partial/ and renamed to OUT/<stem>/ once its run reached the file's end, so a\n"
      "re-run skips finished files and a stopped or killed run leaves nothing that looks done.\n"
      "OUT/manifest.jsonl gets one JSON line per file and run (file, folder, status done|failed|\n"
      "skipped, frames, fps, seconds, faces_found, error); a failed file's log is kept as\n"
      "OUT/.<stem>.failed.log. Ctrl-C stops the children and removes their partial folders.\n"
      "Exit status: 0 when every file is done, 1 when any failed, 2 bad usage, 130 Ctrl-C (143 SIGTERM).\n"
      "To spread the files over a Slurm cluster or SSH hosts, see --plan and docs/cluster.md.");
  parser.positional("GRAPH", "the YAML graph file (e.g. graphs/video.yaml)");
  parser.option("inputs", "DIR|GLOB|FILE",
                "the inputs: a folder (its video files, by extension), a quoted glob such as 'clips/*.mp4', or one "
                "file (repeatable)");
  parser.option("out", "DIR", "the output folder (created)");
  parser.option("jobs", "N", "files at once, also -j N", std::to_string(cores) + ", the cores this process may use");
  parser.option("set", "NODE.PARAM=VALUE",
                "override a parameter in every run (repeatable), e.g. --set source.max_frames=100 or feedback_delay=4; "
                "the source's and the outputs' paths are dde batch's, but --set NODE.path= (empty) leaves that output out");
  parser.option("plan", "LIST", "write the inputs not yet done in OUT to LIST, one absolute path a line, and exit "
                "(for a Slurm job array or GNU parallel: docs/cluster.md)");
  parser.flag("quiet", "no total progress line (each file's outcome and the summary stay)");
  parser.option("progress-every", "SECONDS", "when stderr is not a terminal, the progress line every SECONDS", "5");
  if (auto status = parser.parse(args)) return *status;
  const auto usage = [](const std::string& message) {
    std::cerr << "dde batch: " << message << " (see 'dde batch --help')\n";
    return 2;
  };
  const auto badInput = [](const std::string& message) {
    std::cerr << "dde batch: " << message << "\n";
    return 2;
  };
  if (!parser.has("inputs")) return usage("--inputs DIR|GLOB|FILE is required");
  if (!parser.has("out")) return usage("--out DIR is required");
  const int jobs = parser.has("jobs") ? static_cast<int>(parser.integer("jobs", 1, 1024)) : cores;
  double every = 5;
  {
    const std::string text = parser.get("progress-every");
    char* end = nullptr;
    every = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(every > 0) || !std::isfinite(every))
      return usage("--progress-every expects a number of seconds > 0, got '" + text + "'");
  }

  // The graph, once here, so its mistakes show before any file runs.
  const std::string graphFile = parser.get("GRAPH");
  const std::vector<std::string> sets = parser.all("set");
  const auto loaded = dde::loadGraph(graphFile, sets);
  for (const auto& error : loaded.errors) std::cerr << error.format() << "\n";
  if (!loaded.ok()) return 1;
  std::string error;
  const auto plan = planGraph(loaded.graph, graphFile, &error);
  if (!plan) {
    std::cerr << "dde batch: " << error << "\n";
    return 1;
  }
  for (const auto& set : sets) {
    const std::string key = set.substr(0, set.find('='));
    const auto dot = key.rfind('.');
    if (dot == std::string::npos || key.substr(dot + 1) != "path") continue;
    const std::string node = key.substr(0, dot);
    if (node == plan->sourceNode)
      return badInput("--set " + set + ": the source's path is each input in turn (give the inputs with --inputs)");
    if (set.size() > key.size() + 1)
      return badInput("--set " + set + ": the outputs' paths are dde batch's (OUT/<file stem>/...); only an empty one, " +
                   key + "=, which leaves that output out, may be set");
  }

  std::vector<fs::path> inputs;
  for (const auto& spec : parser.all("inputs")) {
    const auto found = findInputs(spec, plan->folders, &error);
    if (found.empty()) return badInput(error);
    inputs.insert(inputs.end(), found.begin(), found.end());
  }
  std::map<std::string, fs::path> stems;
  std::vector<Job> all;
  for (const auto& input : inputs) {
    const fs::path absolute = fs::absolute(input).lexically_normal();
    const std::string stem = plan->folders ? absolute.filename().string() : absolute.stem().string();
    if (auto [it, added] = stems.emplace(stem, absolute); !added) {
      if (it->second == absolute) continue;  // named twice
      return badInput("inputs " + it->second.string() + " and " + absolute.string() + " have the same name '" + stem +
                   "', so their outputs would share one folder; rename one or run them apart");
    }
    Job job;
    job.input = absolute;
    job.record.file = absolute.string();
    job.record.folder = stem;
    all.push_back(std::move(job));
  }

  const fs::path out = fs::absolute(parser.get("out")).lexically_normal();
  std::error_code code;
  fs::create_directories(out, code);
  if (code || !fs::is_directory(out)) {
    std::cerr << "dde batch: cannot create the output folder " << out.string() << ": "
              << (code ? code.message() : "a file of that name is in the way") << "\n";
    return 1;
  }
  for (auto& job : all) {
    job.partial = out / ("." + job.record.folder + ".partial");
    job.final = out / job.record.folder;
  }

  if (parser.has("plan")) {
    const std::string listFile = parser.get("plan");
    std::ofstream list(listFile);
    std::size_t count = 0;
    for (const auto& job : all)
      if (!fs::is_directory(job.final, code)) list << job.input.string() << "\n", ++count;
    list.close();
    if (!list) {
      std::cerr << "dde batch: cannot write the plan " << listFile << ": " << std::strerror(errno) << "\n";
      return 1;
    }
    std::cerr << "dde batch: wrote " << listFile << " (" << count << " of " << all.size()
              << " files not done in " << out.string() << ")\n";
    if (count > 0)
      std::cerr << "dde batch: e.g. sbatch --array=1-" << count << " tools/cluster/dde_batch.sbatch " << graphFile << " "
                << listFile << " " << out.string() << " (docs/cluster.md)\n";
    return 0;
  }

  Manifest manifest;
  if (!manifest.open(out / "manifest.jsonl", &error)) {
    std::cerr << "dde batch: " << error << "\n";
    return 1;
  }
  bool manifestFailed = false;
  const auto writeRecord = [&](const Record& record) {
    std::string why;
    if (!manifest.append(record, &why)) {
      if (!manifestFailed) std::cerr << "dde batch: " << why << "\n";
      manifestFailed = true;
    }
  };

  const bool terminal = ::isatty(STDERR_FILENO) == 1;
  const bool quiet = parser.has("quiet");
  std::size_t lineWidth = 0;  // of the progress line on the terminal
  const auto say = [&](const std::string& line) {
    if (terminal && lineWidth > 0) std::cerr << '\r' << std::string(lineWidth, ' ') << '\r';
    lineWidth = 0;
    std::cerr << "dde batch: " << line << "\n" << std::flush;
  };

  // Finished in an earlier run: skipped, with that run's figures.
  std::vector<Job*> pending;
  std::size_t skipped = 0;
  for (auto& job : all) {
    if (!fs::is_directory(job.final, code)) {
      pending.push_back(&job);
      continue;
    }
    Record record = job.record;
    record.status = "skipped";
    if (const auto done = readJsonObject(job.final / "done.json")) {
      record.frames = field<std::int64_t>(*done, "frames", 0);
      record.fps = field<double>(*done, "fps", 0);
      record.seconds = field<double>(*done, "seconds", 0);
      record.facesFound = field<std::int64_t>(*done, "faces_found", -1);
    }
    writeRecord(record);
    ++skipped;
  }
  if (skipped > 0)
    say(std::to_string(skipped) + " of " + std::to_string(all.size()) + " files already done in " + out.string() +
        ", skipped");

  std::string exe;
  {
    const fs::path self = fs::read_symlink("/proc/self/exe", code);
    if (code) {
      std::cerr << "dde batch: cannot find its own executable (/proc/self/exe): " << code.message() << "\n";
      return 1;
    }
    exe = self.string();
  }

  struct sigaction action {};
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  struct sigaction previousInt {}, previousTerm {};
  sigaction(SIGINT, &action, &previousInt);
  sigaction(SIGTERM, &action, &previousTerm);

  const auto start = std::chrono::steady_clock::now();
  std::vector<Job*> running;
  std::size_t next = 0, doneCount = 0, failedCount = 0, stoppedCount = 0;
  std::int64_t framesFinished = 0;
  std::vector<std::string> failures;
  bool stopping = false;
  double lastLine = -1;

  const auto finish = [&](Job& job) {
    Record& record = job.record;
    record.seconds = secondsSince(job.start);
    const fs::path summaryFile = job.partial / ".summary.json";
    const auto summary = readJsonObject(summaryFile);
    fs::remove(summaryFile, code);
    const bool exitedZero = WIFEXITED(job.status) && WEXITSTATUS(job.status) == 0;
    if (summary) {
      record.frames = field<std::int64_t>(*summary, "frames", 0);
      record.fps = field<double>(*summary, "fps", 0);
      record.facesFound = field<std::int64_t>(*summary, "faces_found", -1);
    } else {
      record.frames = job.done;
      record.fps = record.seconds > 0 ? job.done / record.seconds : 0;
    }
    const bool complete = exitedZero && summary && field<bool>(*summary, "ok", false) && !field<bool>(*summary, "stopped", true);
    const bool stopped = !complete && stopping;  // by us: not the file's fault
    if (stopped) {
      record.error = std::string("stopped by ") + (stopSignal.load() == SIGTERM ? "SIGTERM" : "Ctrl-C") + " before its end";
    } else if (!complete) {
      if (summary && !field<std::string>(*summary, "error", "").empty())
        record.error = field<std::string>(*summary, "error", "");
      else if (summary && field<bool>(*summary, "stopped", false))
        record.error = "the run stopped before the end of the file (" + field<std::string>(*summary, "stop_reason", "?") + ")";
      else if (WIFSIGNALED(job.status))
        record.error = "dde run was killed by " + signalName(WTERMSIG(job.status)) +
                       (job.lastLine.empty() ? "" : "; its last words: " + job.lastLine);
      else
        record.error = job.lastLine.empty() ? "dde run failed with exit status " + std::to_string(WEXITSTATUS(job.status))
                                            : job.lastLine;
      if (record.error.rfind("dde run: ", 0) == 0) record.error.erase(0, 9);
    }
    if (complete) {
      record.status = "done";
      std::ofstream doneFile(job.partial / "done.json");
      doneFile << record.json() << "\n";
      doneFile.close();
      if (job.log.is_open()) job.log.close();
      if (!doneFile) {
        record.error = "cannot write " + (job.partial / "done.json").string() + ": " + std::strerror(errno);
      } else {
        fs::rename(job.partial, job.final, code);
        if (code) record.error = "cannot rename " + job.partial.string() + " to " + job.final.string() + ": " + code.message();
      }
    }
    if (job.log.is_open()) job.log.close();
    if (record.error.empty()) {
      ++doneCount;
      framesFinished += record.frames;
      std::string line = "done " + record.folder + " (" + std::to_string(record.frames) + " frames";
      char fps[48];
      std::snprintf(fps, sizeof fps, ", %.1f fps", record.fps);
      line += fps;
      if (record.facesFound >= 0) line += ", a face on " + std::to_string(record.facesFound);
      say(line + ")");
    } else {
      record.status = "failed";
      framesFinished += record.frames;
      if (stopped) {
        ++stoppedCount;
        fs::remove_all(job.partial, code);
      } else {
        ++failedCount;
        // The outputs go; the log stays, under a name that does not look done.
        const fs::path log = out / ("." + record.folder + ".failed.log");
        fs::rename(job.partial / "dde_run.log", log, code);
        if (!code) record.log = log.filename().string();
        fs::remove_all(job.partial, code);
        failures.push_back(record.folder + ": " + record.error);
        say("failed " + record.file + ": " + record.error);
      }
    }
    writeRecord(record);
  };

  while (true) {
    if (stopSignal.load() != 0 && !stopping) {
      stopping = true;
      for (Job* job : running) ::kill(-job->pid, SIGTERM);
    }
    while (!stopping && running.size() < static_cast<std::size_t>(jobs) && next < pending.size()) {
      Job& job = *pending[next++];
      fs::remove_all(job.partial, code);  // a run killed before
      fs::remove(out / ("." + job.record.folder + ".failed.log"), code);
      fs::create_directories(job.partial, code);
      if (code) {
        job.record.status = "failed";
        job.record.error = "cannot create " + job.partial.string() + ": " + code.message();
        ++failedCount;
        failures.push_back(job.record.folder + ": " + job.record.error);
        say("failed " + job.record.file + ": " + job.record.error);
        writeRecord(job.record);
        continue;
      }
      std::vector<std::string> childArgs = {"run", graphFile, "--progress-every", "1", "--summary",
                                            (job.partial / ".summary.json").string()};
      for (const auto& set : sets) childArgs.insert(childArgs.end(), {"--set", set});
      childArgs.insert(childArgs.end(), {"--set", plan->sourceNode + ".path=" + job.input.string()});
      for (const auto& [node, name] : plan->outputs) {
        bool left = false;  // --set NODE.path= leaves it out
        for (const auto& set : sets) left = left || set == node + ".path=";
        if (!left) childArgs.insert(childArgs.end(), {"--set", node + ".path=" + (job.partial / name).string()});
      }
      job.log.open(job.partial / "dde_run.log");
      job.start = std::chrono::steady_clock::now();
      std::string why;
      if (!startJob(job, exe, childArgs, &why)) {
        std::cerr << "dde batch: " << why << "\n";
        stopping = true;
        break;
      }
      running.push_back(&job);
    }
    if (running.empty() && (stopping || next >= pending.size())) break;

    std::vector<pollfd> fds;
    for (Job* job : running)
      if (job->pipe >= 0) fds.push_back({job->pipe, POLLIN, 0});
    ::poll(fds.data(), fds.size(), 200);
    for (Job* job : running)
      if (job->pipe >= 0 && !readJob(*job)) {
        ::close(job->pipe);
        job->pipe = -1;
      }
    for (auto it = running.begin(); it != running.end();) {
      Job& job = **it;
      if (!job.exited && ::waitpid(job.pid, &job.status, WNOHANG) == job.pid) job.exited = true;
      if (job.exited && job.pipe < 0) {
        finish(job);
        it = running.erase(it);
      } else {
        ++it;
      }
    }

    const double seconds = secondsSince(start);
    if (!quiet && (terminal ? seconds - lastLine >= 0.25 : seconds - lastLine >= every) && seconds >= (terminal ? 0.25 : every)) {
      lastLine = seconds;
      std::int64_t frames = framesFinished;
      double fraction = static_cast<double>(doneCount + failedCount);
      for (Job* job : running) {
        frames += job->done;
        if (job->total > 0) fraction += std::min(1.0, static_cast<double>(job->done) / job->total);
      }
      const std::string line = totalLine(skipped + doneCount + failedCount, all.size(), failedCount, running.size(), frames,
                                         fraction, pending.size(), seconds);
      if (terminal) {
        std::cerr << '\r' << line << std::string(lineWidth > line.size() ? lineWidth - line.size() : 0, ' ') << std::flush;
        lineWidth = line.size();
      } else {
        std::cerr << line << "\n" << std::flush;
      }
    }
  }
  sigaction(SIGINT, &previousInt, nullptr);
  sigaction(SIGTERM, &previousTerm, nullptr);

  const double seconds = secondsSince(start);
  char rate[96];
  std::snprintf(rate, sizeof rate, "%lld frames in %.1f s (%.1f frames/s)", static_cast<long long>(framesFinished), seconds,
                seconds > 0 ? framesFinished / seconds : 0.0);
  if (stopping && stopSignal.load() != 0) {
    const std::size_t notStarted = pending.size() - std::min(pending.size(), next);
    say(std::string("stopped by ") + (stopSignal.load() == SIGTERM ? "SIGTERM" : "Ctrl-C") + ": " +
        std::to_string(skipped + doneCount) + " of " + std::to_string(all.size()) + " files done, " +
        std::to_string(stoppedCount) + " stopped (their partial outputs removed), " + std::to_string(failedCount) +
        " failed, " + std::to_string(notStarted) + " not started; the same command again does the rest (" +
        (out / "manifest.jsonl").string() + " lists what finished)");
    return stopSignal.load() == SIGTERM ? 143 : 130;
  }
  say(std::to_string(all.size()) + (all.size() == 1 ? " file: " : " files: ") + std::to_string(doneCount) + " done, " + std::to_string(failedCount) +
      " failed, " + std::to_string(skipped) + " skipped (done before); " + rate + "; manifest " +
      (out / "manifest.jsonl").string());
  return failedCount > 0 || manifestFailed || stopping ? 1 : 0;
}

}  // namespace

DDE_COMMAND(batch, "run a graph over many input files, N at a time", runBatch);
