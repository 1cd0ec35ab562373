// `dde eval`: landmark accuracy on labelled faces of the 2D regressor and, with --dde, of the
// DDE regressor on the tracker's first-frame path (2D landmarks → shape-vector fit →
// DDE regression, paper §4.2), side by side with dlib's ERT predictor given the same boxes
// (and, as dlib's fair variant, its own HOG detector's boxes, the convention its model was
// trained with); with --dlib-trained, also dlib's trainer on our own train split, the same
// faces our regressors learn from.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "framework/progress.h"
#include "nodes/dataset/dataset.h"
#include "nodes/detection/face_detector.h"
#include "nodes/face_model/face_model.h"
#include "nodes/fitting/fitting.h"
#include "nodes/regression/dde_regressor.h"
#include "nodes/training/dlib_peer.h"
#include "nodes/training/landmark_metrics.h"
#include "nodes/regression/landmark_model_2d.h"
#include "nodes/eyes/mouth_shape.h"
#include "tools/dde/args.h"
#include "tools/dde/command.h"
#include "tools/dde/teacher_labels.h"

namespace {

namespace fs = std::filesystem;
using namespace dde;
using Clock = std::chrono::steady_clock;

struct MethodResult {
  std::string label;
  std::vector<std::optional<double>> errors;
  double seconds = 0;
  int runs = 0;
  std::vector<dataset::Landmarks> predicted, truth;  // the faces with a prediction

