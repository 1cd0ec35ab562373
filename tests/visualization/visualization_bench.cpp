// Per-frame cost of the visualisation at 640x480: the avatar render (mesh, normals,
// rasterisation) and the overlay drawing, on a synthetic track with a few active shapes, and
// the two nodes end to end (overlay without MP4 output).
#include <benchmark/benchmark.h>

#include "framework/testing/node_runner.h"
#include "nodes/types/video_frame.h"
#include "nodes/visualization/avatar_renderer.h"
#include "nodes/visualization/overlay_drawer.h"
#include "tests/visualization/synthetic_track.h"

namespace dde::visualization {
namespace {

using testing::kHeight;
using testing::kWidth;

tracking::FaceTrack benchTrack() {
  return testing::syntheticTrack(0.3, {{"jawOpen", 0.4}, {"eyeBlinkLeft", 0.7}, {"mouthSmileRight", 0.5}, {"browInnerUp", 0.3}});
}

void BM_AvatarRender(benchmark::State& state) {
  const AvatarRenderer renderer(face::testing::testModel());
  const tracking::FaceTrack track = benchTrack();
  Rasterizer rasterizer({kWidth, kHeight});
  for (auto _ : state) {
    renderer.render(&track, rasterizer, {60, 50, 45});
    benchmark::DoNotOptimize(rasterizer.image().data);
  }
}
BENCHMARK(BM_AvatarRender)->Unit(benchmark::kMillisecond);

void BM_OverlayDraw(benchmark::State& state) {
  const OverlayDrawer drawer(face::testing::testModel());
  const tracking::FaceTracks tracks{0, 0, {benchTrack()}};
  const cv::Mat frame(kHeight, kWidth, CV_8UC3, cv::Scalar(100, 110, 120));
  cv::Mat image;
  for (auto _ : state) {
    frame.copyTo(image);
    drawer.draw(image, tracks, 30);
    benchmark::DoNotOptimize(image.data);
  }
}
BENCHMARK(BM_OverlayDraw)->Unit(benchmark::kMillisecond);

// A node end to end over 100 frames (includes node opening: model load); reported per frame.
void nodeBench(benchmark::State& state, const std::string& type, std::map<std::string, std::string> params) {
  params["face_model"] = testing::testModelPath();
  constexpr int kFrames = 100;
  const tracking::FaceTracks tracks{0, 0, {benchTrack()}};
  const capture::VideoFrame frame{cv::Mat(kHeight, kWidth, CV_8UC3, cv::Scalar(100, 110, 120)), 0, 0};
  for (auto _ : state) {
    dde::testing::NodeRunner runner(type, params);
    for (int i = 0; i < kFrames; ++i) runner.push("FRAME", frame, i).push("TRACKS", tracks, i);
    runner.run();
    benchmark::DoNotOptimize(runner.outputs("FRAME").size());
  }
  state.counters["ms_per_frame"] =
      benchmark::Counter(kFrames * state.iterations(), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
void BM_AvatarRenderNode(benchmark::State& state) { nodeBench(state, "AvatarRender", {}); }
void BM_AvatarRenderNodeSideBySide(benchmark::State& state) { nodeBench(state, "AvatarRender", {{"layout", "side_by_side"}}); }
void BM_OverlayNode(benchmark::State& state) { nodeBench(state, "Overlay", {}); }
BENCHMARK(BM_AvatarRenderNode)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AvatarRenderNodeSideBySide)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OverlayNode)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace dde::visualization
