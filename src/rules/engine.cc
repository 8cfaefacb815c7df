#include "rules/engine.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <type_traits>

#include "common/error.h"

namespace semloc::rules {
namespace {

// " (--max-tuples)": the option a limit's message names; "" for none.
std::string OptionNote(const std::string& option) {
  return option.empty() ? "" : " (" + option + ")";
}

using kb::ColumnType;
using kb::Word;

int64_t Wrap(uint64_t v) { return static_cast<int64_t>(v); }

// base^exp modulo 2^64 (unsigned arithmetic wraps by definition).
uint64_t UnsignedPow(uint64_t base, uint64_t exp) {
  uint64_t result = 1;
  for (; exp > 0; exp >>= 1) {
    if (exp & 1) result *= base;
    base *= base;
  }
  return result;
}

int64_t IntPow(int64_t base, int64_t exp) {
  if (exp < 0) {
    if (base == 1) return 1;
    if (base == -1) return (exp % 2 == 0) ? 1 : -1;
    return 0;
  }
  return Wrap(UnsignedPow(static_cast<uint64_t>(base), static_cast<uint64_t>(exp)));
}

// a < b for min / max / comparisons of cells of one numeric type.
bool NumericLess(ColumnType type, Word a, Word b) {
  switch (type) {
    case ColumnType::kFloat:
      return kb::ToFloat(a) < kb::ToFloat(b);
    case ColumnType::kUnsigned:
      return a < b;
    default:
      return kb::ToNumber(a) < kb::ToNumber(b);
  }
}

std::string FloatToText(double v) {
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, ec == std::errc() ? ptr : buffer);
}

template <typename T>
bool CompareValues(CompareOp op, T a, T b) {
  switch (op) {
    case CompareOp::kEq:
      return a == b;
    case CompareOp::kNe:
      return a != b;
    case CompareOp::kLt:
      return a < b;
    case CompareOp::kLe:
      return a <= b;
    case CompareOp::kGt:
      return a > b;
    case CompareOp::kGe:
      return a >= b;
    case CompareOp::kMatch:
    case CompareOp::kNotMatch:
    case CompareOp::kContains:
    case CompareOp::kNotContains:
      break;  // symbols only: Engine::TextConstraint
  }
  return false;
}

template <typename T, typename Fn>
void EachInRange(T from, T to, std::optional<T> given_step, Fn&& fn) {
  // Soufflé's order: up from `from` by `step` while below `to`, down while
  // above it; no step: towards `to` by 1 (an unsigned range too: it counts
  // down when from > to); step 0: `from` once unless from = to. Integer
  // steps stop before they would pass `to`, so no value wraps around.
  if (given_step && *given_step == T{0}) {
    if (from != to) fn(from);
    return;
  }
  const bool up = given_step ? *given_step > T{0} : from <= to;
  if constexpr (std::is_integral_v<T>) {
    const auto bits = [](T v) { return static_cast<uint64_t>(v); };
    const uint64_t stride = !given_step ? 1
                            : up        ? bits(*given_step)
                                        : uint64_t{0} - bits(*given_step);
    for (T x = from; up ? x < to : x > to;) {
      fn(x);
      if ((up ? bits(to) - bits(x) : bits(x) - bits(to)) <= stride) return;
      x = static_cast<T>(up ? bits(x) + stride : bits(x) - stride);
    }
  } else {
    const T step = given_step ? *given_step : (up ? T{1} : T{-1});
    for (T x = from; up ? x < to : x > to; x += step) fn(x);
  }
}

}  // namespace

Engine::Engine(const AnalyzedProgram& program, kb::Database& db, EngineOptions options,
               const FunctorRegistry* functors)
    : program_(program), db_(db), options_(options), functors_(functors) {
  for (const RelationInfo& r : program_.relations) {
    kb::Relation& rel = db_.Declare(r.name, r.types, r.attribute_names);
    relations_.push_back(&rel);
    const_relations_.push_back(&rel);
  }
  provenance_.Resize(relations_.size());
  lo_.assign(relations_.size(), 0);
  hi_.assign(relations_.size(), 0);
  size_t registers = 0, aggregates = 0, positives = 0;
  for (const Clause& c : program_.program.clauses) {
    plans_.push_back(CompileClause(program_, c.id, functors_, db_.symbols()));
    const ClausePlan& p = plans_.back();
    registers = std::max(registers, static_cast<size_t>(p.registers));
    aggregates = std::max(aggregates, static_cast<size_t>(p.aggregates));
    positives = std::max(positives, p.atom_relations.size());
    indexed_.emplace_back(p.versions.size(), false);
  }
  regs_.assign(registers + 1, 0);
  pending_.assign(kBatch * kMaxArity, 0);
  rows_.assign(positives + 1, 0);
  accumulators_.assign(aggregates + 1, {});
  stratum_reads_.resize(program_.strata.size());
  for (size_t s = 0; s < program_.strata.size(); ++s) {
    std::vector<bool> seen(relations_.size(), false);
    for (int c : program_.strata[s].clauses) {
      for (int r : plans_[c].atom_relations) {
        if (!seen[r]) stratum_reads_[s].push_back(r);
        seen[r] = true;
      }
    }
  }
  ResetLimits();
}