  void add(const regression::Points2d& prediction, const regression::Points2d& labelled) {
    errors.push_back(regression::normalisedMeanError(prediction, labelled));
    predicted.push_back(prediction);
    truth.push_back(labelled);
  }
};

// The option's value, or its declared default; −1 when it has neither.
int parseCount(const cli::ArgParser& parser, const std::string& name) {
  if (!parser.has(name) && parser.get(name).empty()) return -1;
  return static_cast<int>(parser.integer(name, 1, INT_MAX));
}

void printRow(const MethodResult& method) {
  const auto s = regression::summariseErrors(method.errors);
  std::printf("%-34s %5d/%-5d %8.2f%% %9.2f%% %9.4f %10.2f%% %8.2f\n", method.label.c_str(), s.detected, s.faces,
              100 * s.meanNme, 100 * s.medianNme, s.auc, 100 * s.failureRate,
              method.runs ? 1000 * method.seconds / method.runs : 0.0);
}

int runEval(const std::vector<std::string>& args) {
  cli::ArgParser parser("dde eval",
                        "Predict the 68 landmarks of every DIR/NAME.jpg with a DIR/NAME.pts, write them to "
                        "PRED_DIR/NAME.pts and print faces, detected, mean and median NME (mean point error / "
                        "outer-eye-corner distance, points 36-45), AUC and failure rate at NME 0.08, for this "
                        "regressor and dlib's ERT given the same boxes. Undetected faces count as failures.");
  parser.option("images", "DIR", "labelled faces (NAME.jpg + NAME.pts, searched recursively)");
  parser.option("out", "PRED_DIR", "where the predicted NAME.pts files go");
  parser.option("box", "landmarks|detect",
                "starting box: the labelled landmarks' bounding box, or the detection overlapping it most "
                "(a face counts as found at IoU >= 0.3; detect also prints the detector's recall and cost)",
                "landmarks");
  parser.option("detector", "yunet|viola-jones", "the detector of --box detect", "yunet");
  parser.option("model", "FILE", "2D landmark model", "models/cpr2d.bin");
  parser.option("split", "validation|train|all", "which faces of DIR (the project's fixed split)", "all");
  parser.option("guesses", "N", "initial guesses per face (default: the model's)");
  parser.option("stages", "N", "run only the first N stages (default: all)");
  parser.option("passes", "N",
                "regressions per face; each pass after the first starts from the bounding box of the "
                "previous prediction (default: 1 with --box landmarks, 2 with --box detect)");
  parser.option("dde", "FILE",
                "also evaluate this DDE regressor (models/dde.bin): the 2D landmarks are fitted with a shape "
                "vector (mean identity; focal length 10 face sizes, the median of the training fits) and "
                "regressed from there; its predictions are the ones written to PRED_DIR");
  parser.option("mouth-shape", "FILE",
                "with --dde: also evaluate the DDE regressor's landmarks with the mouth (48-67) read by this "
                "mouth-shape reader at their corners, as post-processing reads it (models/mouth_shape.bin)");
  parser.option("dde-passes", "N",
                "DDE regressions per face, each starting from the previous one (measured: more passes are "
                "less accurate on photos, models/dde.md)", "1");
  parser.option("dde-guesses", "N", "DDE guesses K (default: the DDE model's)");
  parser.option("dde-stages", "N", "run only the first N stages of the DDE regressor (default: all)");
  parser.option("face-model", "FILE", "face model for --dde (default: the one `dde model build` wrote)", "");
  parser.flag("no-dlib", "skip the dlib peer");
  parser.option("dlib-trained", "FILE",
                "also evaluate a dlib predictor trained by dlib's own trainer on the project's train split "
                "(`dde train --config models/dlib_ert.yaml` writes build/dlib_ert.dat), given the same boxes");
  if (auto status = parser.parse(args)) return *status;
  if (!parser.has("images") || !parser.has("out")) {
    std::cerr << "dde eval: --images and --out are required\n" << parser.help();
    return 2;
  }
  const std::string boxMode = parser.get("box"), split = parser.get("split");
  if (boxMode != "landmarks" && boxMode != "detect") {
    std::cerr << "dde eval: --box: expected 'landmarks' or 'detect', got '" << boxMode << "'\n";
    return 2;
  }
  if (split != "validation" && split != "train" && split != "all") {
    std::cerr << "dde eval: --split: expected 'validation', 'train' or 'all', got '" << split << "'\n";
    return 2;
  }
  const auto detectorKind = detection::detectorKind(parser.get("detector"));
  if (!detectorKind) {
    std::cerr << "dde eval: --detector: expected 'yunet' or 'viola-jones', got '" << parser.get("detector") << "'\n";
    return 2;
  }
  const int guesses = parseCount(parser, "guesses"), stages = parseCount(parser, "stages");
  const int ddeGuesses = parseCount(parser, "dde-guesses"), ddeStages = parseCount(parser, "dde-stages");
  const bool detect = boxMode == "detect";
  const int passes = parser.has("passes") ? parseCount(parser, "passes") : (detect ? 2 : 1);
  if (passes > 1 && stages > 0) {
    std::cerr << "dde eval: --stages and several --passes do not combine\n";
    return 2;
  }

  const auto model = regression::LandmarkModel2d::load(parser.get("model"));
  if (model.landmarkCount() != dataset::kLandmarkCount)
    throw std::runtime_error("model " + parser.get("model") + " predicts " + std::to_string(model.landmarkCount()) +
                             " points, expected 68");
  const regression::DetectorBoxMapping& mapping =
      *detectorKind == detection::DetectorKind::YuNet ? model.yunetMapping : model.violaJonesMapping;
  if (detect && !mapping.calibrated)
    std::cerr << "dde eval: warning: the model has no " << parser.get("detector") << " box mapping; using raw detections\n";
  // The DDE regressor on the tracker's first-frame path (optional).
  std::optional<face::FaceModel> faceModel;
  std::optional<regression::DdeModel> ddeModel;
  std::optional<fitting::Fitter> fitter;
  std::shared_ptr<const face::LandmarkEvaluator> meanUser;
  const int ddePasses = parseCount(parser, "dde-passes");
  if (parser.has("dde")) {
    const std::string path = parser.get("face-model");
    faceModel.emplace(face::FaceModel::load(path.empty() ? face::defaultModelPath() : fs::path(path)));
    ddeModel.emplace(regression::DdeModel::load(parser.get("dde"), &*faceModel));
    fitter.emplace(*faceModel);
    meanUser = std::make_shared<face::LandmarkEvaluator>(*faceModel, Eigen::VectorXd::Zero(faceModel->identityCount()));
  }
  std::unique_ptr<detection::FaceDetector> detector;
  if (detect) detector = detection::makeDetector(*detectorKind);
  int foundLoose = 0, foundStrict = 0;  // faces with a detection at IoU >= 0.3 / 0.5
  double detectSeconds = 0;
  std::optional<regression::DlibLandmarkPeer> dlib;
  if (!parser.has("no-dlib")) {
    if (regression::DlibLandmarkPeer::available()) dlib.emplace();
    else std::cerr << "dde eval: dlib is unavailable in this build; no side-by-side figures\n";
  }

  std::optional<regression::DlibLandmarkPeer> dlibTrained;
  if (parser.has("dlib-trained")) {
    if (!regression::DlibLandmarkPeer::available())
      throw std::runtime_error("--dlib-trained: this build has no dlib (install libdlib-dev, then rebuild)");
    if (!fs::exists(parser.get("dlib-trained")))
      throw std::runtime_error("--dlib-trained: " + parser.get("dlib-trained") +
                               " not found (make it with `dde train --config models/dlib_ert.yaml`)");
    dlibTrained.emplace(parser.get("dlib-trained"));
  }

  auto load = dataset::loadFolder(parser.get("images"));
  for (const auto& error : load.errors) std::cerr << "dde eval: skipping " << error << "\n";
  auto faces = load.faces;
  if (split != "all") faces = dataset::select(faces, split == "train" ? dataset::Split::Train : dataset::Split::Validation);
  if (faces.empty()) throw std::runtime_error("no labelled faces in " + parser.get("images") + " (split " + split + ")");

  const fs::path outDir = parser.get("out");
  MethodResult mine{"dde cpr2d", {}, 0, 0};
  MethodResult dde3d{"dde DDE regressor (from cpr2d)", {}, 0, 0};
  MethodResult ddeMouth{"dde DDE + mouth reader", {}, 0, 0};
  std::optional<eyes::MouthShapeModel> mouthShape;
  if (parser.has("mouth-shape")) {
    if (!ddeModel) throw std::runtime_error("dde eval: --mouth-shape reads the mouth at the DDE regressor's corners: give --dde too");
    mouthShape.emplace(eyes::MouthShapeModel::load(parser.get("mouth-shape")));
  }
  MethodResult dlibSame{detect ? std::string("dlib ERT (same ") + parser.get("detector") + " box)"
                               : std::string("dlib ERT (same landmark box)"),
                        {}, 0, 0};
  MethodResult dlibOwn{"dlib ERT (own HOG detector box)", {}, 0, 0};
  MethodResult dlibSameFaces{"dlib ERT trainer, our train split", {}, 0, 0};
  const auto evalStart = Clock::now();
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const auto& face = faces[i];
    const cv::Mat colour = cv::imread(face.image.string(), cv::IMREAD_COLOR);
    if (colour.empty()) throw std::runtime_error("cannot read image " + face.image.string());
    cv::Mat gray;
    cv::cvtColor(colour, gray, cv::COLOR_BGR2GRAY);
    const regression::Points2d truth = face.points;
    const cv::Rect2d labelBox = regression::boundingBox(truth);
    std::optional<cv::Rect2d> box = labelBox, peerBox = labelBox;
    if (detect) {
      const auto begin = Clock::now();
      const std::vector<detection::DetectedFace> found = detector->detect(colour);
      detectSeconds += std::chrono::duration<double>(Clock::now() - begin).count();
      const auto best = detection::bestOverlapping(found, labelBox);
      const double iou = best ? detection::overlap(best->box, labelBox) : 0.0;
      foundLoose += iou >= 0.3;
      foundStrict += iou >= 0.5;
      peerBox = box = std::nullopt;
      if (iou >= 0.3) {
        peerBox = best->box;
        box = mapping.calibrated ? mapping.toLandmarkBox(best->box) : best->box;
      }
    }
    if (box) {
      const auto begin = Clock::now();
      const auto predicted =
          passes > 1 ? model.predictReboxed(gray, *box, passes, guesses) : model.predict(gray, *box, guesses, stages);
      mine.seconds += std::chrono::duration<double>(Clock::now() - begin).count();
      ++mine.runs;
      mine.add(predicted, truth);
      regression::Points2d written = predicted;
      if (ddeModel) {
        const auto ddeBegin = Clock::now();
        const face::Camera camera = regression::stillPhotoCamera(regression::boundingBox(predicted), gray.size());
        const fitting::ShapeFit fit = fitter->fitShape({predicted, camera.principalPoint}, meanUser->identity(), camera.focal);
        tracking::ShapeVector shape{fit.expression, fit.pose, fit.displacement.transpose()};
        regression::DdeModel::Result result;
        for (int pass = 0; pass < ddePasses; ++pass) {
          result = ddeModel->regress(gray, shape, meanUser, camera, ddeGuesses, ddeStages);
          shape = result.shape;
        }
        written = result.landmarks.transpose();
        dde3d.seconds += std::chrono::duration<double>(Clock::now() - ddeBegin).count();
        ++dde3d.runs;
        dde3d.add(written, truth);
        if (mouthShape) {
          const auto mouthBegin = Clock::now();
          regression::Points2d withMouth = written;
          if (const auto read = mouthShape->read(gray, eyes::mouthLandmarks(written.transpose())))
            withMouth.middleRows<20>(48) = read->transpose();
          ddeMouth.seconds += std::chrono::duration<double>(Clock::now() - mouthBegin).count() +
                              std::chrono::duration<double>(mouthBegin - ddeBegin).count();
          ++ddeMouth.runs;
          ddeMouth.add(withMouth, truth);
          written = withMouth;
        }
      }
      const fs::path file = (outDir / (face.name + ".pts")).lexically_normal();
      if (file.lexically_relative(outDir.lexically_normal()).string().starts_with(".."))
        throw std::runtime_error("dde eval: the prediction of " + face.name + " would be written outside --out " +
                                 outDir.string());
      fs::create_directories(file.parent_path());
      dataset::writePts(file, written);
    } else {
      mine.errors.push_back(std::nullopt);
      if (ddeModel) dde3d.errors.push_back(std::nullopt);
      if (mouthShape) ddeMouth.errors.push_back(std::nullopt);
    }
    // A dlib predictor given the same box as ours (none: an undetected face).
    auto peerOnSameBox = [&](const regression::DlibLandmarkPeer& peer, MethodResult& result) {
      if (!peerBox) {
        result.errors.push_back(std::nullopt);
        return;
      }
      const auto begin = Clock::now();
      const auto predicted = peer.predict(gray, *peerBox);
      result.seconds += std::chrono::duration<double>(Clock::now() - begin).count();
      ++result.runs;
      result.add(predicted, truth);
    };
    if (dlibTrained) peerOnSameBox(*dlibTrained, dlibSameFaces);
    if (dlib) {
      peerOnSameBox(*dlib, dlibSame);
      std::vector<detection::DetectedFace> own;
      for (const cv::Rect2d& box : dlib->detect(gray)) own.push_back({box, std::nullopt, 1.0});
      if (auto ownBest = detection::bestOverlapping(own, labelBox)) {
        const cv::Rect2d* ownBox = &ownBest->box;
        const auto begin = Clock::now();
        dlibOwn.add(dlib->predict(gray, *ownBox), truth);
        dlibOwn.seconds += std::chrono::duration<double>(Clock::now() - begin).count();
        ++dlibOwn.runs;
      } else {
        dlibOwn.errors.push_back(std::nullopt);
      }
    }
    if ((i + 1) % 25 == 0 || i + 1 == faces.size()) {
      const double seconds = std::chrono::duration<double>(Clock::now() - evalStart).count();
      std::fprintf(stderr, "\r[eval] %zu/%zu faces, %.1f faces/s, ETA %s ", i + 1, faces.size(), (i + 1) / seconds,
                   formatDuration(seconds / (i + 1) * (faces.size() - i - 1)).c_str());
    }
  }
  std::fprintf(stderr, "\n");

