// The `dde` command line as a user sees it: exit statuses, exact messages, --help, Ctrl-C.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

namespace {

struct Outcome {
  int status = -1;
  std::string out, err;
};

std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::filesystem::path tempFile(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("dde_cli_" + std::to_string(::getpid()) + "_" + name);
}

// Runs build/dde with ARGS; when INTERRUPT_AFTER_MS > 0, sends SIGINT that long after the run
// printed its first line.
Outcome dde(const std::vector<std::string>& args, int interruptAfterMs = 0) {
  const auto outFile = tempFile("out"), errFile = tempFile("err");
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open(outFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int err = ::open(errFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<char*> argv;
    std::string program = std::string(DDE_BINARY_DIR) + "/dde";
    argv.push_back(program.data());
    std::vector<std::string> copies = args;
    for (auto& arg : copies) argv.push_back(arg.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  if (interruptAfterMs > 0) {
    // Interrupt only once the run is under way (its first output line: a loaded machine or a
    // sanitizer build can take longer than the delay just to start the program).
    const auto printed = [&] {
      std::error_code missing;  // the child may not have created the file yet
      const auto size = std::filesystem::file_size(outFile, missing);
      return !missing && size > 0;
    };
    for (int waited = 0; waited < 30000 && !printed(); waited += 20)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::this_thread::sleep_for(std::chrono::milliseconds(interruptAfterMs));
    ::kill(pid, SIGINT);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  Outcome outcome;
  outcome.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  outcome.out = slurp(outFile);
  outcome.err = slurp(errFile);
  std::filesystem::remove(outFile);
  std::filesystem::remove(errFile);
  return outcome;
}

TEST(Cli, ValidateBrokenExamplePrintsEveryErrorAndFails) {
  const Outcome result = dde({"validate", "graphs/broken_example.yaml"});
  EXPECT_EQ(result.status, 1);
  EXPECT_EQ(result.out, "");
  EXPECT_EQ(result.err,
            "graphs/broken_example.yaml:5:51: parameter 'count' of node 'source' (Counter) expects an integer, got 'many'\n"
            "graphs/broken_example.yaml:6:24: unknown node type 'Sleeep' (did you mean 'Sleep'?) (see 'dde nodes')\n"
            "graphs/broken_example.yaml:7:38: node 'step' (Add) has no parameter 'amout' (did you mean 'amount'?); it takes amount\n"
            "graphs/broken_example.yaml:8:12: duplicate node name 'step' (first defined at line 7)\n"
            "graphs/broken_example.yaml:11:12: node 'broken' (FailAfter) is missing required parameter 'after' (Int: packets "
            "forwarded before process() throws)\n"
            "graphs/broken_example.yaml:12:12: input lonely.IN (Any) has no producer\n"
            "graphs/broken_example.yaml:15:28: cannot read included graph 'graphs/subgraphs/missing.yaml': no such file\n"
            "graphs/broken_example.yaml:17:12: node 'source' (Counter) has no output 'OUTT' (did you mean 'OUT'?); its outputs: OUT\n"
            "graphs/broken_example.yaml:20:5: type mismatch: text.OUT produces String but again.IN expects Int\n"
            "graphs/broken_example.yaml:21:17: unknown node 'sikn' in edge\n"
            "graphs/broken_example.yaml:23:5: cycle ping -> pong -> ping is not marked as a back edge (write one of its edges as "
            "'back: a.OUT -> b.IN')\n"
            "graphs/broken_example.yaml: 11 errors\n");
}

TEST(Cli, ValidateExampleSucceeds) {
  const Outcome result = dde({"validate", "graphs/example.yaml"});
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_EQ(result.out, "graphs/example.yaml: ok (8 nodes, 8 edges)\n");
}

TEST(Cli, RunExampleWithOverridesAndStats) {
  const Outcome result =
      dde({"run", "graphs/example.yaml", "--set", "source.rate=0", "--set", "learn.delay_ms=1", "--stats"});
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_NE(result.out.find("print t=0.000s 1001000"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("count: 200 packets"), std::string::npos) << result.out;
  EXPECT_NE(result.err.find("p50 ms"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("dde run: 200 frames in "), std::string::npos) << result.err;
}

TEST(Cli, RunReportsBadOverridesAndFailingNodes) {
  const Outcome bad = dde({"run", "graphs/example.yaml", "--set", "source.cont=3"});
  EXPECT_EQ(bad.status, 1);
  EXPECT_EQ(bad.err,
            "--set source.cont=3: node 'source' (Counter) has no parameter 'cont' (did you mean 'count'?); it takes count, rate, "
            "start\n");
  const Outcome failing = dde({"run", "graphs/example.yaml", "--set", "source.rate=0", "--set", "count.expect=7"});
  EXPECT_EQ(failing.status, 1);
  EXPECT_NE(failing.err.find("dde run: node 'count' (Count) failed in close: expected 7 packets, got 200"), std::string::npos)
      << failing.err;
  const Outcome usage = dde({"run"});
  EXPECT_EQ(usage.status, 2);
  EXPECT_EQ(usage.err, "dde run: missing argument GRAPH (see 'dde run --help')\n");
}

TEST(Cli, RunPrintsPlainProgressLinesToALogAndASummary) {
  // stderr is a file here, not a terminal: plain lines, one every --progress-every seconds.
  const Outcome result = dde({"run", "graphs/example.yaml", "--set", "source.rate=100", "--set", "learn.delay_ms=1",
                              "--progress-every", "0.5"});
  EXPECT_EQ(result.status, 0) << result.err;
  std::istringstream lines(result.err);
  int progress = 0;
  std::string summary;
  for (std::string line; std::getline(lines, line);) {
    EXPECT_EQ(line.find('\r'), std::string::npos) << line;
    long long done = 0;
    int percent = 0, consumed = 0;
    double fps = 0;
    if (std::sscanf(line.c_str(), "frame %lld/200 (%d%%), %lf fps, ETA %*d:%*d%n", &done, &percent, &fps, &consumed) == 3) {
      EXPECT_EQ(consumed, static_cast<int>(line.size())) << line;  // no faces: a graph without FaceTracks
      EXPECT_GT(done, 0);
      EXPECT_LE(done, 200);
      EXPECT_NEAR(fps, 100, 40) << line;
      ++progress;
    } else if (line.rfind("dde run: ", 0) == 0) {
      summary = line;
    }
  }
  EXPECT_GE(progress, 2) << result.err;  // about 2 s at 100 frames/s
  EXPECT_LE(progress, 5) << result.err;
  EXPECT_EQ(summary.rfind("dde run: 200 frames in ", 0), 0u) << result.err;
  EXPECT_NE(summary.find(" fps)"), std::string::npos) << summary;

  const Outcome quiet = dde({"run", "graphs/example.yaml", "--set", "source.rate=100", "--set", "learn.delay_ms=1",
                             "--progress-every", "0.5", "--quiet"});
  EXPECT_EQ(quiet.status, 0) << quiet.err;
  EXPECT_EQ(quiet.err.find("frame "), std::string::npos) << quiet.err;
  EXPECT_NE(quiet.err.find("dde run: 200 frames in "), std::string::npos) << quiet.err;
  const Outcome bad = dde({"run", "graphs/example.yaml", "--progress-every", "0"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_EQ(bad.err, "dde run: --progress-every expects a number of seconds > 0, got '0'\n");
}

TEST(Cli, CtrlCStopsARunCleanly) {
  const Outcome result = dde({"run", "graphs/example.yaml", "--set", "source.count=0", "--set", "count.expect=-1"}, 700);
  EXPECT_EQ(result.status, 0) << result.err;
  EXPECT_NE(result.err.find(", stopped by Ctrl-C"), std::string::npos) << result.err;
  EXPECT_NE(result.out.find("count: "), std::string::npos) << "nodes were closed";
}

TEST(Cli, EveryFrameworkCommandHasHelp) {
  for (const std::string command : {"run", "validate", "nodes", "dot"}) {
    const Outcome result = dde({command, "--help"});
    EXPECT_EQ(result.status, 0) << command;
    EXPECT_EQ(result.out.rfind("Usage: dde " + command, 0), 0u) << result.out;
  }
}

TEST(Cli, NodesListsTypesWithPortsAndParameters) {
  const Outcome result = dde({"nodes"});
  EXPECT_EQ(result.status, 0);
  EXPECT_NE(result.out.find("Counter: emits the integers"), std::string::npos);
  EXPECT_NE(result.out.find("    count (Int, default 10, >= 0)  how many integers to emit"), std::string::npos) << result.out;
  EXPECT_NE(result.out.find("    OUT (Int)  the integers"), std::string::npos);
  EXPECT_NE(result.out.find("    after (Int, required, >= 0)"), std::string::npos);
  const Outcome one = dde({"nodes", "--type", "Sleep"});
  EXPECT_EQ(one.out.rfind("Sleep: ", 0), 0u);
  EXPECT_EQ(one.out.find("Counter"), std::string::npos);
  EXPECT_EQ(dde({"nodes", "--type", "Nope"}).status, 1);
}

TEST(Cli, DotPrintsGraphviz) {
  const Outcome result = dde({"dot", "graphs/example.yaml"});
  EXPECT_EQ(result.status, 0);
  EXPECT_EQ(result.out.rfind("digraph \"example\" {", 0), 0u);
  EXPECT_EQ(dde({"dot", "graphs/broken_example.yaml"}).status, 1);
}

}  // namespace
