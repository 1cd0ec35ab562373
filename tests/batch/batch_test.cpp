// `dde batch` as a user runs it (tools/dde/cmd_batch.cpp): build/dde over links to the sample
// clips cut to a few frames (source.max_frames) with graphs/video.yaml, its overlay left out.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <fcntl.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "framework/paths.h"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> lines(const fs::path& file) {
  std::vector<std::string> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

// A fresh folder for one test, removed at its end.
class BatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("dde_batch_" + std::to_string(::getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_ / "in");
  }
  void TearDown() override {
    std::error_code error;
    fs::remove_all(root_, error);
  }

  // A link named NAME in in/ to a sample clip.
  void addClip(const std::string& name, const std::string& clip) {
    fs::create_symlink(dde::dataDir() / "videos" / clip, root_ / "in" / name);
  }

  struct Child {
    pid_t pid = -1;
    fs::path err;
  };
  // Starts build/dde with ARGS, its stdout and stderr to a file.
  Child start(const std::vector<std::string>& args) {
    Child child;
    child.err = root_ / ("stderr_" + std::to_string(runs_++));
    child.pid = ::fork();
    if (child.pid == 0) {
      const int err = ::open(child.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
      ::dup2(err, 1);
      ::dup2(err, 2);
      std::string program = std::string(DDE_BINARY_DIR) + "/dde";
      std::vector<std::string> copies = args;
      std::vector<char*> argv{program.data()};
      for (auto& arg : copies) argv.push_back(arg.data());
      argv.push_back(nullptr);
      ::execv(program.c_str(), argv.data());
      ::_exit(127);
    }
    return child;
  }
  struct Outcome {
    int status = -1;
    std::string err;
  };
  Outcome wait(const Child& child) {
    int status = 0;
    ::waitpid(child.pid, &status, 0);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), slurp(child.err)};
  }
  Outcome dde(const std::vector<std::string>& args) { return wait(start(args)); }

  // `dde batch graphs/video.yaml --inputs in --out OUT` with ARGS after it.
  std::vector<std::string> batch(const fs::path& out, std::vector<std::string> more) {
    std::vector<std::string> args = {"batch", "graphs/video.yaml", "--inputs", (root_ / "in").string(), "--out",
                                     out.string(), "--set", "overlay.path=", "--quiet"};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  }

  // Waits (up to 60 s) until FILE holds something: the run is under way.
  static bool waitForData(const fs::path& file) {
    for (int waited = 0; waited < 60000; waited += 20) {
      std::error_code missing;
      if (fs::file_size(file, missing) > 0 && !missing) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  // Files and folders under DIR whose name says done: neither hidden nor the manifest.
  static std::vector<std::string> finalNames(const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name[0] != '.' && name != "manifest.jsonl") names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    return names;
  }

  fs::path root_;
  int runs_ = 0;
};

