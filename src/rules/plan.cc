#include "rules/plan.h"

#include <algorithm>
#include <map>
#include <set>

#include "common/error.h"

namespace semloc::rules {
namespace {

using kb::ColumnType;

void CollectAggregates(const Expr& e, std::vector<const Expr*>& out) {
  for (const ExprPtr& a : e.args) CollectAggregates(*a, out);
  if (e.kind == Expr::Kind::kAggregate) out.push_back(&e);
}

// Two positive atoms are the same premise when they name the same relation
// and every argument is the same variable or the same number or string
// constant: both must then match the very same row (relations are sets), so
// the second one filters nothing and binds nothing. A wildcard, a float, an
// arithmetic expression or a functor call makes the atom distinct (kept as
// written).
bool SameTerm(const Expr& a, const Expr& b) {
  if (a.kind != b.kind) return false;
  switch (a.kind) {
    case Expr::Kind::kVariable:
    case Expr::Kind::kString:
      return a.name == b.name;
    case Expr::Kind::kNumber:
      return a.number == b.number;
    default:  // floats too: 0.0 == -0.0, but they are different values
      return false;
  }
}
bool SameAtom(const Atom& a, const Atom& b) {
  if (a.relation != b.relation || a.args.size() != b.args.size()) return false;
  for (size_t i = 0; i < a.args.size(); ++i) {
    if (!SameTerm(*a.args[i], *b.args[i])) return false;
  }
  return true;
}

// For each positive atom of `body` (source order), the position of the first
// atom that is the same premise (SameAtom), its own position if none.
std::vector<int> FirstCopies(const std::vector<Literal>& body) {
  std::vector<const Atom*> atoms;
  for (const Literal& l : body) {
    if (l.kind == Literal::Kind::kAtom) atoms.push_back(&l.atom);
  }
  std::vector<int> first(atoms.size());
  for (size_t i = 0; i < atoms.size(); ++i) {
    first[i] = static_cast<int>(i);
    for (size_t j = 0; j < i; ++j) {
      if (first[j] == static_cast<int>(j) && SameAtom(*atoms[i], *atoms[j])) {
        first[i] = static_cast<int>(j);
        break;
      }
    }
  }
  return first;
}

CompareOp ParseCompare(const std::string& op) {
  if (op == "=") return CompareOp::kEq;
  if (op == "!=") return CompareOp::kNe;
  if (op == "<") return CompareOp::kLt;
  if (op == "<=") return CompareOp::kLe;
  if (op == ">") return CompareOp::kGt;
  if (op == "match") return CompareOp::kMatch;
  if (op == "!match") return CompareOp::kNotMatch;
  if (op == "contains") return CompareOp::kContains;
  if (op == "!contains") return CompareOp::kNotContains;
  return CompareOp::kGe;
}

class Compiler {
 public:
  Compiler(const AnalyzedProgram& program, int clause_id, const FunctorRegistry* functors,
           kb::SymbolTable& symbols)
      : program_(program),
        clause_(program.program.clauses[clause_id]),
        types_(program.clause_types[clause_id]),
        functors_(functors),
        symbols_(symbols) {}

  ClausePlan Run() {
    plan_.clause = clause_.id;
    plan_.head = program_.clause_heads[clause_.id];
    for (const Literal& l : clause_.body) {
      if (l.kind == Literal::Kind::kAtom) {
        int r = program_.RelationId(l.atom.relation);
        plan_.atom_relations.push_back(r);
      }
    }
    int positives = static_cast<int>(plan_.atom_relations.size());
    const std::vector<int> first_copy = FirstCopies(clause_.body);
    for (int k = positives == 0 ? -1 : 0; k < positives; ++k) {
      // A version with the delta on a repeated atom derives nothing: its
      // first copy reads only rows older than the delta, and both copies
      // must match the same row. (With 2000 copies of one atom, planning
      // the 1999 empty versions was cubic: 34 s.)
      if (k >= 0 && first_copy[k] != k) continue;
      regs_.clear();
      placed_aggregates_.clear();
      PlanVersion version;
      version.delta_position = k;
      std::set<std::string> bound;
      indexes_.clear();
      PlanBody(clause_.body, bound, k, true, version.ops);
      version.indexes = indexes_;
      PlanOp insert;
      insert.kind = PlanOp::Kind::kInsert;
      insert.relation = plan_.head;
      for (const ExprPtr& a : clause_.head.args) insert.args.push_back(Compile(*a));
      version.ops.push_back(std::move(insert));
      plan_.versions.push_back(std::move(version));
      plan_.registers = std::max(plan_.registers, next_reg_);
    }
    plan_.aggregates = next_aggregate_;
    return std::move(plan_);
  }