void Engine::ResetLimits() {
  start_ = std::chrono::steady_clock::now();
  derived_since_reset_ = 0;
  iterations_since_reset_ = 0;
}

void Engine::Run() {
  std::vector<size_t> base(relations_.size(), 0);
  for (size_t s = 0; s < program_.strata.size(); ++s) {
    EvaluateStratum(static_cast<int>(s), base, true);
  }
}

void Engine::LimitHit(const std::string& what) {
  // Name the running rule, or between rules the stratum's first recursive one.
  const ClausePlan* plan = plan_;
  if (plan == nullptr && stratum_ >= 0) {
    const Stratum& st = program_.strata[stratum_];
    for (int c : st.clauses) {
      for (int r : plans_[c].atom_relations) {
        if (program_.relations[r].stratum == stratum_ && plan == nullptr) plan = &plans_[c];
      }
    }
    if (plan == nullptr && !st.clauses.empty()) plan = &plans_[st.clauses.front()];
  }
  std::string rule;
  if (plan != nullptr) {
    const Clause& c = program_.program.clauses[plan->clause];
    rule = " while evaluating the rule at " + c.location.ToString() + ": " + c.text;
  }
  plan_ = nullptr;
  stratum_ = -1;
  ThrowLimit("rule evaluation stopped: " + what + rule +
             "\nhelp: the program may derive without end (e.g. n(x + 1) :- n(x).); fix the "
             "rules or raise the limit");
}

void Engine::Tick() {
  if ((++ticks_ & 0xfff) != 0) return;
  CheckTimeAndSymbols();
}

void Engine::CheckTimeAndSymbols() {
  std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
  if (elapsed.count() > options_.timeout_seconds) {
    LimitHit("more than " + FloatToText(options_.timeout_seconds) + " s" +
             OptionNote(options_.timeout_option));
  }
  if (db_.symbols().text_bytes() > options_.max_symbol_bytes) {
    LimitHit("more than " + std::to_string(options_.max_symbol_bytes >> 20) +
             " MiB of symbol text (strings built by cat, substr or to_string)");
  }
}

void Engine::Derived() {
  ++stats_.derived;
  if (++derived_since_reset_ > options_.max_tuples) {
    LimitHit("more than " + std::to_string(options_.max_tuples) + " tuples derived" +
             OptionNote(options_.max_tuples_option));
  }
}

void Engine::EvaluateStratum(int stratum, std::span<const size_t> base, bool run_unconditional) {
  const Stratum& st = program_.strata[stratum];
  const std::vector<int>& reads = stratum_reads_[stratum];
  stratum_ = stratum;
  // A relation is the stratum's own if its clauses are evaluated here.
  auto own = [&](int r) { return program_.relations[r].stratum == stratum; };
  for (int r : reads) {
    lo_[r] = static_cast<uint32_t>(std::min(base[r], relations_[r]->size()));
    hi_[r] = static_cast<uint32_t>(relations_[r]->size());
  }
  for (bool first = true;; first = false) {
    for (int c : st.clauses) {
      const ClausePlan& plan = plans_[c];
      for (const PlanVersion& version : plan.versions) {
        if (version.delta_position < 0) {
          if (first && run_unconditional) RunVersion(plan, version);
          continue;
        }
        int k = version.delta_position;
        int rk = plan.atom_relations[k];
        if (lo_[rk] >= hi_[rk]) continue;  // empty delta
        bool old_empty = false;
        for (int j = 0; j < k; ++j) old_empty |= lo_[plan.atom_relations[j]] == 0;
        if (old_empty) continue;  // atoms before k read only old rows: none yet
        RunVersion(plan, version);
      }
    }
    ++stats_.iterations;
    if (++iterations_since_reset_ > options_.max_iterations) {
      LimitHit("more than " + std::to_string(options_.max_iterations) + " iterations" +
               OptionNote(options_.max_iterations_option));
    }
    // Every iteration, not every 4096th tick: an iteration can be slow (a
    // join over millions of rows, or strings growing by one a round).
    CheckTimeAndSymbols();
    bool more = false;
    for (int r : reads) {
      uint32_t size = static_cast<uint32_t>(relations_[r]->size());
      lo_[r] = own(r) ? hi_[r] : size;
      hi_[r] = size;
      if (own(r) && lo_[r] < hi_[r]) more = true;
    }
    if (!st.recursive || !more) break;
  }
  stratum_ = -1;
}

