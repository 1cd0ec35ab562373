// Tracks every frame of a video with the embedded tracker and prints a CSV line per frame:
// the frame's time, whether a face was found, its head translation and three blendshapes.
// At the end, what adaptation learnt (stderr).
//   track_video CLIP [MAX_FRAMES [GRAPH]]
#include <cstdio>
#include <cstdlib>

#include <opencv2/videoio.hpp>

#include <dde/tracker.h>

int main(int argc, char** argv) {
  if (argc < 2 || argc > 4) {
    std::fprintf(stderr, "usage: track_video CLIP [MAX_FRAMES [GRAPH]]  (MAX_FRAMES 0: all; GRAPH: a graph with an "
                         "AppSource and an AppSink, default the installed embedded.yaml)\n");
    return 2;
  }
  const long maxFrames = argc >= 3 ? std::strtol(argv[2], nullptr, 10) : 0;
  cv::VideoCapture video(argv[1]);
  if (!video.isOpened()) {
    std::fprintf(stderr, "track_video: cannot read the video %s\n", argv[1]);
    return 1;
  }
  const double fps = video.get(cv::CAP_PROP_FPS) > 0 ? video.get(cv::CAP_PROP_FPS) : 30;
  try {
    dde::TrackerOptions options;
    if (argc == 4) options.graph = argv[3];
    dde::Tracker tracker(options);
    std::printf("seconds,face,z_cm,jawOpen,mouthSmileLeft,eyeBlinkLeft\n");
    cv::Mat frame;
    for (long index = 0; (maxFrames <= 0 || index < maxFrames) && video.read(frame); ++index) {
      const dde::TrackedFrame result =
          tracker.track({frame.data, frame.cols, frame.rows, frame.channels(), frame.step}, index / fps);
      if (result.faces.empty()) {
        std::printf("%.3f,0,,,,\n", result.seconds);
        continue;
      }
      const dde::Face& face = result.faces[0];
      std::printf("%.3f,1,%.1f,%.3f,%.3f,%.3f\n", result.seconds, face.translation[2], face.blendshape("jawOpen"),
                  face.blendshape("mouthSmileLeft"), face.blendshape("eyeBlinkLeft"));
    }
    const dde::Calibration calibration = tracker.calibration();
    tracker.close();
    std::fprintf(stderr, "track_video: focal length %.0f px after %d adaptation steps, %zu user(s)\n", calibration.focal,
                 calibration.focalSteps, calibration.users.size());
  } catch (const dde::Error& error) {
    std::fprintf(stderr, "track_video: %s\n", error.what());
    return 1;
  }
  return 0;
}
