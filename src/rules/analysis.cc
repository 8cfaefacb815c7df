#include "rules/analysis.h"

#include <algorithm>
#include <deque>
#include <functional>
#include <set>

#include "common/error.h"
#include "common/text.h"
#include "rules/functors.h"
#include "rules/parser.h"
#include "rules/text_constraint.h"

namespace semloc::rules {
namespace {

using kb::ColumnType;

// A type during inference: the three column types, an integer literal that
// may still become a float, or "unknown" (an error was already reported).
// kPoly: integer literals alone (they fit number, unsigned and float);
// kIntPoly: integer literals under an integral operator (1 band 3, 7 % 2),
// which fit number and unsigned but not float.
enum class Type { kSymbol, kNumber, kFloat, kUnsigned, kPoly, kIntPoly, kUnknown };

Type FromColumn(ColumnType t) {
  switch (t) {
    case ColumnType::kSymbol:
      return Type::kSymbol;
    case ColumnType::kNumber:
      return Type::kNumber;
    case ColumnType::kUnsigned:
      return Type::kUnsigned;
    case ColumnType::kFloat:
      return Type::kFloat;
  }
  return Type::kUnknown;
}

bool Numeric(Type t) {
  return t == Type::kNumber || t == Type::kFloat || t == Type::kUnsigned || t == Type::kPoly ||
         t == Type::kIntPoly;
}

// Unifies two types for an operator or comparison; kUnknown if incompatible.
std::optional<Type> Unify(Type a, Type b) {
  if (a == Type::kUnknown || b == Type::kUnknown) return Type::kUnknown;
  if (a == b) return a;
  if (a == Type::kPoly && Numeric(b)) return b;
  if (b == Type::kPoly && Numeric(a)) return a;
  const auto integral = [](Type t) { return t == Type::kNumber || t == Type::kUnsigned; };
  if (a == Type::kIntPoly && integral(b)) return b;
  if (b == Type::kIntPoly && integral(a)) return a;
  return std::nullopt;
}

ColumnType Concrete(Type t) {
  switch (t) {
    case Type::kSymbol:
      return ColumnType::kSymbol;
    case Type::kFloat:
      return ColumnType::kFloat;
    case Type::kUnsigned:
      return ColumnType::kUnsigned;
    default:
      return ColumnType::kNumber;
  }
}

// "a number", "an unsigned": a type name for a message.
std::string ATypeName(Type t) {
  return t == Type::kUnknown ? "an unknown" : kb::ColumnTypeWithArticle(Concrete(t));
}

// Calls fn(expr) for every variable occurrence in `e`, including aggregates.
void ForEachVariable(const Expr& e, const std::function<void(const Expr&)>& fn);
void ForEachVariable(const std::vector<Literal>& body, const std::function<void(const Expr&)>& fn);

void ForEachVariable(const Expr& e, const std::function<void(const Expr&)>& fn) {
  if (e.kind == Expr::Kind::kVariable) fn(e);
  for (const ExprPtr& a : e.args) ForEachVariable(*a, fn);
  if (e.kind == Expr::Kind::kAggregate) ForEachVariable(e.aggregate_body, fn);
}

void ForEachVariable(const std::vector<Literal>& body, const std::function<void(const Expr&)>& fn) {
  for (const Literal& l : body) {
    ForEachTopExpression(l, [&](const Expr& e) { ForEachVariable(e, fn); });
  }
}

// Calls fn(atom, negated_or_aggregated) for every atom of a body, recursing
// into aggregate bodies (whose atoms count as "aggregated").
void ForEachAtom(const std::vector<Literal>& body, bool inside_aggregate,
                 const std::function<void(const Atom&, bool)>& fn);

void ForEachAtomInExpr(const Expr& e, const std::function<void(const Atom&, bool)>& fn) {
  if (e.kind == Expr::Kind::kAggregate) ForEachAtom(e.aggregate_body, true, fn);
  for (const ExprPtr& a : e.args) ForEachAtomInExpr(*a, fn);
}

void ForEachAtom(const std::vector<Literal>& body, bool inside_aggregate,
                 const std::function<void(const Atom&, bool)>& fn) {
  for (const Literal& l : body) {
    if (l.kind != Literal::Kind::kComparison) {
      fn(l.atom, inside_aggregate || l.kind == Literal::Kind::kNegatedAtom);
    }
    ForEachTopExpression(l, [&](const Expr& e) { ForEachAtomInExpr(e, fn); });
  }
}

class ClauseChecker {
 public:
  ClauseChecker(const AnalyzedProgram& program, const Clause& clause, DiagnosticList& diagnostics,
                bool head_inferred)
      : program_(program),
        clause_(clause),
        diagnostics_(diagnostics),
        head_inferred_(head_inferred) {}

  ClauseTypes Run() {
    std::vector<const Expr*> head;
    for (const ExprPtr& a : clause_.head.args) head.push_back(a.get());
    FindCorrelated(clause_.body, head, {});
    CheckAtoms();
    InferVariableTypes(clause_.body);
    RefineLiteralTypedVariables();
    CheckHead();
    CheckBody(clause_.body);
    std::set<std::string> bound;
    Ground(clause_.body, bound);
    for (const ExprPtr& a : clause_.head.args) RequireBound(*a, bound, "the rule head");
    if (!failed_) CheckSubtypes(clause_.body, {}, head_inferred_ ? nullptr : &clause_.head);
    for (const auto& [name, type] : var_types_) {
      if (type != Type::kUnknown) types_.variables[name] = Concrete(type);
    }
    return std::move(types_);
  }

  bool failed() const { return failed_; }
  // "location name" of every variable reported as not grounded: such a
  // variable is often also a singleton, and one diagnostic is enough.
  const std::set<std::string>& ungrounded() const { return ungrounded_; }

 private:
  void Error(const SourceLocation& where, std::string message, std::string help) {
    diagnostics_.AddError(where, std::move(message), std::move(help));
    failed_ = true;
  }

  const RelationInfo* Relation(const Atom& atom) const {
    int id = program_.RelationId(atom.relation);
    return id < 0 ? nullptr : &program_.relations[id];
  }

  // The type attribute i of `rel` demands; kUnknown when there is no such
  // attribute or its declared type did not resolve.
  static Type AttributeType(const RelationInfo* rel, size_t i) {
    if (rel == nullptr || i >= rel->types.size()) return Type::kUnknown;
    if (i < rel->type_resolved.size() && !rel->type_resolved[i]) return Type::kUnknown;
    return FromColumn(rel->types[i]);
  }

  // Unknown relations and arity mismatches, for the head and every body atom.
  void CheckAtoms() {
    CheckAtom(clause_.head, true);
    ForEachAtom(clause_.body, false, [&](const Atom& atom, bool) { CheckAtom(atom, false); });
  }

  void CheckAtom(const Atom& atom, bool is_head) {
    const RelationInfo* rel = Relation(atom);
    if (rel == nullptr && IsTextConstraint(atom.relation)) {
      Error(atom.location,
            "'" + atom.relation + "' takes 2 arguments, given " + std::to_string(atom.args.size()),
            atom.relation == "match" ? "write match(pattern, text), e.g. match(\"door.*\", C)"
                                     : "write contains(part, text), e.g. contains(\"plate\", C)");
      return;
    }
    if (rel == nullptr) {
      const size_t dot = atom.relation.rfind('.');
      // A qualified name is a component instance's relation (parser.h).
      const std::string help = dot != std::string::npos
                                   ? "declare " + atom.relation.substr(dot + 1) +
                                         " in the component that '" + atom.relation.substr(0, dot) +
                                         "' is an instance of (.init " +
                                         atom.relation.substr(0, dot) + " = ...), or fix the name"
                                   : "declare it, e.g. .decl " + atom.relation + "(" +
                                         std::string(atom.args.empty() ? "" : "x: symbol") + ")" +
                                         (is_head ? "" : ", or fix the name");
      Error(atom.location,
            "relation '" + atom.relation + "' is not declared" +
                program_.DidYouMeanRelation(atom.relation),
            help);
      return;
    }
    if (rel->types.size() != atom.args.size() && !(is_head && head_inferred_)) {
      Error(atom.location,
            "arity mismatch: relation '" + atom.relation + "' has " +
                std::to_string(rel->types.size()) + " attribute" +
                (rel->types.size() == 1 ? "" : "s") + " but is used here with " +
                std::to_string(atom.args.size()),
            ArityHelp(*rel));
    }
  }

  // Points at the declaration; a relation declared without a location (one
  // of a database or knowledge base, declared by the host) is spelled out
  // instead, since there is nothing in the source to point at.
  static std::string ArityHelp(const RelationInfo& rel) {
    std::string where = rel.location.ToString();
    if (!where.empty()) return "match its declaration at " + where;
    std::string signature = rel.name + "(";
    for (size_t i = 0; i < rel.types.size(); ++i) {
      if (i) signature += ", ";
      if (i < rel.attribute_names.size()) signature += rel.attribute_names[i] + ": ";
      signature += kb::ColumnTypeName(rel.types[i]);
    }
    return "match its declaration, " + signature + ")";
  }

  // ---- types ---------------------------------------------------------------

  void SetVarType(const Expr& var, Type t, const std::string& where) {
    auto it = var_types_.find(var.name);
    if (it == var_types_.end()) {
      var_types_[var.name] = t;
      var_type_origin_[var.name] = where;
      return;
    }
    std::optional<Type> u = Unify(it->second, t);
    if (!u) {
      Error(var.location,
            "type mismatch: variable '" + var.name + "' is " + ATypeName(t) + " here but " +
                ATypeName(it->second) + " in " + var_type_origin_[var.name],
            "use one type for a variable; convert with to_string, to_number, to_unsigned, itof or "
            "ftoi");
      it->second = Type::kUnknown;
      return;
    }
    it->second = *u;
  }

