// framework/progress.h: the progress line's words and numbers, a plain line every interval
// in a log, one line rewritten in place on a terminal.
#include <gtest/gtest.h>

#include <sstream>

#include "framework/progress.h"

namespace dde {
namespace {

TEST(Progress, TheLineHasFramesTotalFpsEtaAndFaces) {
  EXPECT_EQ(formatProgress({240, 472, 231}, 6.0), "frame 240/472 (51%), 40.0 fps, ETA 0:06, a face on 231 frames (96%)");
  // Nothing unknown is printed: no total (a camera), no faces counted.
  EXPECT_EQ(formatProgress({90, 0, -1}, 3.0), "frame 90, 30.0 fps");
  // Before the first frame: no ETA from 0 fps, no share of no frames.
  EXPECT_EQ(formatProgress({0, 100, 0}, 0.5), "frame 0/100 (0%), 0.0 fps, a face on 0 frames");
  EXPECT_EQ(formatDuration(59.6), "1:00");
  EXPECT_EQ(formatDuration(3723), "1:02:03");
  EXPECT_EQ(formatProgress({10, 100000, -1}, 1.0), "frame 10/100000 (0%), 10.0 fps, ETA 2:46:39");
  // Faces counted at a node ahead of the finished frames: their share is of the frames seen there.
  EXPECT_EQ(formatProgress({99, 472, 101, 104}, 3.0), "frame 99/472 (21%), 33.0 fps, ETA 0:11, a face on 101 frames (97%)");
}

TEST(Progress, NotATerminalGetsAPlainLineEveryInterval) {
  std::ostringstream out;
  ProgressPrinter printer(out, /*terminal=*/false, /*interval=*/5);
  printer.update({10, 100, 10}, 1.0);  // too early for the first line
  EXPECT_EQ(out.str(), "");
  printer.update({50, 100, 40}, 5.0);
  printer.update({60, 100, 50}, 7.5);  // 2.5 s after the last: none
  printer.update({100, 100, 90}, 10.0);
  printer.finish();  // nothing to clear in a log
  EXPECT_EQ(out.str(),
            "frame 50/100 (50%), 10.0 fps, ETA 0:05, a face on 40 frames (80%)\n"
            "frame 100/100 (100%), 10.0 fps, ETA 0:00, a face on 90 frames (90%)\n");
}

TEST(Progress, ATerminalGetsOneLineRewrittenInPlaceAndClearedAtTheEnd) {
  std::ostringstream out;
  ProgressPrinter printer(out, /*terminal=*/true, /*interval=*/5, /*redraw=*/0.25);
  printer.update({1000, 0, -1}, 1.0);
  printer.update({1001, 0, -1}, 1.1);  // within the redraw time: none
  printer.update({5, 0, -1}, 2.0);     // a shorter line blanks the rest of the longer one
  printer.finish();
  const std::string first = "frame 1000, 1000.0 fps", second = "frame 5, 2.5 fps";
  EXPECT_EQ(out.str(), "\r" + first + "\r" + second + std::string(first.size() - second.size(), ' ') + "\r" +
                           std::string(second.size(), ' ') + "\r");
  EXPECT_EQ(out.str().find('\n'), std::string::npos);
}

}  // namespace
}  // namespace dde