 private:
  ColumnType TypeOf(const Expr& e) const {
    auto it = types_.expressions.find(&e);
    return it == types_.expressions.end() ? ColumnType::kNumber : it->second;
  }

  int Add(CompiledExpr e) {
    plan_.exprs.push_back(std::move(e));
    return static_cast<int>(plan_.exprs.size()) - 1;
  }

  int Register(const std::string& name) {
    auto it = regs_.find(name);
    if (it != regs_.end()) return it->second;
    int r = next_reg_++;
    regs_[name] = r;
    return r;
  }

  int Compile(const Expr& e) {
    CompiledExpr c;
    c.type = TypeOf(e);
    switch (e.kind) {
      case Expr::Kind::kVariable:
        c.op = CompiledExpr::Op::kRegister;
        c.reg = Register(e.name);
        break;
      case Expr::Kind::kWildcard:
        ThrowRuntime("internal error: wildcard compiled as a value");
      case Expr::Kind::kNumber:
        c.value = c.type == ColumnType::kFloat ? kb::FromFloat(static_cast<double>(e.number))
                                               : kb::FromNumber(e.number);
        break;
      case Expr::Kind::kFloat:
        c.value = kb::FromFloat(e.real);
        break;
      case Expr::Kind::kString:
        c.value = kb::FromSymbol(symbols_.Intern(e.name));
        break;
      case Expr::Kind::kUnary:
        c.op = e.name == "bnot"   ? CompiledExpr::Op::kBitNot
               : e.name == "lnot" ? CompiledExpr::Op::kLogicalNot
                                  : CompiledExpr::Op::kNeg;
        c.args = {Compile(*e.args[0])};
        break;
      case Expr::Kind::kBinary: {
        using Op = CompiledExpr::Op;
        static const std::map<std::string, Op, std::less<>> kOps = {
            {"+", Op::kAdd},           {"-", Op::kSub},
            {"*", Op::kMul},           {"/", Op::kDiv},
            {"%", Op::kMod},           {"^", Op::kPow},
            {"band", Op::kBitAnd},     {"bor", Op::kBitOr},
            {"bxor", Op::kBitXor},     {"bshl", Op::kShiftLeft},
            {"bshr", Op::kShiftRight}, {"bshru", Op::kShiftRightUnsigned},
            {"land", Op::kLogicalAnd}, {"lor", Op::kLogicalOr},
            {"lxor", Op::kLogicalXor}};
        c.op = kOps.at(e.name);
        c.args = {Compile(*e.args[0]), Compile(*e.args[1])};
        break;
      }
      case Expr::Kind::kFunctor: {
        const BuiltinInfo* info = FindBuiltin(e.name);
        if (info == nullptr) ThrowRuntime("internal error: unknown functor " + e.name);
        c.op = CompiledExpr::Op::kBuiltin;
        c.builtin = info->id;
        c.name = e.name;
        for (const ExprPtr& a : e.args) c.args.push_back(Compile(*a));
        break;
      }
      case Expr::Kind::kUserFunctor: {
        c.op = CompiledExpr::Op::kUser;
        c.name = e.name;
        c.user = ResolveUserFunctor(e);
        for (const ExprPtr& a : e.args) c.args.push_back(Compile(*a));
        break;
      }
      case Expr::Kind::kCast:  // the value itself: as changes no bits
        return Compile(*e.args[0]);
      case Expr::Kind::kAggregate: {
        auto it = placed_aggregates_.find(&e);
        if (it == placed_aggregates_.end()) ThrowRuntime("internal error: aggregate not placed");
        c.op = CompiledExpr::Op::kRegister;
        c.reg = it->second;
        break;
      }
    }
    return Add(std::move(c));
  }

  const FunctorRegistry::Entry* ResolveUserFunctor(const Expr& e) {
    const FunctorRegistry::Entry* entry = functors_ ? functors_->Find(e.name) : nullptr;
    auto sig = program_.functors.find(e.name);
    if (entry == nullptr) {
      ThrowInput(e.location.ToString() + ": error: functor '@" + e.name +
                 "' is declared but no implementation is registered\nhelp: register it in the "
                 "FunctorRegistry given to the engine, or remove the call");
    }
    if (sig != program_.functors.end() &&
        (sig->second.parameters != entry->parameters || sig->second.result != entry->result)) {
      ThrowInput(sig->second.location.ToString() + ": error: the declaration of functor '@" +
                 e.name + "' does not match its registered signature\nhelp: declare it with " +
                 "the parameter and result types the implementation has");
    }
    return entry;
  }

