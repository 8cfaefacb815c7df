// kb_bench: the fact store's Relation against an SQLite in-memory table doing
// the same work, in one binary:
//   insert  10^6 seeded random binary tuples (set semantics, an index on the
//           second column maintained while inserting), then
//   lookup  10^6 point lookups on the second column, visiting every match.
// Reports ns/op for both, their ratios, and bytes per tuple. Exits 1 when the
// lookup ratio misses the target (kb >= 3x faster than SQLite), so that the
// benchmark can fail.
//
//   build/<dir>/tools/bench/kb_bench [--benchmark_...]
#include <benchmark/benchmark.h>
#include <sqlite3.h>

#include <cstdio>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "kb/relation.h"

namespace {

using semloc::kb::ColumnType;
using semloc::kb::FromNumber;
using semloc::kb::Relation;
using semloc::kb::ToNumber;
using semloc::kb::Word;

constexpr int64_t kTuples = 1'000'000;
constexpr int64_t kLookups = 1'000'000;
constexpr int64_t kDomain = 1'000'000;  // values of both columns: ~1 match per lookup
constexpr uint64_t kSeed = 20261214;
constexpr double kLookupTarget = 3.0;

struct Workload {
  std::vector<std::pair<int64_t, int64_t>> tuples;
  std::vector<int64_t> keys;
};

const Workload& TheWorkload() {
  static const Workload w = [] {
    Workload w;
    std::mt19937_64 rng(kSeed);
    std::uniform_int_distribution<int64_t> value(0, kDomain - 1);
    for (int64_t i = 0; i < kTuples; ++i) w.tuples.emplace_back(value(rng), value(rng));
    for (int64_t i = 0; i < kLookups; ++i) w.keys.push_back(value(rng));
    return w;
  }();
  return w;
}

// Records how many operations one iteration does: the console shows the time
// per operation ("per_op", CPU time with an SI prefix) and the reporter
// below derives CPU ns/op from it.
void SetOpsPerIteration(benchmark::State& state, int64_t ops) {
  state.counters["ops"] = static_cast<double>(ops);
  state.counters["per_op"] =
      benchmark::Counter(static_cast<double>(ops), benchmark::Counter::kIsIterationInvariantRate |
                                                       benchmark::Counter::kInvert);
}

// --- the fact store --------------------------------------------------------

std::unique_ptr<Relation> BuildRelation() {
  auto r = std::make_unique<Relation>(
      "pair", std::vector<ColumnType>{ColumnType::kNumber, ColumnType::kNumber});
  r->EnsureIndex(0b10);
  for (const auto& [a, b] : TheWorkload().tuples) {
    const Word t[2] = {FromNumber(a), FromNumber(b)};
    r->Insert(t);
  }
  return r;
}

void BM_KbInsert(benchmark::State& state) {
  size_t payload = 0, index = 0, size = 0;
  for (auto _ : state) {
    auto r = BuildRelation();
    payload = r->PayloadBytes();
    index = r->IndexBytes();
    size = r->size();
    benchmark::DoNotOptimize(r.get());
    state.PauseTiming();
    r.reset();  // freeing is not part of inserting
    state.ResumeTiming();
  }
  SetOpsPerIteration(state, kTuples);
  state.counters["tuples"] = static_cast<double>(size);
  state.counters["payload_bytes_per_tuple"] = static_cast<double>(payload) / size;
  state.counters["total_bytes_per_tuple"] = static_cast<double>(payload + index) / size;
}

void BM_KbLookup(benchmark::State& state) {
  auto r = BuildRelation();
  int64_t sum = 0, matches = 0;
  for (auto _ : state) {
    for (int64_t key : TheWorkload().keys) {
      const Word k[1] = {FromNumber(key)};
      r->Lookup(0b10, k, [&](uint32_t row) {
        sum += ToNumber(r->Row(row)[0]);
        ++matches;
      });
    }
  }
  benchmark::DoNotOptimize(sum);
  SetOpsPerIteration(state, kLookups);
  state.counters["matches_per_lookup"] =
      static_cast<double>(matches) / (static_cast<double>(kLookups) * state.iterations());
}

// --- SQLite ----------------------------------------------------------------

void Check(int rc, sqlite3* db, const char* what) {
  if (rc != SQLITE_OK && rc != SQLITE_DONE && rc != SQLITE_ROW) {
    throw std::runtime_error(std::string(what) + ": " + sqlite3_errmsg(db));
  }
}

struct SqliteTable {
  sqlite3* db = nullptr;
  SqliteTable() {
    Check(sqlite3_open(":memory:", &db), db, "open");
    // Same semantics as the relation: a set (UNIQUE) with an index on b.
    Check(sqlite3_exec(db,
                       "CREATE TABLE pair(a INTEGER NOT NULL, b INTEGER NOT NULL, UNIQUE(a, b));"
                       "CREATE INDEX pair_b ON pair(b);",
                       nullptr, nullptr, nullptr),
          db, "create");
  }
  ~SqliteTable() { sqlite3_close(db); }
  SqliteTable(const SqliteTable&) = delete;
  SqliteTable& operator=(const SqliteTable&) = delete;

