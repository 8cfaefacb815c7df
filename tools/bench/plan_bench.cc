// plan_bench: planning time of the active planner (issue 7 target: 12 actions
// x 5,000 particles <= 10 ms on one core), for three beliefs: "global"
// (uniform over the free space of paper_corridor.json, as after global
// initialisation), "modes" (six clusters at its Type A doorplates' nodes, as
// in the paper's fig 5) and "mrclam" (uniform over mrclam_semantic.json).
// Baselines in the same run:
//  - BM_RankUnshared: Rank with PlannerOptions::share_work off (every action
//    recomputes its logs and turned poses, as the planner did before the
//    shared work; the same results, tested to 1e-12 in planner_test);
//  - BM_RankNoisy: Rank with PlannerOptions::motion_noise set to the
//    simulator's default odometry noise (sim::SimulatorOptions, alphas 0.05,
//    0.02, 0.05, 0.02), as the closed loop, the CLI's sim and the service
//    plan by default: each moved particle's heading gets its noise draw;
//  - BM_RankCold: Rank on a Planner whose p(o | o') memo is empty (a fresh
//    Planner per iteration, its construction not timed): the first plan of
//    a Planner, which computes the sensor model's likelihoods it needs;
//    BM_Rank is the steady state of a Planner that has planned before;
//  - BM_RankCorridor: Rank with forward moves along the corridor
//    (ActionOptions::along_corridor, plan/actions.h), checked against the
//    brute force like BM_Rank;
//  - BM_RankLookahead: Rank with PlannerOptions::lookahead 2 (each action
//    scored by the best sequence "action, then forward 1..K"): an option,
//    timed separately from the one-step target;
//  - BM_RankSplit / BM_RecommendSplit: a belief split between a corridor of
//    paper_corridor.json and its point-symmetric twin (half the particles
//    each): Rank alone, and the recommendation semloc plan, POST /plan and
//    the sim's active policy make (Rank, then RoutePlanner's route search of
//    depth 4, plan/route_planner.h); the summary gives the route search's
//    cost as a ratio to Rank's. BM_RecommendSplit fails unless the split
//    belief is routed;
//  - BM_BruteForce: eq 19 the slow way on the same particles and the same
//    predictions: for every action and every outcome, the posterior's
//    histogram entropy over all particles (O(actions x outcomes x N log N)).
//
// Before timing, every Rank benchmark checks that the grouped and the
// brute-force expected entropies agree (1e-9) and fails otherwise. After the
// run the program prints each Rank time as a ratio to the 10 ms target and
// the speedups over both baselines (all measured in this run, CPU time).
// Run pinned to one core: `taskset -c 1 build/<dir>/tools/bench/plan_bench`.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <string>

#include "contextmap/contextual_map.h"
#include "localize/pose_histogram.h"
#include "map/map.h"
#include "plan/planner.h"
#include "plan/route_planner.h"

namespace semloc::plan {
namespace {

constexpr int kParticles = 5000;
constexpr double kTargetMs = 10.0;

struct MapSetup {
  map::Map map;
  std::unique_ptr<contextmap::ContextualMap> cm;
  std::unique_ptr<ObservationPredictor> predictor;
  PlannerOptions options;  // BM_Rank's
  std::unique_ptr<Planner> planner, unshared, lookahead, noisy, corridor;

