// TestRunner: runs the cases of rule test files (test_file.h) and reports
// failures with proof trees, and which rules the cases made fire.
//
// Contract:
//  - Isolation: every case gets a fresh kb::Database holding only its map's
//    facts (map::AddMapFacts plus camera_intrinsics), its ontologies
//    (ontology::LoadTurtle), its facts files and inline facts; it runs its
//    rule sets, evaluated together as one program (each `.include`d from a
//    generated main file, so shared includes are read once). Parsed rule
//    sets and maps are cached across cases; nothing else is shared.
//  - Geometry functors (contextmap::GeometryFunctors) are always registered,
//    for the case's map or for an empty map (no walls) when it has none.
//  - A case that cannot run (its rule set does not analyse, a fact names an
//    unknown relation or has the wrong types, the engine exceeds a limit) is
//    a failed case with that error as its message; the run goes on.
//  - Coverage: a rule (a clause with a body; the clauses a disjunctive rule
//    becomes count as one rule, keyed by the head's file:line:col) fired in a
//    case when some tuple of the result records it in the provenance. The
//    provenance keeps the first derivation of a tuple, so a rule whose every
//    tuple another rule derived first does not count as fired.
//  - Deterministic: cases run in file order, files in the order given.
#pragma once

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rules/analysis.h"
#include "rules/authoring/test_file.h"
#include "rules/engine.h"

namespace semloc::rules::authoring {

struct TestRunOptions {
  std::string name_filter;  // ECMAScript regex searched in case names; "" runs all
  int proof_depth = 8;      // levels of proof trees in failure reports
  EngineOptions engine;     // limits per case (provenance is always on)
};

struct UnexpectedTuple {
  std::string tuple;
  std::string proof_text;
  nlohmann::json proof;
};

struct ExpectationFailure {
  std::string expectation;  // as written
  SourceLocation location;
  std::string message;
  std::vector<std::string> missing;
  std::vector<UnexpectedTuple> unexpected;
  std::vector<std::string> found;  // context: tuples the relation holds
};

struct CaseResult {
  std::string file;
  std::string name;
  SourceLocation location;
  bool passed = false;
  std::string error;  // the case could not run (see the contract)
  std::vector<ExpectationFailure> failures;
  double seconds = 0;
};

struct RuleCoverage {
  SourceLocation location;
  std::string text;  // the rule's text, shortened to one line
  int cases = 0;     // cases that made it fire
};

struct TestReport {
  std::vector<CaseResult> cases;
  std::vector<RuleCoverage> rules;  // every rule of every rule set run, by file and line
  size_t passed = 0;
  size_t failed = 0;
  double CoveragePercent() const;
};

class TestRunner {
 public:
  explicit TestRunner(TestRunOptions options);
  ~TestRunner();
  TestRunner(const TestRunner&) = delete;
  TestRunner& operator=(const TestRunner&) = delete;

  TestReport Run(const std::vector<TestFile>& files);

 private:
  struct LoadedProgram;
  struct LoadedMap;
  const LoadedProgram& ProgramFor(const CaseSetup& setup);
  LoadedMap& MapFor(const std::string& path);
  CaseResult RunCase(const TestFile& file, const TestCase& test, TestReport& report);

  TestRunOptions options_;
  std::map<std::string, std::unique_ptr<LoadedProgram>> programs_;
  std::map<std::string, std::unique_ptr<LoadedMap>> maps_;
  std::map<std::string, size_t> rule_index_;  // "file:line:col" -> index in report rules
};

// The .test files under each path (a file is taken as is, a folder is
// searched recursively), sorted within each folder. Error(kInput) when a
// path does not exist or nothing is found.
std::vector<std::string> FindTestFiles(const std::vector<std::string>& paths);

// Reports. `coverage` adds the per-rule counts and the never-fired rules.
std::string FormatReportText(const TestReport& report, bool coverage);
nlohmann::json FormatReportJson(const TestReport& report, bool coverage);
std::string FormatReportJunit(const TestReport& report);

}  // namespace semloc::rules::authoring