  void InsertAll() {
    sqlite3_stmt* insert = nullptr;
    Check(sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr), db, "begin");
    Check(sqlite3_prepare_v2(db, "INSERT OR IGNORE INTO pair(a, b) VALUES (?, ?)", -1, &insert,
                             nullptr),
          db, "prepare");
    for (const auto& [a, b] : TheWorkload().tuples) {
      sqlite3_bind_int64(insert, 1, a);
      sqlite3_bind_int64(insert, 2, b);
      Check(sqlite3_step(insert), db, "insert");
      sqlite3_reset(insert);
    }
    sqlite3_finalize(insert);
    Check(sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr), db, "commit");
  }

  int64_t Scalar(const char* sql) {
    sqlite3_stmt* s = nullptr;
    Check(sqlite3_prepare_v2(db, sql, -1, &s, nullptr), db, "prepare");
    Check(sqlite3_step(s), db, "step");
    const int64_t v = sqlite3_column_int64(s, 0);
    sqlite3_finalize(s);
    return v;
  }
};

void BM_SqliteInsert(benchmark::State& state) {
  double bytes_per_tuple = 0, size = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto t = std::make_unique<SqliteTable>();
    state.ResumeTiming();
    t->InsertAll();
    state.PauseTiming();
    size = static_cast<double>(t->Scalar("SELECT count(*) FROM pair"));
    bytes_per_tuple =
        static_cast<double>(t->Scalar("PRAGMA page_count") * t->Scalar("PRAGMA page_size")) / size;
    t.reset();
    state.ResumeTiming();
  }
  SetOpsPerIteration(state, kTuples);
  state.counters["tuples"] = size;
  state.counters["total_bytes_per_tuple"] = bytes_per_tuple;
}

void BM_SqliteLookup(benchmark::State& state) {
  SqliteTable t;
  t.InsertAll();
  sqlite3_stmt* select = nullptr;
  Check(sqlite3_prepare_v2(t.db, "SELECT a FROM pair WHERE b = ?", -1, &select, nullptr), t.db,
        "prepare");
  int64_t sum = 0, matches = 0;
  Check(sqlite3_exec(t.db, "BEGIN", nullptr, nullptr, nullptr), t.db, "begin");
  for (auto _ : state) {
    for (int64_t key : TheWorkload().keys) {
      sqlite3_bind_int64(select, 1, key);
      while (sqlite3_step(select) == SQLITE_ROW) {
        sum += sqlite3_column_int64(select, 0);
        ++matches;
      }
      sqlite3_reset(select);
    }
  }
  Check(sqlite3_exec(t.db, "COMMIT", nullptr, nullptr, nullptr), t.db, "commit");
  sqlite3_finalize(select);
  benchmark::DoNotOptimize(sum);
  SetOpsPerIteration(state, kLookups);
  state.counters["matches_per_lookup"] =
      static_cast<double>(matches) / (static_cast<double>(kLookups) * state.iterations());
}

BENCHMARK(BM_KbInsert)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SqliteInsert)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KbLookup)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SqliteLookup)->Unit(benchmark::kMillisecond);

// Console output plus a record of each run's ns/op, for the ratios.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      auto ops = run.counters.find("ops");
      if (ops == run.counters.end() || run.iterations == 0) continue;
      // CPU time: the machine may be shared, and both sides are single-threaded.
      const double ns =
          run.cpu_accumulated_time * 1e9 / static_cast<double>(run.iterations) / ops->second.value;
      ns_per_op_[run.benchmark_name()] = ns;
      char line[128];
      std::snprintf(line, sizeof line, "%-28s %8.1f ns/op\n", run.benchmark_name().c_str(), ns);
      GetOutputStream() << line;
    }
  }
  // kb/SQLite speed ratio for a pair of benchmarks, 0 when one did not run.
  double Ratio(const std::string& kb, const std::string& sqlite) const {
    auto a = ns_per_op_.find(kb);
    auto b = ns_per_op_.find(sqlite);
    if (a == ns_per_op_.end() || b == ns_per_op_.end() || a->second <= 0) return 0;
    return b->second / a->second;
  }

 private:
  std::map<std::string, double> ns_per_op_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  std::fflush(stdout);
  const double insert = reporter.Ratio("BM_KbInsert", "BM_SqliteInsert");
  const double lookup = reporter.Ratio("BM_KbLookup", "BM_SqliteLookup");
  if (insert > 0) std::printf("insert: kb is %.1fx faster than SQLite\n", insert);
  if (lookup > 0) {
    std::printf("lookup: kb is %.1fx faster than SQLite (target >= %.1fx): %s\n", lookup,
                kLookupTarget, lookup >= kLookupTarget ? "PASS" : "FAIL");
    return lookup >= kLookupTarget ? 0 : 1;
  }
  return 0;
}
