// frame_bench: frame-scoped evaluation (rules/frame_session.h) of a 50-rule
// plausibility-style program over a static database of 10^4 facts (and
// 10^3 and 10^5, to show how per-frame cost follows the static size), with
// frames of 20 detection facts. Each frame is timed from BeginFrame() to
// EndFrame() (insert 20 facts, derive, read results, drop them); the
// benchmark reports p50_us / p99_us over all frames by the wall clock and
// cpu_p50_us / cpu_p99_us by this thread's CPU clock (which a busy shared
// machine does not inflate with preemption). Issue 3 target: p99 <= 200 us
// at 10^4 static facts; checked by tools/bench/rules/run.sh.
// BM_FrameScopedCold/10000 runs 500 frames that each start with evicted
// caches (EvictCaches): the cost of a frame right after another process
// used the core, which is what the p99 measures on a busy machine.
// BM_FixedWorkControl repeats one fixed piece of work per "frame": its
// p99/p50 is the machine's own tail, for comparison in the same run.
//
// It fails (SkipWithError) if a frame's results are inconsistent: every
// detection must be either accepted or rejected, and EndFrame() must restore
// every relation to its static size.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "kb/database.h"
#include "kb/value.h"
#include "rules/analysis.h"
#include "rules/diagnostics.h"
#include "rules/frame_session.h"
#include "rules/parser.h"

