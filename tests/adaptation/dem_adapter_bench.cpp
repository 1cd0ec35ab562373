// Speed of one DEM adaptation step (DemAdapter::addKeyframe) with 15, 30 and 60 keyframes
// already in the set, on the model `dde model build` wrote (defaultModelPath(), the paper's
// 75 identity modes; one is built in the build tree when it is missing). The keyframes are
// frames of the synthetic sequence of tests/adaptation spread over its 400 frames, tracked
// under the adapter's calibration of the moment, as the tracker sends them.
// Measured (2026-12-12, RelWithDebInfo, this 2-core machine under a load of ~10, CPU time):
// 273 ms with 15 keyframes, 595 ms with 30, 1356 ms with 60 (wall 422, 908, 2064 ms); the
// test sequence's selection keeps 15-16 keyframes over 400 frames.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <map>

#include "nodes/adaptation/dem_adapter.h"
#include "tests/adaptation/synthetic_sequence.h"

namespace {

using namespace dde;

const face::FaceModel& model() {
  static const face::FaceModel loaded = [] {
    std::filesystem::path path = face::defaultModelPath();
    if (!std::filesystem::exists(path)) {
      path = std::filesystem::path(DDE_BINARY_DIR) / "tests" / "adaptation" / "bench_model.ddem";
      if (!std::filesystem::exists(path)) face::FaceModel::build(face::defaultIctFolder(), 75).save(path);
    }
    return face::FaceModel::load(path);
  }();
  return loaded;
}

constexpr int kLargest = 60;

struct Prepared {
  adaptation::testing::Sequence sequence;
  std::vector<fitting::ShapeFit> tracked;    // frame i's shape under the adapter before it
  std::map<int, adaptation::DemAdapter> at;  // the adapter with n keyframes
};

const Prepared& prepared() {
  static const Prepared state = [] {
    Prepared p;
    p.sequence = adaptation::testing::makeSequence(model(), 400);
    fitting::FitOptions tracking;
    tracking.noisePixels = adaptation::testing::kLabelNoise;
    const fitting::Fitter tracker(model(), tracking);
    adaptation::DemAdapter adapter(model(), {Eigen::VectorXd::Zero(model().identityCount()), 910},
                                   {.noisePixels = adaptation::testing::kLabelNoise});
    for (int n = 0; n <= kLargest; ++n) {
      const fitting::Observation& frame = p.sequence.frames[n * 400 / (kLargest + 1)];
      p.tracked.push_back(tracker.fitShape(frame, adapter.calibration().identity, adapter.calibration().focal));
      if (n == 15 || n == 30 || n == kLargest) p.at.emplace(n, adapter);
      if (n < kLargest) adapter.addKeyframe(frame, p.tracked.back());
    }
    return p;
  }();
  return state;
}

void BM_AdaptationStep(benchmark::State& state) {
  const int keyframes = static_cast<int>(state.range(0));
  const Prepared& p = prepared();
  const fitting::Observation& frame = p.sequence.frames[keyframes * 400 / (kLargest + 1)];
  for (auto _ : state) {
    state.PauseTiming();
    adaptation::DemAdapter adapter = p.at.at(keyframes);
    state.ResumeTiming();
    adapter.addKeyframe(frame, p.tracked[keyframes]);
    benchmark::DoNotOptimize(adapter.calibration().focal);
  }
  state.counters["identity_modes"] = model().identityCount();
}
BENCHMARK(BM_AdaptationStep)->Arg(15)->Arg(30)->Arg(60)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace
