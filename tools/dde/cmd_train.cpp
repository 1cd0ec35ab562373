// `dde train`: trains a regressor on the TRAIN split of the labelled faces (never the
// validation split). The configuration's `model:` key says which: `landmarks2d` (default) is
// the 2D landmark regressor (ESR with triangle-indexed features; mirrored per the config, with
// the detector → landmark box calibrations of YuNet and Viola-Jones), `dde` the DDE shape-vector regressor trained on
// the fit cache of `dde fit` (photos and their mirrors as fitted), `eyelids` the eyelid
// reader of nodes/eyes/eyelid.h (both eyes of every training face and teacher-labelled frame of
// the pool's training clips, reported on validation),
// `mouth_shape` the mouth-shape reader of nodes/eyes/mouth_shape.h (the training faces and their
// mirrors plus the teacher-labelled frames of the pool's training clips, reported on validation),
// `appearance` the face check of nodes/appearance/face_appearance.h (likewise), `dlib-ert`
// dlib's own ERT trainer on the 2D regressor's faces (the peer of `dde eval --dlib-trained`).
#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <span>

#include <unistd.h>

#include <tbb/parallel_for.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/paths.h"
#include "nodes/appearance/face_appearance.h"
#include "nodes/dataset/dataset.h"
#include "nodes/detection/face_detector.h"
#include "nodes/eyes/eyelid.h"
#include "nodes/eyes/mouth_shape.h"
#include "nodes/face_model/face_model.h"
#include "nodes/fitting/expression_synthesis.h"
#include "nodes/fitting/fit_cache.h"
#include "nodes/training/dde_trainer.h"
#include "nodes/training/dlib_peer.h"
#include "nodes/training/landmark_trainer_2d.h"
#include "nodes/training/training_synthesis.h"
#include "nodes/training/training_config_reader.h"
#include "tools/dde/args.h"
#include "tools/dde/reference_compare.h"
#include "tools/dde/command.h"
#include "tools/dde/teacher_labels.h"

namespace {

namespace fs = std::filesystem;
using namespace dde;

regression::Points2d toPoints(const dataset::Landmarks& landmarks) { return landmarks; }

// "[train] WHAT: done/total" on stderr every `every` items and at the last, on one line that
// rewrites itself on a terminal, a line each elsewhere (logs).
class Progress {
 public:
  Progress(std::string what, std::size_t total, std::size_t every)
      : what_(std::move(what)), total_(total), every_(every), tty_(isatty(2)) {}
  void done(std::size_t count) const {
    if (count % every_ != 0 && count != total_) return;
    std::fprintf(stderr, "%s[train] %s: %zu/%zu%s", tty_ ? "\r" : "", what_.c_str(), count, total_,
                 tty_ && count < total_ ? "" : "\n");
  }