namespace {

using semloc::kb::FromNumber;
using semloc::kb::Word;

// 7 static rules (materialized once) and 43 rules that read the frame's
// detections det(d, class, cell_x, cell_y, height_cm).
constexpr const char* kProgram = R"(
.decl landmark(id: number, cls: number, cx: number, cy: number)
.decl node(n: number, cx: number, cy: number)
.decl edge(a: number, b: number)
.decl class_info(cls: number, lo: number, hi: number)
.decl wall_cell(cx: number, cy: number)
.decl det(d: number, cls: number, cx: number, cy: number, z: number)

.decl adj(a: number, b: number)
.decl two_hop(a: number, b: number)
.decl node_cell(cx: number, cy: number, n: number)
.decl lm_at(cx: number, cy: number, l: number, cls: number)
.decl walled(cx: number, cy: number)
.decl landmark_count(cls: number, k: number)
adj(a, b) :- edge(a, b).
adj(a, b) :- edge(b, a).
two_hop(a, c) :- adj(a, b), adj(b, c), a != c.
node_cell(cx, cy, n) :- node(n, cx, cy).
lm_at(cx, cy, l, c) :- landmark(l, c, cx, cy).
walled(cx, cy) :- wall_cell(cx, cy).
landmark_count(c, k) :- class_info(c, _, _), k = count : { landmark(_, c, _, _) }.

.decl height_ok(d: number)
.decl height_bad(d: number)
.decl in_wall(d: number)
height_ok(d) :- det(d, c, _, _, z), class_info(c, lo, hi), z >= lo, z <= hi.
height_bad(d) :- det(d, _, _, _, _), !height_ok(d).
in_wall(d) :- det(d, _, cx, cy, _), walled(cx, cy).

.decl match(d: number, l: number)
match(d, l) :- det(d, c, cx, cy, _), lm_at(cx, cy, l, c).
match(d, l) :- det(d, c, cx, cy, _), x = cx + 1, lm_at(x, cy, l, c).
match(d, l) :- det(d, c, cx, cy, _), x = cx - 1, lm_at(x, cy, l, c).
match(d, l) :- det(d, c, cx, cy, _), y = cy + 1, lm_at(cx, y, l, c).
match(d, l) :- det(d, c, cx, cy, _), y = cy - 1, lm_at(cx, y, l, c).
match(d, l) :- det(d, c, cx, cy, _), x = cx + 1, y = cy + 1, lm_at(x, y, l, c).
match(d, l) :- det(d, c, cx, cy, _), x = cx + 1, y = cy - 1, lm_at(x, y, l, c).
match(d, l) :- det(d, c, cx, cy, _), x = cx - 1, y = cy + 1, lm_at(x, y, l, c).
match(d, l) :- det(d, c, cx, cy, _), x = cx - 1, y = cy - 1, lm_at(x, y, l, c).

.decl matched(d: number)
.decl unmatched(d: number)
matched(d) :- match(d, _).
unmatched(d) :- det(d, _, _, _, _), !matched(d).

.decl at_node(d: number, n: number)
at_node(d, n) :- det(d, _, cx, cy, _), node_cell(cx, cy, n).
at_node(d, n) :- det(d, _, cx, cy, _), x = cx + 1, node_cell(x, cy, n).
at_node(d, n) :- det(d, _, cx, cy, _), x = cx - 1, node_cell(x, cy, n).
at_node(d, n) :- det(d, _, cx, cy, _), y = cy + 1, node_cell(cx, y, n).
at_node(d, n) :- det(d, _, cx, cy, _), y = cy - 1, node_cell(cx, y, n).

.decl near_nodes(d: number, m: number)
.decl far_nodes(d: number, m: number)
.decl support(d: number, n: number)
near_nodes(d, m) :- at_node(d, n), adj(n, m).
far_nodes(d, m) :- at_node(d, n), two_hop(n, m).
support(d, n) :- match(d, l), landmark(l, _, cx, cy), node_cell(cx, cy, n).

.decl rejected(d: number)
.decl accepted(d: number)
.decl n_accepted(k: number)
rejected(d) :- height_bad(d).
rejected(d) :- in_wall(d).
rejected(d) :- unmatched(d).
accepted(d) :- det(d, _, _, _, _), !rejected(d).
n_accepted(k) :- k = count : accepted(_).

.decl votes(n: number, k: number)
.decl top_votes(k: number)
.decl best(n: number)
votes(n, k) :- support(_, n), k = count : { support(_, n) }.
top_votes(m) :- m = max k : votes(_, k).
best(n) :- votes(n, k), top_votes(k).

.decl pair_consistent(d1: number, d2: number)
pair_consistent(d1, d2) :- accepted(d1), accepted(d2), d1 < d2, at_node(d1, n), near_nodes(d2, n).

.decl class_seen(c: number)
.decl unseen_class(c: number)
class_seen(c) :- accepted(d), det(d, c, _, _, _).
unseen_class(c) :- class_info(c, _, _), !class_seen(c).

.decl lm_expected(l: number)
.decl lm_missing(l: number)
.decl n_missing(k: number)
lm_expected(l) :- at_node(d, n), accepted(d), node(n, cx, cy), lm_at(cx, cy, l, _).
lm_missing(l) :- lm_expected(l), !match(_, l).
n_missing(k) :- k = count : lm_missing(_).

.decl cell_of(d: number, cx: number, cy: number)
.decl crowded(cx: number, cy: number)
.decl lonely(d: number)
cell_of(d, cx, cy) :- det(d, _, cx, cy, _).
crowded(cx, cy) :- cell_of(d1, cx, cy), cell_of(d2, cx, cy), d1 != d2.
lonely(d) :- cell_of(d, cx, cy), !crowded(cx, cy).

.decl score(d: number, k: number)
.decl strong(d: number)
.decl weak(d: number)
.decl sum_z(s: number)
score(d, k) :- accepted(d), k = count : { match(d, _) }.
strong(d) :- score(d, k), k >= 2.
weak(d) :- score(d, k), k < 2.
sum_z(s) :- s = sum z : det(_, _, _, _, z).
)";

constexpr int kClasses = 8;
constexpr int kDetectionsPerFrame = 20;
constexpr int kFrames = 2000;
constexpr int kColdFrames = 500;  // each cold frame first evicts 16 MiB

double ThreadCpuMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) / 1e3;
}

double Percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
}