  // Every variable of `e` bound and every aggregate in it placed (or, with
  // `ready_aggregates`, placed or computable now).
  bool Bound(const Expr& e, const std::set<std::string>& bound,
             bool ready_aggregates = false) const {
    switch (e.kind) {
      case Expr::Kind::kVariable:
        return bound.count(e.name) > 0;
      case Expr::Kind::kWildcard:
        return false;
      case Expr::Kind::kAggregate:
        return placed_aggregates_.count(&e) > 0 || (ready_aggregates && AggregateReady(e, bound));
      default:
        for (const ExprPtr& a : e.args) {
          if (!Bound(*a, bound, ready_aggregates)) return false;
        }
        return true;
    }
  }

  // An aggregate can be computed once every variable it shares with its
  // enclosing scope is bound (ClauseTypes::correlated; the others are local
  // to it).
  bool AggregateReady(const Expr& agg, const std::set<std::string>& bound) const {
    auto it = types_.correlated.find(&agg);
    if (it == types_.correlated.end()) return true;
    return std::all_of(it->second.begin(), it->second.end(),
                       [&](const std::string& v) { return bound.count(v) > 0; });
  }

  // Places the aggregates inside `e` that are ready; true if all are placed.
  bool PlaceAggregates(const Expr& e, std::set<std::string>& bound, std::vector<PlanOp>& ops) {
    std::vector<const Expr*> aggs;
    CollectAggregates(e, aggs);
    for (const Expr* agg : aggs) {
      if (placed_aggregates_.count(agg)) continue;
      if (!AggregateReady(*agg, bound)) return false;
      PlanOp op;
      op.kind = PlanOp::Kind::kAggregate;
      op.aggregate = agg->aggregate_op;
      op.aggregate_id = next_aggregate_++;
      op.reg = next_reg_++;
      std::set<std::string> inner = bound;
      PlanBody(agg->aggregate_body, inner, -1, false, op.body);
      PlanOp acc;
      acc.kind = PlanOp::Kind::kAccumulate;
      acc.aggregate = agg->aggregate_op;
      acc.aggregate_id = op.aggregate_id;
      if (!agg->args.empty()) {
        acc.target = Compile(*agg->args[0]);
        acc.aggregate_type = TypeOf(*agg->args[0]);
      }
      op.aggregate_type = acc.aggregate_type;
      op.target = acc.target;
      op.body.push_back(std::move(acc));
      placed_aggregates_[agg] = op.reg;
      ops.push_back(std::move(op));
    }
    return true;
  }

  bool TryPlaceOther(const Literal& l, std::set<std::string>& bound, std::vector<PlanOp>& ops) {
    if (l.kind == Literal::Kind::kNegatedAtom) {
      for (const ExprPtr& a : l.atom.args) {
        if (a->kind != Expr::Kind::kWildcard && !Bound(*a, bound, true)) return false;
      }
      for (const ExprPtr& a : l.atom.args) {
        if (a->kind != Expr::Kind::kWildcard) PlaceAggregates(*a, bound, ops);
      }
      PlanOp op;
      op.kind = PlanOp::Kind::kNegation;
      op.relation = program_.RelationId(l.atom.relation);
      for (size_t i = 0; i < l.atom.args.size(); ++i) {
        if (l.atom.args[i]->kind == Expr::Kind::kWildcard) continue;
        op.mask |= kb::ColumnMask{1} << i;
        op.key.push_back(Compile(*l.atom.args[i]));
      }
      kb::ColumnMask full = l.atom.args.size() >= 32
                                ? ~kb::ColumnMask{0}
                                : (kb::ColumnMask{1} << l.atom.args.size()) - 1;
      if (op.mask != 0 && op.mask != full) indexes_.push_back({op.relation, op.mask});
      ops.push_back(std::move(op));
      return true;
    }
    // Comparison: an assignment X = expr when X is free, else a filter.
    // X = range(...) (the parser leaves no other range call): a generator,
    // and when X is bound already, a generator of a fresh register and the
    // filter X = it.
    for (int side = 0; side < 2 && l.op == "="; ++side) {
      const Expr& var = side == 0 ? *l.lhs : *l.rhs;
      const Expr& value = side == 0 ? *l.rhs : *l.lhs;
      if (var.kind != Expr::Kind::kVariable || !IsRangeCall(value) || !Bound(value, bound, true))
        continue;
      PlaceAggregates(value, bound, ops);
      PlanOp op;
      op.kind = PlanOp::Kind::kRange;
      op.compare_type = TypeOf(value);
      for (const ExprPtr& a : value.args) op.args.push_back(Compile(*a));
      const bool check = bound.count(var.name) > 0;
      op.reg = check ? next_reg_++ : Register(var.name);
      bound.insert(var.name);
      const int reg = op.reg;
      const ColumnType type = op.compare_type;
      ops.push_back(std::move(op));
      if (check) ops.push_back(RegisterEquals(reg, type, Compile(var)));
      return true;
    }
    for (int side = 0; side < 2 && l.op == "="; ++side) {
      const Expr& var = side == 0 ? *l.lhs : *l.rhs;
      const Expr& value = side == 0 ? *l.rhs : *l.lhs;
      if (var.kind == Expr::Kind::kVariable && !bound.count(var.name) &&
          Bound(value, bound, true)) {
        PlaceAggregates(value, bound, ops);
        PlanOp op;
        op.kind = PlanOp::Kind::kAssign;
        op.rhs = Compile(value);
        op.reg = Register(var.name);
        bound.insert(var.name);
        ops.push_back(std::move(op));
        return true;
      }
    }
    if (!Bound(*l.lhs, bound, true) || !Bound(*l.rhs, bound, true)) {
      return false;
    }
    PlaceAggregates(*l.lhs, bound, ops);
    PlaceAggregates(*l.rhs, bound, ops);
    PlanOp op;
    op.kind = PlanOp::Kind::kFilter;
    op.compare = ParseCompare(l.op);
    op.lhs = Compile(*l.lhs);
    op.rhs = Compile(*l.rhs);
    op.compare_type = plan_.exprs[op.lhs].type;
    ops.push_back(std::move(op));
    return true;
  }