 private:
  std::string what_;
  std::size_t total_, every_;
  bool tty_;
};

// The train and validation splits of the labelled faces (--faces, default $DDE_DATA_DIR/faces).
struct LabelledSplits {
  std::vector<dataset::LabelledFace> train, validation;
};
LabelledSplits loadSplits(const cli::ArgParser& parser) {
  const fs::path facesDir = parser.has("faces") ? fs::path(parser.get("faces")) : dataDir() / "faces";
  auto load = dataset::loadFolder(facesDir);
  for (const auto& error : load.errors) std::cerr << "dde train: skipping " << error << "\n";
  LabelledSplits splits{dataset::select(load.faces, dataset::Split::Train),
                        dataset::select(load.faces, dataset::Split::Validation)};
  if (splits.train.size() < 2) throw std::runtime_error("fewer than two training faces in " + facesDir.string());
  return splits;
}

// --max-faces and --no-synthesis, for studies of the training data (tools/data_study.sh).
void applyDataStudyOptions(const cli::ArgParser& parser, int& maxFaces, regression::SynthesisCounts& copies) {
  if (parser.has("max-faces")) maxFaces = static_cast<int>(parser.integer("max-faces", 1, INT_MAX));
  if (parser.has("no-synthesis")) copies = {};
}

void applyThreads(const cli::ArgParser& parser, int& threads) {
  if (parser.has("threads")) threads = static_cast<int>(parser.integer("threads", 1, INT_MAX));
}

// The photos of a fit cache as fitted (gray, flipped for mirrored fits), with a progress line.
std::vector<cv::Mat> fittedImages(const fitting::FitCache& fits, const std::string& cacheName) {
  std::vector<cv::Mat> images;
  const Progress progress("reading images", fits.faces.size(), 200);
  for (std::size_t i = 0; i < fits.faces.size(); ++i) {
    images.push_back(fitting::fittedImage(fits.faces[i], cacheName));
    progress.done(i + 1);
  }
  return images;
}

// The fit cache of the train split only (a validation face in it is an error).
fitting::FitCache trainFits(const std::string& file) {
  fitting::FitCache fits = fitting::loadFitCache(file);
  for (const auto& face : fits.faces)
    if (dataset::splitOf(face.name) != dataset::Split::Train)
      throw std::runtime_error(file + ": face " + face.name +
                               " is in the validation split; fit the train split only (dde fit --split train)");
  return fits;
}

// Teacher-labelled frames of the expressive pool (`dde label clips`, then `dde fit`): their
// folders must be training clips of the pool, never a check clip.
void checkTeacherFolders(const std::vector<std::string>& folders, const std::string& source, const std::string& poolFile) {
  const auto pool = teacher::readSettings(poolFile);
  std::set<std::string> train;
  for (const auto& clip : pool.train) train.insert(teacher::clipKey(clip));
  for (const auto& folder : folders)
    if (!train.count(folder))
      throw std::runtime_error(source + ": the folder " + folder + " is not a training clip of " + poolFile +
                               " (check clips and other material are never trained on)");
}

std::string folderOf(const std::string& name) { return fs::path(name).parent_path().generic_string(); }

int trainDde(const cli::ArgParser& parser) {
  auto config = regression::loadDdeTrainingConfig(parser.get("config"));
  applyThreads(parser, config.regressor.threads);
  applyDataStudyOptions(parser, config.maxFaces, config.copies);
  if (parser.has("no-synthesis")) config.synthesizedExpressions = 0;
  const fs::path out = parser.has("out") ? parser.get("out") : "models/dde.bin";
  const auto start = std::chrono::steady_clock::now();
  const std::string faceModelPath = parser.get("face-model");
  const face::FaceModel model =
      face::FaceModel::load(faceModelPath.empty() ? face::defaultModelPath() : fs::path(faceModelPath));
  fitting::FitCache fits = trainFits(parser.get("fits"));
  if (config.maxFaces > 0 && static_cast<int>(fits.faces.size()) > config.maxFaces) fits.faces.resize(config.maxFaces);

  std::vector<cv::Mat> images = fittedImages(fits, parser.get("fits"));
  const std::size_t fitted = fits.faces.size();

  if (config.synthesizedExpressions > 0) {
    // Expression transfer: copies of every fitted face with a random smile and/or brows.
    const std::size_t originals = fits.faces.size();
    const int copies = config.synthesizedExpressions;
    std::vector<fitting::SynthesizedFace> made(originals * copies);
    tbb::parallel_for(std::size_t{0}, made.size(), [&](std::size_t n) {
      const std::size_t i = n / copies;
      std::mt19937 random(static_cast<std::uint32_t>(config.synthesisSeed * 1000003u + n));
      const Eigen::VectorXd target = fitting::randomExpression(model, fits.faces[i].expression, random,
                                                               {config.synthesizeSmiles, config.synthesizeBrows});
      made[n] = fitting::transferExpression(model, fits.faces[i], images[i], target, static_cast<int>(n % copies) + 1);
    });
    if (parser.has("synthesis-sheet")) {
      std::vector<const fitting::FittedFace*> shown;
      std::vector<cv::Mat> shownImages;
      std::vector<fitting::SynthesizedFace> shownCopies;
      for (std::size_t n = 0; n < made.size() && shown.size() < 24; n += std::max<std::size_t>(1, made.size() / 24)) {
        shown.push_back(&fits.faces[n / copies]);
        shownImages.push_back(images[n / copies]);
        shownCopies.push_back(made[n]);
      }
      const std::string sheet = parser.get("synthesis-sheet");
      if (!cv::imwrite(sheet, fitting::synthesisSheet(shown, shownImages, shownCopies)))
        throw std::runtime_error("cannot write the synthesis sheet " + sheet);
      std::fprintf(stderr, "[train] wrote %s\n", sheet.c_str());
    }
    for (auto& copy : made) {
      fits.faces.push_back(std::move(copy.face));
      images.push_back(std::move(copy.image));
    }
    std::fprintf(stderr, "[train] %zu fitted faces + %zu with transferred expressions\n", originals,
                 originals * copies);
  }
  if (config.copies.copiesPerFace() > 0) {
    // Copies of the fitted photos only, not of the transferred expressions appended above.
    auto made = regression::synthesizeCopies(model, std::span(fits.faces).first(fitted), std::span(images).first(fitted),
                                             config.copies);
    for (auto& copy : made) {
      fits.faces.push_back(std::move(copy.face));
      images.push_back(std::move(copy.image));
    }
    std::fprintf(stderr, "[train] + %zu turned, photometric and occluded copies of the fitted faces\n", fitted * config.copies.copiesPerFace());
  }

  if (parser.has("teacher-fits")) {
    // After the synthesis: the copies are of the labelled photos only.
    const fitting::FitCache teacherFits = fitting::loadFitCache(parser.get("teacher-fits"));
    std::vector<std::string> folders;
    for (const auto& face : teacherFits.faces) folders.push_back(folderOf(face.name));
    checkTeacherFolders(folders, parser.get("teacher-fits"), parser.get("teacher-pool"));
    const auto teacherImages = fittedImages(teacherFits, parser.get("teacher-fits"));
    for (std::size_t i = 0; i < teacherFits.faces.size(); ++i) {
      fits.faces.push_back(teacherFits.faces[i]);
      images.push_back(teacherImages[i]);
    }
    std::fprintf(stderr, "[train] + %zu teacher-labelled frames (%s)\n", teacherFits.faces.size(), parser.get("teacher-fits").c_str());
  }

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

// The model works in the landmark-box convention: learn where that box lies relative to each
// detector's box (median centre shift and size ratio), on the unmirrored training faces.
// Viola-Jones searches the gray image it was calibrated on before, YuNet the colour one the
// tracker gives it.
void calibrateDetectors(regression::LandmarkModel2d& model, const std::vector<dataset::LabelledFace>& faces) {
  const detection::ViolaJonesDetector violaJones;
  const detection::YuNetDetector yunet;
  std::vector<std::pair<cv::Rect2d, cv::Rect2d>> violaJonesPairs, yunetPairs;
  const Progress progress("calibrating the detector boxes, faces", faces.size(), 100);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const cv::Mat gray = cv::imread(faces[i].image.string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat colour = cv::imread(faces[i].image.string(), cv::IMREAD_COLOR);
    if (gray.empty() || colour.empty()) throw std::runtime_error("cannot read image " + faces[i].image.string());
    const cv::Rect2d labelBox = regression::boundingBox(faces[i].points);
    if (auto found = detection::bestOverlapping(violaJones.detect(gray), labelBox))
      violaJonesPairs.emplace_back(found->box, labelBox);
    if (auto found = detection::bestOverlapping(yunet.detect(colour), labelBox)) yunetPairs.emplace_back(found->box, labelBox);
    progress.done(i + 1);
  }
  model.violaJonesMapping = regression::DetectorBoxMapping::fit(violaJonesPairs);
  model.yunetMapping = regression::DetectorBoxMapping::fit(yunetPairs);
  for (const auto& [name, m] : {std::pair{"Viola-Jones", model.violaJonesMapping}, {"YuNet", model.yunetMapping}})
    std::fprintf(stderr,
                 "[train] %s box mapping from %d of %zu faces: centre shift (%.3f, %.3f), size ratio (%.3f, %.3f)\n",
                 name, m.samples, faces.size(), m.shiftX, m.shiftY, m.scaleX, m.scaleY);
}

// The faces' gray images and points, then (with `mirror`) every one flipped.
std::vector<regression::LabelledImage> labelledImages(const std::vector<dataset::LabelledFace>& faces, bool mirror) {
  std::vector<regression::LabelledImage> images;
  for (const auto& face : faces) {
    cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error("cannot read image " + face.image.string());
    images.push_back({face.name, gray, toPoints(face.points)});
  }
  const std::size_t originals = images.size();
  if (mirror)
    for (std::size_t i = 0; i < originals; ++i) {
      cv::Mat flipped;
      cv::flip(images[i].gray, flipped, 1);
      images.push_back({faces[i].name + "#mirrored", flipped,
                        toPoints(dataset::mirrorLandmarks(faces[i].points, images[i].gray.cols))});
    }
  return images;
}

// dlib's own ERT trainer on the same faces as the 2D regressor (train split, mirrored, each
// face's landmark box): the peer `dde eval --dlib-trained` measures beside ours.
int trainDlibErt(const cli::ArgParser& parser) {
  regression::TrainingConfigReader reader(parser.get("config"));
  const YAML::Node& root = reader.root();
  reader.onlyKeys(root, "(top level)", {"model", "trainer", "training"});
  regression::DlibTrainerConfig config;
  const auto trainer = root["trainer"];
  reader.onlyKeys(trainer, "trainer", {"cascade_depth", "tree_depth", "trees_per_level", "nu", "oversampling",
                                       "feature_pool_size", "lambda", "test_splits", "feature_pool_padding", "threads"});
  reader.read(trainer, "trainer", "cascade_depth", config.cascadeDepth, 1, 100);
  reader.read(trainer, "trainer", "tree_depth", config.treeDepth, 1, 12);
  reader.read(trainer, "trainer", "trees_per_level", config.treesPerLevel, 1, 100000);
  reader.read(trainer, "trainer", "nu", config.nu, 1e-4, 1);
  reader.read(trainer, "trainer", "oversampling", config.oversampling, 1, 1000);
  reader.read(trainer, "trainer", "feature_pool_size", config.featurePoolSize, 2, 100000);
  reader.read(trainer, "trainer", "lambda", config.lambda, 1e-6, 100);
  reader.read(trainer, "trainer", "test_splits", config.testSplits, 1, 1000);
  reader.read(trainer, "trainer", "feature_pool_padding", config.featurePoolPadding, 0, 10);
  reader.read(trainer, "trainer", "threads", config.threads, 1, 256);
  applyThreads(parser, config.threads);
  bool mirror = true;
  const auto training = root["training"];
  reader.onlyKeys(training, "training", {"mirror"});
  reader.read(training, "training", "mirror", mirror, 0, 1);
  if (!regression::DlibLandmarkPeer::available())
    throw std::runtime_error(parser.get("config") + ": this build has no dlib (install libdlib-dev, then rebuild)");

  const fs::path facesDir = parser.has("faces") ? fs::path(parser.get("faces")) : dataDir() / "faces";
  const fs::path out = parser.has("out") ? parser.get("out") : "build/dlib_ert.dat";
  const auto start = std::chrono::steady_clock::now();
  auto load = dataset::loadFolder(facesDir);
  for (const auto& error : load.errors) std::cerr << "dde train: skipping " << error << "\n";
  const auto faces = dataset::select(load.faces, dataset::Split::Train);
  if (faces.size() < 2) throw std::runtime_error("fewer than two training faces in " + facesDir.string());
  std::vector<regression::DlibTrainingFace> trainingFaces;
  for (auto& image : labelledImages(faces, mirror))
    trainingFaces.push_back({image.gray, regression::boundingBox(image.points), image.points});
  std::cerr << "[train] dlib's ERT trainer on " << faces.size() << " training faces from " << facesDir.string()
            << (mirror ? " (+ mirrored)" : "") << ", their landmark boxes\n";
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  regression::trainDlibPredictor(trainingFaces, config, out);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s: %zu images, %d cascade levels x %d trees, %.1f MB, %.0f s\n", out.string().c_str(),
              trainingFaces.size(), config.cascadeDepth, config.treesPerLevel,
              static_cast<double>(fs::file_size(out)) / 1e6, seconds);
  return 0;
}

int trainLandmarks2d(const cli::ArgParser& parser) {
  auto config = regression::loadLandmarkTrainingConfig(parser.get("config"));
  applyThreads(parser, config.regressor.threads);
  applyDataStudyOptions(parser, config.maxImages, config.synthesis);
  const fs::path facesDir = parser.has("faces") ? fs::path(parser.get("faces")) : dataDir() / "faces";
  const fs::path out = parser.has("out") ? parser.get("out") : "models/cpr2d.bin";
  const auto start = std::chrono::steady_clock::now();

  auto load = dataset::loadFolder(facesDir);
  for (const auto& error : load.errors) std::cerr << "dde train: skipping " << error << "\n";
  auto faces = dataset::select(load.faces, dataset::Split::Train);
  if (config.maxImages > 0 && static_cast<int>(faces.size()) > config.maxImages) faces.resize(config.maxImages);
  if (faces.size() < 2) throw std::runtime_error("fewer than two training faces in " + facesDir.string());
  if (parser.has("calibrate-only")) {
    auto model = regression::LandmarkModel2d::load(out);
    calibrateDetectors(model, faces);
    model.save(out);
    std::printf("calibrated the detector box mappings of %s on %zu faces\n", out.string().c_str(), faces.size());
    return 0;
  }

  auto images = labelledImages(faces, config.mirror);
  std::cerr << "[train] " << faces.size() << " training faces from " << facesDir.string()
            << (config.mirror ? " (+ mirrored)" : "") << "\n";
  if (config.synthesis.copiesPerFace() > 0) {
    // The copies come from the fitted photos (the same train split, photos and mirrors).
    fitting::FitCache fits = trainFits(parser.get("fits"));
    std::set<std::string> chosen;
    for (const auto& face : faces) chosen.insert(face.name);
    std::erase_if(fits.faces, [&](const fitting::FittedFace& f) { return !chosen.count(f.name) || (f.mirrored && !config.mirror); });
    const std::string faceModelPath = parser.get("face-model");
    const face::FaceModel model =
        face::FaceModel::load(faceModelPath.empty() ? face::defaultModelPath() : fs::path(faceModelPath));
    const auto made = regression::synthesizeCopies(model, fits.faces, fittedImages(fits, parser.get("fits")), config.synthesis);
    for (const auto& copy : made) images.push_back({copy.face.name, copy.image, toPoints(copy.face.points)});
    std::cerr << "[train] + " << made.size() << " turned, photometric and occluded copies of " << fits.faces.size()
              << " fitted faces (" << parser.get("fits") << ")\n";
  }

  if (parser.has("teacher")) {
    auto teacherLoad = dataset::loadFolder(parser.get("teacher"));
    for (const auto& error : teacherLoad.errors) std::cerr << "dde train: skipping " << error << "\n";
    std::vector<std::string> folders;
    for (const auto& face : teacherLoad.faces) folders.push_back(folderOf(face.name));
    checkTeacherFolders(folders, parser.get("teacher"), parser.get("teacher-pool"));
    const auto teacherImages = labelledImages(teacherLoad.faces, config.mirror);
    images.insert(images.end(), teacherImages.begin(), teacherImages.end());
    std::cerr << "[train] + " << teacherImages.size() << " teacher-labelled frames and mirrors (" << parser.get("teacher") << ")\n";
  }

  const fs::path checkpoint = out.string() + ".checkpoint";
  regression::LandmarkTrainer2d trainer(config);
  auto model = trainer.train(images, checkpoint);

  if (config.calibrateDetector) calibrateDetectors(model, faces);
  model.save(out);
  std::error_code ignored;
  fs::remove(checkpoint, ignored);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s: %zu images, %d stages, %.1f MB, %.0f s\n", out.string().c_str(), images.size(),
              static_cast<int>(model.regressor.stages.size()), static_cast<double>(fs::file_size(out)) / 1e6, seconds);
  return 0;
}