void Engine::RunVersion(const ClausePlan& plan, const PlanVersion& version) {
  size_t v = static_cast<size_t>(&version - plan.versions.data());
  if (!indexed_[plan.clause][v]) {
    for (const auto& [relation, mask] : version.indexes) relations_[relation]->EnsureIndex(mask);
    indexed_[plan.clause][v] = true;
  }
  plan_ = &plan;
  delta_position_ = version.delta_position;
  try {
    Exec(version.ops, 0);
    Flush();
  } catch (...) {
    // A limit stopped the rule: what it derived but did not insert is dropped.
    pending_count_ = 0;
    pending_rows_.clear();
    throw;
  }
  plan_ = nullptr;
}

void Engine::Emit(const PlanOp& op) {
  // A version derives into one head relation, so the check below flushes
  // only between versions; the tuple is evaluated straight into the batch
  // and counted once every argument evaluated.
  if (pending_count_ > 0 && pending_relation_ != op.relation) Flush();
  const size_t arity = op.args.size();
  Word* tuple = pending_.data() + pending_count_ * arity;
  for (size_t i = 0; i < arity; ++i) {
    if (!Value(op.args[i], tuple[i])) return;
  }
  pending_relation_ = op.relation;
  if (options_.provenance) {
    pending_rows_.insert(pending_rows_.end(), rows_.begin(),
                         rows_.begin() + static_cast<std::ptrdiff_t>(plan_->atom_relations.size()));
  }
  if (++pending_count_ == kBatch) Flush();
}

void Engine::Flush() {
  if (pending_count_ == 0) return;
  const size_t count = pending_count_;
  pending_count_ = 0;
  kb::Relation& head = *relations_[pending_relation_];
  auto row = static_cast<uint32_t>(head.size());
  head.InsertBatch(std::span<const Word>(pending_.data(), count * head.arity()), count,
                   pending_new_);
  const size_t premises = plan_->atom_relations.size();
  for (size_t i = 0; i < count; ++i) {
    if (!pending_new_[i]) continue;
    if (options_.provenance) {
      PremiseRef refs[33];
      for (size_t j = 0; j < premises; ++j) {
        refs[j] = {static_cast<uint32_t>(plan_->atom_relations[j]),
                   pending_rows_[i * premises + j]};
      }
      provenance_.Record(static_cast<uint32_t>(pending_relation_), row, plan_->clause,
                         std::span<const PremiseRef>(refs, premises));
    }
    ++row;
    Derived();
  }
  pending_rows_.clear();
}

void Engine::FreezeStatic(const std::vector<bool>& frozen) {
  static_indexes_.clear();
  static_indexes_.resize(relations_.size());
  static_storage_ = {};
  auto is_frozen = [&frozen](int r) {
    return r >= 0 && r < static_cast<int>(frozen.size()) && frozen[r];
  };
  for (const ClausePlan& plan : plans_) {
    // A rule deriving a frozen relation has run for the last time (nothing
    // changes what it reads): its lookups need no static index.
    if (is_frozen(plan.head)) continue;
    for (const PlanVersion& version : plan.versions) {
      for (const auto& [relation, mask] : version.indexes) {
        if (mask == 0 || !is_frozen(relation)) continue;
        std::vector<StaticIndex>& built = static_indexes_[relation];
        bool have = false;
        for (const StaticIndex& s : built) have |= s.mask() == mask;
        if (!have) built.emplace_back(*relations_[relation], mask);
      }
    }
  }
  // One block for all of them (huge pages once it reaches 2 MiB), so that
  // a frame's lookups touch few pages: see StaticIndex::MoveTablesTo.
  size_t bytes = 0;
  for (const auto& built : static_indexes_) {
    for (const StaticIndex& s : built) bytes += s.Bytes();
  }
  static_storage_ = kb::LargeArray<std::byte>(bytes);
  std::byte* at = static_storage_.data();
  for (auto& built : static_indexes_) {
    for (StaticIndex& s : built) {
      const size_t size = s.Bytes();
      s.MoveTablesTo(at);
      at += size;
    }
  }
}

