#include "rules/authoring/test_runner.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <set>

#include "common/error.h"
#include "contextmap/contextual_map.h"
#include "contextmap/geometry_functors.h"
#include "map/map.h"
#include "map/map_facts.h"
#include "ontology/turtle_loader.h"
#include "rules/diagnostics.h"
#include "rules/facts_io.h"
#include "rules/parser.h"
#include "rules/provenance.h"
#include "rules/runner.h"

namespace semloc::rules::authoring {

namespace fs = std::filesystem;

struct TestRunner::LoadedProgram {
  std::unique_ptr<AnalyzedProgram> program;  // null when it does not load
  std::string error;                         // rendered diagnostics
};

struct TestRunner::LoadedMap {
  explicit LoadedMap(map::Map m) : map(std::move(m)), geometry(map) { geometry.Register(functors); }
  map::Map map;
  contextmap::GeometryFunctors geometry;
  FunctorRegistry functors;
};

namespace {

// A rule set's path in the style the user named the test file: a test file
// named relative to the working folder gives relative rule paths, an absolute
// one absolute paths (the parser joins the two), without the "dir/../" the
// join leaves.
std::string DisplayPath(const std::string& path) {
  return fs::path(path).lexically_normal().string();
}

// A rule's text shortened to one line of a report.
std::string Summary(const std::string& text) {
  constexpr size_t kMax = 72;
  std::string line = text.substr(0, text.find('\n'));
  if (line.size() > kMax) return line.substr(0, kMax) + " ...";
  return line.size() < text.size() ? line + " ..." : line;
}

// A fact's constants as the relation's cells; throws Error(kInput) with a
// rendered diagnostic for an unknown relation or a wrong type.
void InsertFact(Engine& engine, const Atom& fact, const std::string& file_text) {
  const AnalyzedProgram& program = engine.program();
  DiagnosticList diagnostics;
  std::map<std::string, std::string> sources = {{fact.location.file, file_text}};
  int id = program.RelationId(fact.relation);
  if (id < 0) {
    diagnostics.AddError(fact.location,
                         "relation '" + fact.relation +
                             "' is not declared by the case's rule sets" +
                             program.DidYouMeanRelation(fact.relation),
                         "give facts of relations the rule sets declare");
    diagnostics.ThrowIfErrors(sources);
  }
  const RelationInfo& info = program.relations[id];
  if (fact.args.size() != info.types.size()) {
    diagnostics.AddError(fact.location,
                         "relation '" + fact.relation + "' has " +
                             std::to_string(info.types.size()) + " attributes but the fact gives " +
                             std::to_string(fact.args.size()),
                         "give one value per attribute");
    diagnostics.ThrowIfErrors(sources);
  }
  std::vector<kb::Word> row(fact.args.size());
  for (size_t c = 0; c < fact.args.size(); ++c) {
    const Expr& a = *fact.args[c];
    kb::ColumnType type = info.types[c];
    bool ok = true;
    if (type == kb::ColumnType::kSymbol) {
      ok = a.kind == Expr::Kind::kString;
      if (ok) row[c] = kb::FromSymbol(engine.database().symbols().Intern(a.name));
    } else if (auto cell = NumericLiteralCell(a, type)) {
      row[c] = *cell;
    } else {
      ok = false;
    }
    if (!ok) {
      std::string attribute =
          c < info.attribute_names.size() ? " (" + info.attribute_names[c] + ")" : "";
      diagnostics.AddError(
          a.location,
          "attribute " + std::to_string(c + 1) + attribute + " of '" + fact.relation + "' is " +
              kb::ColumnTypeWithArticle(type) + ", the fact gives " + ToString(a),
          type == kb::ColumnType::kSymbol ? "write a symbol as a bare lowercase word or \"quoted\""
          : type == kb::ColumnType::kUnsigned ? "write an integer from 0 to 2^64 - 1"
                                              : "write a number such as 2 or a float such as 0.5");
    }
  }
  diagnostics.ThrowIfErrors(sources);
  engine.relation(id).Insert(row);
}

void LoadFactPath(Engine& engine, const NamedPath& path) {
  std::vector<fs::path> files;
  if (fs::is_directory(path.path)) {
    for (const auto& e : fs::directory_iterator(path.path)) {
      if (e.path().extension() == ".facts") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
  } else {
    files.push_back(path.path);
  }
  for (const fs::path& f : files) {
    std::string relation = f.stem().string();
    int id = engine.program().RelationId(relation);
    if (id < 0) {
      ThrowInput(path.location.ToString() + ": error: facts file " + f.string() +
                 " is for relation '" + relation + "', which the case's rule sets do not declare");
    }
    LoadFactsFile(f.string(), engine.relation(id), engine.database().symbols());
  }
}

// The rows matching an expectation's pattern (every row of the relation for
// `expect_count rel = N`).
std::vector<uint32_t> Matches(Engine& engine, const Expectation& e, const std::string& file_text,
                              int& relation) {
  Atom atom = e.atom;
  relation = engine.program().RelationId(atom.relation);
  if (e.whole_relation && relation >= 0) {
    for (size_t i = 0; i < engine.program().relations[relation].types.size(); ++i) {
      Expr w;
      w.kind = Expr::Kind::kWildcard;
      w.name = "_";
      w.location = atom.location;
      atom.args.push_back(std::make_shared<const Expr>(std::move(w)));
    }
  }
  return MatchGoal(engine, atom, file_text);
}

std::string Plural(size_t n, const std::string& word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

std::string XmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        // XML 1.0 admits no other control characters.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\n' && c != '\t' && c != '\r')
          out += ' ';
        else
          out += c;
    }
  }
  return out;
}

}  // namespace