// The `crops` section of an eyelid or mouth-shape configuration.
eyes::EyelidTrainingConfig readCrops(regression::TrainingConfigReader& reader) {
  eyes::EyelidTrainingConfig config;
  const auto crops = reader.root()["crops"];
  reader.onlyKeys(crops, "crops", {"jitters", "jitter_sigma", "ridge", "seed"});
  reader.read(crops, "crops", "jitters", config.jitters, 1, 100);
  reader.read(crops, "crops", "jitter_sigma", config.jitterSigma, 0, 0.3);
  reader.read(crops, "crops", "ridge", config.ridge, 0, 100);
  reader.read(crops, "crops", "seed", config.seed, 0, 4e9);
  return config;
}

eyes::EyelidTrainingConfig loadEyelidConfig(const fs::path& file) {
  regression::TrainingConfigReader reader(file);
  reader.onlyKeys(reader.root(), "(top level)", {"model", "crops"});
  return readCrops(reader);
}

// The teacher-labelled frames of the pool's training clips (--teacher, default
// build/teacher/frames): they hold the open mouths and narrowed eyes the photos lack.
std::vector<dataset::LabelledFace> loadTeacherFrames(const cli::ArgParser& parser) {
  const fs::path dir = parser.has("teacher") ? fs::path(parser.get("teacher")) : fs::path("build/teacher/frames");
  auto load = dataset::loadFolder(dir);
  for (const auto& error : load.errors) std::cerr << "dde train: skipping " << error << "\n";
  std::vector<std::string> folders;
  for (const auto& face : load.faces) folders.push_back(folderOf(face.name));
  checkTeacherFolders(folders, dir.string(), parser.get("teacher-pool"));
  return load.faces;
}

