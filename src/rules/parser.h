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
//  - Soufflé features outside the subset (components, eqrel, unsigned,
//    union types, ...) are reported as "not supported".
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
