// Analysis: checks a parsed Program and computes what evaluation needs —
// relation signatures, the type of every variable and expression, and the
// strata (SCCs of the relation dependency graph in dependency order).
//
// Contract: Analyze() reports every problem it finds in `diagnostics`
// (errors and warnings, each with file:line:col and a `help:` remedy):
// syntax-level leftovers, unknown types, redeclaration, unknown relations
// (with did-you-mean), arity and type mismatches, ungrounded variables in
// heads, negations, comparisons and functor arguments, unknown functors,
// negation or aggregation through recursion (naming the cycle of
// relations), and singleton variables (warning, per rule as written:
// FindSingletonVariables). When diagnostics has no
// errors afterwards, the returned AnalyzedProgram is well-formed and can be
// evaluated: every clause is range-restricted and well-typed, and every
// negated or aggregated relation lies in a strictly earlier stratum.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "kb/value.h"
#include "rules/ast.h"
#include "rules/diagnostics.h"

namespace semloc::rules {

struct RelationInfo {
  std::string name;
  std::vector<kb::ColumnType> types;
  // Per attribute: false when its declared type did not resolve (an error
  // reported at the .decl); the clause checks then take the attribute as of
  // any type, so that one bad type name is one error, not one per use.
  std::vector<bool> type_resolved;
  // Per attribute: its declared type's name with aliases followed (a .type
  // subtype's name, or symbol / number / float); for the subtype check.
  std::vector<std::string> type_names;
  std::vector<std::string> attribute_names;
  SourceLocation location;
  bool input = false;
  bool output = false;
  bool printsize = false;
  // The parameters of each .input r(...) / .output r(...) directive, in
  // source order (a relation may be read from, or written to, several places).
  std::vector<std::map<std::string, std::string>> input_parameters;
  std::vector<std::map<std::string, std::string>> output_parameters;
  int stratum = -1;
};

struct Stratum {
  std::vector<int> relations;  // relation ids, declaration order
  std::vector<int> clauses;    // clause ids whose head is in this stratum
  bool recursive = false;      // some clause reads a relation of this stratum
};

struct FunctorSignature {
  std::string name;
  std::vector<kb::ColumnType> parameters;
  kb::ColumnType result = kb::ColumnType::kFloat;
  SourceLocation location;
};

// Types the analysis resolved for one clause.
struct ClauseTypes {
  std::map<std::string, kb::ColumnType> variables;
  std::unordered_map<const Expr*, kb::ColumnType> expressions;  // every non-wildcard term
  // Per aggregate: the variables it shares with its enclosing scope (the
  // clause outside every aggregate, and the bodies of the aggregates it is
  // nested in, outside their other aggregates), which must be bound before it
  // is computed; its other variables are local to it, as in Soufflé.
  std::unordered_map<const Expr*, std::set<std::string>> correlated;
};

struct AnalyzedProgram {
  Program program;
  std::vector<RelationInfo> relations;
  std::map<std::string, int, std::less<>> relation_ids;
  std::vector<Stratum> strata;  // dependency order: a stratum reads only itself and earlier
  std::map<std::string, FunctorSignature, std::less<>> functors;  // user-defined (.functor)
  std::vector<ClauseTypes> clause_types;                          // by clause id
  std::vector<int> clause_heads;                                  // relation id by clause id
  // Each type -> the types it is a direct subtype of (aliases followed): a
  // `.type T <: B` has B; a union `.type U = A | B` has its primitive, and
  // each member has U.
  std::map<std::string, std::vector<std::string>, std::less<>> supertypes;
  // Each alias (.type A = B) -> the type it names, aliases followed.
  std::map<std::string, std::string, std::less<>> aliases;
  // True when `type` is `of` or a subtype of it (names as in type_names).
  bool IsSubtype(std::string_view type, std::string_view of) const;
  // Every type (declared, or a primitive a union or subtype names) that is a
  // subtype of all of `types`: what a value of all of them can be.
  std::vector<std::string> CommonSubtypes(std::span<const std::string> types) const;

  int RelationId(std::string_view name) const {
    auto it = relation_ids.find(name);
    return it == relation_ids.end() ? -1 : it->second;
  }
  // " (did you mean 'x'?)" naming the declared relation closest to `name`,
  // or "" (common/text.h DidYouMean over the relation names).
  std::string DidYouMeanRelation(std::string_view name) const;
  // For C++ code that reads or fills a relation of the program: throws
  // Error(kInput) unless `name` is declared with exactly these column types.
  // The message names the declaration's file:line:col (or, for a relation
  // not declared, `program_path`) and `user`, the code that needs it
  // ("the plausibility filter"), so that a rule set edited by hand is
  // refused with a reason instead of being read with the wrong layout.
  void RequireRelation(std::string_view name, const std::vector<kb::ColumnType>& types,
                       std::string_view user, std::string_view program_path) const;
};

struct AnalyzeOptions {
  // Name of a relation that is not declared but whose signature is inferred
  // from the types of its clauses' head variables (used for queries).
  std::string inferred_relation;
};

AnalyzedProgram Analyze(Program program, DiagnosticList& diagnostics,
                        const AnalyzeOptions& options = {});

// A variable that occurs only once in a rule, at `location`.
struct SingletonVariable {
  std::string name;
  SourceLocation location;
};

// The singleton variables of `clauses` (Analyze's warning, and `semloc rules
// lint`'s), counted per rule as written, not per clause: the clauses one
// rule becomes (one per `;` alternative, rules/ast.h) follow each other with
// the same head location and text and share the nodes of their common part,
// so an occurrence is a distinct variable node over all of them. A variable
// written twice, in one alternative or in two, or in an alternative and the
// common part, is no singleton; one written once anywhere in the rule is.
// Names starting with '_' are exempt. In rule order, by name within a rule.
std::vector<SingletonVariable> FindSingletonVariables(const std::vector<Clause>& clauses);

// Parses and analyses a file; throws Error(kInput) with every diagnostic
// rendered when there is an error. Warnings are appended to `warnings`
// (rendered) when it is given.
AnalyzedProgram LoadProgram(const std::string& path, std::string* warnings = nullptr);

}  // namespace semloc::rules
