// closure_bench: the rule engine on non-linear recursion and on repeated
// body atoms, each timed against a baseline program in the same process
// that derives the same tuples the cheap way:
//  - BM_Closure/<nodes>/<linear>: transitive closure of the chain
//    edge(i, i + 1), i < nodes, by path(x, z) :- path(x, y), edge(y, z)
//    (linear = 1: one join result per path, the baseline) or by
//    path(x, z) :- path(x, y), path(y, z) (linear = 0: about nodes^3 / 6
//    join results, nearly all of them repeats of a path already known);
//  - BM_RepeatedAtom/<copies>: r(x, y) :- edge(x, y), ..., edge(x, y) with
//    `copies` identical atoms over the same chain (copies = 1 is the
//    baseline).
// Each run checks its result size (nodes * (nodes + 1) / 2 paths, `nodes`
// r tuples) and reports it as `tuples`; SkipWithError on a mismatch.
// One iteration each (BM_Closure/2000/0 alone takes ~45 s of CPU);
// tools/bench/rules/closure.sh runs the binary several times, prints
// medians and the ratios (non-linear / linear, 2000 copies / one atom) and
// fails when a ratio exceeds its limit.
#include <benchmark/benchmark.h>

#include <string>

#include "kb/database.h"
#include "kb/value.h"
#include "rules/analysis.h"
#include "rules/diagnostics.h"
#include "rules/engine.h"
#include "rules/parser.h"

namespace {

using semloc::kb::FromNumber;
using semloc::kb::Word;

// Parses, analyses, plans and evaluates `text` over the chain of `nodes`
// edges (loaded untimed into a fresh database each iteration: planning is
// timed because a body's size costs there too); SkipWithError unless
// relation `result` ends with `expected` tuples.
void RunChain(benchmark::State& state, const std::string& text, int nodes, const char* result,
              size_t expected) {
  size_t size = 0;
  for (auto _ : state) {
    state.PauseTiming();
    semloc::kb::Database db;
    semloc::kb::Relation& edge =
        db.Declare("edge", {semloc::kb::ColumnType::kNumber, semloc::kb::ColumnType::kNumber});
    for (int i = 0; i < nodes; ++i) {
      const Word t[2] = {FromNumber(i), FromNumber(i + 1)};
      edge.Insert(t);
    }
    state.ResumeTiming();
    semloc::rules::DiagnosticList diagnostics;
    semloc::rules::AnalyzedProgram program = semloc::rules::Analyze(
        semloc::rules::ParseProgramText(text, "closure_bench.dl", diagnostics), diagnostics);
    if (diagnostics.HasErrors()) {
      state.SkipWithError("closure_bench.dl does not analyse");
      return;
    }
    semloc::rules::EngineOptions options;
    options.timeout_seconds = 3600;
    semloc::rules::Engine engine(program, db, options);
    engine.Run();
    size = db.Find(result)->size();
  }
  state.counters["tuples"] = static_cast<double>(size);
  if (size != expected) {
    state.SkipWithError(
        ("wrong result size " + std::to_string(size) + ", expected " + std::to_string(expected))
            .c_str());
  }
}

constexpr const char* kDecls =
    ".decl edge(x: number, y: number)\n.decl path(x: number, y: number)\n"
    ".decl r(x: number, y: number)\n";

void BM_Closure(benchmark::State& state) {
  const int nodes = static_cast<int>(state.range(0));
  const bool linear = state.range(1) != 0;
  std::string text = std::string(kDecls) + "path(x, y) :- edge(x, y).\n" +
                     (linear ? "path(x, z) :- path(x, y), edge(y, z).\n"
                             : "path(x, z) :- path(x, y), path(y, z).\n");
  RunChain(state, text, nodes, "path", static_cast<size_t>(nodes) * (nodes + 1) / 2);
}
BENCHMARK(BM_Closure)
    ->ArgNames({"nodes", "linear"})
    ->ArgsProduct({{500, 1000, 2000}, {1, 0}})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->Iterations(1);

void BM_RepeatedAtom(benchmark::State& state) {
  const int copies = static_cast<int>(state.range(0));
  std::string text = std::string(kDecls) + "r(x, y) :- edge(x, y)";
  for (int i = 1; i < copies; ++i) text += ", edge(x, y)";
  text += ".\n";
  RunChain(state, text, 2000, "r", 2000);
}
BENCHMARK(BM_RepeatedAtom)
    ->ArgNames({"copies"})
    ->Arg(1)
    ->Arg(2000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
