// localize_bench: cost of one localizer update (odometry prediction + the
// measurement update with 8 detections) for both measurement models, at
// 1,000 and 10,000 particles, and against map size (15, 150, 1,500
// landmarks: the same neighbourhood tiled, so a spatial index keeps the cost
// flat while a scan would grow 100x). One core. tools/results/localize_bench.sh runs it
// and turns the figures into the ratios the targets are stated in
// (contextual / metric; 1,500 / 15 landmarks) and fails when they are missed.
//
// Every iteration checks that the update produced finite, normalised weights
// and fails the benchmark otherwise.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "localize/measurement_model.h"
#include "localize/particle_filter.h"
#include "localize/synthetic.h"

namespace semloc::localize {
namespace {

// The MRCLAM-like arena (15 landmarks in 6 x 11 m, `classes` classes), tiled
// tiles_x x tiles_y times with gaps wider than the camera's range: the robot
// in tile (0, 0) sees the same neighbourhood in every map, so any growth of
// cost with the number of tiles is the price of finding the nearby landmarks
// (a spatial index stays flat, a scan grows linearly). The robot stands
// where it sees the most landmarks (the first such pose of a 0.5 m x 22.5
// degree grid over the arena) and its 8 detections are the nearest of those
// it sees: so the particles around it have candidates in view and the
// update does eq 10's work. (It used to face +x from the arena's centre,
// where the 8 nearest landmarks all lay behind it: every particle had an
// empty view and the contextual update reduced to the outlier floor.)
struct Setup {
  map::Map map;
  Pose2 pose;
  std::vector<log::Detection> detections;
};

// `negative_information`: the camera declares its detection probability, so
// the models also weight the landmarks in view that the frame did not report.
Setup MakeSetup(int tiles_x, int tiles_y, int classes, bool negative_information = false) {
  ArenaSpec spec;
  spec.width = 6;
  spec.height = 11;
  spec.landmarks = 15;
  spec.classes = classes;
  spec.seed = 5;
  Setup s;
  s.map = MakeArena(spec);
  size_t most_visible = 0;
  for (double x = 0.25; x < spec.width; x += 0.5)
    for (double y = 0.25; y < spec.height; y += 0.5)
      for (int h = 0; h < 16; ++h) {
        Pose2 pose{x, y, -std::numbers::pi + h * std::numbers::pi / 8};
        size_t visible = s.map.VisibleLandmarks(pose).size();
        if (visible > most_visible) {
          most_visible = visible;
          s.pose = pose;
        }
      }
  double gap = s.map.camera.max_range + 2;
  std::vector<map::Landmark> base = s.map.landmarks;
  s.map.landmarks.clear();
  for (int tx = 0; tx < tiles_x; ++tx)
    for (int ty = 0; ty < tiles_y; ++ty)
      for (map::Landmark l : base) {
        l.id += "_" + std::to_string(tx) + "_" + std::to_string(ty);
        l.x += tx * (spec.width + gap);
        l.y += ty * (spec.height + gap);
        s.map.landmarks.push_back(l);
      }
  s.map.max = {tiles_x * (spec.width + gap), tiles_y * (spec.height + gap)};
  if (negative_information) {
    s.map.camera.p_detect_near = 0.95;
    s.map.camera.p_detect_far = 0.6;
  }
  s.map.BuildIndex();
  // 8 detections: the 8 landmarks nearest to the pose among those it sees,
  // with exact range and bearing.
  std::vector<std::pair<double, int>> near;
  for (int i : s.map.VisibleLandmarks(s.pose)) {
    const map::Landmark& l = s.map.landmarks[i];
    near.push_back({std::hypot(l.x - s.pose.x, l.y - s.pose.y), i});
  }
  std::sort(near.begin(), near.end());
  for (size_t k = 0; k < near.size() && k < 8; ++k) {
    const map::Landmark& l = s.map.landmarks[near[k].second];
    log::Detection d;
    d.id = "d" + std::to_string(k);
    d.label = l.cls;
    d.score = 0.9;
    d.range = near[k].first;
    d.bearing = BearingTo(s.pose, {l.x, l.y});
    s.detections.push_back(d);
  }
  return s;
}

void RunUpdates(benchmark::State& state, const Setup& s, const std::string& model_name,
                int particles) {
  ParticleFilterOptions o;
  o.particles = o.max_particles = particles;
  o.min_particles = 1;
  o.ess_threshold = 0;  // measure prediction + weighting; resampling is its own benchmark
  ParticleFilter pf(s.map, o);
  pf.InitAround(s.pose, 0.5, 0.2);  // a tracking cloud
  const std::vector<Particle> initial = pf.particles();
  auto model = MakeMeasurementModel(model_name, s.map);
  for (auto _ : state) {
    // Every iteration starts from the same cloud, so the cloud does not
    // diffuse over the iterations.
    state.PauseTiming();
    pf.SetParticles(initial);
    state.ResumeTiming();
    pf.Predict({0.05, 0.0, 0.01});
    model->BeginFrame(s.detections);
    pf.Update(*model);
    double total = 0;
    for (const Particle& p : pf.particles()) total += p.weight;
    if (!std::isfinite(total) || std::abs(total - 1) > 1e-6) {
      state.SkipWithError("weights not normalised");
      break;
    }
    benchmark::DoNotOptimize(total);
  }
  state.counters["detections"] = static_cast<double>(s.detections.size());
  state.counters["landmarks"] = static_cast<double>(s.map.landmarks.size());
  state.SetItemsProcessed(state.iterations() * particles);
}

// Identity classes (every landmark its own class), as mrclam.json.
void BM_Update(benchmark::State& state, const char* model) {
  static const Setup s = MakeSetup(1, 1, 15);
  if (s.detections.size() != 8) state.SkipWithError("setup needs 8 detections");
  RunUpdates(state, s, model, static_cast<int>(state.range(0)));
}
BENCHMARK_CAPTURE(BM_Update, contextual, "contextual")
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Update, metric, "metric")
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);

