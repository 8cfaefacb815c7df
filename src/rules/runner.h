// Runner: the Soufflé-compatible file side of running a program —
// `.input` relations read from `<dir>/<Rel>.facts`, `.output` relations
// written to `<dir>/<Rel>.csv` (or stdout), `.printsize` counts — plus
// matching an explain goal against the evaluated relations.
//
// Contract (as Soufflé's command line): `filename=` and `delimiter=` I/O
// parameters override the defaults (tab); relative file names are relative
// to the fact/output directory; output directory "-" (or IO=stdout) prints
// each relation to `out` framed by its name, as Soufflé does; a relation with
// several .input or .output directives is read from or written to each place
// they name (once per distinct place). A missing
// .facts file leaves the relation empty and adds a warning (Soufflé stops
// with an error here; semloc treats it as an empty input). Output
// directories are created when missing.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "rules/ast.h"
#include "rules/engine.h"

namespace semloc::rules {

// Loads every .input relation; warnings (missing files) are appended.
void LoadInputs(Engine& engine, const std::string& fact_dir, std::string* warnings);

// Loads the files of one .input relation (each of its directives: filename=
// and delimiter=, default <name>.facts) into `rel`. A missing file adds a
// warning; a path that is a directory, or a malformed file, throws
// Error(kInput) naming it.
void LoadInputRelation(const RelationInfo& info, const std::string& fact_dir, kb::Relation& rel,
                       kb::SymbolTable& symbols, std::string* warnings);

// Writes every .output relation and prints .printsize ones to `out`. The
// files are written as a set: each goes to a temporary beside its target
// (common/output_file.h) and none replaces its previous version until all
// are written, so a failure half way (a full disk, a path that cannot be
// created) leaves every earlier result file as it was.
void WriteOutputs(Engine& engine, const std::string& output_dir, std::ostream& out);

// Rows of the goal's relation whose columns equal the goal's constants (and
// agree on repeated variables). Throws Error(kInput) with a rendered
// diagnostic for an unknown relation (did-you-mean), an arity mismatch or a
// constant of the wrong type. `goal_text` is the text the atom was parsed
// from (for the caret line).
std::vector<uint32_t> MatchGoal(Engine& engine, const Atom& goal, const std::string& goal_text);

// Parses `goal_text` (query syntax, e.g. "path(1, 3)" or "rejected(d7, R)"),
// and renders the proof trees of up to `limit` matching tuples, `depth`
// levels deep, as text or as a JSON array; a `depth` beyond
// ProofPrinter::kMaxDepth, or a proof of more than ProofPrinter::kMaxSteps
// tuples, is cut with a marker that says so (rules/provenance.h). Needs an
// engine run with provenance on. Throws Error(kInput) for a bad goal or when nothing matches.
std::string ExplainGoal(Engine& engine, const std::string& goal_text, int depth, size_t limit,
                        bool json);

}  // namespace semloc::rules