  int BoundColumns(const Atom& atom, const std::set<std::string>& bound) const {
    int n = 0;
    for (const ExprPtr& a : atom.args) {
      if (a->kind != Expr::Kind::kWildcard && Bound(*a, bound)) ++n;
    }
    return n;
  }

  // An atom's argument that is an expression over variables bound neither
  // before the atom nor by its own columns (p(Y - 1) scanned before the atom
  // that binds Y: the delta atom of a recursive rule, or the greedy order):
  // the column's value is kept in `reg` and compared with the expression once
  // its variables are bound.
  struct DeferredCheck {
    int reg = 0;
    const Expr* expr = nullptr;
  };

  void PlaceAtom(const Atom& atom, int position, bool is_delta, std::set<std::string>& bound,
                 std::vector<PlanOp>& ops, std::vector<DeferredCheck>& deferred) {
    PlanOp op;
    op.kind = PlanOp::Kind::kScan;
    op.relation = program_.RelationId(atom.relation);
    op.atom_position = position;
    op.row_slot = position;
    const std::set<std::string> before = bound;
    std::vector<std::pair<int, const Expr*>> post_checks;
    auto fresh_variable = [&](const Expr& a) {
      return a.kind == Expr::Kind::kVariable && !before.count(a.name);
    };
    // The atom's own variables first, so that an expression over them
    // (p(X, X + 1)) is a check on the same row.
    for (size_t i = 0; i < atom.args.size(); ++i) {
      const Expr& a = *atom.args[i];
      if (!fresh_variable(a)) continue;
      if (bound.count(a.name)) {
        post_checks.push_back({static_cast<int>(i), &a});  // repeated in this atom: p(X, X)
      } else {
        op.binds.push_back({static_cast<int>(i), Register(a.name)});
        bound.insert(a.name);
      }
    }
    for (size_t i = 0; i < atom.args.size(); ++i) {
      const Expr& a = *atom.args[i];
      int column = static_cast<int>(i);
      if (a.kind == Expr::Kind::kWildcard || fresh_variable(a)) continue;
      if (Bound(a, before) && !is_delta) {
        op.mask |= kb::ColumnMask{1} << i;
        op.key.push_back(Compile(a));
      } else if (Bound(a, bound)) {
        post_checks.push_back({column, &a});
      } else {
        int reg = next_reg_++;
        op.binds.push_back({column, reg});
        deferred.push_back({reg, &a});
      }
    }
    for (const auto& [column, expr] : post_checks) op.checks.push_back({column, Compile(*expr)});
    if (op.mask != 0) indexes_.push_back({op.relation, op.mask});
    ops.push_back(std::move(op));
  }

