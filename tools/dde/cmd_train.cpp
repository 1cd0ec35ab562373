// `dde train`: trains the 2D landmark regressor (ESR with triangle-indexed features) on the
// TRAIN split of the labelled faces (never the validation split), mirrored per the config,
// calibrates the Viola-Jones → landmark box mapping, and writes the model file.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/detection/face_detector.h"
#include "nodes/regression/landmark_trainer_2d.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

namespace fs = std::filesystem;
using namespace dde;

regression::Points2d toPoints(const dataset::Landmarks& landmarks) { return landmarks; }

int runTrain(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde train",
                        "Train the 2D landmark regressor on the train split of the labelled faces "
                        "(with mirroring as configured) and write the model file. Writes a checkpoint "
                        "OUT.checkpoint after every stage and resumes from it when rerun with the same "
                        "configuration.");
  parser.option("config", "FILE", "training configuration (YAML)", "models/cpr2d.yaml");
  parser.option("out", "FILE", "model file to write", "models/cpr2d.bin");
  parser.option("faces", "DIR", "labelled faces (default: $DDE_DATA_DIR/faces)");
  parser.option("threads", "N", "worker threads (overrides regressor.threads)");
  if (auto status = parser.parse(args)) return *status;

  auto config = regression::loadLandmarkTrainingConfig(parser.get("config"));
  if (parser.has("threads")) {
    try {
      config.regressor.threads = std::stoi(parser.get("threads"));
    } catch (const std::exception&) {
      throw std::runtime_error("--threads: expected a positive integer, got '" + parser.get("threads") + "'");
    }
    if (config.regressor.threads < 1) throw std::runtime_error("--threads: expected a positive integer");
  }
  const fs::path facesDir = parser.has("faces") ? fs::path(parser.get("faces")) : dataDir() / "faces";
  const fs::path out = parser.get("out");
  const auto start = std::chrono::steady_clock::now();

  auto load = dataset::loadFolder(facesDir);
  for (const auto& error : load.errors) std::cerr << "dde train: skipping " << error << "\n";
  auto faces = dataset::select(load.faces, dataset::Split::Train);
  if (config.maxImages > 0 && static_cast<int>(faces.size()) > config.maxImages) faces.resize(config.maxImages);
  if (faces.size() < 2) throw std::runtime_error("fewer than two training faces in " + facesDir.string());

  std::vector<regression::LabelledImage> images;
  for (const auto& face : faces) {
    cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error("cannot read image " + face.image.string());
    images.push_back({face.name, gray, toPoints(face.points)});
  }
  const std::size_t originals = images.size();
  if (config.mirror)
    for (std::size_t i = 0; i < originals; ++i) {
      cv::Mat flipped;
      cv::flip(images[i].gray, flipped, 1);
      images.push_back({faces[i].name + "#mirrored", flipped,
                        toPoints(dataset::mirrorLandmarks(faces[i].points, images[i].gray.cols))});
    }
  std::cerr << "[train] " << originals << " training faces from " << facesDir.string()
            << (config.mirror ? " (+ mirrored)" : "") << "\n";

  const fs::path checkpoint = out.string() + ".checkpoint";
  regression::LandmarkTrainer2d trainer(config);
  auto model = trainer.train(images, checkpoint);

  if (config.calibrateDetector) {
    // The model works in the landmark-box convention; learn where that box lies relative to
    // a Viola-Jones detection, on the (unmirrored) training faces.
    detection::FaceDetector detector;
    std::vector<std::pair<cv::Rect2d, cv::Rect2d>> pairs;
    const bool tty = isatty(2);
    for (std::size_t i = 0; i < originals; ++i) {
      const cv::Rect2d labelBox = regression::boundingBox(images[i].points);
      if (auto found = detection::bestOverlapping(detector.detect(images[i].gray), labelBox))
        pairs.emplace_back(*found, labelBox);
      if ((i + 1) % 100 == 0 || i + 1 == originals)
        std::fprintf(stderr, "%s[train] calibrating the detector box: %zu/%zu faces%s", tty ? "\r" : "", i + 1,
                     originals, tty ? "" : "\n");
    }
    if (tty) std::fprintf(stderr, "\n");
    model.detectorMapping = regression::DetectorBoxMapping::fit(pairs);
    const auto& m = model.detectorMapping;
    std::fprintf(stderr,
                 "[train] detector box mapping from %d of %zu faces: centre shift (%.3f, %.3f), size ratio (%.3f, %.3f)\n",
                 m.samples, originals, m.shiftX, m.shiftY, m.scaleX, m.scaleY);
  }
  model.save(out);
  std::error_code ignored;
  fs::remove(checkpoint, ignored);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s: %zu images, %d stages, %.1f MB, %.0f s\n", out.string().c_str(), images.size(),
              static_cast<int>(model.regressor.stages.size()), static_cast<double>(fs::file_size(out)) / 1e6, seconds);
  return 0;
}

}  // namespace

DDE_COMMAND(train, "train the 2D landmark regressor on the train split", runTrain);