  // Variable types come from positive atoms first, then from assignments
  // X = expr (iterated, since one assignment may type the next).
  void InferVariableTypes(const std::vector<Literal>& body) {
    for (const Literal& l : body) {
      if (l.kind != Literal::Kind::kAtom) continue;
      const RelationInfo* rel = Relation(l.atom);
      if (rel == nullptr) continue;
      for (size_t i = 0; i < l.atom.args.size() && i < rel->types.size(); ++i) {
        const Expr& a = *l.atom.args[i];
        if (a.kind == Expr::Kind::kVariable && AttributeType(rel, i) != Type::kUnknown) {
          SetVarType(a, AttributeType(rel, i),
                     "'" + l.atom.relation + "' attribute " + std::to_string(i + 1));
        }
      }
    }
    // Aggregate bodies type their own variables.
    std::function<void(const Expr&)> visit = [&](const Expr& e) {
      if (e.kind == Expr::Kind::kAggregate) InferVariableTypes(e.aggregate_body);
      for (const ExprPtr& a : e.args) visit(*a);
    };
    for (const Literal& l : body) {
      if (l.kind == Literal::Kind::kComparison) {
        visit(*l.lhs);
        visit(*l.rhs);
      }
    }
    for (int round = 0; round < 8; ++round) {
      bool changed = false;
      for (const Literal& l : body) {
        if (l.kind != Literal::Kind::kComparison || l.op != "=") continue;
        for (int side = 0; side < 2; ++side) {
          const Expr& var = side == 0 ? *l.lhs : *l.rhs;
          const Expr& value = side == 0 ? *l.rhs : *l.lhs;
          if (var.kind != Expr::Kind::kVariable || var_types_.count(var.name)) continue;
          std::optional<Type> t = Peek(value);
          if (t && *t != Type::kUnknown) {
            var_types_[var.name] = *t;
            var_type_origin_[var.name] = "an assignment";
            changed = true;
          }
        }
      }
      if (!changed) break;
    }
  }

  // Type of a variable, wildcard or literal, shared by Peek and Check:
  // nullopt for a wildcard or a variable not typed yet (Check reports those
  // as kUnknown). Literal numbers are kPoly: they fit number and float.
  static bool IsLeaf(const Expr& e) {
    return e.kind == Expr::Kind::kVariable || e.kind == Expr::Kind::kWildcard ||
           e.kind == Expr::Kind::kNumber || e.kind == Expr::Kind::kFloat ||
           e.kind == Expr::Kind::kString;
  }
  std::optional<Type> LeafType(const Expr& e) const {
    switch (e.kind) {
      case Expr::Kind::kVariable: {
        auto it = var_types_.find(e.name);
        if (it == var_types_.end()) return std::nullopt;
        return it->second;
      }
      case Expr::Kind::kNumber:
        return e.unsigned_literal ? Type::kUnsigned : Type::kPoly;
      case Expr::Kind::kFloat:
        return Type::kFloat;
      case Expr::Kind::kString:
        return Type::kSymbol;
      default:
        return std::nullopt;
    }
  }

  // Type of an expression without reporting errors (nullopt if not yet known).
  std::optional<Type> Peek(const Expr& e) {
    if (IsLeaf(e)) return LeafType(e);
    switch (e.kind) {
      case Expr::Kind::kUnary: {
        auto a = Peek(*e.args[0]);
        return a ? IntegralIfIntegerOperator(e, *a) : a;
      }
      case Expr::Kind::kBinary: {
        auto a = Peek(*e.args[0]);
        auto b = Peek(*e.args[1]);
        if (!a || !b) return std::nullopt;
        auto u = Unify(*a, *b);
        return u ? IntegralIfIntegerOperator(e, *u) : Type::kUnknown;
      }
      case Expr::Kind::kFunctor: {
        const BuiltinInfo* info = FindBuiltin(e.name);
        if (info == nullptr) return Type::kUnknown;
        if (info->result) return FromColumn(*info->result);
        std::optional<Type> t;
        for (const ExprPtr& a : e.args) {
          auto at = Peek(*a);
          if (!at) return std::nullopt;
          t = t ? Unify(*t, *at).value_or(Type::kUnknown) : *at;
        }
        return t;
      }
      case Expr::Kind::kUserFunctor: {
        auto it = program_.functors.find(e.name);
        if (it == program_.functors.end()) return Type::kUnknown;
        return FromColumn(it->second.result);
      }
      case Expr::Kind::kCast:
        return CastType(e);
      case Expr::Kind::kAggregate: {
        if (e.aggregate_op == AggregateOp::kCount) return Type::kNumber;
        if (e.aggregate_op == AggregateOp::kMean) return Type::kFloat;
        return Peek(*e.args[0]);
      }
      default:  // leaves: answered by LeafType above
        break;
    }
    return std::nullopt;
  }

  // Checks an expression bottom-up, reports errors, returns its type.
  Type Check(const Expr& e) {
    if (IsLeaf(e)) return LeafType(e).value_or(Type::kUnknown);
    switch (e.kind) {
      case Expr::Kind::kUnary: {
        Type t = Check(*e.args[0]);
        if (e.name != "-") {
          if (t == Type::kSymbol || t == Type::kFloat) {
            Error(e.location, "'" + e.name + "' applied to " + ATypeName(t),
                  "'" + e.name + "' takes a number; convert with " +
                      (t == Type::kFloat ? "ftoi(X)" : "to_number(S)"));
            return Type::kUnknown;
          }
          return t == Type::kUnknown || t == Type::kUnsigned ? t
                 : t == Type::kPoly || t == Type::kIntPoly   ? Type::kIntPoly
                                                             : Type::kNumber;
        }
        if (t == Type::kSymbol || t == Type::kUnsigned) {
          Error(e.location, "unary minus applied to " + ATypeName(t),
                t == Type::kSymbol ? "negate numbers or floats only"
                                   : "negate numbers or floats only; convert with to_number(X)");
          return Type::kUnknown;
        }
        return t;
      }
      case Expr::Kind::kBinary: {
        Type a = Check(*e.args[0]);
        Type b = Check(*e.args[1]);
        if (a == Type::kUnknown || b == Type::kUnknown) return Type::kUnknown;
        if (a == Type::kSymbol || b == Type::kSymbol) {
          Error(e.location, "arithmetic '" + e.name + "' on a symbol",
                e.name == "+" ? "join symbols with cat(a, b)"
                              : "convert with to_number(S) before computing");
          return Type::kUnknown;
        }
        std::optional<Type> u = Unify(a, b);
        if (!u) {
          Error(e.location,
                "type mismatch: '" + e.name + "' between " + ATypeName(a) + " and " + ATypeName(b),
                a == Type::kUnsigned || b == Type::kUnsigned
                    ? "convert one side with to_unsigned(X) or to_number(X)"
                    : "convert one side with itof(X) or ftoi(X)");
          return Type::kUnknown;
        }
        if (IsIntegralOperator(e.name) && *u == Type::kFloat) {
          Error(e.location, "'" + e.name + "' is not defined on floats",
                e.name == "%" ? "use numbers, or fmod-like arithmetic"
                              : "'" + e.name + "' takes numbers; convert a float with ftoi(X)");
          return Type::kUnknown;
        }
        return IntegralIfIntegerOperator(e, *u);
      }
      case Expr::Kind::kFunctor:
        return CheckBuiltin(e);
      case Expr::Kind::kUserFunctor:
        return CheckUserFunctor(e);
      case Expr::Kind::kCast:
        return CheckCast(e);
      case Expr::Kind::kAggregate: {
        CheckBody(e.aggregate_body);
        if (e.aggregate_op == AggregateOp::kCount) return Type::kNumber;
        Type t = Check(*e.args[0]);
        if (t == Type::kSymbol) {
          Error(e.location,
                std::string(AggregateOpName(e.aggregate_op)) + " over symbols is not supported",
                "aggregate a number or float, or use count");
          return Type::kUnknown;
        }
        if (e.aggregate_op == AggregateOp::kMean) return t == Type::kUnknown ? t : Type::kFloat;
        return t;
      }
      default:  // leaves: answered by LeafType above
        break;
    }
    return Type::kUnknown;
  }