  explicit MapSetup(const std::string& relative) {
    map = map::LoadMap(std::string(SEMLOC_SOURCE_DIR) + "/" + relative);
    cm = contextmap::ContextualMap::Build(map, std::string(SEMLOC_SOURCE_DIR) + "/rules");
    predictor = std::make_unique<ObservationPredictor>(*cm);
    PlannerOptions o;
    o.actions.max_forward_steps = 5;  // 5 forward + 7 turns = 12 actions
    options = o;
    planner = std::make_unique<Planner>(*predictor, o);
    PlannerOptions with_noise = o;
    with_noise.motion_noise = localize::OdometryNoise{0.05, 0.02, 0.05, 0.02};
    noisy = std::make_unique<Planner>(*predictor, with_noise);
    PlannerOptions along = o;
    along.actions.along_corridor = true;
    corridor = std::make_unique<Planner>(*predictor, along);
    o.lookahead = 2;
    lookahead = std::make_unique<Planner>(*predictor, o);
    o.lookahead = 1;
    o.share_work = false;
    unshared = std::make_unique<Planner>(*predictor, o);
  }
  std::vector<localize::Particle> Uniform(std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> theta(-std::numbers::pi, std::numbers::pi);
    std::vector<localize::Particle> out;
    for (int i = 0; i < kParticles; ++i) {
      Vec2 p = map.SampleFreeSpace(rng);
      out.push_back({{p.x, p.y, theta(rng)}, 1.0});
    }
    return out;
  }
};

struct Setup {
  MapSetup paper{"data/maps/paper_corridor.json"};
  MapSetup mrclam{"data/maps/mrclam_semantic.json"};
  std::vector<localize::Particle> global, modes, mrclam_global, split;
};

Setup& Shared() {
  static Setup* setup = [] {
    auto* s = new Setup;
    std::mt19937_64 rng(42);
    s->global = s->paper.Uniform(rng);
    // Nodes nearest to each Type A doorplate, heading towards it.
    const map::Map& m = s->paper.map;
    std::vector<Pose2> centres;
    for (const map::Landmark& l : m.landmarks) {
      if (l.cls != "doorplate_a") continue;
      const map::Node& n = m.nodes[m.NearestNode({l.x, l.y})];
      centres.push_back({n.x, n.y, std::atan2(l.y - n.y, l.x - n.x)});
    }
    std::normal_distribution<double> xy(0, 0.3), th(0, 0.15);
    for (int i = 0; i < kParticles; ++i) {
      const Pose2& c = centres[i % centres.size()];
      s->modes.push_back({{c.x + xy(rng), c.y + xy(rng), NormalizeAngle(c.theta + th(rng))}, 1.0});
    }
    s->mrclam_global = s->mrclam.Uniform(rng);
    // West corridor by fire plug 1 facing north, and its point-symmetric
    // twin (14 - x, 26.5 - y) facing south (docs/simulator.md "Session 11").
    for (int i = 0; i < kParticles; ++i) {
      const Pose2 c = i % 2 ? Pose2{13.0, 19.5, -std::numbers::pi / 2}
                            : Pose2{1.0, 7.0, std::numbers::pi / 2};
      s->split.push_back({{c.x + xy(rng), c.y + xy(rng), NormalizeAngle(c.theta + th(rng))}, 1.0});
    }
    return s;
  }();
  return *setup;
}

const char* kBeliefNames[] = {"global", "modes", "mrclam"};

const std::vector<localize::Particle>& Particles(Setup& s, int which) {
  return which == 0 ? s.global : which == 1 ? s.modes : s.mrclam_global;
}
MapSetup& MapOf(Setup& s, int which) { return which == 2 ? s.mrclam : s.paper; }

// Eq 19 the slow way (see the header comment), on the planner's moved poses
// (Planner::MovedPose: ApplyAction, then the heading noise draw if any).
double BruteForce(const Planner& planner, std::span<const localize::Particle> particles,
                  const Action& action) {
  std::vector<std::pair<int64_t, double>> keyed(particles.size());
  std::vector<int> predicted(particles.size());
  std::vector<int> outcomes;
  double total = 0;
  for (const localize::Particle& p : particles) total += p.weight;
  std::vector<double> w(particles.size());
  std::vector<int64_t> keys(particles.size());
  for (size_t i = 0; i < particles.size(); ++i) {
    Pose2 pose = planner.MovedPose(particles[i].pose, i, action).pose;
    keys[i] = localize::PoseBinKey(pose, planner.bins());
    predicted[i] = planner.predictor().Predict(pose);
    w[i] = particles[i].weight / total;
    if (std::find(outcomes.begin(), outcomes.end(), predicted[i]) == outcomes.end())
      outcomes.push_back(predicted[i]);
  }
  std::map<std::pair<int, int>, double> likelihood;
  auto l = [&](int o, int g) {
    auto [it, fresh] = likelihood.emplace(std::make_pair(o, g), 0.0);
    if (fresh) it->second = planner.confusion().Likelihood(o, g);
    return it->second;
  };
  double expected = 0;
  for (size_t o = 0; o <= outcomes.size(); ++o) {
    double p_o = 0;
    for (size_t i = 0; i < particles.size(); ++i) {
      double li;
      if (o < outcomes.size()) {
        li = l(outcomes[o], predicted[i]);
      } else {
        li = 1;
        for (int q : outcomes) li -= l(q, predicted[i]);
        li = std::max(0.0, li);
      }
      keyed[i] = {keys[i], w[i] * li};
      p_o += w[i] * li;
    }
    if (p_o <= 0) continue;
    // Without negative information "nothing seen" leaves the moved belief.
    if (!planner.confusion().EmptyObservationInforms() && o < outcomes.size() &&
        planner.predictor().observation(outcomes[o]).sightings.empty())
      for (size_t i = 0; i < particles.size(); ++i) keyed[i].second = w[i];
    expected += p_o * localize::HistogramEntropy(keyed);
  }
  return expected;
}

bool Agree(benchmark::State& state, const Planner& planner,
           const std::vector<localize::Particle>& particles) {
  for (const ActionScore& a : planner.Rank(particles)) {
    double brute = BruteForce(planner, particles, a.action);
    if (std::abs(brute - a.expected_entropy) > 1e-9) {
      state.SkipWithError(("grouped and brute-force eq 19 differ for " + a.action.name).c_str());
      return false;
    }
  }
  return true;
}

enum class Variant { kShared, kUnshared, kLookahead, kNoisy, kCold, kCorridor };

void RunRank(benchmark::State& state, Variant variant) {
  Setup& s = Shared();
  const int which = static_cast<int>(state.range(0));
  const MapSetup& m = MapOf(s, which);
  const Planner& planner = variant == Variant::kUnshared    ? *m.unshared
                           : variant == Variant::kLookahead ? *m.lookahead
                           : variant == Variant::kNoisy     ? *m.noisy
                           : variant == Variant::kCorridor  ? *m.corridor
                                                            : *m.planner;
  const std::vector<localize::Particle>& particles = Particles(s, which);
  // The sequences are checked in planner_test against a brute-force
  // two-frame update.
  if (variant != Variant::kLookahead && !Agree(state, planner, particles)) return;
  std::unique_ptr<Planner> fresh;  // kCold: built (and freed) with the timer paused
  for (auto _ : state) {
    if (variant == Variant::kCold) {
      state.PauseTiming();
      fresh = std::make_unique<Planner>(*m.predictor, m.options);
      state.ResumeTiming();
    }
    std::vector<ActionScore> ranked = (fresh ? *fresh : planner).Rank(particles);
    if (ranked.size() != 12 || !std::isfinite(ranked[0].utility)) {
      state.SkipWithError("Rank returned a bad ranking");
      return;
    }
    benchmark::DoNotOptimize(ranked.data());
  }
  state.SetLabel(kBeliefNames[which]);
  state.counters["particles"] = static_cast<double>(particles.size());
  state.counters["actions"] = static_cast<double>(planner.actions().size());
}

void BM_Rank(benchmark::State& state) { RunRank(state, Variant::kShared); }
void BM_RankUnshared(benchmark::State& state) { RunRank(state, Variant::kUnshared); }
void BM_RankLookahead(benchmark::State& state) { RunRank(state, Variant::kLookahead); }
void BM_RankNoisy(benchmark::State& state) { RunRank(state, Variant::kNoisy); }
void BM_RankCold(benchmark::State& state) { RunRank(state, Variant::kCold); }
void BM_RankCorridor(benchmark::State& state) { RunRank(state, Variant::kCorridor); }

void RunSplit(benchmark::State& state, bool recommend) {
  Setup& s = Shared();
  const Planner& planner = *s.paper.planner;
  RoutePlanner routes(planner, {});
  for (auto _ : state) {
    std::vector<ActionScore> ranked = planner.Rank(s.split);
    if (recommend) {
      Recommendation r = Recommend(ranked, &routes, s.split, false, 0);
      if (!r.route) {
        state.SkipWithError("the split belief was not routed");
        return;
      }
      benchmark::DoNotOptimize(r.action.data());
    }
    benchmark::DoNotOptimize(ranked.data());
  }
  state.SetLabel("split");
}
void BM_RankSplit(benchmark::State& state) { RunSplit(state, false); }
void BM_RecommendSplit(benchmark::State& state) { RunSplit(state, true); }

void BM_BruteForce(benchmark::State& state) {
  Setup& s = Shared();
  const int which = static_cast<int>(state.range(0));
  const Planner& planner = *MapOf(s, which).planner;
  for (auto _ : state) {
    double sum = 0;
    for (const Action& a : planner.actions()) sum += BruteForce(planner, Particles(s, which), a);
    benchmark::DoNotOptimize(sum);
  }
  state.SetLabel(kBeliefNames[which]);
}

BENCHMARK(BM_Rank)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RankUnshared)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RankLookahead)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RankNoisy)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RankCold)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RankCorridor)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RankSplit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RecommendSplit)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BruteForce)->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->MinTime(1.0);