size_t Engine::StaticIndexBytes() const { return static_storage_.size(); }

const StaticIndex* Engine::StaticFor(const PlanOp& op, const kb::Relation& rel) const {
  if (static_indexes_.empty()) return nullptr;
  for (const StaticIndex& s : static_indexes_[op.relation]) {
    if (s.mask() == op.mask) return s.size() == rel.size() ? &s : nullptr;
  }
  return nullptr;
}

// match / contains on the symbols' texts; compiled patterns are cached by
// the pattern's symbol id.
bool Engine::TextConstraint(CompareOp op, Word pattern, Word text) {
  const kb::SymbolTable& symbols = db_.symbols();
  const uint32_t pattern_id = kb::ToSymbol(pattern);
  const std::string_view p = symbols.Text(pattern_id);
  const std::string_view t = symbols.Text(kb::ToSymbol(text));
  switch (op) {
    case CompareOp::kMatch:
      return patterns_.Matches(pattern_id, p, t);
    case CompareOp::kNotMatch:
      return !patterns_.Matches(pattern_id, p, t);
    case CompareOp::kContains:
      return TextContains(p, t);
    case CompareOp::kNotContains:
      return !TextContains(p, t);
    default:
      return false;
  }
}

// Registers and constants are most of the expressions the hot loops
// evaluate (keys, checks, head arguments): answer them without the switch.
inline bool Engine::Value(int expr, Word& out) {
  const CompiledExpr& e = plan_->exprs[expr];
  if (e.op == CompiledExpr::Op::kRegister) {
    out = regs_[e.reg];
    return true;
  }
  if (e.op == CompiledExpr::Op::kConst) {
    out = e.value;
    return true;
  }
  return Eval(expr, out);
}

bool Engine::MatchRow(const PlanOp& op, const Word* t, uint32_t row) {
  Tick();
  for (const auto& [column, reg] : op.binds) regs_[reg] = t[column];
  for (const auto& [column, expr] : op.checks) {
    Word v;
    if (!Value(expr, v) || v != t[column]) return false;
  }
  if (op.row_slot >= 0) rows_[op.row_slot] = row;
  for (int slot : op.copy_slots) rows_[slot] = row;  // repeated atoms (plan.h)
  return true;
}

