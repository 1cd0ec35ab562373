// The mouth reader (nodes/eyes/mouth.h) on a folder of labelled frames, for measuring only:
//   build/mouth_eval MODEL DIR OUT.tsv
// writes per frame its name, the labelled inner-lip opening of its .pts and the reading of the
// crop those points' corners place. DIR may hold labels of frames never trained on (the check
// clips, `dde label video`), or another placement of the same frames (the tracker's landmarks
// written as .pts) to measure the reader as the tracker would place it.
#include <cstdio>
#include <fstream>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

#include "nodes/dataset/dataset.h"
#include "nodes/eyes/mouth.h"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: mouth_eval MODEL DIR OUT.tsv\n";
    return 2;
  }
  try {
    const auto model = dde::eyes::MouthModel::load(argv[1]);
    const auto load = dde::dataset::loadFolder(argv[2]);
    std::ofstream out(argv[3]);
    out << "name\tlabelled\treading\n";
    int written = 0;
    for (const auto& face : load.faces) {
      const cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
      const auto mouth = dde::eyes::mouthLandmarks(face.points.transpose());
      const auto reading = model.opening(gray, mouth);
      out << face.name << '\t' << dde::eyes::mouthOpening(mouth) << '\t';
      if (reading) out << *reading; else out << "nan";
      out << '\n';
      ++written;
    }
    std::printf("mouth_eval: %d frames of %s -> %s\n", written, argv[2], argv[3]);
  } catch (const std::exception& e) {
    std::cerr << "mouth_eval: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
