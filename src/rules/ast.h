// AST of the rule language, a Soufflé-compatible Datalog subset (DESIGN.md,
// "The rule language").
//
// Contract: the parser produces a Program whose clauses are already in
// normal form — one head per clause (a rule with several heads becomes one
// clause per head) and a conjunctive body (a body with `;` becomes one
// clause per disjunct). Every node carries the SourceLocation of its first
// token, so analysis can point at it. Expressions are immutable and shared
// (std::shared_ptr<const Expr>) so that the disjunctive normal form can share
// sub-trees between clauses. Nothing here knows about evaluation.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "common/diagnostic.h"

namespace semloc::rules {

struct Expr;
using ExprPtr = std::shared_ptr<const Expr>;
struct Literal;

enum class AggregateOp { kCount, kSum, kMin, kMax, kMean };

// A term or arithmetic expression.
struct Expr {
  enum class Kind {
    kVariable,     // name
    kWildcard,     // `_`
    kNumber,       // number (int64)
    kFloat,        // real
    kString,       // text (a symbol constant)
    kUnary,        // op "-", "bnot" or "lnot", args[0]
    kBinary,       // op one of + - * / % ^ and Soufflé's band bor bxor bshl bshr bshru
                   // land lor lxor, args[0], args[1]
    kFunctor,      // built-in functor: name(args)
    kUserFunctor,  // @name(args)
    kCast,         // as(args[0], name): the value of args[0] as type `name` (one primitive)
    kAggregate,    // aggregate_op, target (args[0] if any), aggregate_body
  };
  Kind kind = Kind::kVariable;
  SourceLocation location;
  std::string name;  // variable name, functor name, string text, operator, or cast type
  int64_t number = 0;
  // kNumber from 2^63 up (`number` holds its bits): only an unsigned holds it.
  bool unsigned_literal = false;
  double real = 0;
  std::vector<ExprPtr> args;
  AggregateOp aggregate_op = AggregateOp::kCount;
  std::vector<Literal> aggregate_body;  // a conjunction
};

struct Atom {
  std::string relation;
  std::vector<ExprPtr> args;
  SourceLocation location;
};

// One conjunct of a rule body.
struct Literal {
  enum class Kind { kAtom, kNegatedAtom, kComparison };
  Kind kind = Kind::kAtom;
  Atom atom;  // kAtom, kNegatedAtom
  // kComparison: < <= > >= = !=, or a string constraint written as a call
  // (IsTextConstraint): match, contains, !match, !contains with lhs the
  // pattern or part and rhs the text.
  std::string op;
  ExprPtr lhs, rhs;  // kComparison
  SourceLocation location;
};

// Soufflé's string constraints match(pattern, text) and contains(part,
// text), and their negations: kComparison ops written as calls.
// TextConstraintName is the constraint an op names without its '!'
// ("match" for "!match"), "" for any other op.
std::string_view TextConstraintName(std::string_view op);
inline bool IsTextConstraint(std::string_view op) { return !TextConstraintName(op).empty(); }
// A comparison in source syntax, from its sides' texts: `lhs op rhs`, or
// `op(lhs, rhs)` for a text constraint.
std::string ComparisonText(const std::string& op, const std::string& lhs, const std::string& rhs);

// The first call of built-in functor `name` in `e` (e itself, its arguments
// or an aggregate's body), or nullptr.
const Expr* FindFunctorCall(const Expr& e, std::string_view name);
inline bool IsRangeCall(const Expr& e) {
  return e.kind == Expr::Kind::kFunctor && e.name == "range";
}

// The variable the parser binds a range(...) call to (parser.cc
// RangeHoister): "range#N", a name no program can write. Not a query's
// column, and never reported as ungrounded (its call's arguments are).
inline bool IsRangeVariable(std::string_view name) { return name.starts_with("range#"); }

// Calls fn(expr) for each top-level expression of `l`: a comparison's two
// sides or an atom's arguments (fn recurses if it needs to).
template <typename Fn>
void ForEachTopExpression(const Literal& l, Fn&& fn) {
  if (l.kind == Literal::Kind::kComparison) {
    fn(*l.lhs);
    fn(*l.rhs);
  } else {
    for (const ExprPtr& a : l.atom.args) fn(*a);
  }
}

struct Clause {
  Atom head;
  std::vector<Literal> body;  // empty for a fact
  SourceLocation location;    // of the head
  std::string text;           // the source text of the whole rule, for explanations
  int id = 0;                 // index in Program::clauses
  // One of the closure rules an eqrel declaration adds (parser.cc): its
  // relation still takes facts (a knowledge base stores them).
  bool equivalence_closure = false;
};

struct Attribute {
  std::string name;
  std::string type_name;  // as written: symbol, number, float or a .type name
  SourceLocation location;
};

struct Declaration {
  std::string name;
  std::vector<Attribute> attributes;
  SourceLocation location;
  // Declared for a database's relation (query.h DeclareDatabaseRelations),
  // not written in the program.
  bool from_database = false;
};

struct TypeDeclaration {
  std::string name;
  std::string base;    // type name it is a subtype or alias of (a union: its first member)
  bool alias = false;  // `.type Name = Base` (the same type), not `<:` (a subtype)
  // `.type Name = A | B | ...`: the members, each of which becomes a subtype
  // of Name (empty for a subtype or an alias; alias is then false).
  std::vector<std::string> union_members;
  std::vector<SourceLocation> union_member_locations;  // one per member
  SourceLocation location;
};

struct FunctorDeclaration {
  std::string name;
  std::vector<std::string> parameter_types;
  std::string result_type;
  SourceLocation location;
};

struct IoDirective {
  enum class Kind { kInput, kOutput, kPrintSize };
  Kind kind = Kind::kInput;
  std::string relation;
  std::map<std::string, std::string> parameters;  // e.g. filename, delimiter
  SourceLocation location;
};

struct Program {
  std::vector<TypeDeclaration> types;
  std::vector<Declaration> declarations;
  std::vector<FunctorDeclaration> functors;
  std::vector<IoDirective> directives;
  std::vector<Clause> clauses;
  // Texts of every file read (the main file and its .include's), keyed by
  // the path used in SourceLocation::file, for rendering diagnostics.
  std::map<std::string, std::string> sources;
};

std::string_view AggregateOpName(AggregateOp op);

// Renders an expression / atom in source syntax (used by explanations and
// diagnostics).
std::string ToString(const Expr& expr);
// How a kUnary prints before its operand: "-", or "bnot " / "lnot ".
inline std::string UnaryPrefix(const Expr& unary) {
  return unary.name == "-" ? "-" : unary.name + " ";
}
// Soufflé's word operators: band bor bxor bshl bshr bshru land lor lxor
// (binary) and bnot lnot (prefix).
bool IsWordOperator(std::string_view word);
// Whether op `op` takes and gives integers only (% and the word operators),
// as in Soufflé.
inline bool IsIntegralOperator(std::string_view op) { return op == "%" || IsWordOperator(op); }
std::string ToString(const Atom& atom);
// A body literal: an atom, !atom, `lhs op rhs`, or a text constraint as a call.
std::string ToString(const Literal& literal);

}  // namespace semloc::rules