void Engine::Exec(const std::vector<PlanOp>& ops, size_t i) {
  const PlanOp& op = ops[i];
  switch (op.kind) {
    case PlanOp::Kind::kScan: {
      const kb::Relation& rel = *relations_[op.relation];
      uint32_t lo = 0, hi = static_cast<uint32_t>(rel.size());
      if (op.atom_position >= 0) {
        if (op.atom_position == delta_position_) {
          lo = lo_[op.relation];
          hi = hi_[op.relation];
        } else if (op.atom_position < delta_position_) {
          hi = lo_[op.relation];
        } else {
          hi = hi_[op.relation];
        }
      }
      if (op.mask == 0) {
        for (uint32_t r = lo; r < hi; ++r) {
          if (MatchRow(op, rel.Row(r).data(), r)) Exec(ops, i + 1);
        }
        return;
      }
      Word key[32];
      for (size_t j = 0; j < op.key.size(); ++j) {
        if (!Value(op.key[j], key[j])) return;
      }
      const std::span<const Word> k(key, op.key.size());
      // Both lookups yield rows newest first: rows >= hi are newer than this
      // iteration's snapshot; once a row is < lo, the rest are older still.
      if (const StaticIndex* frozen = StaticFor(op, rel)) {
        frozen->Lookup(k, [&](uint32_t r, const Word* t) -> bool {
          if (r >= hi) return true;
          if (r < lo) return false;
          if (MatchRow(op, t, r)) Exec(ops, i + 1);
          return true;
        });
        return;
      }
      rel.Lookup(op.mask, k, [&](uint32_t r) -> bool {
        if (r >= hi) return true;
        if (r < lo) return false;
        if (MatchRow(op, rel.Row(r).data(), r)) Exec(ops, i + 1);
        return true;
      });
      return;
    }
    case PlanOp::Kind::kNegation: {
      const kb::Relation& rel = *relations_[op.relation];
      Word key[32];
      for (size_t j = 0; j < op.key.size(); ++j) {
        if (!Value(op.key[j], key[j])) return;
      }
      std::span<const Word> k(key, op.key.size());
      bool found = false;
      if (op.key.size() == rel.arity()) {
        found = rel.Contains(k);
      } else if (op.mask == 0) {
        found = !rel.empty();
      } else if (const StaticIndex* frozen = StaticFor(op, rel)) {
        frozen->Lookup(k, [&](uint32_t, const Word*) -> bool {
          found = true;
          return false;
        });
      } else {
        rel.Lookup(op.mask, k, [&](uint32_t) -> bool {
          found = true;
          return false;
        });
      }
      if (!found) Exec(ops, i + 1);
      return;
    }
    case PlanOp::Kind::kFilter: {
      Word a, b;
      if (!Value(op.lhs, a) || !Value(op.rhs, b)) return;
      bool pass = false;
      if (op.compare >= CompareOp::kMatch) {
        if (TextConstraint(op.compare, a, b)) Exec(ops, i + 1);
        return;
      }
      switch (op.compare_type) {
        case ColumnType::kNumber:
          pass = CompareValues(op.compare, kb::ToNumber(a), kb::ToNumber(b));
          break;
        case ColumnType::kUnsigned:
          pass = CompareValues(op.compare, kb::ToUnsigned(a), kb::ToUnsigned(b));
          break;
        case ColumnType::kFloat:
          pass = CompareValues(op.compare, kb::ToFloat(a), kb::ToFloat(b));
          break;
        case ColumnType::kSymbol:
          if (op.compare == CompareOp::kEq || op.compare == CompareOp::kNe) {
            pass = CompareValues(op.compare, a, b);
          } else {
            pass = CompareValues(op.compare, db_.symbols().Text(kb::ToSymbol(a)),
                                 db_.symbols().Text(kb::ToSymbol(b)));
          }
          break;
      }
      if (pass) Exec(ops, i + 1);
      return;
    }
    case PlanOp::Kind::kAssign: {
      Word v;
      if (!Value(op.rhs, v)) return;
      regs_[op.reg] = v;
      Exec(ops, i + 1);
      return;
    }
    case PlanOp::Kind::kRange: {
      Word from, to, step = 0;
      if (!Value(op.args[0], from) || !Value(op.args[1], to)) return;
      const bool stepped = op.args.size() > 2;
      if (stepped && !Value(op.args[2], step)) return;
      auto each = [&](Word v) {
        Tick();  // a range of 2^63 values must still meet the time limit
        regs_[op.reg] = v;
        Exec(ops, i + 1);
      };
      // The range in the values' own type (decode), each value back to a cell (encode).
      auto run = [&](auto decode, auto encode) {
        EachInRange(decode(from), decode(to), stepped ? std::optional(decode(step)) : std::nullopt,
                    [&](auto v) { each(encode(v)); });
      };
      if (op.compare_type == ColumnType::kUnsigned) {
        run(kb::ToUnsigned, kb::FromUnsigned);
      } else if (op.compare_type == ColumnType::kFloat) {
        run(kb::ToFloat, kb::FromFloat);
      } else {
        run(kb::ToNumber, kb::FromNumber);
      }
      return;
    }
    case PlanOp::Kind::kAggregate: {
      accumulators_[op.aggregate_id] = Accumulator{};
      Exec(op.body, 0);
      const Accumulator& acc = accumulators_[op.aggregate_id];
      Word result = 0;
      switch (op.aggregate) {
        case AggregateOp::kCount:
          result = kb::FromNumber(static_cast<int64_t>(acc.count));
          break;
        case AggregateOp::kSum:
          result = op.aggregate_type == ColumnType::kFloat ? kb::FromFloat(acc.float_sum)
                                                           : kb::FromNumber(acc.int_sum);
          break;
        case AggregateOp::kMin:
        case AggregateOp::kMax:
          if (!acc.any) return;  // min/max of nothing: no tuple
          result = acc.best;
          break;
        case AggregateOp::kMean:
          if (acc.count == 0) return;
          result = kb::FromFloat(acc.float_sum / static_cast<double>(acc.count));
          break;
      }
      regs_[op.reg] = result;
      Exec(ops, i + 1);
      return;
    }
    case PlanOp::Kind::kAccumulate: {
      Accumulator& acc = accumulators_[op.aggregate_id];
      if (op.target < 0) {
        ++acc.count;
        return;
      }
      Word v;
      if (!Value(op.target, v)) return;
      ++acc.count;
      bool is_float = op.aggregate_type == ColumnType::kFloat;
      switch (op.aggregate) {
        case AggregateOp::kCount:
          break;
        case AggregateOp::kSum:
        case AggregateOp::kMean:
          if (is_float) {
            acc.float_sum += kb::ToFloat(v);
          } else {
            acc.int_sum = Wrap(static_cast<uint64_t>(acc.int_sum) + v);
            acc.float_sum += op.aggregate_type == ColumnType::kUnsigned
                                 ? static_cast<double>(kb::ToUnsigned(v))
                                 : static_cast<double>(kb::ToNumber(v));
          }
          break;
        case AggregateOp::kMin:
        case AggregateOp::kMax: {
          const bool better = !acc.any || (op.aggregate == AggregateOp::kMin
                                               ? NumericLess(op.aggregate_type, v, acc.best)
                                               : NumericLess(op.aggregate_type, acc.best, v));
          if (better) acc.best = v;
          acc.any = true;
          break;
        }
      }
      return;
    }
    case PlanOp::Kind::kInsert:
      Emit(op);
      return;
  }
}