  Type CheckBuiltin(const Expr& e) {
    const BuiltinInfo* info = FindBuiltin(e.name);
    if (info == nullptr) {
      Error(e.location, "unknown functor '" + e.name + "'",
            "call user-defined functors as @name(...) after declaring them with .functor");
      return Type::kUnknown;
    }
    int n = static_cast<int>(e.args.size());
    if (n < info->min_args || (info->max_args >= 0 && n > info->max_args)) {
      std::string expected = info->min_args == info->max_args ? std::to_string(info->min_args)
                             : info->max_args < 0 ? "at least " + std::to_string(info->min_args)
                                                  : std::to_string(info->min_args) + " to " +
                                                        std::to_string(info->max_args);
      Error(e.location,
            "functor '" + e.name + "' takes " + expected + " argument" +
                (expected == "1" ? "" : "s") + ", given " + std::to_string(n),
            "check the functor's arguments");
      return Type::kUnknown;
    }
    std::vector<Type> args;
    for (const ExprPtr& a : e.args) args.push_back(Check(*a));
    for (Type t : args) {
      if (t == Type::kUnknown) return info->result ? FromColumn(*info->result) : Type::kUnknown;
    }
    // `want` with its article: "a symbol", "an unsigned".
    auto mismatch = [&](size_t i, const std::string& want, const std::string& help) {
      Error(e.args[i]->location,
            "functor '" + e.name + "' expects " + want + " as argument " + std::to_string(i + 1) +
                ", given " + ATypeName(args[i]),
            help);
    };
    switch (info->args) {
      case BuiltinArgs::kSymbols:
        for (size_t i = 0; i < args.size(); ++i) {
          if (args[i] != Type::kSymbol) mismatch(i, "a symbol", "convert with to_string(X)");
        }
        break;
      case BuiltinArgs::kAny:
        break;
      case BuiltinArgs::kFloats:
        for (size_t i = 0; i < args.size(); ++i) {
          if (args[i] != Type::kFloat && args[i] != Type::kPoly) {
            mismatch(i, "a float", "convert numbers with itof(X)");
          }
        }
        break;
      case BuiltinArgs::kAnyNumeric:
        if (!Numeric(args[0])) mismatch(0, "a number, an unsigned or a float", "");
        break;
      case BuiltinArgs::kFixed:
        for (size_t i = 0; i < args.size(); ++i) {
          if (!Unify(args[i], FromColumn(info->fixed[i]))) {
            mismatch(i, ATypeName(FromColumn(info->fixed[i])), "");
          }
        }
        break;
      case BuiltinArgs::kNumeric:
      case BuiltinArgs::kOrdered: {
        // min and max also order symbols (Soufflé's SMIN / SMAX), all of them.
        bool symbols = info->args == BuiltinArgs::kOrdered && args[0] == Type::kSymbol;
        Type t = args[0];
        for (size_t i = 0; i < args.size(); ++i) {
          std::optional<Type> u = Numeric(args[i]) || symbols ? Unify(t, args[i]) : std::nullopt;
          if (!u) {
            mismatch(i, ATypeName(t == Type::kSymbol && !symbols ? Type::kNumber : t),
                     symbols ? "give every argument the same type"
                             : "give every argument the same numeric type");
            return Type::kUnknown;
          }
          t = *u;
        }
        return t;
      }
    }
    return FromColumn(*info->result);
  }

  // The type as(value, T) names, aliases followed.
  std::string CastTarget(const Expr& e) const {
    auto it = program_.aliases.find(e.name);
    return it == program_.aliases.end() ? e.name : it->second;
  }

  // The primitive of as(value, T)'s type T; kUnknown when T is no type.
  Type CastType(const Expr& e) const {
    const std::string target = CastTarget(e);
    for (ColumnType p :
         {ColumnType::kSymbol, ColumnType::kNumber, ColumnType::kFloat, ColumnType::kUnsigned}) {
      if (program_.IsSubtype(target, kb::ColumnTypeName(p))) return FromColumn(p);
    }
    return Type::kUnknown;
  }

  // An atom's argument as(value, T) must be of the attribute's type, as a
  // variable must (Soufflé checks every argument's type so).
  bool CastFits(const Expr& arg, const std::string* attribute_type, const Atom& atom, size_t i) {
    if (arg.kind != Expr::Kind::kCast || attribute_type == nullptr ||
        CastType(arg) == Type::kUnknown || program_.IsSubtype(CastTarget(arg), *attribute_type))
      return true;
    Error(arg.location,
          "type mismatch: attribute " + std::to_string(i + 1) + " of '" + atom.relation +
              "' has type " + *attribute_type + ", given as(..., " + arg.name + ")",
          "a value of type " + arg.name + " is not of type " + *attribute_type + "; cast to " +
              *attribute_type + " or a subtype of it");
    return false;
  }

  // as(value, T) changes a value's type within its primitive (a symbol into
  // a subtype of symbol, a subtype back to its base). Soufflé also lets it
  // reinterpret a value's bits as another primitive; that is refused here,
  // with the conversion functor that does what is usually meant.
  Type CheckCast(const Expr& e) {
    Type value = Check(*e.args[0]);
    Type target = CastType(e);
    if (target == Type::kUnknown) {
      std::vector<std::string> names = {"symbol", "number", "float", "unsigned"};
      for (const auto& [name, bases] : program_.supertypes) names.push_back(name);
      for (const auto& [name, target] : program_.aliases) names.push_back(name);
      Error(e.location, "unknown type '" + e.name + "' in as(...)" + DidYouMean(e.name, names),
            "name a declared type or symbol, number, unsigned or float");
      return Type::kUnknown;
    }
    if (value != Type::kUnknown && !Unify(value, target)) {
      Error(e.location,
            "as(...) cannot turn " + ATypeName(value) + " into '" + e.name + "' (" +
                ATypeName(target) + " type)",
            "as changes the type within one primitive; convert between primitives with " +
                std::string(target == Type::kSymbol     ? "to_string(X)"
                            : target == Type::kFloat    ? "to_float(X)"
                            : target == Type::kUnsigned ? "to_unsigned(X)"
                                                        : "to_number(X)"));
      return Type::kUnknown;
    }
    return target;
  }

  Type CheckUserFunctor(const Expr& e) {
    auto it = program_.functors.find(e.name);
    if (it == program_.functors.end()) {
      std::vector<std::string> names;
      for (const auto& [name, sig] : program_.functors) names.push_back(name);
      Error(e.location, "functor '@" + e.name + "' is not declared" + DidYouMean(e.name, names),
            "declare it, e.g. .functor " + e.name + "(a: float): float");
      for (const ExprPtr& a : e.args) Check(*a);
      return Type::kUnknown;
    }
    const FunctorSignature& sig = it->second;
    if (sig.parameters.size() != e.args.size()) {
      Error(e.location,
            "functor '@" + e.name + "' takes " + std::to_string(sig.parameters.size()) +
                " arguments, given " + std::to_string(e.args.size()),
            "match its declaration at " + sig.location.ToString());
      return FromColumn(sig.result);
    }
    for (size_t i = 0; i < e.args.size(); ++i) {
      Type t = Check(*e.args[i]);
      if (t != Type::kUnknown && !Unify(t, FromColumn(sig.parameters[i]))) {
        Error(e.args[i]->location,
              "functor '@" + e.name + "' expects " + ATypeName(FromColumn(sig.parameters[i])) +
                  " as argument " + std::to_string(i + 1) + ", given " + ATypeName(t),
              "convert the argument or change the .functor declaration");
      }
    }
    return FromColumn(sig.result);
  }

  // '%' and the word operators are integral (as in Soufflé): of integer
  // literals, a number or an unsigned (kIntPoly), never a float.
  static Type IntegralIfIntegerOperator(const Expr& op, Type unified) {
    return IsIntegralOperator(op.name) && unified == Type::kPoly ? Type::kIntPoly : unified;
  }

  // The type argument i of a functor call `e` of type `own` must have
  // (kUnknown when the call does not fix it).
  Type ArgumentContext(const Expr& e, size_t i, Type own) const {
    if (e.kind == Expr::Kind::kUserFunctor) {
      auto it = program_.functors.find(e.name);
      if (it != program_.functors.end() && i < it->second.parameters.size())
        return FromColumn(it->second.parameters[i]);
      return Type::kUnknown;
    }
    const BuiltinInfo* info = FindBuiltin(e.name);
    if (info == nullptr) return Type::kUnknown;
    switch (info->args) {
      case BuiltinArgs::kSymbols:
        return Type::kSymbol;
      case BuiltinArgs::kFloats:
        return Type::kFloat;
      case BuiltinArgs::kFixed:
        // A call with too many arguments has been reported (CheckBuiltin);
        // the extra ones have no type to resolve against.
        return i < info->fixed.size() ? FromColumn(info->fixed[i]) : Type::kUnknown;
      case BuiltinArgs::kNumeric:
      case BuiltinArgs::kOrdered:
        return own;
      case BuiltinArgs::kAnyNumeric:
        return Type::kNumber;
      case BuiltinArgs::kAny:
        return Type::kUnknown;
    }
    return Type::kUnknown;
  }

  // Variables typed by integer literals alone (X = 3, N = sum 1 : {...}:
  // kPoly) take the type their uses demand — a float column of the head or
  // of an atom, a comparison or arithmetic with a float — as Soufflé's
  // polymorphic constants do (a(X) :- X = 3. with a float column writes 3.0,
  // not the integer's bits); a use that demands a number first makes it a
  // number, and a later float use is then a type mismatch. Those no use
  // decides stay kPoly and become numbers (Concrete).
  void RefineLiteralTypedVariables() {
    const RelationInfo* head = head_inferred_ ? nullptr : Relation(clause_.head);
    for (bool changed = true; changed;) {
      changed = false;
      for (size_t i = 0; head && i < clause_.head.args.size() && i < head->types.size(); ++i)
        changed |= Refine(*clause_.head.args[i], AttributeType(head, i));
      changed |= RefineBody(clause_.body);
    }
  }

  bool RefineBody(const std::vector<Literal>& body) {
    bool changed = false;
    for (const Literal& l : body) {
      if (l.kind == Literal::Kind::kComparison) {
        Type t = Unify(Peek(*l.lhs).value_or(Type::kUnknown), Peek(*l.rhs).value_or(Type::kUnknown))
                     .value_or(Type::kUnknown);
        changed |= Refine(*l.lhs, t);
        changed |= Refine(*l.rhs, t);
        continue;
      }
      const RelationInfo* rel = Relation(l.atom);
      for (size_t i = 0; i < l.atom.args.size(); ++i) {
        changed |= Refine(*l.atom.args[i], AttributeType(rel, i));
      }
    }
    return changed;
  }

