// Per-face time of the 2D landmark regressor (models/cpr2d.bin, or $DDE_CPR2D_MODEL) on
// validation faces with the landmark box, for 1 and the model's default number of guesses,
// and of one frame's DDE regression (models/dde.bin, all K guesses on one core, from a shape
// vector fitted to the labelled landmarks). Reports p50/p99 as counters (microseconds).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
#include "nodes/fitting/fitting.h"
#include "nodes/regression/dde_regressor.h"
#include "nodes/regression/landmark_model_2d.h"

namespace {

using namespace dde;

struct Fixture {
  regression::LandmarkModel2d model;
  std::vector<std::pair<cv::Mat, cv::Rect2d>> faces;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture fx;
    const char* chosen = std::getenv("DDE_CPR2D_MODEL");
    fx.model = regression::LandmarkModel2d::load(chosen ? chosen : DDE_SOURCE_DIR "/models/cpr2d.bin");
    auto faces = dataset::select(dataset::loadFolder(dataDir() / "faces").faces, dataset::Split::Validation);
    faces.resize(std::min<std::size_t>(faces.size(), 50));
    for (const auto& face : faces)
      fx.faces.emplace_back(cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE), regression::boundingBox(face.points));
    return fx;
  }();
  return f;
}

void predictFace(benchmark::State& state) {
  const auto& f = fixture();
  const int guesses = state.range(0) == 0 ? f.model.defaultGuesses : static_cast<int>(state.range(0));
  std::vector<double> micros;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [gray, box] = f.faces[i++ % f.faces.size()];
    const auto begin = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(f.model.predict(gray, box, guesses));
    micros.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count());
  }
  std::sort(micros.begin(), micros.end());
  state.counters["guesses"] = guesses;
  state.counters["p50_us"] = micros[micros.size() / 2];
  state.counters["p99_us"] = micros[std::min(micros.size() - 1, micros.size() * 99 / 100)];
}
BENCHMARK(predictFace)->Arg(1)->Arg(0)->Unit(benchmark::kMicrosecond);

struct DdeFixture {
  face::FaceModel faceModel;
  regression::DdeModel model;
  std::shared_ptr<const face::LandmarkEvaluator> user;
  struct Frame {
    cv::Mat gray;
    face::Camera camera;
    tracking::ShapeVector previous;
  };
  std::vector<Frame> frames;
};

const DdeFixture& ddeFixture() {
  static const DdeFixture f = [] {
    DdeFixture fx{face::FaceModel::load(face::defaultModelPath()), {}, {}, {}};
    fx.model = regression::DdeModel::load(DDE_SOURCE_DIR "/models/dde.bin", &fx.faceModel);
    fx.user = std::make_shared<face::LandmarkEvaluator>(fx.faceModel, Eigen::VectorXd::Zero(fx.faceModel.identityCount()));
    const fitting::Fitter fitter(fx.faceModel);
    auto faces = dataset::select(dataset::loadFolder(dataDir() / "faces").faces, dataset::Split::Validation);
    faces.resize(std::min<std::size_t>(faces.size(), 20));
    for (const auto& face : faces) {
      DdeFixture::Frame frame;
      frame.gray = cv::imread(face.image.string(), cv::IMREAD_GRAYSCALE);
      frame.camera = regression::stillPhotoCamera(regression::boundingBox(face.points), frame.gray.size());
      const auto fit = fitter.fitShape({face.points, frame.camera.principalPoint}, fx.user->identity(), frame.camera.focal);
      frame.previous = {fit.expression, fit.pose, fit.displacement.transpose()};
      fx.frames.push_back(frame);
    }
    return fx;
  }();
  return f;
}

void regressDdeFrame(benchmark::State& state) {
  const auto& f = ddeFixture();
  std::vector<double> micros;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& frame = f.frames[i++ % f.frames.size()];
    const auto begin = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(f.model.regress(frame.gray, frame.previous, f.user, frame.camera, -1, -1, false));
    micros.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - begin).count());
  }
  std::sort(micros.begin(), micros.end());
  state.counters["guesses"] = f.model.defaultGuesses;
  state.counters["p50_us"] = micros[micros.size() / 2];
  state.counters["p99_us"] = micros[std::min(micros.size() - 1, micros.size() * 99 / 100)];
}
BENCHMARK(regressDdeFrame)->Unit(benchmark::kMicrosecond);

void loadDdeModel(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(regression::DdeModel::load(DDE_SOURCE_DIR "/models/dde.bin"));
}
BENCHMARK(loadDdeModel)->Unit(benchmark::kMillisecond);

void loadModel(benchmark::State& state) {
  const char* chosen = std::getenv("DDE_CPR2D_MODEL");
  for (auto _ : state)
    benchmark::DoNotOptimize(regression::LandmarkModel2d::load(chosen ? chosen : DDE_SOURCE_DIR "/models/cpr2d.bin"));
}
BENCHMARK(loadModel)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