bool Engine::Eval(int index, Word& out) {
  const CompiledExpr& e = plan_->exprs[index];
  using Op = CompiledExpr::Op;
  switch (e.op) {
    case Op::kConst:
      out = e.value;
      return true;
    case Op::kRegister:
      out = regs_[e.reg];
      return true;
    case Op::kNeg: {
      Word a;
      if (!Eval(e.args[0], a)) return false;
      out = e.type == ColumnType::kFloat ? kb::FromFloat(-kb::ToFloat(a)) : Word{0} - a;
      return true;
    }
    case Op::kAdd:
    case Op::kSub:
    case Op::kMul:
    case Op::kDiv:
    case Op::kMod:
    case Op::kPow: {
      Word a, b;
      if (!Eval(e.args[0], a) || !Eval(e.args[1], b)) return false;
      if (e.type == ColumnType::kFloat) {
        double x = kb::ToFloat(a), y = kb::ToFloat(b), r = 0;
        switch (e.op) {
          case Op::kAdd:
            r = x + y;
            break;
          case Op::kSub:
            r = x - y;
            break;
          case Op::kMul:
            r = x * y;
            break;
          case Op::kDiv:
            r = x / y;
            break;
          case Op::kPow:
            r = std::pow(x, y);
            break;
          default:
            return false;
        }
        out = kb::FromFloat(r);
        return true;
      }
      if (e.type == ColumnType::kUnsigned) {
        switch (e.op) {
          case Op::kDiv:
          case Op::kMod:
            if (b == 0) return false;
            out = e.op == Op::kDiv ? a / b : a % b;
            return true;
          case Op::kPow:
            out = UnsignedPow(a, b);
            return true;
          default:  // + - *: the same bits as on numbers
            break;
        }
      }
      int64_t x = kb::ToNumber(a), y = kb::ToNumber(b);
      switch (e.op) {
        case Op::kAdd:
          out = a + b;
          return true;
        case Op::kSub:
          out = a - b;
          return true;
        case Op::kMul:
          out = a * b;
          return true;
        case Op::kDiv:
          if (y == 0) return false;
          if (y == -1) {
            out = Word{0} - a;  // also INT64_MIN / -1, which wraps
            return true;
          }
          out = kb::FromNumber(x / y);
          return true;
        case Op::kMod:
          if (y == 0) return false;
          out = y == -1 ? 0 : kb::FromNumber(x % y);
          return true;
        case Op::kPow:
          out = kb::FromNumber(IntPow(x, y));
          return true;
        default:
          return false;
      }
    }
    case Op::kBitNot:
    case Op::kLogicalNot: {
      Word a;
      if (!Eval(e.args[0], a)) return false;
      out = e.op == Op::kBitNot ? ~a : Word{a == 0};
      return true;
    }
    case Op::kBitAnd:
    case Op::kBitOr:
    case Op::kBitXor:
    case Op::kShiftLeft:
    case Op::kShiftRight:
    case Op::kShiftRightUnsigned:
    case Op::kLogicalAnd:
    case Op::kLogicalOr:
    case Op::kLogicalXor: {
      Word a, b;
      if (!Eval(e.args[0], a) || !Eval(e.args[1], b)) return false;
      // A shift count is taken modulo 64, as x86 shifts do (Soufflé leaves
      // counts outside 0..63 undefined).
      const unsigned count = static_cast<unsigned>(b & 63);
      switch (e.op) {
        case Op::kBitAnd:
          out = a & b;
          break;
        case Op::kBitOr:
          out = a | b;
          break;
        case Op::kBitXor:
          out = a ^ b;
          break;
        case Op::kShiftLeft:
          out = a << count;
          break;
        case Op::kShiftRight:  // arithmetic on numbers, logical on unsigned (Soufflé's)
          out = e.type == ColumnType::kUnsigned ? a >> count
                                                : kb::FromNumber(kb::ToNumber(a) >> count);
          break;
        case Op::kShiftRightUnsigned:
          out = a >> count;
          break;
        case Op::kLogicalAnd:
          out = Word{a != 0 && b != 0};
          break;
        case Op::kLogicalOr:
          out = Word{a != 0 || b != 0};
          break;
        default:  // kLogicalXor
          out = Word{(a != 0) != (b != 0)};
          break;
      }
      return true;
    }
    case Op::kBuiltin:
      return EvalBuiltin(e, out);
    case Op::kUser: {
      Word args[32] = {};
      size_t n = e.args.size();
      if (n > 32) return false;
      for (size_t i = 0; i < n; ++i) {
        if (!Eval(e.args[i], args[i])) return false;
      }
      std::optional<Word> r = e.user->function(std::span<const Word>(args, n), db_.symbols());
      if (!r) return false;
      out = *r;
      return true;
    }
  }
  return false;
}