// The same with negative information (paper eq 9 over the whole class
// vector): its cost is the ratio to BM_Update in the same run.
void BM_UpdateNegativeInformation(benchmark::State& state, const char* model) {
  static const Setup s = MakeSetup(1, 1, 15, true);
  if (s.detections.size() != 8) state.SkipWithError("setup needs 8 detections");
  RunUpdates(state, s, model, static_cast<int>(state.range(0)));
}
BENCHMARK_CAPTURE(BM_UpdateNegativeInformation, contextual, "contextual")
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_UpdateNegativeInformation, metric, "metric")
    ->Arg(1000)
    ->Arg(10000)
    ->Unit(benchmark::kMillisecond);

// Semantic classes (5 classes of 3, as mrclam_semantic.json); 1 x 1, 10 x 1
// and 10 x 10 tiles = 15, 150 and 1,500 landmarks; 10,000 particles.
void BM_MapSize(benchmark::State& state, const char* model) {
  int n = static_cast<int>(state.range(0));
  Setup s = MakeSetup(n >= 150 ? 10 : 1, n >= 1500 ? 10 : 1, 5);
  if (s.detections.size() != 8) state.SkipWithError("setup needs 8 detections");
  RunUpdates(state, s, model, 10000);
}
BENCHMARK_CAPTURE(BM_MapSize, contextual, "contextual")
    ->Arg(15)
    ->Arg(150)
    ->Arg(1500)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_MapSize, metric, "metric")
    ->Arg(15)
    ->Arg(150)
    ->Arg(1500)
    ->Unit(benchmark::kMillisecond);

// Systematic resampling with the KLD sizing pass, 10,000 particles.
void BM_Resample(benchmark::State& state) {
  static const Setup s = MakeSetup(1, 1, 15);
  ParticleFilterOptions o;
  o.particles = o.max_particles = 10000;
  o.min_particles = 10000;  // keep the count fixed across iterations
  ParticleFilter pf(s.map, o);
  pf.InitAround(s.pose, 1.0, 0.3);
  for (auto _ : state) {
    int injected = pf.Resample(10000, 0.0);
    if (injected != 0 || pf.particles().size() != 10000u) {
      state.SkipWithError("resampling changed the count");
      break;
    }
    benchmark::DoNotOptimize(pf.OccupiedBins());
  }
}
BENCHMARK(BM_Resample)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace semloc::localize

BENCHMARK_MAIN();
