#include "rules/frame_session.h"

#include <functional>

#include "common/error.h"

namespace semloc::rules {
namespace {

// Calls fn(relation name, negated_or_aggregated) for each atom of a body.
void VisitAtoms(const std::vector<Literal>& body, bool inside,
                const std::function<void(const std::string&, bool)>& fn);
void VisitExpr(const Expr& e, const std::function<void(const std::string&, bool)>& fn) {
  if (e.kind == Expr::Kind::kAggregate) VisitAtoms(e.aggregate_body, true, fn);
  for (const ExprPtr& a : e.args) VisitExpr(*a, fn);
}
void VisitAtoms(const std::vector<Literal>& body, bool inside,
                const std::function<void(const std::string&, bool)>& fn) {
  for (const Literal& l : body) {
    if (l.kind == Literal::Kind::kComparison) {
      VisitExpr(*l.lhs, fn);
      VisitExpr(*l.rhs, fn);
      continue;
    }
    fn(l.atom.relation, inside || l.kind == Literal::Kind::kNegatedAtom);
    for (const ExprPtr& a : l.atom.args) VisitExpr(*a, fn);
  }
}

}  // namespace

FrameSession::FrameSession(const AnalyzedProgram& program, kb::Database& db,
                           const std::vector<std::string>& frame_relations, EngineOptions options,
                           const FunctorRegistry* functors)
    : program_(program), engine_(program, db, options, functors) {
  size_t n = program_.relations.size();
  frame_relation_.assign(n, false);
  volatile_.assign(n, false);
  for (const std::string& name : frame_relations) {
    int id = program_.RelationId(name);
    if (id < 0) ThrowInput("frame relation '" + name + "' is not declared in the program");
    frame_relation_[id] = volatile_[id] = true;
  }
  std::vector<bool> nonmonotone(n, false);
  // Strata come in dependency order, so one pass settles both properties.
  stratum_mode_.assign(program_.strata.size(), Mode::kStatic);
  for (size_t s = 0; s < program_.strata.size(); ++s) {
    const Stratum& st = program_.strata[s];
    bool is_volatile = false, recompute = false;
    for (int r : st.relations) is_volatile |= volatile_[r];
    for (bool changed = true; changed;) {  // recursion inside the stratum
      changed = false;
      for (int c : st.clauses) {
        VisitAtoms(program_.program.clauses[c].body, false,
                   [&](const std::string& name, bool negative) {
                     int r = program_.RelationId(name);
                     if (r < 0 || !volatile_[r]) return;
                     if (!is_volatile) changed = true;
                     is_volatile = true;
                     if (negative || nonmonotone[r]) recompute = true;
                   });
      }
    }
    if (!is_volatile) continue;
    stratum_mode_[s] = recompute ? Mode::kRecompute : Mode::kIncremental;
    for (int r : st.relations) {
      volatile_[r] = true;
      nonmonotone[r] = recompute;
      if (recompute && frame_relation_[r]) {
        ThrowInput("frame relation '" + program_.relations[r].name +
                   "' is derived by rules that negate or aggregate frame data; make the frame "
                   "relation input-only and derive into another relation");
      }
    }
  }
}

int FrameSession::Id(const std::string& name) const {
  int id = program_.RelationId(name);
  if (id < 0) ThrowInput("relation '" + name + "' is not declared in the program");
  return id;
}

kb::Relation& FrameSession::relation(const std::string& name) { return engine_.relation(Id(name)); }

size_t FrameSession::static_size(const std::string& name) const {
  return static_sizes_.empty() ? 0 : static_sizes_[Id(name)];
}

bool FrameSession::IsRecomputed(const std::string& name) const {
  int s = program_.relations[Id(name)].stratum;
  return s >= 0 && stratum_mode_[s] == Mode::kRecompute;
}

bool FrameSession::IsVolatile(const std::string& name) const { return volatile_[Id(name)]; }

void FrameSession::Materialize() {
  if (in_frame_) ThrowRuntime("FrameSession::Materialize called inside a frame");
  engine_.ResetLimits();
  engine_.Run();
  size_t n = program_.relations.size();
  static_sizes_.resize(n);
  saved_.assign(n, {});
  for (size_t r = 0; r < n; ++r) {
    kb::Relation& rel = engine_.relation(static_cast<int>(r));
    // Frames read the static rows through the indexes: lay them out so that
    // each key's rows are contiguous (kb::Relation::Freeze).
    rel.Freeze();
    static_sizes_[r] = rel.size();
    int s = program_.relations[r].stratum;
    if (s >= 0 && stratum_mode_[s] == Mode::kRecompute) {
      for (uint32_t row = 0; row < rel.size(); ++row) {
        std::span<const kb::Word> t = rel.Row(row);
        saved_[r].insert(saved_[r].end(), t.begin(), t.end());
      }
    }
  }
  // Frames never change the relations that are not volatile: their lookups
  // can read compact read-only indexes (rules/static_index.h), which touch
  // two cache lines per hit where a kb index walk touches four; that is what
  // a frame pays once the static indexes outgrow the caches.
  std::vector<bool> frozen(n);
  for (size_t r = 0; r < n; ++r) frozen[r] = !volatile_[r];
  engine_.FreezeStatic(frozen);
  zeros_.assign(n, 0);
  materialized_ = true;
}

void FrameSession::BeginFrame() {
  if (!materialized_) ThrowRuntime("FrameSession::BeginFrame called before Materialize");
  if (in_frame_) ThrowRuntime("FrameSession::BeginFrame called inside a frame");
  in_frame_ = true;
  engine_.ResetLimits();
}

bool FrameSession::Insert(const std::string& name, std::span<const kb::Word> tuple) {
  if (!in_frame_) ThrowRuntime("FrameSession::Insert called outside a frame");
  int id = Id(name);
  if (!frame_relation_[id]) {
    ThrowInput("relation '" + name + "' is not a frame relation of this session");
  }
  return engine_.relation(id).Insert(tuple);
}

void FrameSession::Evaluate() {
  if (!in_frame_) ThrowRuntime("FrameSession::Evaluate called outside a frame");
  for (size_t s = 0; s < program_.strata.size(); ++s) {
    switch (stratum_mode_[s]) {
      case Mode::kStatic:
        break;
      case Mode::kIncremental:
        engine_.EvaluateStratum(static_cast<int>(s), static_sizes_, false);
        break;
      case Mode::kRecompute:
        for (int r : program_.strata[s].relations) {
          engine_.relation(r).Truncate(0);
          engine_.mutable_provenance().Truncate(static_cast<uint32_t>(r), 0);
        }
        engine_.EvaluateStratum(static_cast<int>(s), zeros_, true);
        break;
    }
  }
}

void FrameSession::EndFrame() {
  if (!in_frame_) return;
  for (size_t r = 0; r < program_.relations.size(); ++r) {
    if (!volatile_[r]) continue;
    kb::Relation& rel = engine_.relation(static_cast<int>(r));
    int s = program_.relations[r].stratum;
    if (s >= 0 && stratum_mode_[s] == Mode::kRecompute) {
      rel.Truncate(0);
      engine_.mutable_provenance().Truncate(static_cast<uint32_t>(r), 0);
      size_t arity = rel.arity();
      const std::vector<kb::Word>& rows = saved_[r];
      if (arity == 0 && static_sizes_[r] > 0) rel.Insert({});
      for (size_t i = 0; arity > 0 && i + arity <= rows.size(); i += arity) {
        rel.Insert(std::span<const kb::Word>(rows.data() + i, arity));
      }
    } else if (rel.size() > static_sizes_[r]) {
      rel.Truncate(static_sizes_[r]);
      engine_.mutable_provenance().Truncate(static_cast<uint32_t>(r), static_sizes_[r]);
    }
  }
  in_frame_ = false;
}

}  // namespace semloc::rules