TEST_F(BatchTest, GoodFilesAreDoneABadFileFailsAloneAndAReRunSkipsTheDone) {
  addClip("a.mp4", "cap12_edit.mp4");
  addClip("b.mp4", "cap13_edit2.mp4");
  std::ofstream(root_ / "in" / "bad.mp4") << "not a video\n";
  std::ofstream(root_ / "in" / "notes.txt") << "not an input: no video extension\n";
  const fs::path out = root_ / "out";

  const Outcome first = dde(batch(out, {"-j", "2", "--set", "source.max_frames=6"}));
  EXPECT_EQ(first.status, 1) << first.err;
  const std::string bad = (root_ / "in" / "bad.mp4").string();
  EXPECT_NE(first.err.find("dde batch: failed " + bad + ": node 'source' (VideoFile) failed in open: video file " + bad +
                           " cannot be decoded"),
            std::string::npos)
      << first.err;
  EXPECT_NE(first.err.find("dde batch: 3 files: 2 done, 1 failed, 0 skipped"), std::string::npos) << first.err;

  // The manifest: one line per file, in the order they finished.
  const auto manifest = lines(out / "manifest.jsonl");
  ASSERT_EQ(manifest.size(), 3u) << slurp(out / "manifest.jsonl");
  std::map<std::string, YAML::Node> records;
  for (const auto& line : manifest) {
    const YAML::Node record = YAML::Load(line);
    records[record["folder"].as<std::string>()] = record;
  }
  ASSERT_EQ(records.size(), 3u);
  for (const std::string name : {"a", "b"}) {
    const YAML::Node& record = records[name];
    EXPECT_EQ(record["file"].as<std::string>(), (root_ / "in" / (name + ".mp4")).string());
    EXPECT_EQ(record["status"].as<std::string>(), "done");
    EXPECT_EQ(record["frames"].as<int>(), 6);
    EXPECT_GT(record["fps"].as<double>(), 0);
    EXPECT_GT(record["seconds"].as<double>(), 0);
    EXPECT_EQ(record["faces_found"].as<int>(), 6) << "a face on every frame of the sample clips";
    EXPECT_TRUE(record["error"].IsNull());
    // Its outputs, under the graph's file names, the frames all there.
    EXPECT_EQ(lines(out / name / "tracks.jsonl").size(), 6u);
    EXPECT_EQ(lines(out / name / "tracks.csv").size(), 7u) << "a header and 6 rows";
    EXPECT_FALSE(fs::exists(out / name / "overlay.mp4")) << "--set overlay.path= leaves the overlay out";
    EXPECT_EQ(YAML::LoadFile((out / name / "done.json").string())["frames"].as<int>(), 6);
  }
  const YAML::Node& failed = records["bad"];
  EXPECT_EQ(failed["status"].as<std::string>(), "failed");
  EXPECT_NE(failed["error"].as<std::string>().find("cannot be decoded (not a video"), std::string::npos);
  EXPECT_EQ(failed["log"].as<std::string>(), ".bad.failed.log");
  EXPECT_NE(slurp(out / ".bad.failed.log").find("cannot be decoded"), std::string::npos);
  EXPECT_EQ(finalNames(out), (std::vector<std::string>{"a", "b"})) << "nothing for the bad file, no notes";
  EXPECT_FALSE(fs::exists(out / ".a.partial"));
  EXPECT_FALSE(fs::exists(out / ".bad.partial"));

  // --plan lists what is not done.
  const Outcome plan = dde(batch(out, {"--plan", (root_ / "plan.txt").string()}));
  EXPECT_EQ(plan.status, 0) << plan.err;
  EXPECT_EQ(slurp(root_ / "plan.txt"), bad + "\n");

  // A re-run skips the done files (their outputs untouched) and tries the bad one again.
  const auto written = fs::last_write_time(out / "a" / "tracks.jsonl");
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const Outcome again = dde(batch(out, {"-j", "2", "--set", "source.max_frames=6"}));
  EXPECT_EQ(again.status, 1) << again.err;
  EXPECT_NE(again.err.find("dde batch: 2 of 3 files already done in " + out.string() + ", skipped"), std::string::npos)
      << again.err;
  EXPECT_EQ(fs::last_write_time(out / "a" / "tracks.jsonl"), written);
  const auto after = lines(out / "manifest.jsonl");
  ASSERT_EQ(after.size(), 6u);
  int skipped = 0;
  for (std::size_t i = 3; i < after.size(); ++i) {
    const YAML::Node record = YAML::Load(after[i]);
    if (record["status"].as<std::string>() != "skipped") {
      EXPECT_EQ(record["folder"].as<std::string>(), "bad");
      EXPECT_EQ(record["status"].as<std::string>(), "failed");
      continue;
    }
    ++skipped;
    EXPECT_EQ(record["frames"].as<int>(), 6) << "the figures of the run that did it";
  }
  EXPECT_EQ(skipped, 2);
}

TEST_F(BatchTest, AKilledRunLeavesNothingUnderAFinalName) {
  addClip("a.mp4", "cap12_edit.mp4");
  const fs::path out = root_ / "out";
  // The whole clip, so the kill comes mid-file.
  const Child child = start(batch(out, {"-j", "1"}));
  ASSERT_TRUE(waitForData(out / ".a.partial" / "tracks.jsonl")) << slurp(child.err);
  ::kill(child.pid, SIGKILL);
  EXPECT_EQ(wait(child).status, 128 + SIGKILL);
  // Its child `dde run` dies with it: the partial recording stops growing.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto size = fs::file_size(out / ".a.partial" / "tracks.jsonl");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(fs::file_size(out / ".a.partial" / "tracks.jsonl"), size);
  EXPECT_EQ(finalNames(out), std::vector<std::string>{});

  // The next run starts the file over and finishes it.
  const Outcome again = dde(batch(out, {"--set", "source.max_frames=4"}));
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(finalNames(out), std::vector<std::string>{"a"});
  EXPECT_FALSE(fs::exists(out / ".a.partial"));
  EXPECT_EQ(lines(out / "a" / "tracks.jsonl").size(), 4u);
}

TEST_F(BatchTest, CtrlCStopsTheChildrenRemovesTheirPartsAndSaysWhatFinished) {
  addClip("a.mp4", "cap12_edit.mp4");
  addClip("b.mp4", "cap13_edit2.mp4");
  const fs::path out = root_ / "out";
  const Child child = start(batch(out, {"-j", "1"}));
  ASSERT_TRUE(waitForData(out / ".a.partial" / "tracks.jsonl")) << slurp(child.err);
  ::kill(child.pid, SIGINT);
  const Outcome stopped = wait(child);
  EXPECT_EQ(stopped.status, 130) << stopped.err;
  EXPECT_NE(stopped.err.find("dde batch: stopped by Ctrl-C: 0 of 2 files done, 1 stopped (their partial outputs removed), "
                             "0 failed, 1 not started; the same command again does the rest"),
            std::string::npos)
      << stopped.err;
  EXPECT_EQ(finalNames(out), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(out / ".a.partial"));
  const auto manifest = lines(out / "manifest.jsonl");
  ASSERT_EQ(manifest.size(), 1u);
  const YAML::Node record = YAML::Load(manifest[0]);
  EXPECT_EQ(record["folder"].as<std::string>(), "a");
  EXPECT_EQ(record["status"].as<std::string>(), "failed");
  EXPECT_EQ(record["error"].as<std::string>(), "stopped by Ctrl-C before its end");
}