// Both eyes of each face, `jitters` crops each, read with a progress line. A face's number
// (which half of the reading's line it is in) is FIRSTFACE + its index, or + its folder's index
// with byFolder (a clip's frames show one person: they stay in one half).
std::vector<eyes::EyelidSample> eyelidSamples(const std::vector<dataset::LabelledFace>& faces, int jitters,
                                              double jitterSigma, std::uint32_t seed, const char* what,
                                              std::uint32_t firstFace = 0, bool byFolder = false) {
  std::mt19937 random(seed);
  std::vector<eyes::EyelidSample> samples;
  std::map<std::string, std::uint32_t> folders;
  const Progress progress(std::string(what) + " eyes, faces", faces.size(), 100);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    cv::Mat gray = cv::imread(faces[i].image.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error("cannot read image " + faces[i].image.string());
    const auto index = byFolder ? folders.emplace(folderOf(faces[i].name), folders.size()).first->second
                                : static_cast<std::uint32_t>(i);
    eyes::addEyelidSamples(gray, faces[i].points.transpose(), firstFace + index, jitters, jitterSigma, random, samples);
    progress.done(i + 1);
  }
  return samples;
}

int trainEyelids(const cli::ArgParser& parser) {
  const auto config = loadEyelidConfig(parser.get("config"));
  const fs::path out = parser.has("out") ? parser.get("out") : "models/eyelids.bin";
  const auto start = std::chrono::steady_clock::now();
  const auto [train, validation] = loadSplits(parser);
  const auto teacherFrames = loadTeacherFrames(parser);
  auto samples = eyelidSamples(train, config.jitters, config.jitterSigma, config.seed, "training");
  const auto teacherSamples = eyelidSamples(teacherFrames, config.jitters, config.jitterSigma, config.seed, "teacher",
                                            static_cast<std::uint32_t>(train.size()), true);
  samples.insert(samples.end(), teacherSamples.begin(), teacherSamples.end());
  const eyes::EyelidModel model = eyes::trainEyelidModel(samples, config);
  model.save(out);

  // Validation: the labelled corners, and corners jittered as in training (the tracker's).
  for (const int jitters : {1, 2}) {
    auto held = eyelidSamples(validation, jitters, config.jitterSigma, config.seed + 1, "validation");
    // Two crops per eye, the first at the labelled corners: keep only the jittered one.
    if (jitters == 2) std::erase_if(held, [i = 0](const auto&) mutable { return i++ % 2 == 0; });
    if (held.empty()) continue;
    std::vector<double> predicted, labelled, lowerRead, lowerLabelled;
    double error = 0, closed = 0;
    int closedCount = 0;
    for (const auto& s : held) {
      predicted.push_back(std::max(0.0, model.opening.reading(s.features)));
      labelled.push_back(s.opening);
      lowerRead.push_back(model.lowerLid.valueOf(model.lowerLid.reading(s.features)));
      lowerLabelled.push_back(s.lowerLid);
      error += std::abs(predicted.back() - s.opening);
      if (s.opening < 0.1) closed += predicted.back(), ++closedCount;
    }
    const double n = static_cast<double>(held.size());
    const double closedReading = closedCount ? closed / closedCount : 0.0;
    std::printf("validation (%s corners): %zu eyes, opening: reading mean |error| %.3f, correlation %.3f; "
                "%d eyes nearly closed (< 0.1): read %.3f on average, %.3f through the reading's line; "
                "lower lid: correlation %.3f\n",
                jitters == 1 ? "labelled" : "jittered", held.size(), error / n,
                compare::correlation(predicted, labelled), closedCount, closedReading,
                model.opening.valueOf(closedReading), compare::correlation(lowerRead, lowerLabelled));
  }
  for (const auto& [name, reading] : {std::pair{"opening", &model.opening}, std::pair{"lower lid", &model.lowerLid}})
    std::printf("the %s reading's line (two folds of the training faces): reading = %.3f + %.3f x value\n", name,
                reading->readingOffset, reading->readingSlope);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s: %zu eye crops from %zu photos and %zu teacher frames, %.0f s\n", out.string().c_str(),
              samples.size(), train.size(), teacherFrames.size(), seconds);
  return 0;
}