// Static facts in the proportions landmark 40%, edge 30%, wall 20%,
// node 10%, plus one class_info per class; the grid grows with the count so
// density stays the same.
void LoadStatic(semloc::kb::Database& db, int facts, std::mt19937_64& rng, int* grid,
                std::vector<std::vector<int64_t>>* landmarks) {
  *grid = std::max(10, static_cast<int>(std::sqrt(facts)));
  auto cell = [&] { return static_cast<int64_t>(rng() % static_cast<uint64_t>(*grid)); };
  auto insert = [&](const char* rel, std::vector<int64_t> values) {
    std::vector<Word> t;
    for (int64_t v : values) t.push_back(FromNumber(v));
    db.Find(rel)->Insert(t);
  };
  for (int c = 0; c < kClasses; ++c) insert("class_info", {c, 20 + 10 * c, 120 + 10 * c});
  int n_landmarks = facts * 4 / 10, n_edges = facts * 3 / 10, n_walls = facts * 2 / 10;
  int n_nodes = facts - n_landmarks - n_edges - n_walls - kClasses;
  for (int i = 0; i < n_landmarks; ++i) {
    std::vector<int64_t> lm = {i, static_cast<int64_t>(rng() % kClasses), cell(), cell()};
    insert("landmark", lm);
    landmarks->push_back(lm);
  }
  for (int i = 0; i < n_nodes; ++i) insert("node", {i, cell(), cell()});
  for (int i = 0; i < n_edges; ++i) {
    insert("edge", {static_cast<int64_t>(rng() % static_cast<uint64_t>(n_nodes)),
                    static_cast<int64_t>(rng() % static_cast<uint64_t>(n_nodes))});
  }
  for (int i = 0; i < n_walls; ++i) insert("wall_cell", {cell(), cell()});
}

// Writes one word per cache line of a buffer larger than the core's caches,
// as another process scheduled on the core between two frames would: the
// next frame then starts with cold caches and TLB. On a shared machine such
// frames are the p99 of BM_FrameScoped (a frame after a context switch costs
// 2-3x the median), so BM_FrameScopedCold measures them on purpose.
void EvictCaches(std::vector<uint64_t>& buffer) {
  for (size_t i = 0; i < buffer.size(); i += 8) buffer[i] += i;
  benchmark::DoNotOptimize(buffer.data());
}