TEST_F(BatchTest, BadInputGetsOneSentenceEach) {
  const fs::path out = root_ / "out";
  // No videos in the folder.
  std::ofstream(root_ / "in" / "notes.txt") << "no video\n";
  Outcome result = dde({"batch", "graphs/video.yaml", "--inputs", (root_ / "in").string(), "--out", out.string()});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.err, "dde batch: folder " + (root_ / "in").string() +
                            " holds no video files (.mp4, .mov, .avi, .mkv, .webm, ...)\n");
  result = dde({"batch", "graphs/video.yaml", "--inputs", (root_ / "in" / "*.mp4").string(), "--out", out.string()});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.err, "dde batch: --inputs '" + (root_ / "in" / "*.mp4").string() + "' matches no files\n");
  EXPECT_FALSE(fs::exists(out)) << "nothing made before the inputs are known";

  // An output folder that cannot be made.
  addClip("a.mp4", "cap12_edit.mp4");
  result = dde({"batch", "graphs/video.yaml", "--inputs", (root_ / "in").string(), "--out", (root_ / "in" / "notes.txt" / "out").string()});
  EXPECT_EQ(result.status, 1);
  EXPECT_EQ(result.err, "dde batch: cannot create the output folder " + (root_ / "in" / "notes.txt" / "out").string() +
                            ": Not a directory\n");

  // The paths are dde batch's; a graph without a file source; a bad -j; no --out.
  result = dde({"batch", "graphs/video.yaml", "--inputs", (root_ / "in").string(), "--out", out.string(), "--set", "record.path=x.jsonl"});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.err, "dde batch: --set record.path=x.jsonl: the outputs' paths are dde batch's (OUT/<file stem>/...); only "
                        "an empty one, record.path=, which leaves that output out, may be set\n");
  result = dde({"batch", "graphs/webcam.yaml", "--inputs", (root_ / "in").string(), "--out", out.string()});
  EXPECT_EQ(result.status, 1);
  EXPECT_EQ(result.err, "dde batch: graph graphs/webcam.yaml has no VideoFile or ImageSequence source to point at each input\n");
  result = dde({"batch", "graphs/video.yaml", "--inputs", (root_ / "in").string(), "--out", out.string(), "-j", "0"});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.err, "dde batch: --jobs expects an integer in [1, 1024], got '0' (see 'dde batch --help')\n");
  result = dde({"batch", "graphs/video.yaml", "--inputs", (root_ / "in").string()});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.err, "dde batch: --out DIR is required (see 'dde batch --help')\n");
  // Two inputs whose outputs would share a folder.
  addClip("a.mov", "cap13_edit2.mp4");
  result = dde({"batch", "graphs/video.yaml", "--inputs", (root_ / "in").string(), "--out", out.string()});
  EXPECT_EQ(result.status, 2);
  EXPECT_EQ(result.err, "dde batch: inputs " + (root_ / "in" / "a.mov").string() + " and " + (root_ / "in" / "a.mp4").string() +
                            " have the same name 'a', so their outputs would share one folder; rename one or run them apart\n");
}

// A disk that fills mid-file (a 200 kB tmpfs, so root only): the file fails with the
// sentence of the recorder that met it and nothing is left under a final name.
TEST_F(BatchTest, AFullDiskFailsTheFileAndLeavesNothingHalfWritten) {
  const fs::path small = root_ / "small";
  fs::create_directories(small);
  if (::geteuid() != 0 || ::mount("tmpfs", small.c_str(), "tmpfs", 0, "size=200k") != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  addClip("a.mp4", "cap12_edit.mp4");
  const fs::path out = small / "out";
  const Outcome result = dde(batch(out, {"--set", "source.max_frames=100"}));
  const auto manifest = lines(out / "manifest.jsonl");
  const auto names = finalNames(out);
  const bool partial = fs::exists(out / ".a.partial");
  ::umount(small.c_str());
  EXPECT_EQ(result.status, 1) << result.err;
  // Whichever recorder meets the full disk first (the JSON lines or the CSV) names its file.
  const std::string partialFolder = (out / ".a.partial").string() + "/tracks.";
  EXPECT_TRUE(result.err.find("cannot write recording " + partialFolder + "jsonl after ") != std::string::npos ||
              result.err.find("cannot write CSV " + partialFolder + "csv after ") != std::string::npos)
      << result.err;
  EXPECT_NE(result.err.find("No space left on device"), std::string::npos) << result.err;
  EXPECT_EQ(names, std::vector<std::string>{});
  EXPECT_FALSE(partial);
  ASSERT_EQ(manifest.size(), 1u);
  EXPECT_EQ(YAML::Load(manifest[0])["status"].as<std::string>(), "failed");
}

}  // namespace