  // The type a literal-typed `own` (kPoly, kIntPoly) takes where `context`
  // is demanded; `own` itself when the context does not decide it.
  static Type InContext(Type own, Type context) {
    if (own == Type::kPoly && Numeric(context) && context != Type::kPoly) return context;
    if (own == Type::kIntPoly && (context == Type::kNumber || context == Type::kUnsigned))
      return context;
    return own;
  }

  // Gives kPoly variables under `e` the numeric type `context` demands (or
  // the one e's own operands fix); true if one changed.
  bool Refine(const Expr& e, Type context) {
    const Type own = InContext(Peek(e).value_or(Type::kUnknown), context);
    bool changed = false;
    switch (e.kind) {
      case Expr::Kind::kVariable: {
        auto it = var_types_.find(e.name);
        if (it != var_types_.end() && (it->second == Type::kPoly || it->second == Type::kIntPoly) &&
            own != it->second && Unify(it->second, own) == own) {
          it->second = own;
          changed = true;
        }
        break;
      }
      case Expr::Kind::kUnary:
      case Expr::Kind::kBinary:
        for (const ExprPtr& a : e.args) changed |= Refine(*a, own);
        break;
      case Expr::Kind::kFunctor:
      case Expr::Kind::kUserFunctor:
        for (size_t i = 0; i < e.args.size(); ++i)
          changed |= Refine(*e.args[i], ArgumentContext(e, i, own));
        break;
      case Expr::Kind::kCast:
        changed |= Refine(*e.args[0], CastType(e));
        break;
      case Expr::Kind::kAggregate:
        if (!e.args.empty() &&
            (e.aggregate_op == AggregateOp::kSum || e.aggregate_op == AggregateOp::kMin ||
             e.aggregate_op == AggregateOp::kMax))
          changed |= Refine(*e.args[0], own);
        changed |= RefineBody(e.aggregate_body);
        break;
      default:
        break;
    }
    return changed;
  }

  // Records the concrete type of every term: integer literals take the type
  // their context demands (1 in X + 1 with X a float is 1.0).
  void Resolve(const Expr& e, Type context) {
    Type own = Peek(e).value_or(Type::kUnknown);
    if (own == Type::kUnknown) own = context;
    own = InContext(own, context);
    if (own == Type::kPoly || own == Type::kIntPoly) own = Type::kNumber;  // nothing decided
    if (e.kind == Expr::Kind::kNumber && own == Type::kUnsigned && e.number < 0 &&
        !e.unsigned_literal) {
      Error(e.location, "negative constant " + std::to_string(e.number) + " for an unsigned",
            "an unsigned holds 0 .. 2^64 - 1; convert a number with to_unsigned(X)");
    }
    // -(1), -(2 band 1): literals that Check could not tell from numbers.
    if (e.kind == Expr::Kind::kUnary && e.name == "-" && own == Type::kUnsigned &&
        (Peek(*e.args[0]) == Type::kPoly || Peek(*e.args[0]) == Type::kIntPoly)) {
      Error(e.location, "unary minus applied to an unsigned",
            "negate numbers or floats only; convert with to_number(X)");
    }
    if (e.kind != Expr::Kind::kWildcard && own != Type::kUnknown) {
      types_.expressions[&e] = Concrete(own);
    }
    switch (e.kind) {
      case Expr::Kind::kUnary:
      case Expr::Kind::kBinary:
        for (const ExprPtr& a : e.args) Resolve(*a, own);
        break;
      case Expr::Kind::kFunctor:
      case Expr::Kind::kUserFunctor:
        for (size_t i = 0; i < e.args.size(); ++i) Resolve(*e.args[i], ArgumentContext(e, i, own));
        break;
      case Expr::Kind::kCast:
        Resolve(*e.args[0], own);
        break;
      case Expr::Kind::kAggregate:
        if (!e.args.empty()) {
          Type t = Peek(*e.args[0]).value_or(Type::kUnknown);
          Resolve(*e.args[0],
                  e.aggregate_op == AggregateOp::kMean && (t == Type::kPoly || t == Type::kIntPoly)
                      ? Type::kNumber
                      : own);
        }
        ResolveBody(e.aggregate_body);
        break;
      default:
        break;
    }
  }

  void ResolveBody(const std::vector<Literal>& body) {
    for (const Literal& l : body) {
      if (l.kind == Literal::Kind::kComparison) {
        Type a = Peek(*l.lhs).value_or(Type::kUnknown);
        Type b = Peek(*l.rhs).value_or(Type::kUnknown);
        Type t = Unify(a, b).value_or(Type::kUnknown);
        if (t == Type::kUnknown) t = a != Type::kUnknown ? a : b;
        Resolve(*l.lhs, t);
        Resolve(*l.rhs, t);
      } else {
        const RelationInfo* rel = Relation(l.atom);
        for (size_t i = 0; i < l.atom.args.size(); ++i) {
          Resolve(*l.atom.args[i], AttributeType(rel, i));
        }
      }
    }
  }

  void CheckArgs(const Atom& atom, bool is_head) {
    const RelationInfo* rel = Relation(atom);
    for (size_t i = 0; i < atom.args.size(); ++i) {
      const Expr& a = *atom.args[i];
      if (a.kind == Expr::Kind::kWildcard) {
        if (is_head) {
          Error(a.location, "'_' in the head of a rule",
                "every head argument needs a value: use a variable bound in the body or a "
                "constant");
        }
        continue;
      }
      if (is_head && a.kind == Expr::Kind::kAggregate) {
        Error(a.location, "aggregates in a rule head are not supported",
              "bind the aggregate to a variable in the body: N = count : { ... }");
        continue;
      }
      Type t = Check(a);
      if (rel == nullptr || i >= rel->types.size() || (is_head && head_inferred_)) continue;
      Type want = AttributeType(rel, i);
      if (t != Type::kUnknown && want != Type::kUnknown && !Unify(t, want)) {
        Error(a.location,
              "type mismatch: attribute " + std::to_string(i + 1) + " ('" +
                  rel->attribute_names[i] + "') of '" + atom.relation + "' is " + ATypeName(want) +
                  ", given " + ATypeName(t),
              want == Type::kSymbol ? "symbol constants are written in quotes: \"text\""
                                    : "convert the value, e.g. with to_number or itof");
      }
    }
  }

  void CheckHead() {
    CheckArgs(clause_.head, true);
    for (const ExprPtr& a : clause_.head.args) {
      if (a->kind != Expr::Kind::kWildcard) {
        const RelationInfo* rel = Relation(clause_.head);
        size_t i = &a - clause_.head.args.data();
        Type want = head_inferred_ ? Type::kUnknown : AttributeType(rel, i);
        Resolve(*a, want);
      }
    }
  }

  // Soufflé's rule for subtypes (.type A <: number), checked where a plain
  // variable passes a value on: the variable's type is the intersection of
  // the attribute types it takes in the body's positive atoms and through
  // X = Y between variables, which must not be empty (no value is both an A
  // and a sibling B; two unions meet in the members they share), and a head
  // or negated atom it appears in must accept that type (a number is not an
  // A). Aggregate bodies are checked the same way, with the enclosing body's
  // variables. Other expressions are not checked: arithmetic and functors
  // give a primitive.
  struct DeducedType {
    // The intersection, as the most specific of the types met (no one of
    // them a subtype of another), and where the first of them came from.
    std::vector<std::string> types;
    std::string where;
  };
  using DeducedTypes = std::map<std::string, DeducedType>;

  static const std::string* DeclaredType(const RelationInfo* rel, size_t i) {
    if (rel == nullptr || i >= rel->type_names.size() || !rel->type_resolved[i]) return nullptr;
    return &rel->type_names[i];
  }

  static std::string Join(const std::vector<std::string>& types) {
    std::string out;
    for (const std::string& t : types) out += (out.empty() ? "" : " & ") + t;
    return out;
  }

  // Whether every value of the intersection `types` is of type `t`.
  bool Within(const std::vector<std::string>& types, const std::string& t) const {
    for (const std::string& s : types)
      if (program_.IsSubtype(s, t)) return true;
    if (types.size() < 2) return false;
    std::vector<std::string> common = program_.CommonSubtypes(types);
    return std::all_of(common.begin(), common.end(),
                       [&](const std::string& c) { return program_.IsSubtype(c, t); });
  }

  // Narrows `var`'s deduced type by `type` (from `where`); false (reported)
  // when no value has both.
  bool Narrow(DeducedTypes& deduced, const Expr& var, const std::string& type,
              const std::string& where) {
    auto [it, fresh] = deduced.try_emplace(var.name, DeducedType{{type}, where});
    if (fresh) return true;
    std::vector<std::string>& types = it->second.types;
    if (Within(types, type)) return true;
    std::vector<std::string> narrowed;
    for (const std::string& t : types)
      if (!program_.IsSubtype(type, t)) narrowed.push_back(t);
    narrowed.push_back(type);
    if (narrowed.size() > 1 && program_.CommonSubtypes(narrowed).empty()) {
      Error(var.location,
            "type mismatch: variable '" + var.name + "' has type " + type + " here but type " +
                Join(types) + " in " + it->second.where,
            "no value has both types; declare both attributes with one type, or one type as a "
            "subtype of the other (.type " +
                type + " <: " + types.front() + ")");
      return false;
    }
    if (narrowed.size() == 1) it->second.where = where;
    types = std::move(narrowed);
    return true;
  }