void RunFrames(benchmark::State& state, bool cold) {
  const int static_facts = static_cast<int>(state.range(0));
  const int frames = cold ? kColdFrames : kFrames;
  std::vector<uint64_t> eviction_buffer(cold ? size_t{16} << 17 : 0);  // 16 MiB
  semloc::rules::DiagnosticList diagnostics;
  semloc::rules::Program parsed =
      semloc::rules::ParseProgramText(kProgram, "frame_bench.dl", diagnostics);
  semloc::rules::AnalyzedProgram program = semloc::rules::Analyze(std::move(parsed), diagnostics);
  if (diagnostics.HasErrors()) {
    state.SkipWithError("frame_bench.dl does not analyse");
    return;
  }
  semloc::kb::Database db;
  semloc::rules::FrameSession session(program, db, {"det"});
  std::mt19937_64 rng(42);
  int grid = 0;
  std::vector<std::vector<int64_t>> landmarks;
  LoadStatic(db, static_facts, rng, &grid, &landmarks);
  session.Materialize();

  std::vector<std::string> relations;
  std::vector<size_t> static_sizes;
  for (const auto& r : program.relations) {
    relations.push_back(r.name);
    static_sizes.push_back(session.static_size(r.name));
  }

  std::vector<double> frame_us, frame_cpu_us;
  frame_us.reserve(frames);
  frame_cpu_us.reserve(frames);
  uint64_t accepted_total = 0;
  for (auto _ : state) {
    frame_us.clear();
    frame_cpu_us.clear();
    for (int f = 0; f < frames; ++f) {
      // Half the detections sit on a landmark of their class (plausible),
      // the rest anywhere with any class.
      std::vector<std::vector<Word>> dets;
      for (int i = 0; i < kDetectionsPerFrame; ++i) {
        int64_t cls, cx, cy;
        if (i % 2 == 0) {
          const auto& lm = landmarks[rng() % landmarks.size()];
          cls = lm[1], cx = lm[2], cy = lm[3];
        } else {
          cls = static_cast<int64_t>(rng() % kClasses);
          cx = static_cast<int64_t>(rng() % static_cast<uint64_t>(grid));
          cy = static_cast<int64_t>(rng() % static_cast<uint64_t>(grid));
        }
        int64_t z = 10 + static_cast<int64_t>(rng() % 200);
        dets.push_back(
            {FromNumber(i), FromNumber(cls), FromNumber(cx), FromNumber(cy), FromNumber(z)});
      }
      if (cold) EvictCaches(eviction_buffer);
      double cpu_start = ThreadCpuMicros();
      auto start = std::chrono::steady_clock::now();
      session.BeginFrame();
      for (const auto& d : dets) session.Insert("det", d);
      session.Evaluate();
      size_t accepted = session.relation("accepted").size() - session.static_size("accepted");
      size_t rejected = session.relation("rejected").size() - session.static_size("rejected");
      session.EndFrame();
      auto stop = std::chrono::steady_clock::now();
      frame_cpu_us.push_back(ThreadCpuMicros() - cpu_start);
      frame_us.push_back(std::chrono::duration<double, std::micro>(stop - start).count());
      accepted_total += accepted;
      if (accepted + rejected != kDetectionsPerFrame) {
        state.SkipWithError("a detection is neither accepted nor rejected exactly once");
        return;
      }
    }
  }
  for (size_t i = 0; i < relations.size(); ++i) {
    if (session.relation(relations[i]).size() != static_sizes[i]) {
      state.SkipWithError(("EndFrame() did not restore " + relations[i]).c_str());
      return;
    }
  }
  state.counters["p50_us"] = Percentile(frame_us, 0.50);
  state.counters["p99_us"] = Percentile(frame_us, 0.99);
  state.counters["max_us"] = Percentile(frame_us, 1.0);
  state.counters["cpu_p50_us"] = Percentile(frame_cpu_us, 0.50);
  state.counters["cpu_p99_us"] = Percentile(frame_cpu_us, 0.99);
  state.counters["frames"] = static_cast<double>(frame_us.size());
  state.counters["static_facts"] = static_facts;
  // Memory the frames' static lookups read (rules/static_index.h): against
  // the per-core cache size, it explains how the frame cost grows.
  state.counters["static_index_mib"] =
      static_cast<double>(session.engine().StaticIndexBytes()) / (1 << 20);
  state.counters["accepted_per_frame"] =
      static_cast<double>(accepted_total) / static_cast<double>(state.iterations() * frames);
}

// Control for the machine, not the engine: 2000 "frames" of fixed work
// (2,000 independent random reads of a 2.75 MiB table, the size of the
// static indexes at 10^4 facts, ~30 us). Every frame does the same work, so
// its p99/p50 is what the machine adds by itself; compare it with
// BM_FrameScoped's in the same run.
void BM_FixedWorkControl(benchmark::State& state) {
  std::vector<uint64_t> table((size_t{11} << 20) / 32, 1);  // 2.75 MiB
  std::mt19937_64 rng(5);
  std::vector<double> frame_cpu_us;
  uint64_t sum = 0;
  for (auto _ : state) {
    frame_cpu_us.clear();
    for (int f = 0; f < kFrames; ++f) {
      const double start = ThreadCpuMicros();
      for (int i = 0; i < 2000; ++i) sum += table[rng() % table.size()];
      frame_cpu_us.push_back(ThreadCpuMicros() - start);
    }
  }
  benchmark::DoNotOptimize(sum);
  state.counters["cpu_p50_us"] = Percentile(frame_cpu_us, 0.50);
  state.counters["cpu_p99_us"] = Percentile(frame_cpu_us, 0.99);
  state.counters["frames"] = static_cast<double>(frame_cpu_us.size());
}

void BM_FrameScoped(benchmark::State& state) { RunFrames(state, false); }
void BM_FrameScopedCold(benchmark::State& state) { RunFrames(state, true); }
BENCHMARK(BM_FrameScoped)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FrameScopedCold)->Arg(10000)->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FixedWorkControl)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