// Each face and its mirror, read with a progress line.
std::vector<eyes::MouthShapeFace> mouthShapeFaces(const std::vector<dataset::LabelledFace>& faces, const char* what) {
  std::vector<eyes::MouthShapeFace> out;
  const Progress progress(std::string(what) + " mouths, faces", faces.size(), 200);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    cv::Mat gray = cv::imread(faces[i].image.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error("cannot read image " + faces[i].image.string());
    cv::Mat flipped;
    cv::flip(gray, flipped, 1);
    out.push_back({gray, eyes::mouthLandmarks(faces[i].points.transpose())});
    out.push_back({flipped, eyes::mouthLandmarks(dataset::mirrorLandmarks(faces[i].points, gray.cols).transpose())});
    progress.done(i + 1);
  }
  return out;
}

int trainMouthShape(const cli::ArgParser& parser) {
  regression::TrainingConfigReader reader(parser.get("config"));
  const YAML::Node& root = reader.root();
  reader.onlyKeys(root, "(top level)", {"model", "crop", "crops", "components"});
  const eyes::EyelidTrainingConfig crops = readCrops(reader);
  eyes::MouthShapeTrainingConfig config;
  config.jitters = crops.jitters, config.jitterSigma = crops.jitterSigma, config.ridge = crops.ridge, config.seed = crops.seed;
  const auto crop = root["crop"];
  reader.onlyKeys(crop, "crop", {"pixels", "cell"});
  reader.read(crop, "crop", "pixels", config.pixels, 8, 64);
  reader.read(crop, "crop", "cell", config.cell, 2, 16);
  const auto components = root["components"];
  reader.onlyKeys(components, "components", {"variance", "crop_stages", "point_stages", "patch"});
  reader.read(components, "components", "variance", config.variance, 0.5, 1);
  reader.read(components, "components", "crop_stages", config.cropStages, 1, 5);
  reader.read(components, "components", "point_stages", config.pointStages, 0, 5);
  reader.read(components, "components", "patch", config.patch, 0.05, 1);
  const fs::path out = parser.has("out") ? parser.get("out") : "models/mouth_shape.bin";
  const auto start = std::chrono::steady_clock::now();
  const auto [train, validation] = loadSplits(parser);
  const auto teacherFrames = loadTeacherFrames(parser);
  auto faces = mouthShapeFaces(train, "training");
  const auto teacherFaces = mouthShapeFaces(teacherFrames, "teacher");
  faces.insert(faces.end(), teacherFaces.begin(), teacherFaces.end());
  const eyes::MouthShapeModel model = eyes::trainMouthShapeModel(faces, config);
  model.save(out);

  // Validation photos, corners jittered as in training: the mean point error over the outer
  // eye-corner distance, of the reading and of the mean shape at the same corners.
  std::mt19937 random(config.seed + 1);
  std::normal_distribution<double> normal(0.0, 1.0);
  double readError = 0, meanError = 0, innerRead = 0, innerMean = 0;
  int read = 0;
  for (const auto& face : validation) {
    const cv::Mat gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error("cannot read image " + face.image.string());
    const Eigen::Matrix2Xd points = face.points.transpose();
    const eyes::MouthPoints labelled = eyes::mouthLandmarks(points);
    const double width = (labelled.col(6) - labelled.col(0)).norm(), eyes = dataset::interOcularDistance(face.points);
    eyes::MouthPoints placed = labelled;
    placed.col(0) += config.jitterSigma * width * Eigen::Vector2d(normal(random), normal(random));
    placed.col(6) += config.jitterSigma * width * Eigen::Vector2d(normal(random), normal(random));
    const auto reading = model.read(gray, placed);
    if (!reading || !(eyes > 0)) continue;
    const eyes::MouthPoints meanShape = eyes::fromCornerFrame(model.stages.front().mean, placed.col(0), placed.col(6));
    const Eigen::ArrayXd r = (*reading - labelled).colwise().norm().transpose().array() / eyes,
                         m = (meanShape - labelled).colwise().norm().transpose().array() / eyes;
    readError += r.mean(), meanError += m.mean(), innerRead += r.tail(8).mean(), innerMean += m.tail(8).mean();
    ++read;
  }
  if (read > 0)
    std::printf("validation (%d photos, jittered corners): mouth point error %.2f%% (inner lips %.2f%%) of the eye-corner "
                "distance; the mean shape at the same corners %.2f%% (%.2f%%)\n",
                read, 100 * readError / read, 100 * innerRead / read, 100 * meanError / read, 100 * innerMean / read);
  for (const auto& stage : model.stages)
    std::printf("%s stage: %d components\n", stage.atPoints ? "point" : "crop", static_cast<int>(stage.basis.cols()));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s: %zu mouths (%zu photos and %zu teacher frames, each with its mirror), %d placements each, "
              "%.0f s\n",
              out.string().c_str(), faces.size(), train.size(), teacherFrames.size(), config.jitters, seconds);
  return 0;
}

