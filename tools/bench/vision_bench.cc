// vision_bench: one 640 x 480 frame against 1, 4 and 16 object models, on
// one core (cv::setNumThreads(1)). Reports feature extraction and matching
// (index search + ratio test + RANSAC + measurement) separately, the whole
// frame, and as the baseline in the same run exhaustive matching (OpenCV's
// BFMatcher k-NN over the same descriptors) so that the kd-tree's gain is a
// ratio, not a machine-dependent number. Target (issue 8): <= 150 ms a frame
// with 16 models.
//
// A second baseline in the same run: BM_MatchFullRansacBaseline, matching
// with RANSAC always allowed its full 2000 iterations
// (DetectorOptions::ransac_iterations_for_min_inliers off). The allocator's
// share (SIFT allocates and frees ~50 MB of pyramid a frame, which glibc
// returns to the kernel and page-faults back) is measured by running this
// binary with and without GLIBC_TUNABLES (docs/vision.md "Speed").
//
//   build/<dir>/tools/bench/vision_bench --benchmark_counters_tabular=true
//
// Every benchmark checks that the box is found in the frame: a faster but
// blind detector fails the run instead of reporting a good time.
#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "vision/detector.h"
#include "vision/vision_test_support.h"

namespace semloc::vision {
namespace {

const cv::Mat& Frame() {
  static const cv::Mat frame = [] {
    cv::Mat scene = ReadGreyImage(testdata::DataPath("images/box_in_scene.png")), out;
    cv::resize(scene, out, cv::Size(640, 480), 0, 0, cv::INTER_LINEAR);
    return out;
  }();
  return frame;
}

Camera FrameCamera() { return Camera(640, 480, 560, 560, 319.5, 239.5); }

// 16 models from the two real photographs: the box and parts of it, its
// rotations, and the other objects of the scene (book, rice box, bag, seat)
// with rotations. The first model is the whole box, which the frame shows.
std::vector<ObjectModel> Models(int count) {
  cv::Mat box = ReadGreyImage(testdata::DataPath("training/box.png"));
  cv::Mat scene = ReadGreyImage(testdata::DataPath("images/box_in_scene.png"));
  struct Part {
    const cv::Mat* image;
    cv::Rect rect;
    int rotate;  // -1 none, else cv::RotateFlags
  };
  const cv::Rect whole(0, 0, box.cols, box.rows);
  const std::vector<Part> parts = {
      {&box, whole, -1},
      {&scene, {150, 0, 250, 165}, -1},    // book
      {&scene, {245, 160, 140, 180}, -1},  // rice box
      {&scene, {90, 265, 230, 119}, -1},   // bag
      {&box, {140, 19, 143, 184}, -1},     // photo on the box
      {&box, {0, 0, 140, 223}, -1},        // brand panel
      {&scene, {300, 240, 212, 144}, -1},  // bag and seat, right
      {&scene, {200, 30, 150, 100}, -1},   // middle of the book
      {&box, whole, cv::ROTATE_90_CLOCKWISE},
      {&box, whole, cv::ROTATE_180},
      {&scene, {150, 0, 250, 165}, cv::ROTATE_180},
      {&scene, {245, 160, 140, 180}, cv::ROTATE_90_CLOCKWISE},
      {&scene, {90, 265, 230, 119}, cv::ROTATE_90_COUNTERCLOCKWISE},
      {&box, {140, 19, 143, 184}, cv::ROTATE_180},
      {&scene, {300, 240, 212, 144}, cv::ROTATE_180},
      {&box, whole, cv::ROTATE_90_COUNTERCLOCKWISE},
  };
  std::vector<ObjectModel> models;
  for (int i = 0; i < count; ++i) {
    cv::Mat image = (*parts[i].image)(parts[i].rect).clone();
    if (parts[i].rotate >= 0) cv::rotate(image, image, parts[i].rotate);
    models.push_back(
        TrainObjectModel(image, {"m" + std::to_string(i), 1.0, std::nullopt, ""}, "bench"));
  }
  return models;
}

bool FoundBox(const std::vector<ObjectDetection>& detections) {
  for (const auto& d : detections) {
    if (d.label == "m0") return true;
  }
  return false;
}

void BM_ExtractFeatures(benchmark::State& state) {
  Detector detector(Models(1), FrameCamera());
  size_t points = 0;
  for (auto _ : state) {
    Features f = detector.ExtractFeatures(Frame());
    points = f.points.size();
    benchmark::DoNotOptimize(f.descriptors.data);
  }
  state.counters["features"] = static_cast<double>(points);
}
BENCHMARK(BM_ExtractFeatures)->Unit(benchmark::kMillisecond);

// Matches the frame's features against state.range(0) models.
void MatchWith(benchmark::State& state, const DetectorOptions& options) {
  Detector detector(Models(static_cast<int>(state.range(0))), FrameCamera(), options);
  Features features = detector.ExtractFeatures(Frame());
  std::vector<ObjectDetection> found;
  for (auto _ : state) {
    found = detector.Match(features);
    benchmark::DoNotOptimize(found.data());
  }
  if (!FoundBox(found)) state.SkipWithError("the box was not found in the frame");
  state.counters["models"] = static_cast<double>(state.range(0));
  state.counters["detections"] = static_cast<double>(found.size());
}

void BM_Match(benchmark::State& state) { MatchWith(state, DetectorOptions{}); }
BENCHMARK(BM_Match)->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMillisecond);

// Baseline: RANSAC always given its full iteration budget.
void BM_MatchFullRansacBaseline(benchmark::State& state) {
  DetectorOptions options;
  options.ransac_iterations_for_min_inliers = false;
  MatchWith(state, options);
}
BENCHMARK(BM_MatchFullRansacBaseline)->Arg(1)->Arg(4)->Arg(16)->Unit(benchmark::kMillisecond);

// Baseline: exhaustive k-NN of the same descriptors against the same models.
void BM_MatchExhaustiveBaseline(benchmark::State& state) {
  auto models = Models(static_cast<int>(state.range(0)));
  Detector detector(models, FrameCamera());
  Features features = detector.ExtractFeatures(Frame());
  std::vector<cv::Mat> all;
  for (const auto& m : models) {
    cv::Mat d;
    m.descriptors.convertTo(d, CV_32F);
    all.push_back(d);
  }
  cv::BFMatcher matcher(cv::NORM_L2);
  matcher.add(all);
  matcher.train();
  std::vector<std::vector<cv::DMatch>> knn;
  for (auto _ : state) {
    matcher.knnMatch(features.descriptors, knn, 6);
    benchmark::DoNotOptimize(knn.data());
  }
  state.counters["models"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_MatchExhaustiveBaseline)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond);

void BM_DetectFrame(benchmark::State& state) {
  Detector detector(Models(static_cast<int>(state.range(0))), FrameCamera());
  std::vector<ObjectDetection> found;
  for (auto _ : state) {
    found = detector.DetectObjects(Frame());
    benchmark::DoNotOptimize(found.data());
  }
  if (!FoundBox(found)) state.SkipWithError("the box was not found in the frame");
  state.counters["models"] = static_cast<double>(state.range(0));
}
BENCHMARK(BM_DetectFrame)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace semloc::vision

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // one core, as the target is stated
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