  // The filter reg = expr of a DeferredCheck, once every variable of expr is
  // bound (its aggregates placed first); false while some is not.
  bool TryPlaceDeferred(const DeferredCheck& d, std::set<std::string>& bound,
                        std::vector<PlanOp>& ops) {
    if (!Bound(*d.expr, bound, true)) return false;
    PlaceAggregates(*d.expr, bound, ops);
    ops.push_back(RegisterEquals(d.reg, TypeOf(*d.expr), Compile(*d.expr)));
    return true;
  }

  // The filter register `reg` (of `type`) = expression `expr`.
  PlanOp RegisterEquals(int reg, ColumnType type, int expr) {
    CompiledExpr read;
    read.op = CompiledExpr::Op::kRegister;
    read.reg = reg;
    read.type = type;
    PlanOp op;
    op.kind = PlanOp::Kind::kFilter;
    op.compare = CompareOp::kEq;
    op.compare_type = type;
    op.lhs = Add(std::move(read));
    op.rhs = expr;
    return op;
  }

  void PlanBody(const std::vector<Literal>& body, std::set<std::string>& bound, int delta_position,
                bool top_level, std::vector<PlanOp>& ops) {
    // Repeated atoms (SameAtom) are scanned once, by their first copy, which
    // also fills the copies' premise slots (provenance lists every atom as
    // written). The first copy has the smallest position, so it reads the
    // rows every copy would have read (see Engine::Exec's row ranges).
    std::vector<std::pair<int, const Atom*>> atoms;  // (position, atom)
    std::vector<std::vector<int>> copies;            // per entry of `atoms`
    std::vector<const Literal*> others;
    const std::vector<int> first_copy = FirstCopies(body);
    std::vector<int> entry_of(first_copy.size(), -1);
    int position = 0;
    for (const Literal& l : body) {
      if (l.kind == Literal::Kind::kAtom) {
        const int first = first_copy[position];
        if (first == position) {
          entry_of[position] = static_cast<int>(atoms.size());
          atoms.push_back({top_level ? position : -1, &l.atom});
          copies.emplace_back();
        } else if (top_level) {
          copies[entry_of[first]].push_back(position);
        }
        ++position;
      } else {
        others.push_back(&l);
      }
    }
    std::vector<DeferredCheck> deferred;
    auto place_others = [&] {
      for (bool progress = true; progress;) {
        progress = false;
        for (auto it = others.begin(); it != others.end();) {
          if (TryPlaceOther(**it, bound, ops)) {
            it = others.erase(it);
            progress = true;
          } else {
            ++it;
          }
        }
        for (auto it = deferred.begin(); it != deferred.end();) {
          if (TryPlaceDeferred(*it, bound, ops)) {
            it = deferred.erase(it);
            progress = true;
          } else {
            ++it;
          }
        }
      }
    };
    auto place = [&](size_t entry, bool is_delta) {
      PlaceAtom(*atoms[entry].second, atoms[entry].first, is_delta, bound, ops, deferred);
      ops.back().copy_slots = std::move(copies[entry]);
      atoms.erase(atoms.begin() + static_cast<std::ptrdiff_t>(entry));
      copies.erase(copies.begin() + static_cast<std::ptrdiff_t>(entry));
    };
    if (delta_position >= 0) place(static_cast<size_t>(entry_of[delta_position]), true);
    while (true) {
      place_others();
      if (atoms.empty()) break;
      size_t best = 0;
      int best_score = -1;
      for (size_t i = 0; i < atoms.size(); ++i) {
        int score = BoundColumns(*atoms[i].second, bound);
        if (score > best_score) {
          best = i;
          best_score = score;
        }
      }
      place(best, false);
    }
    if (!others.empty()) {
      ThrowRuntime(others.front()->location.ToString() +
                   ": internal error: a literal could not be scheduled (ungrounded variable)");
    }
    if (!deferred.empty()) {
      ThrowRuntime(deferred.front().expr->location.ToString() +
                   ": internal error: an atom's argument could not be checked (ungrounded "
                   "variable)");
    }
  }

  const AnalyzedProgram& program_;
  const Clause& clause_;
  const ClauseTypes& types_;
  const FunctorRegistry* functors_;
  kb::SymbolTable& symbols_;
  ClausePlan plan_;
  std::map<std::string, int> regs_;
  std::map<const Expr*, int> placed_aggregates_;
  std::vector<std::pair<int, kb::ColumnMask>> indexes_;
  int next_reg_ = 0;
  int next_aggregate_ = 0;
};

}  // namespace

ClausePlan CompileClause(const AnalyzedProgram& program, int clause_id,
                         const FunctorRegistry* functors, kb::SymbolTable& symbols) {
  return Compiler(program, clause_id, functors, symbols).Run();
}

}  // namespace semloc::rules
