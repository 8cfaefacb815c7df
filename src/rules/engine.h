// Engine: evaluates an analysed program bottom-up on a kb::Database.
//
// Contract:
//  - The constructor declares every relation of the program in `db` (an
//    existing relation must have the same types) and compiles every clause
//    once into a ClausePlan; the indexes a plan version needs are built
//    (Relation::EnsureIndex) just before it first runs.
//  - Run() evaluates the strata in dependency order; rows already present
//    in a relation (loaded facts) are input. Within a recursive stratum the
//    evaluation is semi-naive: a relation's delta is the range of rows added
//    in the previous iteration (kb::Relation rows are append-only and
//    insertion-ordered, so no separate delta relations are needed).
//  - Rules insert into their head relation while lookups on it run
//    (kb::Relation allows this); a lookup only visits the rows of the
//    iteration's snapshot, so new rows wait for the next iteration. Derived
//    tuples are therefore buffered and inserted in batches (in derivation
//    order, kb::Relation::InsertBatch, whose prefetching overlaps the dedup
//    probes' cache misses); every batch is flushed before the clause
//    version that derived it returns, so the result is the same.
//  - Set semantics and deterministic order: results are the rows of each
//    relation in insertion order, the same on every run.
//  - Limits: more than max_tuples derived tuples, more than max_iterations
//    fixpoint iterations, more than timeout_seconds of evaluation (checked
//    at least once an iteration), or more than max_symbol_bytes of symbol
//    text throw Error(kLimit) naming the limit and the rule that was
//    running; memory is bounded through max_tuples and max_symbol_bytes.
//  - Arithmetic on numbers wraps around (two's complement). String functors
//    follow Soufflé's C++ library calls: substr(s, i, n) is s.substr(i, n)
//    with "" for a start outside [0, strlen] and the rest for n < 0;
//    to_number reads as std::stoll (white space, sign, digits, rest ignored);
//    to_string(float) is std::to_string (six decimals). Where Soufflé aborts
//    the run (division or modulo by zero, to_number of a string without
//    digits) the rule does not fire for that binding.
//  - autoinc() counts 0, 1, 2, ... over the engine's life (frames included),
//    in evaluation order; a tuple derived twice keeps its first number.
//  - With provenance on, each derived tuple records its clause and premise
//    rows (rules/provenance.h).
//  - FreezeStatic() lets lookups into relations that no longer change read
//    a StaticIndex (rules/static_index.h) instead of the kb::Relation index;
//    the results and their order are the same.
//  - Not thread-safe; one Engine per database at a time.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "kb/database.h"
#include "kb/large_array.h"
#include "rules/analysis.h"
#include "rules/functors.h"
#include "rules/plan.h"
#include "rules/provenance.h"
#include "rules/static_index.h"
#include "rules/text_constraint.h"

namespace semloc::rules {

struct EngineOptions {
  bool provenance = false;
  uint64_t max_tuples = 10'000'000;
  uint64_t max_iterations = 1'000'000;
  double timeout_seconds = 60;
  // The options that set the limits, named in a limit's message so that the
  // user knows what to raise (`semloc serve` calls the time --query-timeout);
  // empty where the command has no such option: the message names none.
  std::string max_tuples_option = "--max-tuples";
  std::string max_iterations_option = "--max-iterations";
  std::string timeout_option = "--timeout";
  // Symbol text the database may hold before evaluation stops: strings that
  // cat/substr/to_string build grow without adding many tuples
  // (s(cat(X, "a")) :- s(X). takes 1e5 iterations to hold 5 GB).
  uint64_t max_symbol_bytes = uint64_t{1} << 30;
};

struct EngineStats {
  uint64_t derived = 0;     // tuples the rules added
  uint64_t iterations = 0;  // fixpoint iterations over all strata
};

class Engine {
 public:
  Engine(const AnalyzedProgram& program, kb::Database& db, EngineOptions options = {},
         const FunctorRegistry* functors = nullptr);
  Engine(const Engine&) = delete;
  Engine& operator=(const Engine&) = delete;

  void Run();

  const AnalyzedProgram& program() const { return program_; }
  kb::Database& database() { return db_; }
  kb::Relation& relation(int id) { return *relations_[id]; }
  const std::vector<const kb::Relation*>& relations() const { return const_relations_; }
  const Provenance& provenance() const { return provenance_; }
  Provenance& mutable_provenance() { return provenance_; }
  const EngineStats& stats() const { return stats_; }
  const EngineOptions& options() const { return options_; }

