// Rule test files (.test): named cases of plain Datalog facts and
// expectations that `semloc rules test` runs against the rule sets they name
// (rules/README.md, "Testing rules"). Example:
//
//   rules "../plausibility.dl".          // file-wide: rule sets, map, ontology,
//   ontology "../../ontology/semloc.ttl". // facts files and facts for every case
//   case "a unicorn is no class" {
//     det(d1, unicorn, 0.9, 2.0, 0.1).    // a given fact
//     expect rejected(d1, _).             // some tuple matches
//     expect_not accepted(d1).            // no tuple matches
//     expect_count rejected = 1.          // exactly 1 tuple (or a pattern = N)
//   }
//
// Contract: ParseTestFile() reads the text with the rule language's lexer
// and parses every atom with rules::ParseGoal (query syntax: lowercase bare
// words are symbol constants, capitalised words and _ are variables), so an
// atom is written as in `semloc query`. Every problem of the file is
// collected; then Error(kInput) is thrown carrying every diagnostic rendered
// with file:line:col and a caret. Relative paths are resolved against the
// test file's folder and must exist (a missing rule set, map, ontology or
// facts path is an error at the line naming it). A case with no rule set
// (neither its own `rules` line nor a file-wide one) is an error. Whether a
// relation exists and the types of its arguments are checked when the case
// runs (they depend on the rule set).
#pragma once

#include <string>
#include <vector>

#include "common/diagnostic.h"
#include "rules/ast.h"

namespace semloc::rules::authoring {

// A path named in the file, resolved, with where it was named.
struct NamedPath {
  std::string path;  // resolved (test folder + relative path), lexically normal
  SourceLocation location;
};

struct Expectation {
  enum class Kind { kPresent, kAbsent, kCount };
  Kind kind = Kind::kPresent;
  Atom atom;                    // the pattern; for kCount of a whole relation, no args
  bool whole_relation = false;  // kCount written as `expect_count rel = N.`
  int64_t count = 0;            // kCount
  std::string text;             // the expectation as written, for reports
  SourceLocation location;
};

// The background a case runs on: rule sets, optional map and ontology,
// facts files or folders, and inline facts.
struct CaseSetup {
  std::vector<NamedPath> rule_sets;
  std::vector<NamedPath> maps;  // at most one is allowed
  std::vector<NamedPath> ontologies;
  std::vector<NamedPath> fact_paths;
  std::vector<Atom> facts;
};

struct TestCase {
  std::string name;
  SourceLocation location;  // of the `case` keyword
  CaseSetup setup;          // the file-wide setup merged with the case's own
  std::vector<Expectation> expectations;
};

struct TestFile {
  std::string path;
  std::string text;
  std::vector<TestCase> cases;
};

// Parses `text` as the test file `path` (see the header comment).
TestFile ParseTestText(const std::string& text, const std::string& path);
// Reads and parses a file; an unreadable file is Error(kInput).
TestFile ParseTestFile(const std::string& path);

}  // namespace semloc::rules::authoring