double TestReport::CoveragePercent() const {
  if (rules.empty()) return 100.0;
  size_t fired =
      std::count_if(rules.begin(), rules.end(), [](const RuleCoverage& r) { return r.cases > 0; });
  return 100.0 * static_cast<double>(fired) / static_cast<double>(rules.size());
}

TestRunner::TestRunner(TestRunOptions options) : options_(std::move(options)) {
  options_.engine.provenance = true;
}

TestRunner::~TestRunner() = default;

const TestRunner::LoadedProgram& TestRunner::ProgramFor(const CaseSetup& setup) {
  std::string main_text;
  for (const NamedPath& p : setup.rule_sets) {
    main_text += ".include \"" + DisplayPath(p.path) + "\"\n";
  }
  auto& slot = programs_[main_text];
  if (slot) return *slot;
  slot = std::make_unique<LoadedProgram>();
  DiagnosticList diagnostics;
  // No folder: the include paths are relative to the working folder.
  rules::Program parsed = ParseProgramText(main_text, "rule-sets", diagnostics);
  std::map<std::string, std::string> sources = parsed.sources;
  AnalyzedProgram analyzed;
  if (!diagnostics.HasErrors()) analyzed = Analyze(std::move(parsed), diagnostics);
  if (diagnostics.HasErrors()) {
    slot->error = "the rule sets do not load:\n" + diagnostics.Render(sources);
  } else {
    slot->program = std::make_unique<AnalyzedProgram>(std::move(analyzed));
  }
  return *slot;
}

TestRunner::LoadedMap& TestRunner::MapFor(const std::string& path) {
  auto& slot = maps_[path];
  if (!slot) slot = std::make_unique<LoadedMap>(path.empty() ? map::Map{} : map::LoadMap(path));
  return *slot;
}