  // Evaluates stratum `stratum`, treating the rows >= base[r] of every
  // relation r as new (the delta). Clauses without positive body atoms
  // (facts, assignments) run only when `run_unconditional`. Used by Run()
  // with base all zero and by FrameSession with the pre-frame sizes.
  void EvaluateStratum(int stratum, std::span<const size_t> base, bool run_unconditional);
  // Restarts the limit counters and the clock (FrameSession: per frame).
  void ResetLimits();
  // Builds a StaticIndex for every lookup mask the plans use on each
  // relation r with frozen[r] (FrameSession: the relations frames never
  // change, after Materialize) and serves those lookups from it while the
  // relation keeps as many rows as it has now: should it grow or shrink
  // after all, its lookups go back to the kb::Relation index. A relation
  // emptied and refilled to the same size is not noticed, so freeze only
  // relations nothing writes to any more.
  void FreezeStatic(const std::vector<bool>& frozen);
  // Bytes held by the static indexes (tools/bench/rules/frame_bench.cc).
  size_t StaticIndexBytes() const;

 private:
  struct Accumulator {
    uint64_t count = 0;
    int64_t int_sum = 0;
    double float_sum = 0;
    kb::Word best = 0;
    bool any = false;
  };

  void RunVersion(const ClausePlan& plan, const PlanVersion& version);
  void Exec(const std::vector<PlanOp>& ops, size_t i);
  // Binds and checks the row's words `t` (row id `row`) against op.
  bool MatchRow(const PlanOp& op, const kb::Word* t, uint32_t row);
  // The static index serving op's lookup, or nullptr.
  const StaticIndex* StaticFor(const PlanOp& op, const kb::Relation& rel) const;
  bool Value(int expr, kb::Word& out);  // Eval with a fast path for registers, constants
  // match / contains and their negations on two symbol cells.
  bool TextConstraint(CompareOp op, kb::Word pattern, kb::Word text);
  bool Eval(int expr, kb::Word& out);
  bool EvalBuiltin(const CompiledExpr& e, kb::Word& out);
  void Emit(const PlanOp& op);
  void Flush();
  void Derived();
  void Tick();
  void CheckTimeAndSymbols();  // the time and symbol-text limits, now
  [[noreturn]] void LimitHit(const std::string& what);

  const AnalyzedProgram& program_;
  kb::Database& db_;
  EngineOptions options_;
  const FunctorRegistry* functors_;
  std::vector<kb::Relation*> relations_;
  std::vector<const kb::Relation*> const_relations_;
  std::vector<ClausePlan> plans_;                // by clause id
  std::vector<std::vector<bool>> indexed_;       // by clause id, version: its indexes are built
  std::vector<std::vector<int>> stratum_reads_;  // relations read by positive atoms
  std::vector<std::vector<StaticIndex>> static_indexes_;  // by relation; empty until frozen
  kb::LargeArray<std::byte> static_storage_;              // the static indexes' tables
  Provenance provenance_;
  EngineStats stats_;
  TextPatterns patterns_;  // match's compiled patterns, by the pattern's symbol id

  // Evaluation state of the running version.
  const ClausePlan* plan_ = nullptr;
  int stratum_ = -1;  // the stratum being evaluated, for limit messages
  int delta_position_ = -1;
  std::vector<uint32_t> lo_, hi_;  // per relation: delta rows [lo, hi)
  std::vector<kb::Word> regs_;
  std::vector<uint32_t> rows_;  // premise rows by positive atom position
  std::vector<Accumulator> accumulators_;
  // Derived tuples awaiting insertion into relation pending_relation_
  // (arity words each) and, with provenance, their premise rows.
  static constexpr size_t kBatch = 64;
  static constexpr size_t kMaxArity = 32;  // kb::ColumnMask has 32 bits
  int pending_relation_ = -1;
  size_t pending_count_ = 0;
  std::vector<kb::Word> pending_;  // kBatch x kMaxArity words, filled from the front
  std::vector<uint32_t> pending_rows_;
  bool pending_new_[kBatch] = {};
  uint64_t ticks_ = 0;
  int64_t autoinc_ = 0;  // the next autoinc() value (never reset: ids stay unique)
  uint64_t derived_since_reset_ = 0;
  uint64_t iterations_since_reset_ = 0;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace semloc::rules