namespace {

// ftoi, and to_number of a float: truncation toward zero; a value outside
// the int64 range (or not finite) makes the rule not fire.
bool FloatToNumber(double v, Word& out) {
  if (!std::isfinite(v) || v >= 9.2233720368547758e18 || v < -9.2233720368547758e18) return false;
  out = kb::FromNumber(static_cast<int64_t>(v));
  return true;
}

// Truncated; nothing for a float below 0 or from 2^64 up (C++ leaves those
// casts undefined, Soufflé with them).
bool FloatToUnsigned(double v, Word& out) {
  if (!(v > -1.0 && v < 1.8446744073709552e19)) return false;
  out = kb::FromUnsigned(static_cast<uint64_t>(v));
  return true;
}

// As Soufflé's std::stoll / std::stoull: leading white space and a sign,
// then the longest run of digits (the rest ignored). No digits, out of
// range, or (unsigned) a minus: nothing, and the rule does not fire where
// Soufflé aborts the run.
template <typename T>
std::optional<T> LeadingInteger(std::string_view s) {
  size_t at = s.find_first_not_of(" \t\n\v\f\r");
  if (at == std::string_view::npos) return std::nullopt;
  s.remove_prefix(at);
  if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);
  T v = 0;
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc()) return std::nullopt;
  return v;
}

}  // namespace