CaseResult TestRunner::RunCase(const TestFile& file, const TestCase& test, TestReport& report) {
  CaseResult result;
  result.file = file.path;
  result.name = test.name;
  result.location = test.location;
  auto start = std::chrono::steady_clock::now();
  try {
    const LoadedProgram& loaded = ProgramFor(test.setup);
    if (!loaded.program) ThrowInput(loaded.error);
    const AnalyzedProgram& program = *loaded.program;
    LoadedMap& map = MapFor(test.setup.maps.empty() ? "" : test.setup.maps[0].path);
    kb::Database db;
    if (!test.setup.maps.empty()) {
      map::AddMapFacts(map.map, db);
      contextmap::AddCameraIntrinsics(map.map, db);
    }
    for (const NamedPath& o : test.setup.ontologies) ontology::LoadTurtle(o.path, db);
    Engine engine(program, db, options_.engine, &map.functors);
    for (const NamedPath& p : test.setup.fact_paths) LoadFactPath(engine, p);
    for (const Atom& fact : test.setup.facts) InsertFact(engine, fact, file.text);
    try {
      engine.Run();
    } catch (const Error& e) {
      if (e.kind() != Error::Kind::kLimit) throw;
      ThrowLimit(std::string("the case exceeded an engine limit: ") + e.what());
    }

    // Coverage: the clauses the result's tuples record.
    std::set<size_t> fired;
    for (size_t r = 0; r < engine.relations().size(); ++r) {
      for (uint32_t row = 0; row < engine.relations()[r]->size(); ++row) {
        int32_t clause = engine.provenance().Get(static_cast<uint32_t>(r), row).clause;
        if (clause == Provenance::kInputFact) continue;
        const Clause& c = program.program.clauses[clause];
        if (c.body.empty()) continue;
        auto it = rule_index_.find(c.location.ToString());
        if (it != rule_index_.end()) fired.insert(it->second);
      }
    }
    for (size_t i : fired) ++report.rules[i].cases;

    ProofPrinter printer(program, db, engine.relations(), engine.provenance());
    // Tuples some `expect` of the case asks for are not unexpected in a count.
    std::set<std::pair<int, uint32_t>> expected;
    for (const Expectation& e : test.expectations) {
      if (e.kind != Expectation::Kind::kPresent) continue;
      int relation = -1;
      for (uint32_t row : Matches(engine, e, file.text, relation)) expected.insert({relation, row});
    }
    auto unexpected = [&](int relation, uint32_t row) {
      return UnexpectedTuple{printer.TupleText(relation, row),
                             printer.Text(relation, row, options_.proof_depth),
                             printer.Json(relation, row, options_.proof_depth)};
    };
    for (const Expectation& e : test.expectations) {
      int relation = -1;
      std::vector<uint32_t> rows = Matches(engine, e, file.text, relation);
      ExpectationFailure f;
      f.expectation = e.text;
      f.location = e.location;
      const kb::Relation& rel = *engine.relations()[relation];
      auto add_found = [&] {
        for (uint32_t row = 0; row < rel.size() && f.found.size() < 10; ++row)
          f.found.push_back(printer.TupleText(relation, row));
      };
      switch (e.kind) {
        case Expectation::Kind::kPresent:
          if (!rows.empty()) continue;
          f.message = "no tuple matches " + ToString(e.atom);
          f.missing.push_back(ToString(e.atom));
          add_found();
          break;
        case Expectation::Kind::kAbsent:
          if (rows.empty()) continue;
          f.message =
              Plural(rows.size(), "tuple") + " match " + ToString(e.atom) + ", expected none";
          for (uint32_t row : rows) f.unexpected.push_back(unexpected(relation, row));
          break;
        case Expectation::Kind::kCount: {
          if (static_cast<int64_t>(rows.size()) == e.count) continue;
          std::string what = e.whole_relation ? e.atom.relation : ToString(e.atom);
          f.message = "expected " + std::to_string(e.count) + " of " + what + ", found " +
                      std::to_string(rows.size());
          if (static_cast<int64_t>(rows.size()) > e.count) {
            for (uint32_t row : rows) {
              if (!expected.count({relation, row}))
                f.unexpected.push_back(unexpected(relation, row));
            }
          }
          if (f.unexpected.empty()) {
            for (uint32_t row : rows) {
              if (f.found.size() < 10) f.found.push_back(printer.TupleText(relation, row));
            }
          }
          break;
        }
      }
      result.failures.push_back(std::move(f));
    }
    result.passed = result.failures.empty();
  } catch (const Error& e) {
    result.passed = false;
    result.error = e.what();
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

TestReport TestRunner::Run(const std::vector<TestFile>& files) {
  TestReport report;
  std::optional<std::regex> filter;
  if (!options_.name_filter.empty()) {
    try {
      filter.emplace(options_.name_filter);
    } catch (const std::regex_error& e) {
      ThrowInput("--run: '" + options_.name_filter + "' is not a valid regular expression (" +
                 e.what() + ")");
    }
  }
  // Every rule of every rule set the selected cases run, before any case, so
  // that a rule no case fires is listed too.
  std::map<std::string, RuleCoverage> rules;  // sorted by file then position
  auto key = [](const SourceLocation& l) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, ":%08d:%08d", l.line, l.column);
    return l.file + buffer;
  };
  std::vector<std::pair<const TestFile*, const TestCase*>> selected;
  for (const TestFile& f : files) {
    for (const TestCase& c : f.cases) {
      if (filter && !std::regex_search(c.name, *filter)) continue;
      selected.push_back({&f, &c});
      const LoadedProgram& loaded = ProgramFor(c.setup);
      if (!loaded.program) continue;
      for (const Clause& clause : loaded.program->program.clauses) {
        if (clause.body.empty()) continue;
        rules.try_emplace(key(clause.location),
                          RuleCoverage{clause.location, Summary(clause.text), 0});
      }
    }
  }
  for (auto& [k, r] : rules) {
    rule_index_[r.location.ToString()] = report.rules.size();
    report.rules.push_back(r);
  }
  for (const auto& [file, test] : selected) {
    report.cases.push_back(RunCase(*file, *test, report));
    (report.cases.back().passed ? report.passed : report.failed)++;
  }
  return report;
}