  void Receives(const DeducedTypes& deduced, const Atom& atom) {
    const RelationInfo* rel = Relation(atom);
    for (size_t i = 0; i < atom.args.size(); ++i) {
      const Expr& a = *atom.args[i];
      const std::string* t = DeclaredType(rel, i);
      if (!CastFits(a, t, atom, i)) continue;
      if (a.kind != Expr::Kind::kVariable || t == nullptr) continue;
      auto it = deduced.find(a.name);
      if (it == deduced.end() || Within(it->second.types, *t)) continue;
      const std::string given = Join(it->second.types);
      const bool both = it->second.types.size() > 1;
      Error(a.location,
            "type mismatch: attribute " + std::to_string(i + 1) + " ('" + rel->attribute_names[i] +
                "') of '" + atom.relation + "' has type " + *t + ", given '" + a.name +
                "' of type " + given + " (from " + it->second.where + ")",
            (both ? "not every value of all of " + given + " is of type " + *t +
                        " (as in Soufflé); declare the attribute with a type those values have"
                  : "a value of type " + given + " is not of type " + *t +
                        " (as in Soufflé); declare the attribute as " + given +
                        " or a supertype of it") +
                ", or cast with as(" + a.name + ", " + *t + ")");
    }
  }

  void CheckSubtypes(const std::vector<Literal>& body, DeducedTypes deduced, const Atom* head) {
    for (const Literal& l : body) {
      if (l.kind != Literal::Kind::kAtom) continue;
      const RelationInfo* rel = Relation(l.atom);
      for (size_t i = 0; i < l.atom.args.size(); ++i) {
        const std::string* t = DeclaredType(rel, i);
        if (!CastFits(*l.atom.args[i], t, l.atom, i)) return;
        if (l.atom.args[i]->kind != Expr::Kind::kVariable || t == nullptr) continue;
        if (!Narrow(deduced, *l.atom.args[i], *t,
                    "'" + l.atom.relation + "' attribute " + std::to_string(i + 1)))
          return;
      }
    }
    // V = as(E, T): V is a T.
    for (const Literal& l : body) {
      if (l.kind != Literal::Kind::kComparison || l.op != "=") continue;
      for (const auto& [var, cast] :
           {std::pair{l.lhs.get(), l.rhs.get()}, {l.rhs.get(), l.lhs.get()}}) {
        if (var->kind == Expr::Kind::kVariable && cast->kind == Expr::Kind::kCast &&
            CastType(*cast) != Type::kUnknown &&
            !Narrow(deduced, *var, CastTarget(*cast), "as(..., " + cast->name + ")"))
          return;
      }
    }
    // X = Y: each side takes the other's type (a chain of n needs n rounds).
    for (size_t round = 0; round <= body.size(); ++round) {
      bool changed = false;
      for (const Literal& l : body) {
        if (l.kind != Literal::Kind::kComparison || l.op != "=" ||
            l.lhs->kind != Expr::Kind::kVariable || l.rhs->kind != Expr::Kind::kVariable)
          continue;
        for (const auto& [from, to] :
             {std::pair{l.lhs.get(), l.rhs.get()}, {l.rhs.get(), l.lhs.get()}}) {
          auto it = deduced.find(from->name);
          if (it == deduced.end()) continue;
          const DeducedType known = it->second;
          auto before = deduced.find(to->name);
          const std::vector<std::string> was =
              before == deduced.end() ? std::vector<std::string>{} : before->second.types;
          for (const std::string& t : known.types)
            if (!Narrow(deduced, *to, t, known.where)) return;
          changed |= deduced[to->name].types != was;
        }
      }
      if (!changed) break;
    }
    if (head) Receives(deduced, *head);
    for (const Literal& l : body) {
      if (l.kind == Literal::Kind::kNegatedAtom) Receives(deduced, l.atom);
      ForEachTopExpression(l, [&](const Expr& e) { CheckAggregateSubtypes(e, deduced); });
    }
  }

  void CheckAggregateSubtypes(const Expr& e, const DeducedTypes& deduced) {
    if (e.kind == Expr::Kind::kAggregate) CheckSubtypes(e.aggregate_body, deduced, nullptr);
    for (const ExprPtr& a : e.args) CheckAggregateSubtypes(*a, deduced);
  }

  // match(pattern, text) / contains(part, text): both symbols, and a
  // constant pattern must compile (text_constraint.h).
  void CheckTextConstraint(const Literal& l, Type a, Type b) {
    const std::string_view name = TextConstraintName(l.op);
    const bool is_match = name == "match";
    const std::pair<const Expr*, Type> sides[] = {{l.lhs.get(), a}, {l.rhs.get(), b}};
    for (size_t i = 0; i < 2; ++i) {
      auto [e, t] = sides[i];
      if (t == Type::kUnknown || t == Type::kSymbol) continue;
      Error(e->location,
            "type mismatch: the " +
                std::string(i == 1     ? "text"
                            : is_match ? "pattern"
                                       : "part") +
                " of '" + std::string(name) + "' is " + ATypeName(t) + ", not a symbol",
            std::string(name) + " compares symbols; convert numbers with to_string");
    }
    if (is_match && l.lhs->kind == Expr::Kind::kString) {
      if (std::optional<std::string> error = PatternError(l.lhs->name)) {
        Error(l.lhs->location, "invalid regular expression in 'match': " + *error,
              "a match pattern is an RE2 regular expression matched against the whole text, "
              "e.g. \"door_.*\"");
      }
    }
  }

  void CheckBody(const std::vector<Literal>& body) {
    for (const Literal& l : body) {
      if (l.kind == Literal::Kind::kComparison) {
        Type a = Check(*l.lhs);
        Type b = Check(*l.rhs);
        if (IsTextConstraint(l.op)) {
          CheckTextConstraint(l, a, b);
          continue;
        }
        if (a != Type::kUnknown && b != Type::kUnknown && !Unify(a, b)) {
          Error(
              l.location,
              "type mismatch: comparison '" + l.op + "' between " + ATypeName(a) + " and " +
                  ATypeName(b),
              "compare values of one type; convert with to_string, to_number, to_unsigned, itof or "
              "ftoi");
        }
        if (a == Type::kSymbol && b == Type::kSymbol && l.op != "=" && l.op != "!=") {
          // Allowed: symbols compare by their text.
        }
      } else {
        CheckArgs(l.atom, false);
      }
    }
    if (&body == &clause_.body) ResolveBody(body);
  }

  // ---- grounding -----------------------------------------------------------

  // ClauseTypes::correlated for every aggregate of `body` and `extra` (the
  // head's arguments, or an aggregate's target) and below, given the
  // variables of the enclosing scopes. A variable used only inside
  // aggregates of one level is local to each of them, as in Soufflé
  // (L = min T : {...}, H = max T : {...} share no T); one bound in an
  // enclosing aggregate's body is that aggregate's to give
  // (sum C : { s(X), C = count : { r(X, _) } } counts r(X, _) per X).
  void FindCorrelated(const std::vector<Literal>& body, const std::vector<const Expr*>& extra,
                      std::set<std::string> scope) {
    std::vector<const Expr*> aggregates;
    std::function<void(const Expr&)> visit = [&](const Expr& e) {
      if (e.kind == Expr::Kind::kAggregate) {
        aggregates.push_back(&e);
        return;
      }
      if (e.kind == Expr::Kind::kVariable) scope.insert(e.name);
      for (const ExprPtr& a : e.args) visit(*a);
    };
    for (const Expr* e : extra) visit(*e);
    for (const Literal& l : body) ForEachTopExpression(l, visit);
    for (const Expr* agg : aggregates) {
      std::set<std::string>& shared = types_.correlated[agg];
      ForEachVariable(*agg, [&](const Expr& v) {
        if (scope.count(v.name)) shared.insert(v.name);
      });
      std::vector<const Expr*> target;
      for (const ExprPtr& a : agg->args) target.push_back(a.get());
      FindCorrelated(agg->aggregate_body, target, scope);
    }
  }

  // Variables an aggregate needs from outside (correlated variables).
  const std::set<std::string>& Correlated(const Expr& agg) const {
    static const std::set<std::string> kNone;
    auto it = types_.correlated.find(&agg);
    return it == types_.correlated.end() ? kNone : it->second;
  }

  bool AllBound(const Expr& e, const std::set<std::string>& bound) {
    if (e.kind == Expr::Kind::kVariable) return bound.count(e.name) > 0;
    if (e.kind == Expr::Kind::kWildcard) return false;
    if (e.kind == Expr::Kind::kAggregate) {
      for (const std::string& v : Correlated(e)) {
        if (!bound.count(v)) return false;
      }
      return true;
    }
    for (const ExprPtr& a : e.args) {
      if (!AllBound(*a, bound)) return false;
    }
    return true;
  }

  void RequireBound(const Expr& e, const std::set<std::string>& bound, const std::string& where) {
    if (e.kind == Expr::Kind::kVariable) {
      if (IsRangeVariable(e.name)) return;
      if (!bound.count(e.name) && !reported_.count(e.name)) {
        reported_.insert(e.name);
        ungrounded_.insert(e.location.ToString() + " " + e.name);
        Error(e.location, "variable '" + e.name + "' is not grounded in " + where,
              "bind '" + e.name + "' in a positive body atom, e.g. p(" + e.name +
                  "), or assign it with " + e.name + " = <expression>");
      }
      return;
    }
    if (e.kind == Expr::Kind::kAggregate) {
      for (const std::string& v : Correlated(e)) {
        if (!bound.count(v) && !reported_.count(v)) {
          reported_.insert(v);
          Error(e.location,
                "variable '" + v + "' used by this aggregate is not grounded outside it",
                "bind '" + v + "' in a positive atom of the rule body outside the aggregate");
        }
      }
      return;
    }
    for (const ExprPtr& a : e.args) RequireBound(*a, bound, where);
  }