appearance::FaceAppearanceConfig loadAppearanceConfig(const fs::path& file) {
  regression::TrainingConfigReader reader(file);
  const YAML::Node& root = reader.root();
  reader.onlyKeys(root, "(top level)", {"model", "crops"});
  appearance::FaceAppearanceConfig config;
  const auto crops = root["crops"];
  reader.onlyKeys(crops, "crops", {"faces", "background", "slid", "covered", "jitter", "l2", "iterations", "seed"});
  reader.read(crops, "crops", "faces", config.faces, 1, 100);
  reader.read(crops, "crops", "background", config.background, 0, 100);
  reader.read(crops, "crops", "slid", config.slid, 0, 100);
  reader.read(crops, "crops", "covered", config.covered, 0, 100);
  reader.read(crops, "crops", "jitter", config.jitter, 0, 0.3);
  reader.read(crops, "crops", "l2", config.l2, 0, 100);
  reader.read(crops, "crops", "iterations", config.iterations, 1, 100);
  reader.read(crops, "crops", "seed", config.seed, 0, 4e9);
  return config;
}

// Face and non-face crops of each face and its mirror, read with a progress line.
std::vector<appearance::FaceSample> appearanceSamples(const std::vector<dataset::LabelledFace>& faces,
                                                      const Eigen::Matrix2Xd& meanShape,
                                                      const appearance::FaceAppearanceConfig& config,
                                                      std::uint32_t seed, const char* what) {
  std::mt19937 random(seed);
  std::vector<appearance::FaceSample> samples;
  std::vector<cv::Mat> patches;  // backgrounds of the photos so far, to cover faces with
  const Progress progress(std::string(what) + " crops, faces", faces.size(), 100);
  for (std::size_t i = 0; i < faces.size(); ++i) {
    cv::Mat gray = cv::imread(faces[i].image.string(), cv::IMREAD_GRAYSCALE);
    if (gray.empty()) throw std::runtime_error("cannot read image " + faces[i].image.string());
    cv::Mat flipped;
    cv::flip(gray, flipped, 1);
    const Eigen::Matrix2Xd points = faces[i].points.transpose();
    const Eigen::Matrix2Xd mirrored = dataset::mirrorLandmarks(faces[i].points, gray.cols).transpose();
    for (const auto& [image, landmarks] : {std::pair{gray, points}, std::pair{flipped, mirrored}})
      appearance::addFaceSamples(image, landmarks, meanShape, patches, config, random, samples);
    if (cv::Mat patch = appearance::backgroundPatch(gray, points, random); !patch.empty()) patches.push_back(patch);
    progress.done(i + 1);
  }
  return samples;
}

