// `dde train`: trains a regressor on the TRAIN split of the labelled faces (never the
// validation split). The configuration's `model:` key says which: `landmarks2d` (default) is
// the 2D landmark regressor (ESR with triangle-indexed features; mirrored per the config, with
// the Viola-Jones → landmark box calibration), `dde` the DDE shape-vector regressor trained on
// the fit cache of `dde fit` (photos and their mirrors as fitted).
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
#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/regression/dde_trainer.h"
#include "nodes/regression/landmark_trainer_2d.h"
#include "nodes/regression/training_config_reader.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"

namespace {

namespace fs = std::filesystem;
using namespace dde;

regression::Points2d toPoints(const dataset::Landmarks& landmarks) { return landmarks; }

void applyThreads(const cli::ArgParser& parser, regression::RegressorConfig& config) {
  if (!parser.has("threads")) return;
  try {
    config.threads = std::stoi(parser.get("threads"));
  } catch (const std::exception&) {
    throw std::runtime_error("--threads: expected a positive integer, got '" + parser.get("threads") + "'");
  }
  if (config.threads < 1) throw std::runtime_error("--threads: expected a positive integer");
}

int trainDde(const cli::ArgParser& parser) {
  auto config = regression::loadDdeTrainingConfig(parser.get("config"));
  applyThreads(parser, config.regressor);
  const fs::path out = parser.has("out") ? parser.get("out") : "models/dde.bin";
  const auto start = std::chrono::steady_clock::now();
  const std::string faceModelPath = parser.get("face-model");
  const face::FaceModel model =
      face::FaceModel::load(faceModelPath.empty() ? face::defaultModelPath() : fs::path(faceModelPath));
  fitting::FitCache fits = fitting::loadFitCache(parser.get("fits"));
  for (const auto& face : fits.faces)
    if (dataset::splitOf(face.name) != dataset::Split::Train)
      throw std::runtime_error(parser.get("fits") + ": face " + face.name +
                               " is in the validation split; fit the train split only (dde fit --split train)");
  if (config.maxFaces > 0 && static_cast<int>(fits.faces.size()) > config.maxFaces) fits.faces.resize(config.maxFaces);

  std::vector<cv::Mat> images;
  const bool tty = isatty(2);
  for (std::size_t i = 0; i < fits.faces.size(); ++i) {
    const auto& face = fits.faces[i];
    cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error("cannot read image " + face.image.string() + " (named by " + parser.get("fits") + ")");
    if (gray.cols != face.imageWidth || gray.rows != face.imageHeight)
      throw std::runtime_error(face.image.string() + ": the image is not the size it was fitted at; re-run `dde fit`");
    if (face.mirrored) cv::flip(gray, gray, 1);
    images.push_back(gray);
    if ((i + 1) % 200 == 0 || i + 1 == fits.faces.size())
      std::fprintf(stderr, "%s[train] reading images: %zu/%zu%s", tty ? "\r" : "", i + 1, fits.faces.size(), tty ? "" : "\n");
  }
  if (tty) std::fprintf(stderr, "\n");

  const fs::path checkpoint = out.string() + ".checkpoint";
  regression::DdeTrainer trainer(config, model);
  const regression::DdeModel trained = trainer.train(fits, images, checkpoint);
  trained.save(out);
  std::error_code ignored;
  fs::remove(checkpoint, ignored);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s: %zu fitted faces, %d stages, %.1f MB, %.0f s\n", out.string().c_str(), fits.faces.size(),
              static_cast<int>(trained.regressor.stages.size()), static_cast<double>(fs::file_size(out)) / 1e6, seconds);
  return 0;
}

int trainLandmarks2d(const cli::ArgParser& parser) {
  auto config = regression::loadLandmarkTrainingConfig(parser.get("config"));
  applyThreads(parser, config.regressor);
  const fs::path facesDir = parser.has("faces") ? fs::path(parser.get("faces")) : dataDir() / "faces";
  const fs::path out = parser.has("out") ? parser.get("out") : "models/cpr2d.bin";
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

int runTrain(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde train",
                        "Train a regressor on the train split of the labelled faces and write the model file. "
                        "The configuration's `model:` key says which: landmarks2d (default; the 2D first-frame "
                        "regressor, from the labelled faces, mirrored as configured) or dde (the DDE shape-vector "
                        "regressor, from the fit cache of `dde fit`). Writes a checkpoint OUT.checkpoint after "
                        "every stage and resumes from it when rerun with the same configuration.");
  parser.option("config", "FILE", "training configuration (YAML): models/cpr2d.yaml or models/dde.yaml",
                "models/cpr2d.yaml");
  parser.option("out", "FILE", "model file to write (default: models/cpr2d.bin or models/dde.bin)");
  parser.option("faces", "DIR", "labelled faces, landmarks2d only (default: $DDE_DATA_DIR/faces)");
  parser.option("fits", "CACHE", "fit cache of the train split, dde only (from `dde fit`)", "build/train.ddefit");
  parser.option("face-model", "FILE", "face model, dde only (default: the one `dde model build` wrote)", "");
  parser.option("threads", "N", "worker threads (overrides regressor.threads)");
  if (auto status = parser.parse(args)) return *status;
  const std::string kind = regression::TrainingConfigReader(parser.get("config")).modelKind();
  if (kind == "dde") return trainDde(parser);
  if (kind == "landmarks2d") return trainLandmarks2d(parser);
  throw std::runtime_error(parser.get("config") + ": model: expected landmarks2d or dde, got '" + kind + "'");
}

}  // namespace

DDE_COMMAND(train, "train the 2D landmark or the DDE regressor on the train split", runTrain);
