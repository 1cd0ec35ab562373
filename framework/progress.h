// A long job's progress as people read it: one line rewritten in place on a terminal, or a
// plain line every few seconds in a log (stderr not a terminal), e.g.
//
//   frame 240/472 (51%), 38.2 fps, ETA 0:06, a face on 231 frames (96%)
//
// The total, the ETA and the faces are left out where they are not known.
//
//   ProgressPrinter progress(std::cerr, isatty(2));
//   progress.update({done, total, withFace}, secondsSoFar);   // as often as you like
//   progress.finish();
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

namespace dde {

struct ProgressCounts {
  std::int64_t done = 0;       // frames (or items) finished
  std::int64_t total = 0;      // expected; 0: unknown
  std::int64_t withFace = -1;  // frames with a face; < 0: not counted
  std::int64_t faceFrames = 0; // the frames withFace is of, when not `done` (counted elsewhere)
};

// The line for COUNTS after SECONDS of work (no newline).
std::string formatProgress(const ProgressCounts& counts, double seconds);
// SECONDS as M:SS, or H:MM:SS from an hour on.
std::string formatDuration(double seconds);

class ProgressPrinter {
 public:
  // TERMINAL: rewrite the line on OUT at most REDRAW seconds apart; else a plain line every
  // INTERVAL seconds.
  ProgressPrinter(std::ostream& out, bool terminal, double interval = 5, double redraw = 0.25);

  // Prints the line for COUNTS at SECONDS when it is time to.
  void update(const ProgressCounts& counts, double seconds);
  // On a terminal: clears the line, so what follows starts on a clean one.
  void finish();

 private:
  std::ostream& out_;
  bool terminal_;
  double interval_, redraw_;
  double last_ = -1;  // seconds of the last line printed; < 0: none yet
  std::size_t width_ = 0;  // of the line on the terminal
};

}  // namespace dde
