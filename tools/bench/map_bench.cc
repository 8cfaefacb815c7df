// map_bench: cost of the map queries a particle update makes (landmarks
// near a pose, field of view, line of sight through the wall grid) on the
// paper floor (16 landmarks) and on 100 copies of it tiled 10 x 10 (1,600
// landmarks, 1,200 walls). The copies stand max_range + 1 m apart, so that a
// pose sees the same neighbourhood in both maps and the ratio measures how
// the query cost grows with the map's size alone (the spatial grids), not
// with a denser neighbourhood. The localizer's target is an update cost
// growing <= 2x from ~15 to ~1,500 landmarks; the map's share of it must not
// grow more than that. Exits 1 when the ratio of CPU times exceeds 2.
//
//   build/<dir>/tools/bench/map_bench [--benchmark_min_time=0.2s]
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>

#include "map/map.h"

namespace {

using semloc::Pose2;
using semloc::Vec2;
using semloc::map::Map;

Map Tiled(int k) {
  Map base =
      semloc::map::LoadMap(std::string(SEMLOC_SOURCE_DIR) + "/data/maps/paper_corridor.json");
  Map m = base;
  m.landmarks.clear(), m.walls.clear(), m.nodes.clear(), m.edges.clear();
  double gap = base.camera.max_range + 1.0;
  double w = base.max.x - base.min.x + gap, h = base.max.y - base.min.y + gap;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      Vec2 off{i * w, j * h};
      std::string tag = "_" + std::to_string(i) + "_" + std::to_string(j);
      int node_base = static_cast<int>(m.nodes.size());
      for (auto l : base.landmarks) {
        l.id += tag, l.x += off.x, l.y += off.y;
        m.landmarks.push_back(l);
      }
      for (auto x : base.walls) m.walls.push_back({x.a + off, x.b + off, x.id + tag});
      for (auto n : base.nodes) m.nodes.push_back({n.id + tag, n.x + off.x, n.y + off.y});
      for (auto e : base.edges) m.edges.push_back({e.from + node_base, e.to + node_base, e.width});
    }
  }
  m.max = {base.min.x + k * w - gap, base.min.y + k * h - gap};
  m.BuildIndex();
  return m;
}

// One "update": 1,000 particles at free-space poses, each asking which
// landmarks it would see.
void BM_VisibleLandmarks(benchmark::State& state) {
  Map m = Tiled(static_cast<int>(state.range(0)));
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> heading(-3.14159, 3.14159);
  std::vector<Pose2> poses;
  for (int i = 0; i < 1000; ++i) {
    Vec2 p = m.SampleFreeSpace(rng);
    poses.push_back({p.x, p.y, heading(rng)});
  }
  size_t seen = 0;
  for (auto _ : state) {
    for (const Pose2& p : poses) seen += m.VisibleLandmarks(p).size();
    benchmark::DoNotOptimize(seen);
  }
  state.counters["landmarks"] = static_cast<double>(m.landmarks.size());
}
BENCHMARK(BM_VisibleLandmarks)->Arg(1)->Arg(10)->Unit(benchmark::kMicrosecond);

// Records each run's time per iteration so that main() can compare them.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) times[r.benchmark_name()] = r.GetAdjustedCPUTime();
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> times;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  auto small = reporter.times.find("BM_VisibleLandmarks/1");
  auto large = reporter.times.find("BM_VisibleLandmarks/10");
  if (small == reporter.times.end() || large == reporter.times.end()) return 0;  // filtered
  double ratio = large->second / small->second;
  std::printf("visible-landmark query CPU time, 1,600 vs 16 landmarks: %.2fx (target <= 2x)\n",
              ratio);
  return ratio <= 2.0 ? 0 : 1;
}