bool Engine::EvalBuiltin(const CompiledExpr& e, Word& out) {
  Word args[32] = {};
  size_t n = std::min<size_t>(e.args.size(), 32);
  for (size_t i = 0; i < n; ++i) {
    if (!Eval(e.args[i], args[i])) return false;
  }
  kb::SymbolTable& symbols = db_.symbols();
  auto text = [&](size_t i) { return symbols.Text(kb::ToSymbol(args[i])); };
  auto arg_type = [&](size_t i) { return plan_->exprs[e.args[i]].type; };
  auto f = [&](size_t i) { return kb::ToFloat(args[i]); };
  auto set_float = [&](double v) {
    out = kb::FromFloat(v);
    return true;
  };
  switch (e.builtin) {
    case BuiltinFunctor::kCat: {
      std::string s;
      for (size_t i = 0; i < n; ++i) s += text(i);
      out = kb::FromSymbol(symbols.Intern(s));
      return true;
    }
    case BuiltinFunctor::kStrlen:
      out = kb::FromNumber(static_cast<int64_t>(text(0).size()));
      return true;
    case BuiltinFunctor::kSubstr: {
      // As Soufflé (std::string::substr on the converted indices): a start
      // outside [0, size] gives "", a negative length the rest.
      std::string_view s = text(0);
      int64_t from = kb::ToNumber(args[1]), len = kb::ToNumber(args[2]);
      std::string piece;
      if (from >= 0 && static_cast<uint64_t>(from) <= s.size()) {
        piece = s.substr(static_cast<size_t>(from),
                         len < 0 ? std::string_view::npos : static_cast<size_t>(len));
      }
      out = kb::FromSymbol(symbols.Intern(piece));
      return true;
    }
    case BuiltinFunctor::kToString: {
      // Soufflé's to_string is std::to_string: a float with six decimals.
      std::string s = arg_type(0) == ColumnType::kFloat ? std::to_string(f(0))
                      : arg_type(0) == ColumnType::kUnsigned
                          ? std::to_string(kb::ToUnsigned(args[0]))
                          : std::to_string(kb::ToNumber(args[0]));
      out = kb::FromSymbol(symbols.Intern(s));
      return true;
    }
    case BuiltinFunctor::kToNumber:
    case BuiltinFunctor::kToUnsigned: {
      // Between number and unsigned the bits stay (Soufflé's casts).
      const bool to_unsigned = e.builtin == BuiltinFunctor::kToUnsigned;
      switch (arg_type(0)) {
        case ColumnType::kNumber:
        case ColumnType::kUnsigned:
          out = args[0];
          return true;
        case ColumnType::kFloat:
          return to_unsigned ? FloatToUnsigned(f(0), out) : FloatToNumber(f(0), out);
        case ColumnType::kSymbol:
          break;
      }
      if (to_unsigned) {
        auto v = LeadingInteger<uint64_t>(text(0));
        if (v) out = kb::FromUnsigned(*v);
        return v.has_value();
      }
      auto v = LeadingInteger<int64_t>(text(0));
      if (v) out = kb::FromNumber(*v);
      return v.has_value();
    }
    case BuiltinFunctor::kToFloat: {
      if (arg_type(0) == ColumnType::kFloat) {
        out = args[0];
        return true;
      }
      if (arg_type(0) == ColumnType::kNumber)
        return set_float(static_cast<double>(kb::ToNumber(args[0])));
      if (arg_type(0) == ColumnType::kUnsigned)
        return set_float(static_cast<double>(kb::ToUnsigned(args[0])));
      std::string s(text(0));
      if (s.empty()) return false;
      char* end = nullptr;
      double v = std::strtod(s.c_str(), &end);
      if (end != s.c_str() + s.size()) return false;
      return set_float(v);
    }
    case BuiltinFunctor::kOrd:
      // The cell itself: a number, a float's bits, a symbol's table id. Like
      // Soufflé's, the ids follow first use, so they order symbols by when
      // the run met them, not by their text.
      out = args[0];
      return true;
    case BuiltinFunctor::kItof:
      return set_float(static_cast<double>(kb::ToNumber(args[0])));
    case BuiltinFunctor::kFtoi:
      return FloatToNumber(f(0), out);
    case BuiltinFunctor::kItou:
    case BuiltinFunctor::kUtoi:
      out = args[0];  // the 64 bits stay
      return true;
    case BuiltinFunctor::kFtou:
      return FloatToUnsigned(f(0), out);
    case BuiltinFunctor::kUtof:
      return set_float(static_cast<double>(kb::ToUnsigned(args[0])));
    case BuiltinFunctor::kMin:
    case BuiltinFunctor::kMax: {
      bool is_min = e.builtin == BuiltinFunctor::kMin;
      Word best = args[0];
      for (size_t i = 1; i < n; ++i) {
        bool better = false;
        if (e.type == ColumnType::kSymbol) {
          std::string_view a = text(i), b = symbols.Text(kb::ToSymbol(best));
          better = is_min ? a < b : a > b;
        } else {
          better = is_min ? NumericLess(e.type, args[i], best) : NumericLess(e.type, best, args[i]);
        }
        if (better) best = args[i];
      }
      out = best;
      return true;
    }
    case BuiltinFunctor::kAbs:
      if (e.type == ColumnType::kFloat) return set_float(std::fabs(f(0)));
      out =
          e.type == ColumnType::kNumber && kb::ToNumber(args[0]) < 0 ? Word{0} - args[0] : args[0];
      return true;
    case BuiltinFunctor::kSqrt:
      return set_float(std::sqrt(f(0)));
    case BuiltinFunctor::kSin:
      return set_float(std::sin(f(0)));
    case BuiltinFunctor::kCos:
      return set_float(std::cos(f(0)));
    case BuiltinFunctor::kTan:
      return set_float(std::tan(f(0)));
    case BuiltinFunctor::kAsin:
      return set_float(std::asin(f(0)));
    case BuiltinFunctor::kAcos:
      return set_float(std::acos(f(0)));
    case BuiltinFunctor::kAtan:
      return set_float(std::atan(f(0)));
    case BuiltinFunctor::kAtan2:
      return set_float(std::atan2(f(0), f(1)));
    case BuiltinFunctor::kExp:
      return set_float(std::exp(f(0)));
    case BuiltinFunctor::kLog:
      return set_float(std::log(f(0)));
    case BuiltinFunctor::kFloor:
      return set_float(std::floor(f(0)));
    case BuiltinFunctor::kCeil:
      return set_float(std::ceil(f(0)));
    case BuiltinFunctor::kRound:
      return set_float(std::round(f(0)));
    case BuiltinFunctor::kRange:  // generated by PlanOp::kRange, never a single value
      return false;
    case BuiltinFunctor::kAutoinc:
      out = kb::FromNumber(autoinc_++);
      return true;
  }
  return false;
}

}  // namespace semloc::rules