std::vector<std::string> FindTestFiles(const std::vector<std::string>& paths) {
  std::vector<std::string> out;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      out.push_back(p);
      continue;
    }
    if (!fs::is_directory(p, ec)) ThrowInput(p + ": no such test file or folder");
    std::vector<std::string> found;
    for (const auto& e : fs::recursive_directory_iterator(p, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".test")
        found.push_back(e.path().lexically_normal().string());
    }
    std::sort(found.begin(), found.end());
    out.insert(out.end(), found.begin(), found.end());
  }
  if (out.empty()) ThrowInput("no .test files found under the given paths");
  return out;
}

std::string FormatReportText(const TestReport& report, bool coverage) {
  std::string out;
  for (const CaseResult& c : report.cases) {
    if (c.passed) continue;
    out += "FAIL " + c.name + "  (" + c.location.ToString() + ")\n";
    if (!c.error.empty()) {
      std::string error = c.error;
      if (!error.empty() && error.back() != '\n') error += '\n';
      out += "  error: " + error;
    }
    for (const ExpectationFailure& f : c.failures) {
      out += "  " + f.location.ToString() + ": " + f.expectation + "\n";
      out += "    " + f.message + "\n";
      for (const std::string& m : f.missing) out += "    missing:    " + m + "\n";
      for (const UnexpectedTuple& u : f.unexpected) {
        out += "    unexpected: " + u.tuple + "\n";
        out += "      proof:\n";
        size_t begin = 0;
        while (begin < u.proof_text.size()) {
          size_t end = u.proof_text.find('\n', begin);
          if (end == std::string::npos) end = u.proof_text.size();
          out += "        " + u.proof_text.substr(begin, end - begin) + "\n";
          begin = end + 1;
        }
      }
      if (!f.found.empty()) {
        out += "    the relation holds:\n";
        for (const std::string& t : f.found) out += "      " + t + "\n";
      }
    }
    out += "\n";
  }
  if (coverage) {
    size_t fired = 0;
    std::string never;
    out += "coverage (cases that made each rule fire):\n";
    for (const RuleCoverage& r : report.rules) {
      char count[16];
      std::snprintf(count, sizeof count, "%5d", r.cases);
      out += std::string(count) + "  " + r.location.ToString() + "  " + r.text + "\n";
      if (r.cases > 0)
        ++fired;
      else
        never += "  " + r.location.ToString() + "  " + r.text + "\n";
    }
    if (!never.empty()) out += "rules never fired:\n" + never;
    char line[96];
    std::snprintf(line, sizeof line, "coverage: %zu of %zu rules fired (%.1f%%)\n", fired,
                  report.rules.size(), report.CoveragePercent());
    out += line;
  }
  out += std::to_string(report.passed) + " passed, " + std::to_string(report.failed) + " failed\n";
  return out;
}