  // Computes the variables a conjunction binds (given `bound` on entry) and
  // reports every use of an unbound one.
  void Ground(const std::vector<Literal>& body, std::set<std::string>& bound) {
    for (const Literal& l : body) {
      if (l.kind != Literal::Kind::kAtom) continue;
      for (const ExprPtr& a : l.atom.args) {
        if (a->kind == Expr::Kind::kVariable) bound.insert(a->name);
      }
    }
    for (bool changed = true; changed;) {
      changed = false;
      for (const Literal& l : body) {
        if (l.kind != Literal::Kind::kComparison || l.op != "=") continue;
        for (int side = 0; side < 2; ++side) {
          const Expr& var = side == 0 ? *l.lhs : *l.rhs;
          const Expr& value = side == 0 ? *l.rhs : *l.lhs;
          if (var.kind == Expr::Kind::kVariable && !bound.count(var.name) &&
              AllBound(value, bound)) {
            bound.insert(var.name);
            changed = true;
          }
        }
      }
    }
    for (const Literal& l : body) {
      switch (l.kind) {
        case Literal::Kind::kAtom:
          for (const ExprPtr& a : l.atom.args) {
            if (a->kind != Expr::Kind::kVariable && a->kind != Expr::Kind::kWildcard) {
              RequireBound(*a, bound, "an argument of '" + l.atom.relation + "'");
            }
          }
          break;
        case Literal::Kind::kNegatedAtom:
          for (const ExprPtr& a : l.atom.args) {
            if (a->kind != Expr::Kind::kWildcard) {
              RequireBound(*a, bound, "the negation of '" + l.atom.relation + "'");
            }
          }
          break;
        case Literal::Kind::kComparison: {
          // match / contains name themselves: "a comparison" would puzzle.
          std::string what = "a comparison";
          if (IsTextConstraint(l.op)) what = "'" + std::string(TextConstraintName(l.op)) + "'";
          if (IsRangeCall(*l.lhs) || IsRangeCall(*l.rhs)) what = "'range'";
          if (l.lhs->kind == Expr::Kind::kWildcard || l.rhs->kind == Expr::Kind::kWildcard) {
            Error(l.location, "'_' in " + what, "compare variables or constants");
            break;
          }
          RequireBound(*l.lhs, bound, what);
          RequireBound(*l.rhs, bound, what);
          break;
        }
      }
    }
    // Aggregate bodies: correlated variables come from outside. A '_' is an
    // atom's argument or nothing: inside an expression (-_, _ + 1, f(_), an
    // aggregate's target) it has no value to compute with.
    std::function<void(const Expr&)> visit = [&](const Expr& e) {
      for (const ExprPtr& a : e.args) {
        if (a->kind == Expr::Kind::kWildcard) {
          Error(a->location, "'_' inside an expression",
                "'_' stands for an atom's argument; name a variable to compute with a value");
        }
      }
      if (e.kind == Expr::Kind::kAggregate) {
        // Correlated variables count as bound inside: when one is unbound
        // outside, that was reported there; no second error inside.
        std::set<std::string> inner = Correlated(e);
        Ground(e.aggregate_body, inner);
        if (!e.args.empty()) RequireBound(*e.args[0], inner, "the aggregate's target");
      }
      for (const ExprPtr& a : e.args) visit(*a);
    };
    for (const Literal& l : body) ForEachTopExpression(l, visit);
  }

  const AnalyzedProgram& program_;
  const Clause& clause_;
  DiagnosticList& diagnostics_;
  bool head_inferred_;
  bool failed_ = false;
  ClauseTypes types_;
  std::map<std::string, Type> var_types_;
  std::map<std::string, std::string> var_type_origin_;
  std::set<std::string> reported_;
  std::set<std::string> ungrounded_;
};

class Analyzer {
 public:
  Analyzer(Program program, DiagnosticList& diagnostics, const AnalyzeOptions& options)
      : diagnostics_(diagnostics), options_(options) {
    out_.program = std::move(program);
  }

  AnalyzedProgram Run() {
    ResolveTypes();
    Declarations();
    RelationsNamedLikeTextConstraints();
    Functors();
    Directives();
    Clauses();
    Stratify();
    return std::move(out_);
  }

 private:
  std::optional<ColumnType> ResolveType(const std::string& name, const SourceLocation& where) {
    std::string current = name;
    for (int depth = 0; depth < 64; ++depth) {
      if (auto t = kb::ParseColumnType(current)) return t;
      auto it = type_bases_.find(current);
      if (it == type_bases_.end()) {
        std::vector<std::string> names = {"symbol", "number", "float", "unsigned"};
        for (const auto& [n, b] : type_bases_) names.push_back(n);
        diagnostics_.AddError(
            where, "unknown type '" + current + "'" + DidYouMean(current, names),
            "use symbol, number, unsigned or float, or declare .type " + current + " <: symbol");
        return std::nullopt;
      }
      current = it->second;
    }
    diagnostics_.AddError(where, "type '" + name + "' is defined in a cycle",
                          "make every .type a subtype of symbol, number, unsigned or float");
    return std::nullopt;
  }

  void ResolveTypes() {
    std::map<std::string, SourceLocation> seen;
    for (const TypeDeclaration& t : out_.program.types) {
      if (kb::ParseColumnType(t.name) || seen.count(t.name)) {
        diagnostics_.AddError(t.location, "type '" + t.name + "' is declared twice",
                              "remove one declaration or rename it");
        continue;
      }
      seen[t.name] = t.location;
      type_bases_[t.name] = t.base;
      if (t.alias) type_aliases_.insert(t.name);
    }
    for (const TypeDeclaration& t : out_.program.types) {
      if (t.union_members.empty() && !t.alias)
        out_.supertypes[t.name].push_back(CanonicalType(t.base));
      if (t.alias) out_.aliases[t.name] = CanonicalType(t.name);
    }
    for (const TypeDeclaration& t : out_.program.types) {
      if (!t.union_members.empty()) ResolveUnion(t);
    }
    CheckUnionCycles();
  }

  // `.type U = A | B`: every member resolves to one primitive, which U is a
  // subtype of, and each member becomes a subtype of U (Soufflé's union).
  void ResolveUnion(const TypeDeclaration& u) {
    std::optional<ColumnType> primitive;
    std::string first;
    // Members that resolve are linked even when another does not, so that
    // one bad member is one error, not one more per rule using the union.
    std::vector<std::string> linked;
    for (size_t i = 0; i < u.union_members.size(); ++i) {
      const std::string& member = u.union_members[i];
      const SourceLocation& where = u.union_member_locations[i];
      std::optional<ColumnType> t = ResolveType(member, where);
      if (!t) continue;
      if (primitive && *t != *primitive) {
        diagnostics_.AddError(where,
                              "union type '" + u.name + "' mixes " +
                                  std::string(kb::ColumnTypeName(*primitive)) + " (" + first +
                                  ") and " + std::string(kb::ColumnTypeName(*t)) + " (" + member +
                                  ") members",
                              "every member of a union must be of one primitive type");
        continue;
      }
      if (!primitive) first = member;
      primitive = t;
      linked.push_back(CanonicalType(member));
    }
    if (!primitive) return;
    out_.supertypes[u.name].push_back(std::string(kb::ColumnTypeName(*primitive)));
    for (const std::string& member : linked) {
      std::vector<std::string>& up = out_.supertypes[member];
      if (std::find(up.begin(), up.end(), u.name) == up.end()) up.push_back(u.name);
    }
  }

  // A union that is one of its own members, directly (.type U = A | U) or
  // through another union (.type U = A | V, .type V = B | U), defines itself
  // in a cycle.
  void CheckUnionCycles() {
    for (const TypeDeclaration& u : out_.program.types) {
      for (size_t i = 0; i < u.union_members.size(); ++i) {
        const std::string member = CanonicalType(u.union_members[i]);
        // A primitive member makes the union that primitive, not a cycle.
        if (kb::ParseColumnType(member)) continue;
        if (member == u.name || out_.IsSubtype(u.name, member)) {
          diagnostics_.AddError(
              u.union_member_locations[i],
              "union type '" + u.name + "' contains itself through '" + u.union_members[i] + "'",
              "a union's members must be types defined without it");
          break;
        }
      }
    }
  }

  // The type `name` stands for: aliases (.type B = A) followed. A cycle is
  // reported by ResolveType; here it only ends the walk.
  std::string CanonicalType(std::string name) const {
    for (size_t depth = 0; depth <= type_aliases_.size(); ++depth) {
      auto it = type_bases_.find(name);
      if (it == type_bases_.end() || !type_aliases_.count(name)) break;
      name = it->second;
    }
    return name;
  }

