// Speed of the face model's per-frame work: the 68 landmarks with the contour update, the
// Jacobians, and loading the model file. Uses the model `dde model build` wrote
// (defaultModelPath(), the paper's 75 identity modes) and builds one in the build tree when
// it is missing.
#include <benchmark/benchmark.h>

#include <Eigen/Geometry>
#include <filesystem>

#include "nodes/face_model/face_model.h"
#include "nodes/face_model/landmarks.h"

namespace {

using namespace dde::face;

std::filesystem::path modelFile() {
  static const std::filesystem::path file = [] {
    std::filesystem::path path = defaultModelPath();
    if (!std::filesystem::exists(path)) {
      path = std::filesystem::path(DDE_BINARY_DIR) / "tests" / "face_model" / "bench_model.ddem";
      FaceModel::build(defaultIctFolder(), 75).save(path);
    }
    return path;
  }();
  return file;
}

const FaceModel& model() {
  static const FaceModel loaded = FaceModel::load(modelFile());
  return loaded;
}

// A turned head with a two-expression face, or (dense) every expression at 0.1-0.5: the
// silhouette search skips expressions at exactly 0.
struct Frame {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(53);
  RigidPose pose;
  Camera camera;
  explicit Frame(bool dense = true) {
    if (dense) e = Eigen::VectorXd::LinSpaced(53, 0.1, 0.5);
    e[model().expressionIndex("jawOpen")] = 0.3;
    e[model().expressionIndex("mouthSmile_L")] = 0.5;
    pose.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitX());
    camera.focal = 600;
    camera.principalPoint = {320, 240};
  }
};

void BM_LandmarksWithContourUpdate(benchmark::State& state) {
  const LandmarkEvaluator evaluator(model(), Eigen::VectorXd::Constant(model().identityCount(), 0.3));
  const Frame frame(state.range(0) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(evaluator.evaluate(frame.e, frame.pose, frame.camera));
}
BENCHMARK(BM_LandmarksWithContourUpdate)->ArgName("dense")->Arg(0)->Arg(1);

void BM_LandmarksFrozenContour(benchmark::State& state) {
  const LandmarkEvaluator evaluator(model());
  const Frame frame;
  const LandmarkBindings bindings = evaluator.bindings(frame.e, frame.pose, frame.camera);
  for (auto _ : state) benchmark::DoNotOptimize(evaluator.evaluate(frame.e, frame.pose, frame.camera, &bindings));
}
BENCHMARK(BM_LandmarksFrozenContour);

void BM_Jacobians(benchmark::State& state) {
  const LandmarkEvaluator evaluator(model());
  const Frame frame;
  const bool withIdentity = state.range(0) != 0;
  const LandmarkBindings bindings = evaluator.bindings(frame.e, frame.pose, frame.camera);
  for (auto _ : state)
    benchmark::DoNotOptimize(evaluator.jacobians(frame.e, frame.pose, frame.camera, bindings, withIdentity));
}
BENCHMARK(BM_Jacobians)->ArgName("identity")->Arg(0)->Arg(1);

void BM_SetIdentity(benchmark::State& state) {
  LandmarkEvaluator evaluator(model());
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(model().identityCount(), 0.5);
  for (auto _ : state) evaluator.setIdentity(u);
}
BENCHMARK(BM_SetIdentity);

void BM_FullMesh(benchmark::State& state) {
  const Frame frame;
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(model().identityCount(), 0.5);
  for (auto _ : state) benchmark::DoNotOptimize(model().mesh(u, frame.e));
}
BENCHMARK(BM_FullMesh)->Unit(benchmark::kMillisecond);

void BM_LoadModel(benchmark::State& state) {
  const auto file = modelFile();
  for (auto _ : state) benchmark::DoNotOptimize(FaceModel::load(file));
  state.counters["file_MB"] = static_cast<double>(std::filesystem::file_size(file)) / 1e6;
}
BENCHMARK(BM_LoadModel)->Unit(benchmark::kMillisecond);

}  // namespace