nlohmann::json FormatReportJson(const TestReport& report, bool coverage) {
  nlohmann::json cases = nlohmann::json::array();
  for (const CaseResult& c : report.cases) {
    nlohmann::json failures = nlohmann::json::array();
    for (const ExpectationFailure& f : c.failures) {
      nlohmann::json unexpected = nlohmann::json::array();
      for (const UnexpectedTuple& u : f.unexpected)
        unexpected.push_back({{"tuple", u.tuple}, {"proof", u.proof}});
      failures.push_back({{"expectation", f.expectation},
                          {"location", f.location.ToString()},
                          {"message", f.message},
                          {"missing", f.missing},
                          {"unexpected", unexpected},
                          {"found", f.found}});
    }
    nlohmann::json j = {{"name", c.name},
                        {"file", c.file},
                        {"location", c.location.ToString()},
                        {"status", c.passed ? "passed" : "failed"},
                        {"seconds", c.seconds},
                        {"failures", failures}};
    if (!c.error.empty()) j["error"] = c.error;
    cases.push_back(std::move(j));
  }
  nlohmann::json out = {{"cases", cases}, {"passed", report.passed}, {"failed", report.failed}};
  if (coverage) {
    nlohmann::json rules = nlohmann::json::array();
    for (const RuleCoverage& r : report.rules)
      rules.push_back({{"location", r.location.ToString()}, {"rule", r.text}, {"cases", r.cases}});
    out["coverage"] = {{"percent", report.CoveragePercent()}, {"rules", rules}};
  }
  return out;
}

std::string FormatReportJunit(const TestReport& report) {
  // One <testsuite> per test file, in the order the files ran.
  std::vector<std::string> files;
  for (const CaseResult& c : report.cases) {
    if (std::find(files.begin(), files.end(), c.file) == files.end()) files.push_back(c.file);
  }
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  char totals[128];
  std::snprintf(totals, sizeof totals,
                "<testsuites name=\"semloc rules test\" tests=\"%zu\" "
                "failures=\"%zu\">\n",
                report.cases.size(), report.failed);
  out += totals;
  for (const std::string& file : files) {
    size_t tests = 0, failures = 0;
    double seconds = 0;
    std::string body;
    for (const CaseResult& c : report.cases) {
      if (c.file != file) continue;
      ++tests;
      seconds += c.seconds;
      char time[32];
      std::snprintf(time, sizeof time, "%.3f", c.seconds);
      body += "    <testcase name=\"" + XmlEscape(c.name) + "\" classname=\"" + XmlEscape(file) +
              "\" file=\"" + XmlEscape(file) + "\" line=\"" + std::to_string(c.location.line) +
              "\" time=\"" + time + "\"";
      if (c.passed) {
        body += "/>\n";
        continue;
      }
      ++failures;
      TestReport one;
      one.cases.push_back(c);
      std::string text = FormatReportText(one, false);
      std::string message = !c.error.empty()      ? c.error.substr(0, c.error.find('\n'))
                            : !c.failures.empty() ? c.failures[0].message
                                                  : "failed";
      body += ">\n      <failure message=\"" + XmlEscape(message) + "\">" + XmlEscape(text) +
              "</failure>\n    </testcase>\n";
    }
    char head[64];
    std::snprintf(head, sizeof head, "\" tests=\"%zu\" failures=\"%zu\" time=\"%.3f\">\n", tests,
                  failures, seconds);
    out += "  <testsuite name=\"" + XmlEscape(file) + head + body + "  </testsuite>\n";
  }
  out += "</testsuites>\n";
  return out;
}

}  // namespace semloc::rules::authoring