  void Declarations() {
    for (const Declaration& d : out_.program.declarations) {
      auto it = out_.relation_ids.find(d.name);
      if (it != out_.relation_ids.end()) {
        diagnostics_.AddError(d.location,
                              "relation '" + d.name + "' is declared twice (first at " +
                                  out_.relations[it->second].location.ToString() + ")",
                              "remove the second .decl or give the relation another name");
        continue;
      }
      RelationInfo info;
      info.name = d.name;
      info.location = d.location;
      std::set<std::string> names;
      for (const Attribute& a : d.attributes) {
        std::optional<ColumnType> t = ResolveType(a.type_name, a.location);
        info.types.push_back(t.value_or(ColumnType::kSymbol));
        info.type_resolved.push_back(t.has_value());
        info.type_names.push_back(CanonicalType(a.type_name));
        info.attribute_names.push_back(a.name);
        if (!names.insert(a.name).second) {
          diagnostics_.AddError(a.location,
                                "attribute '" + a.name + "' appears twice in '" + d.name + "'",
                                "give each attribute its own name");
        }
      }
      if (info.types.size() > 32) {
        diagnostics_.AddError(d.location, "relation '" + d.name + "' has more than 32 attributes",
                              "split it into several relations");
      }
      out_.relation_ids[d.name] = static_cast<int>(out_.relations.size());
      out_.relations.push_back(std::move(info));
    }
    if (!options_.inferred_relation.empty() &&
        !out_.relation_ids.count(options_.inferred_relation)) {
      RelationInfo info;
      info.name = options_.inferred_relation;
      out_.relation_ids[info.name] = static_cast<int>(out_.relations.size());
      out_.relations.push_back(std::move(info));
    }
  }

  // A relation declared as match or contains is what those names mean in
  // rule bodies, aggregate bodies included: the parser's string constraints
  // become atoms of it. Declared in the program (a Soufflé keyword, so only in
  // programs Soufflé refuses): in every clause. Declared only for a
  // database's facts (a knowledge base's `contains(kitchen, mug)`): in the
  // query alone, so that loading such facts does not change what stored
  // rules mean.
  void RelationsNamedLikeTextConstraints() {
    std::set<std::string, std::less<>> in_program, in_database;
    for (const Declaration& d : out_.program.declarations) {
      if (IsTextConstraint(d.name)) (d.from_database ? in_database : in_program).insert(d.name);
    }
    if (in_program.empty() && in_database.empty()) return;
    for (Clause& c : out_.program.clauses) {
      const bool query =
          !options_.inferred_relation.empty() && c.head.relation == options_.inferred_relation;
      std::set<std::string, std::less<>> names = in_program;
      if (query) names.insert(in_database.begin(), in_database.end());
      if (names.empty()) continue;
      for (Literal& l : c.body) AtomsOfDeclaredNames(l, names);
    }
  }

  // Rewrites `l` (and the aggregate bodies under it); true if anything changed.
  static bool AtomsOfDeclaredNames(Literal& l, const std::set<std::string, std::less<>>& names) {
    bool changed = false;
    if (l.kind == Literal::Kind::kComparison && IsTextConstraint(l.op)) {
      const std::string_view name = TextConstraintName(l.op);
      if (names.count(name)) {
        l.kind = l.op.starts_with('!') ? Literal::Kind::kNegatedAtom : Literal::Kind::kAtom;
        l.atom.relation = std::string(name);
        l.atom.args = {std::move(l.lhs), std::move(l.rhs)};
        l.atom.location = l.location;
        l.op.clear();
        changed = true;
      }
    }
    auto rewrite = [&](ExprPtr& e) {
      if (!e) return;
      ExprPtr n = AtomsOfDeclaredNames(e, names);
      if (n != e) e = std::move(n), changed = true;
    };
    if (l.kind == Literal::Kind::kComparison) {
      rewrite(l.lhs);
      rewrite(l.rhs);
    } else {
      for (ExprPtr& a : l.atom.args) rewrite(a);
    }
    return changed;
  }

  // `e`, or a copy with the aggregate bodies under it rewritten.
  static ExprPtr AtomsOfDeclaredNames(const ExprPtr& e,
                                      const std::set<std::string, std::less<>>& names) {
    Expr copy = *e;
    bool changed = false;
    for (ExprPtr& a : copy.args) {
      ExprPtr n = AtomsOfDeclaredNames(a, names);
      if (n != a) a = std::move(n), changed = true;
    }
    for (Literal& l : copy.aggregate_body) changed |= AtomsOfDeclaredNames(l, names);
    return changed ? std::make_shared<const Expr>(std::move(copy)) : e;
  }

  void Functors() {
    for (const FunctorDeclaration& f : out_.program.functors) {
      if (out_.functors.count(f.name)) {
        diagnostics_.AddError(f.location, "functor '" + f.name + "' is declared twice",
                              "remove one of the .functor declarations");
        continue;
      }
      if (FindBuiltin(f.name)) {
        diagnostics_.AddWarning(f.location,
                                "functor '" + f.name + "' has the name of a built-in functor",
                                "call it as @" + f.name + "(...) to use this one");
      }
      FunctorSignature sig;
      sig.name = f.name;
      sig.location = f.location;
      for (const std::string& p : f.parameter_types) {
        sig.parameters.push_back(ResolveType(p, f.location).value_or(ColumnType::kFloat));
      }
      sig.result = ResolveType(f.result_type, f.location).value_or(ColumnType::kFloat);
      out_.functors[f.name] = std::move(sig);
    }
  }

  void Directives() {
    for (const IoDirective& io : out_.program.directives) {
      int id = out_.RelationId(io.relation);
      if (id < 0) {
        diagnostics_.AddError(
            io.location,
            "relation '" + io.relation + "' is not declared" + out_.DidYouMeanRelation(io.relation),
            "declare it with .decl before using it in a directive");
        continue;
      }
      RelationInfo& rel = out_.relations[id];
      for (const auto& [key, value] : io.parameters) {
        static const std::set<std::string> kKnown = {"IO", "filename", "delimiter"};
        if (!kKnown.count(key)) {
          diagnostics_.AddWarning(io.location, "I/O parameter '" + key + "' is ignored",
                                  "semloc reads IO, filename and delimiter");
        }
        if (key == "IO" && value != "file" && value != "stdout") {
          diagnostics_.AddError(io.location, "I/O kind '" + value + "' is not supported",
                                "use IO=file (the default) or IO=stdout");
        }
        if (key == "delimiter" && value.size() != 1) {
          diagnostics_.AddError(io.location, "the delimiter must be a single character",
                                "write delimiter=\",\" or delimiter=\"\\t\"");
        }
      }
      switch (io.kind) {
        case IoDirective::Kind::kInput:
          rel.input = true;
          rel.input_parameters.push_back(io.parameters);
          break;
        case IoDirective::Kind::kOutput:
          rel.output = true;
          rel.output_parameters.push_back(io.parameters);
          break;
        case IoDirective::Kind::kPrintSize:
          rel.printsize = true;
          break;
      }
    }
  }

  void Clauses() {
    out_.clause_types.resize(out_.program.clauses.size());
    out_.clause_heads.assign(out_.program.clauses.size(), -1);
    bool inferred_done = false;
    std::set<std::string> ungrounded;
    for (const Clause& c : out_.program.clauses) {
      bool inferred = c.head.relation == options_.inferred_relation;
      ClauseChecker checker(out_, c, diagnostics_, inferred);
      out_.clause_types[c.id] = checker.Run();
      ungrounded.insert(checker.ungrounded().begin(), checker.ungrounded().end());
      out_.clause_heads[c.id] = out_.RelationId(c.head.relation);
      if (inferred && !checker.failed()) {
        RelationInfo& rel = out_.relations[out_.RelationId(c.head.relation)];
        std::vector<ColumnType> types;
        for (const ExprPtr& a : c.head.args) {
          auto it = out_.clause_types[c.id].expressions.find(a.get());
          types.push_back(it == out_.clause_types[c.id].expressions.end() ? ColumnType::kSymbol
                                                                          : it->second);
        }
        if (!inferred_done) {
          rel.types = types;
          for (const ExprPtr& a : c.head.args) rel.attribute_names.push_back(ToString(*a));
          inferred_done = true;
        } else if (rel.types != types) {
          diagnostics_.AddError(c.location,
                                "the alternatives of the query give a variable different types",
                                "use one type for each variable in every alternative");
        }
      }
    }
    for (const SingletonVariable& v : FindSingletonVariables(out_.program.clauses)) {
      if (ungrounded.count(v.location.ToString() + " " + v.name)) continue;
      diagnostics_.AddWarning(v.location, "variable '" + v.name + "' occurs only once in this rule",
                              "replace it with '_' if any value will do (in an atom; a "
                              "comparison nothing reads can go), or check its spelling");
    }
  }

  struct Edge {
    int to;
    bool negative;  // negation or aggregation
    SourceLocation location;
    bool aggregate;
  };