// Keeps the CPU time per iteration of every run for the summary.
class SummaryReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred || r.run_type != Run::RT_Iteration) continue;
      std::string name = r.benchmark_name();
      name = name.substr(0, name.find("/min_time"));
      // CPU time: the time on one core, whatever else the machine runs.
      ms_[name] = r.GetAdjustedCPUTime() *
                  benchmark::GetTimeUnitMultiplier(benchmark::kMillisecond) /
                  benchmark::GetTimeUnitMultiplier(r.time_unit);
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> ms_;
};

}  // namespace
}  // namespace semloc::plan

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  semloc::plan::SummaryReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  std::printf(
      "\nplan_bench summary, CPU time (12 actions x %d particles, one core, target %.0f ms):\n",
      semloc::plan::kParticles, semloc::plan::kTargetMs);
  for (int which = 0; which < 3; ++which) {
    const std::string arg = "/" + std::to_string(which);
    auto rank = reporter.ms_.find("BM_Rank" + arg);
    if (rank == reporter.ms_.end()) continue;
    std::printf("  %-6s Rank %.3f ms = %.3f x target", semloc::plan::kBeliefNames[which],
                rank->second, rank->second / semloc::plan::kTargetMs);
    auto unshared = reporter.ms_.find("BM_RankUnshared" + arg);
    if (unshared != reporter.ms_.end())
      std::printf("; unshared %.3f ms, speedup %.2f x", unshared->second,
                  unshared->second / rank->second);
    auto noisy = reporter.ms_.find("BM_RankNoisy" + arg);
    if (noisy != reporter.ms_.end())
      std::printf("; motion noise %.3f ms = %.3f x target", noisy->second,
                  noisy->second / semloc::plan::kTargetMs);
    auto corridor = reporter.ms_.find("BM_RankCorridor" + arg);
    if (corridor != reporter.ms_.end())
      std::printf("; corridor moves %.3f ms = %.3f x target", corridor->second,
                  corridor->second / semloc::plan::kTargetMs);
    auto cold = reporter.ms_.find("BM_RankCold" + arg);
    if (cold != reporter.ms_.end()) std::printf("; cold memo %.3f ms", cold->second);
    auto lookahead = reporter.ms_.find("BM_RankLookahead" + arg);
    if (lookahead != reporter.ms_.end())
      std::printf("; lookahead 2 %.3f ms = %.2f x one-step", lookahead->second,
                  lookahead->second / rank->second);
    auto brute = reporter.ms_.find("BM_BruteForce" + arg);
    if (brute != reporter.ms_.end())
      std::printf("; brute-force eq 19 %.1f ms, speedup %.1f x", brute->second,
                  brute->second / rank->second);
    std::printf("\n");
  }
  auto split = reporter.ms_.find("BM_RankSplit");
  auto recommend = reporter.ms_.find("BM_RecommendSplit");
  if (split != reporter.ms_.end() && recommend != reporter.ms_.end())
    std::printf(
        "  split  Rank %.3f ms; Rank + route search (the recommendation) %.3f ms = %.2f x Rank "
        "= %.3f x target\n",
        split->second, recommend->second, recommend->second / split->second,
        recommend->second / semloc::plan::kTargetMs);
  benchmark::Shutdown();
  return 0;
}