int trainAppearance(const cli::ArgParser& parser) {
  const auto config = loadAppearanceConfig(parser.get("config"));
  const fs::path out = parser.has("out") ? parser.get("out") : "models/appearance.bin";
  const auto start = std::chrono::steady_clock::now();
  const auto [train, validation] = loadSplits(parser);
  std::vector<Eigen::Matrix2Xd> shapes;
  for (const auto& face : train) shapes.push_back(face.points.transpose());
  const Eigen::Matrix2Xd meanShape = appearance::meanFaceShape(shapes);
  const auto samples = appearanceSamples(train, meanShape, config, config.seed, "training");
  const auto model = appearance::trainFaceAppearance(samples, meanShape, config);
  model.save(out);

  // Validation: the share of each kind of crop on the right side of 0.5.
  const auto held = appearanceSamples(validation, meanShape, config, config.seed + 1, "validation");
  const char* names[appearance::kCropKinds] = {"faces", "background", "slid off", "covered"};
  std::array<int, appearance::kCropKinds> total{}, right{};
  std::array<std::vector<double>, appearance::kCropKinds> scores;
  for (const auto& s : held) {
    const auto kind = static_cast<int>(s.kind);
    const double p = model.probability(s.features);
    ++total[kind];
    right[kind] += (p >= 0.5) == (s.kind == appearance::CropKind::Face);
    scores[kind].push_back(p);
  }
  std::printf("validation (%zu faces, mirrored too): confidence >= 0.5 on faces, < 0.5 on the rest\n", validation.size());
  for (int kind = 0; kind < appearance::kCropKinds; ++kind) {
    if (total[kind] == 0) continue;
    auto& v = scores[kind];
    std::sort(v.begin(), v.end());
    std::printf("  %-10s %5d crops, %5.1f%% right, confidence p10 %.3f, median %.3f, p90 %.3f\n", names[kind],
                total[kind], 100.0 * right[kind] / total[kind], v[v.size() / 10], v[v.size() / 2], v[v.size() * 9 / 10]);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("trained %s: %zu crops from %zu faces, %.0f s\n", out.string().c_str(), samples.size(), train.size(),
              seconds);
  return 0;
}

int runTrain(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde train",
                        "Train a regressor on the train split of the labelled faces and write the model file. "
                        "The configuration's `model:` key says which: landmarks2d (default; the 2D first-frame "
                        "regressor, from the labelled faces, mirrored as configured) or dde (the DDE shape-vector "
                        "regressor, from the fit cache of `dde fit`) or eyelids (the eyelid reader behind eyeBlink and "
                        "eyeSquint, from the labelled faces and the teacher frames) or mouth_shape (the mouth-shape reader post-processing fits, from the labelled faces and the teacher frames) or appearance (the face check behind each track's confidence, from the labelled faces) or dlib-ert "
                        "(dlib's own ERT trainer on the 2D regressor's faces, the peer of `dde eval --dlib-trained`). The regressors write a checkpoint OUT.checkpoint after every stage "
                        "and resume from it when rerun with the same configuration.");
  parser.option("config", "FILE", "training configuration (YAML): models/cpr2d.yaml, models/dde.yaml, models/eyelids.yaml, "
                "models/mouth_shape.yaml or models/appearance.yaml",
                "models/cpr2d.yaml");
  parser.option("out", "FILE", "model file to write (default: models/cpr2d.bin, models/dde.bin, models/eyelids.bin, "
                "models/mouth_shape.bin, models/appearance.bin or build/dlib_ert.dat)");
  parser.option("faces", "DIR", "labelled faces, all but dde (default: $DDE_DATA_DIR/faces)");
  parser.option("fits", "CACHE", "fit cache of the train split (from `dde fit`): dde, and landmarks2d with synthesis", "build/train.ddefit");
  parser.option("face-model", "FILE", "face model, dde and landmarks2d with synthesis (default: the one `dde model build` wrote)", "");
  parser.option("synthesis-sheet", "IMAGE", "dde with synthesis: write a contact sheet of photos beside their copies (.png or .jpg)");
  parser.option("threads", "N", "worker threads (overrides regressor.threads)");
  parser.option("max-faces", "N", "landmarks2d and dde: train on the first N faces only (overrides training.max_images, "
                "pairs.max_faces; dde counts a photo and its mirror as 2)");
  parser.option("teacher-fits", "CACHE", "dde: also train on these teacher-labelled frames (dde label clips, then dde fit "
                "--split all --one-identity-per-folder)");
  parser.option("teacher", "DIR", "landmarks2d, mouth_shape, eyelids: also train on these teacher-labelled frames "
                "(dde label clips; landmarks2d and mouth_shape with their mirrors; mouth_shape and eyelids: default "
                "build/teacher/frames)");
  parser.option("teacher-pool", "FILE", "the pool whose training clips alone --teacher and --teacher-fits may hold", "models/teacher.yaml");
  parser.flag("no-synthesis", "landmarks2d and dde: leave out the configuration's synthesized training faces");
  parser.flag("calibrate-only", "landmarks2d: only re-learn the detector box mappings of the model in --out, on the train split");
  if (auto status = parser.parse(args)) return *status;
  const std::string kind = regression::TrainingConfigReader(parser.get("config")).modelKind();
  if (kind == "dde") return trainDde(parser);
  if (kind == "landmarks2d") return trainLandmarks2d(parser);
  if (kind == "eyelids") return trainEyelids(parser);
  if (kind == "mouth_shape") return trainMouthShape(parser);
  if (kind == "appearance") return trainAppearance(parser);
  if (kind == "dlib-ert") return trainDlibErt(parser);
  throw std::runtime_error(parser.get("config") + ": model: expected landmarks2d, dde, eyelids, mouth_shape, appearance or dlib-ert, got '" +
                           kind + "'");
}

}  // namespace

DDE_COMMAND(train, "train the 2D landmark, DDE or eyelid regressor, the face check or dlib's peer on the train split", runTrain);