  void Stratify() {
    size_t n = out_.relations.size();
    std::vector<std::vector<Edge>> edges(n);
    for (const Clause& c : out_.program.clauses) {
      int head = out_.clause_heads[c.id];
      if (head < 0) continue;
      // ForEachAtom marks negated and aggregated atoms alike; recompute which.
      std::function<void(const std::vector<Literal>&, bool)> walk;
      std::function<void(const Expr&)> walk_expr = [&](const Expr& e) {
        if (e.kind == Expr::Kind::kAggregate) walk(e.aggregate_body, true);
        for (const ExprPtr& a : e.args) walk_expr(*a);
      };
      walk = [&](const std::vector<Literal>& body, bool in_aggregate) {
        for (const Literal& l : body) {
          if (l.kind == Literal::Kind::kComparison) {
            walk_expr(*l.lhs);
            walk_expr(*l.rhs);
            continue;
          }
          int to = out_.RelationId(l.atom.relation);
          if (to >= 0) {
            bool negated = l.kind == Literal::Kind::kNegatedAtom;
            edges[head].push_back({to, negated || in_aggregate, l.atom.location, in_aggregate});
          }
          for (const ExprPtr& a : l.atom.args) walk_expr(*a);
        }
      };
      walk(c.body, false);
    }
    // Tarjan's SCC algorithm (iterative); SCCs come out dependencies first.
    std::vector<int> index(n, -1), low(n, 0), component(n, -1);
    std::vector<bool> on_stack(n, false);
    std::vector<int> stack;
    int counter = 0;
    std::vector<std::vector<int>> components;
    for (size_t root = 0; root < n; ++root) {
      if (index[root] >= 0) continue;
      std::vector<std::pair<int, size_t>> work = {{static_cast<int>(root), 0}};
      index[root] = low[root] = counter++;
      stack.push_back(static_cast<int>(root));
      on_stack[root] = true;
      while (!work.empty()) {
        auto& [v, next] = work.back();
        if (next < edges[v].size()) {
          int w = edges[v][next++].to;
          if (index[w] < 0) {
            index[w] = low[w] = counter++;
            stack.push_back(w);
            on_stack[w] = true;
            work.push_back({w, 0});
          } else if (on_stack[w]) {
            low[v] = std::min(low[v], index[w]);
          }
          continue;
        }
        if (low[v] == index[v]) {
          std::vector<int> comp;
          while (true) {
            int w = stack.back();
            stack.pop_back();
            on_stack[w] = false;
            component[w] = static_cast<int>(components.size());
            comp.push_back(w);
            if (w == v) break;
          }
          std::sort(comp.begin(), comp.end());
          components.push_back(std::move(comp));
        }
        int finished = v;
        work.pop_back();
        if (!work.empty()) low[work.back().first] = std::min(low[work.back().first], low[finished]);
      }
    }
    // Negation or aggregation inside one SCC cannot be stratified.
    for (size_t v = 0; v < n; ++v) {
      for (const Edge& e : edges[v]) {
        if (!e.negative || component[e.to] != component[v]) continue;
        std::string cycle = CycleText(static_cast<int>(v), e, edges, component);
        diagnostics_.AddError(
            e.location,
            std::string(e.aggregate ? "unstratifiable aggregation over '"
                                    : "unstratifiable negation of '") +
                out_.relations[e.to].name + "': it lies on the cycle " + cycle,
            "a relation cannot depend on the negation or an aggregate of itself; break the "
            "cycle, e.g. by computing the negated relation in an earlier layer");
      }
    }
    out_.strata.resize(components.size());
    for (size_t s = 0; s < components.size(); ++s) {
      out_.strata[s].relations = components[s];
      for (int r : components[s]) out_.relations[r].stratum = static_cast<int>(s);
    }
    for (const Clause& c : out_.program.clauses) {
      int head = out_.clause_heads[c.id];
      if (head < 0) continue;
      Stratum& s = out_.strata[component[head]];
      s.clauses.push_back(c.id);
      bool recursive = false;
      for (const Literal& l : c.body) {
        int to = out_.RelationId(l.atom.relation);
        if (l.kind == Literal::Kind::kAtom && to >= 0 && component[to] == component[head]) {
          recursive = true;
        }
      }
      s.recursive |= recursive;
      if (const Expr* call = recursive ? FindCall(c, "autoinc") : nullptr) {
        // As Soufflé: semi-naive evaluation runs such a rule again on every
        // new tuple, and fresh numbers would keep the fixpoint from ending.
        diagnostics_.AddError(call->location, "autoinc() in a recursive rule",
                              "number the tuples in a rule that does not read its own head "
                              "relation (directly or through others)");
      }
    }
  }

  // The first call of built-in functor `name` in the clause, or nullptr.
  static const Expr* FindCall(const Clause& c, std::string_view name) {
    const Expr* found = nullptr;
    auto look = [&](const Expr& e) {
      if (found == nullptr) found = FindFunctorCall(e, name);
    };
    for (const ExprPtr& a : c.head.args) look(*a);
    for (const Literal& l : c.body) ForEachTopExpression(l, look);
    return found;
  }

  // "a -> !b -> c -> a": from v over edge e back to v inside the SCC.
  std::string CycleText(int v, const Edge& e, const std::vector<std::vector<Edge>>& edges,
                        const std::vector<int>& component) {
    std::map<int, std::pair<int, const Edge*>> parent;
    std::deque<int> queue = {e.to};
    parent[e.to] = {-1, nullptr};
    while (!queue.empty() && !parent.count(v)) {
      int u = queue.front();
      queue.pop_front();
      for (const Edge& next : edges[u]) {
        if (component[next.to] != component[v] || parent.count(next.to)) continue;
        parent[next.to] = {u, &next};
        queue.push_back(next.to);
      }
    }
    std::vector<std::string> path;
    if (e.to != v) {
      for (int u = v; u != e.to && parent.count(u);) {
        auto [p, edge] = parent[u];
        path.push_back((edge && edge->negative ? "!" : "") + out_.relations[u].name);
        u = p;
        if (u < 0) break;
      }
    }
    std::reverse(path.begin(), path.end());
    std::string out = out_.relations[v].name + " -> !" + out_.relations[e.to].name;
    for (const std::string& step : path) out += " -> " + step;
    if (e.to == v) return out;
    return out;
  }

  DiagnosticList& diagnostics_;
  const AnalyzeOptions& options_;
  AnalyzedProgram out_;
  std::map<std::string, std::string> type_bases_;
  std::set<std::string> type_aliases_;  // declared with '=', not '<:'
};

}  // namespace

bool AnalyzedProgram::IsSubtype(std::string_view type, std::string_view of) const {
  // A walk up the supertype graph; `seen` ends a cycle (reported by the analysis).
  std::vector<std::string_view> pending = {type};
  std::set<std::string_view> seen;
  while (!pending.empty()) {
    std::string_view t = pending.back();
    pending.pop_back();
    if (t == of) return true;
    if (!seen.insert(t).second) continue;
    auto it = supertypes.find(t);
    if (it == supertypes.end()) continue;
    for (const std::string& up : it->second) pending.push_back(up);
  }
  return false;
}

std::vector<std::string> AnalyzedProgram::CommonSubtypes(std::span<const std::string> types) const {
  std::set<std::string> candidates;
  for (const auto& [name, ups] : supertypes) {
    candidates.insert(name);
    candidates.insert(ups.begin(), ups.end());
  }
  candidates.insert(types.begin(), types.end());
  std::vector<std::string> common;
  for (const std::string& c : candidates) {
    if (std::all_of(types.begin(), types.end(),
                    [&](const std::string& t) { return IsSubtype(c, t); }))
      common.push_back(c);
  }
  return common;
}

std::string AnalyzedProgram::DidYouMeanRelation(std::string_view name) const {
  std::vector<std::string> names;
  names.reserve(relations.size());
  for (const RelationInfo& r : relations) names.push_back(r.name);
  return DidYouMean(name, names);
}

std::vector<SingletonVariable> FindSingletonVariables(const std::vector<Clause>& clauses) {
  // Occurrence nodes of one variable in one rule; the head apart from the
  // body because a query's head reuses its body's nodes (rules/query.h).
  struct Occurrences {
    std::set<const Expr*> head, body;
  };
  std::vector<SingletonVariable> out;
  std::map<std::string, Occurrences> rule;
  auto flush = [&] {
    for (const auto& [name, o] : rule) {
      if (o.head.size() + o.body.size() != 1 || name.empty() || name[0] == '_') continue;
      const Expr* only = o.head.empty() ? *o.body.begin() : *o.head.begin();
      out.push_back({name, only->location});
    }
    rule.clear();
  };
  for (size_t i = 0; i < clauses.size(); ++i) {
    const Clause& c = clauses[i];
    // The parser emits a rule's clauses one after another, all with its
    // head's location and its text.
    if (i > 0 && (c.location.ToString() != clauses[i - 1].location.ToString() ||
                  c.text != clauses[i - 1].text)) {
      flush();
    }
    for (const ExprPtr& a : c.head.args) {
      ForEachVariable(*a, [&](const Expr& v) { rule[v.name].head.insert(&v); });
    }
    ForEachVariable(c.body, [&](const Expr& v) { rule[v.name].body.insert(&v); });
  }
  flush();
  return out;
}

AnalyzedProgram Analyze(Program program, DiagnosticList& diagnostics,
                        const AnalyzeOptions& options) {
  return Analyzer(std::move(program), diagnostics, options).Run();
}

void AnalyzedProgram::RequireRelation(std::string_view name,
                                      const std::vector<kb::ColumnType>& types,
                                      std::string_view user, std::string_view program_path) const {
  const std::string wanted = std::string(name) + "(" + kb::ColumnTypeNames(types) + ")";
  int id = RelationId(name);
  if (id < 0) {
    ThrowInput(std::string(program_path) + ": the rules declare no relation '" + std::string(name) +
               "'" + DidYouMeanRelation(name) + "; " + std::string(user) + " needs " + wanted);
  }
  const RelationInfo& r = relations[static_cast<size_t>(id)];
  if (r.types != types) {
    ThrowInput(r.location.ToString() + ": relation '" + r.name + "' is declared (" +
               kb::ColumnTypeNames(r.types) + "); " + std::string(user) + " needs " + wanted);
  }
}

AnalyzedProgram LoadProgram(const std::string& path, std::string* warnings) {
  DiagnosticList diagnostics;
  Program program = ParseProgramFile(path, diagnostics);
  std::map<std::string, std::string> sources = program.sources;
  AnalyzedProgram analyzed =
      diagnostics.HasErrors() ? AnalyzedProgram{} : Analyze(std::move(program), diagnostics);
  diagnostics.ThrowIfErrors(sources);
  if (warnings != nullptr) *warnings += diagnostics.Render(sources);
  return analyzed;
}

}  // namespace semloc::rules