  std::printf("faces: %zu (%s, split %s), box: %s\n", faces.size(), parser.get("images").c_str(), split.c_str(),
              detect ? (parser.get("detector") + " detection overlapping the landmark box most").c_str()
                     : "bounding box of the labelled landmarks");
  if (detect)
    std::printf("detection (%s): recall %.1f%% at IoU >= 0.3 (%d/%zu), %.1f%% at IoU >= 0.5, %.1f ms a photo\n",
                parser.get("detector").c_str(), 100.0 * foundLoose / faces.size(), foundLoose, faces.size(),
                100.0 * foundStrict / faces.size(), 1000 * detectSeconds / faces.size());
  std::printf("%-34s %11s %9s %10s %9s %11s %8s\n", "method", "detected", "mean NME", "median NME", "AUC@0.08",
              "fail@0.08", "ms/face");
  printRow(mine);
  if (ddeModel) printRow(dde3d);
  if (mouthShape) printRow(ddeMouth);
  if (dlibTrained) printRow(dlibSameFaces);
  if (dlib) {
    printRow(dlibSame);
    printRow(dlibOwn);
  }
  std::printf("\nby region, mean point error / outer-eye-corner distance over the detected faces:\n%-34s", "method");
  for (int r = 0; r < teacher::kRegionCount; ++r) std::printf(" %7s", teacher::regionName(static_cast<teacher::Region>(r)));
  std::printf("\n");
  for (const MethodResult* method : {&mine, &dde3d, &ddeMouth, &dlibSameFaces, &dlibSame, &dlibOwn}) {
    if (method->predicted.empty()) continue;
    const auto regions = teacher::regionErrors(method->predicted, method->truth);
    std::printf("%-34s", method->label.c_str());
    for (double e : regions.region) std::printf(" %6.2f%%", 100 * e);
    std::printf("\n");
  }
  if (dlib) {
    std::printf("note: dlib's model was trained on 300-W, which includes these images, so its figures are optimistic;\n"
                "      it expects dlib-HOG-detector boxes, so 'same box' rows are off its convention and the\n"
                "      'own HOG detector' row is its fair variant (mean/median NME over detected faces only).\n");
  }
  return 0;
}

}  // namespace

DDE_COMMAND(eval, "landmark accuracy of the 2D and DDE regressors (and dlib's) on labelled faces", runEval);
