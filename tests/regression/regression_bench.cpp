// Per-face time of the 2D landmark regressor (models/cpr2d.bin, or $DDE_CPR2D_MODEL) on
// validation faces with the landmark box, for 1 and the model's default number of guesses.
// Reports p50/p99 of single predictions as counters (microseconds).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iostream>

#include <opencv2/imgcodecs.hpp>

#include "framework/paths.h"
#include "nodes/dataset/dataset.h"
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

void loadModel(benchmark::State& state) {
  const char* chosen = std::getenv("DDE_CPR2D_MODEL");
  for (auto _ : state)
    benchmark::DoNotOptimize(regression::LandmarkModel2d::load(chosen ? chosen : DDE_SOURCE_DIR "/models/cpr2d.bin"));
}
BENCHMARK(loadModel)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
