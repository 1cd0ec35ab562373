// Windows on screen (OpenCV highgui) from one thread of their own. OpenCV's Qt backend must be
// driven from the thread that first used it, and handles its events (drawing, a click on the
// close button, a key) only inside waitKey(), so nodes, which run on any of the runtime's
// threads, never call highgui themselves: they hand frames to this thread, which shows the
// latest one of each window, pumps events every 10 ms and notes a window closed or an Esc.
#pragma once

#include <condition_variable>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

namespace dde::visualization {

class PreviewWindows {
 public:
  enum class State { Open, Closed, Escaped };  // Closed: its close button; Escaped: Esc in it

  // The process's one GUI thread (started on first use, stopped at exit).
  static PreviewWindows& instance();

  // Shows IMAGE in window TITLE (opened on the first frame); a frame not shown yet is
  // replaced. Nothing is shown once the window was closed.
  void show(const std::string& title, const cv::Mat& image);
  State state(const std::string& title);
  // Frames shown in window TITLE so far.
  std::int64_t shown(const std::string& title);
  // Takes window TITLE off the screen and forgets it; returns once it is gone.
  void close(const std::string& title);

  ~PreviewWindows();

 private:
  PreviewWindows();
  void loop();

  struct Window {
    cv::Mat pending;
    bool open = false, seen = false;  // seen: visible once (a window not mapped yet is not closed)
    bool remove = false;
    State state = State::Open;
    std::int64_t shown = 0;
  };
  std::mutex mutex_;
  std::condition_variable removed_;
  std::map<std::string, Window> windows_;
  bool quit_ = false;
  std::thread thread_;
};

}  // namespace dde::visualization
