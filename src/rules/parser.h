// Parser: rule-language text -> Program (rules/ast.h), in normal form.
//
// Contract:
//  - Syntax errors become diagnostics in `diagnostics` (file:line:col of the
//    offending token); the parser then skips to the end of the statement and
//    goes on, so one run reports every broken statement. The returned
//    Program holds everything that parsed.
//  - `.include "f.dl"` is resolved relative to the including file's folder;
//    a file is read once (a second include of it is skipped) and an include
//    cycle is an error naming the chain.
//  - The C preprocessor lines Soufflé programs use are read first
//    (preprocessor.h); `.decl r(a: T, b: T) eqrel` adds r's equivalence
//    closure rules (Clause::equivalence_closure).
//  - Each range(...) call that is not one side of `V = range(...)` is
//    replaced by a fresh variable (IsRangeVariable) bound by such an
//    equality added to its conjunction (an aggregate's call to the
//    aggregate's body), in rules and queries alike; `as(value, Type)` is an
//    Expr::Kind::kCast.
//  - Components (`.comp`, `.init`, `.override`) are expanded here: every
//    instance becomes ordinary declarations and clauses whose relations
//    and types are qualified by the instance name (`g.path`), so later
//    passes never see a component. Top-level `.init`s are expanded after
//    every file is read; a component no instance reads is still checked
//    for syntax errors.
//  - Soufflé features outside the subset (records, ADTs, ...) are reported
//    as "not supported".
//  - An expression is at most kMaxExpressionDepth levels deep: every binary
//    operator (a chain 1 + 1 + 1 is one level per '+'), parenthesis, unary
//    minus, functor call and aggregate counts as one, and so do the
//    constant or variable at the bottom and a parenthesised body around
//    it. Deeper is the error "expression nested too deeply (more than N
//    levels)" at the operator or opening token of the level too many. Every later pass (analysis,
//    planning, evaluation, printing, destruction of the tree) recurses over
//    expressions, so this bound is what keeps them within the stack.
//  - In program syntax every identifier in argument position is a variable
//    (Soufflé); symbol constants are quoted strings. In query syntax
//    (`semloc query`, explain goals) identifiers starting with a lowercase
//    letter are symbol constants, as in Prolog: near(X, robot).
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "rules/ast.h"
#include "rules/diagnostics.h"

namespace semloc::rules {

// Far deeper than any rule a person writes (semloc's own stay below 10), and
// shallow enough that the recursive passes need well under 1 MiB of stack
// even with AddressSanitizer's larger frames.
inline constexpr int kMaxExpressionDepth = 256;

// Reads and parses `path` (and its includes). A missing file is a diagnostic.
Program ParseProgramFile(const std::string& path, DiagnosticList& diagnostics);

// Parses program text; `file_name` is used in locations and to resolve
// .include (relative to its folder). With `include_files` (path -> text, the
// paths as Program::sources keys them), includes are read from it instead of
// the disk; a missing one is a diagnostic.
Program ParseProgramText(std::string_view text, const std::string& file_name,
                         DiagnosticList& diagnostics,
                         const std::map<std::string, std::string>* include_files = nullptr);

// A query: any rule body (`,` and `;`, negation, comparisons, aggregates) in
// query syntax. Returns its disjuncts, each a conjunction. `file_name` names
// the text in locations ("" prints just line:col). The text is also stored
// by the caller for rendering.
std::vector<std::vector<Literal>> ParseQuery(std::string_view text, const std::string& file_name,
                                             DiagnosticList& diagnostics);

// A single atom with constant or variable arguments in query syntax, e.g. an
// explain goal 'path(1, 3)'.
Atom ParseGoal(std::string_view text, const std::string& file_name, DiagnosticList& diagnostics);

// True for the names of built-in functors (cat, strlen, ...).
bool IsBuiltinFunctor(std::string_view name);

}  // namespace semloc::rules
