#include "rules/knowledge_base.h"

#include <sys/stat.h>

#include <algorithm>
#include <optional>
#include <set>
#include <utility>

#include "common/error.h"
#include "common/text.h"
#include "kb/sqlite_store.h"
#include "rules/analysis.h"
#include "rules/parser.h"
#include "rules/runner.h"

namespace semloc::rules {
namespace {

bool SameLimits(const EngineOptions& a, const EngineOptions& b) {
  return a.max_tuples == b.max_tuples && a.max_iterations == b.max_iterations &&
         a.timeout_seconds == b.timeout_seconds;
}

// Appends the items of `part` that come from files not already merged, so
// that a file included by several stored programs contributes once.
void MergeProgram(Program& into, Program part, std::set<std::string>& merged_files) {
  auto fresh = [&](const SourceLocation& l) { return merged_files.count(l.file) == 0; };
  for (auto& t : part.types)
    if (fresh(t.location)) into.types.push_back(std::move(t));
  for (auto& d : part.declarations)
    if (fresh(d.location)) into.declarations.push_back(std::move(d));
  for (auto& f : part.functors)
    if (fresh(f.location)) into.functors.push_back(std::move(f));
  for (auto& d : part.directives)
    if (fresh(d.location)) into.directives.push_back(std::move(d));
  for (auto& c : part.clauses) {
    if (!fresh(c.location)) continue;
    c.id = static_cast<int>(into.clauses.size());
    into.clauses.push_back(std::move(c));
  }
  for (auto& [file, text] : part.sources) {
    merged_files.insert(file);
    into.sources.emplace(file, std::move(text));
  }
}

// The stored programs as one analysed program over `facts`: every fact
// relation is visible; a relation the rules declare with other types than
// the stored facts, or that rules derive while it holds stored facts, is an
// error at its declaration / first rule. Throws Error(kInput) rendered with
// file:line:col; warnings are rendered into `warnings`.
AnalyzedProgram AnalyzeStored(const kb::Database& facts, const std::vector<StoredProgram>& programs,
                              std::string* warnings) {
  DiagnosticList diagnostics;
  Program combined;
  std::set<std::string> merged_files;
  for (const StoredProgram& p : programs) {
    MergeProgram(combined, ParseProgramText(p.text, p.origin, diagnostics, &p.includes),
                 merged_files);
  }
  diagnostics.ThrowIfErrors(combined.sources);
  for (const Declaration& d : combined.declarations) {
    const kb::Relation* stored = facts.Find(d.name);
    if (stored == nullptr) continue;
    if (stored->arity() != d.attributes.size()) {
      diagnostics.AddError(d.location,
                           "relation '" + d.name + "' is stored in the knowledge base with " +
                               std::to_string(stored->arity()) + " columns, declared here with " +
                               std::to_string(d.attributes.size()),
                           "declare it as the knowledge base holds it (semloc kb dump)");
    }
  }
  DeclareDatabaseRelations(facts, combined);
  const std::map<std::string, std::string> sources = combined.sources;
  AnalyzedProgram analyzed = Analyze(std::move(combined), diagnostics);
  diagnostics.ThrowIfErrors(sources);
  for (const RelationInfo& r : analyzed.relations) {
    const kb::Relation* stored = facts.Find(r.name);
    if (stored == nullptr || stored->types() == r.types) continue;
    diagnostics.AddError(r.location,
                         "relation '" + r.name + "' is stored in the knowledge base as " + r.name +
                             "(" + kb::ColumnTypeNames(stored->types()) +
                             "), with other column types than declared here",
                         "declare it with the stored types (semloc kb dump)");
  }
  std::set<int> reported;
  for (const Clause& c : analyzed.program.clauses) {
    if (c.equivalence_closure) continue;
    const int head = analyzed.clause_heads[c.id];
    const kb::Relation* stored = facts.Find(analyzed.relations[head].name);
    if (stored == nullptr || stored->empty() || !reported.insert(head).second) continue;
    diagnostics.AddError(c.location,
                         "rules may not derive '" + stored->name() +
                             "': the knowledge base holds " + std::to_string(stored->size()) +
                             " stored fact(s) of it",
                         "derive another relation, or retract the stored facts");
  }
  diagnostics.ThrowIfErrors(sources);
  if (warnings) *warnings = diagnostics.Render(sources);
  return analyzed;
}

// Relation names some clause of `program` derives.
std::set<std::string> DerivedNames(const AnalyzedProgram& program) {
  std::set<std::string> names;
  // An eqrel relation's closure rules do not make it derived: its facts are stored.
  for (const Clause& c : program.program.clauses)
    if (!c.equivalence_closure) names.insert(program.relations[program.clause_heads[c.id]].name);
  return names;
}

// Copies every symbol (same ids) and relation of `from` into empty `to`.
void CopyDatabase(const kb::Database& from, kb::Database& to) {
  for (uint32_t id = 0; id < from.symbols().size(); ++id)
    to.symbols().Intern(from.symbols().Text(id));
  for (const std::string& name : from.RelationNames()) {
    const kb::Relation& r = *from.Find(name);
    kb::Relation& copy = to.Declare(name, r.types(), r.attribute_names());
    copy.Reserve(r.size());
    for (uint32_t row = 0; row < r.size(); ++row) copy.Insert(r.Row(row));
  }
}

}  // namespace

// The facts, the stored programs, and the cached evaluation of the programs
// over a copy of the facts (derived tuples never reach the facts).
struct KnowledgeBase::State {
  struct Evaluation {
    kb::Database db;
    AnalyzedProgram program;
    std::unique_ptr<Engine> engine;
    EngineOptions options;
  };

  std::string path;
  bool read_only = false;
  std::unique_ptr<kb::SqliteStore> store;
  int64_t data_version = 0;  // the store's, when facts and programs were read
  std::unique_ptr<kb::Database> facts;
  std::vector<StoredProgram> programs;
  std::unique_ptr<Evaluation> evaluation;
  std::string warnings;
  std::set<std::string> derived;  // valid while derived_valid
  bool derived_valid = false;

  void RequireWritable() const {
    if (read_only) ThrowInput(path + ": opened read-only; cannot change the knowledge base");
  }

  void Invalidate() {
    evaluation.reset();
    derived_valid = false;
  }

  // Facts and programs from the file (all or nothing: on error the old ones
  // stay), the cached evaluation dropped. Facts and programs are read by
  // separate statements: read again while another connection committed in
  // between, so that both are of one version of the file.
  void ReadFile() {
    for (int attempt = 0;; ++attempt) {
      const int64_t version = store->DataVersion();
      auto fresh = std::make_unique<kb::Database>();
      store->LoadInto(*fresh);
      std::vector<StoredProgram> stored;
      for (kb::RuleProgramRecord& r : store->LoadRulePrograms()) {
        stored.push_back({std::move(r.origin), std::move(r.text), std::move(r.includes)});
      }
      if (store->DataVersion() != version && attempt < kMaxReadAttempts) continue;
      facts = std::move(fresh);
      programs = std::move(stored);
      data_version = version;  // a commit after the first read is seen next time
      Invalidate();
      return;
    }
  }
  static constexpr int kMaxReadAttempts = 3;

  // Identity of the file at `path` (device, inode); nullopt when it cannot
  // be read (removed).
  static std::optional<std::pair<uint64_t, uint64_t>> FileIdentity(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return std::nullopt;
    return std::pair<uint64_t, uint64_t>(st.st_dev, st.st_ino);
  }
  std::optional<std::pair<uint64_t, uint64_t>> identity;  // of the file the store opened

  const std::set<std::string>& Derived() {
    if (!derived_valid) {
      derived.clear();
      if (!programs.empty()) derived = DerivedNames(AnalyzeStored(*facts, programs, nullptr));
      derived_valid = true;
    }
    return derived;
  }

  Evaluation& Evaluate(const EngineOptions& options) {
    if (evaluation && SameLimits(evaluation->options, options)) return *evaluation;
    evaluation.reset();
    auto e = std::make_unique<Evaluation>();
    CopyDatabase(*facts, e->db);
    e->program = AnalyzeStored(*facts, programs, nullptr);
    e->options = options;
    EngineOptions engine_options = options;
    engine_options.provenance = true;  // Explain reads the derivations
    e->engine = std::make_unique<Engine>(e->program, e->db, engine_options);
    e->engine->Run();
    SyncSymbols(*e);
    evaluation = std::move(e);
    return *evaluation;
  }

  // Rule constants and query constants are interned in the evaluation's
  // table after the facts' symbols; interning them into the facts in the
  // same order gives them the same ids there, so facts().symbols() renders
  // every result.
  void SyncSymbols(const Evaluation& e) {
    for (uint32_t id = static_cast<uint32_t>(facts->symbols().size()); id < e.db.symbols().size();
         ++id) {
      facts->symbols().Intern(e.db.symbols().Text(id));
    }
  }

  // `relations`: the relations whose facts are being added or removed.
  void CheckNotDerived(const std::vector<std::string>& relations, const std::string& doing) {
    const std::set<std::string>& names = Derived();
    for (const std::string& name : relations) {
      if (names.count(name) == 0) continue;
      ThrowInput("cannot " + doing + " facts of '" + name +
                 "': the knowledge base's rules derive it\nhelp: " + doing +
                 " the facts it is derived from instead");
    }
  }
};

KnowledgeBase::KnowledgeBase() : state_(std::make_unique<State>()) {}
KnowledgeBase::~KnowledgeBase() = default;

std::unique_ptr<KnowledgeBase> KnowledgeBase::Open(const std::string& path, bool read_only) {
  std::unique_ptr<KnowledgeBase> kb(new KnowledgeBase());
  State& s = *kb->state_;
  s.path = path;
  s.read_only = read_only;
  s.identity = State::FileIdentity(path);
  s.store = std::make_unique<kb::SqliteStore>(kb::SqliteStore::Open(path, read_only));
  s.ReadFile();
  return kb;
}

bool KnowledgeBase::ReloadIfChangedElsewhere(bool wait) {
  State& s = *state_;
  // A file replaced under its name (`kb init --force` and a load): open the
  // new one. A file removed: keep what was read.
  const auto identity = State::FileIdentity(s.path);
  if (identity && identity != s.identity) {
    auto store = std::make_unique<kb::SqliteStore>(kb::SqliteStore::Open(s.path, s.read_only));
    std::swap(s.store, store);
    try {
      s.ReadFile();
    } catch (...) {
      std::swap(s.store, store);
      throw;
    }
    s.identity = identity;
    return true;
  }
  if (s.store->DataVersion(wait) == s.data_version) return false;
  s.ReadFile();
  return true;
}

const kb::Database& KnowledgeBase::facts() const { return *state_->facts; }
const std::vector<StoredProgram>& KnowledgeBase::programs() const { return state_->programs; }
const std::string& KnowledgeBase::warnings() const { return state_->warnings; }

std::vector<std::string> KnowledgeBase::DerivedRelations() {
  const std::set<std::string>& names = state_->Derived();
  return {names.begin(), names.end()};
}

QueryResult KnowledgeBase::Query(std::string_view query, const EngineOptions& options) {
  State::Evaluation& e = state_->Evaluate(options);
  // The stored rules are already evaluated: the query runs alone over the
  // materialized relations (RunQuery treats them as input).
  // What the query interns (its constants, cat(...) results) is forgotten
  // afterwards, also when it fails: a reader that answers queries for days
  // keeps only the KB's symbols (docs/service.md). The result keeps the text
  // of those it holds.
  kb::SymbolTable& symbols = e.db.symbols();
  const size_t before = symbols.size();
  struct Forget {
    kb::SymbolTable& symbols;
    size_t size;
    ~Forget() { symbols.Truncate(size); }
  } forget{symbols, before};
  QueryResult result = RunQuery(e.db, query, nullptr, options);
  for (const auto& row : result.rows) {
    for (size_t c = 0; c < row.size(); ++c) {
      const uint32_t id = kb::ToSymbol(row[c]);
      if (result.types[c] == kb::ColumnType::kSymbol && id >= before)
        result.query_symbols.try_emplace(id, symbols.Text(id));
    }
  }
  return result;
}

std::string KnowledgeBase::Explain(std::string_view goal, int depth, size_t limit, bool json,
                                   const EngineOptions& options) {
  State::Evaluation& e = state_->Evaluate(options);
  return ExplainGoal(*e.engine, std::string(goal), depth, limit, json);
}

kb::LoadReport KnowledgeBase::LoadFacts(const std::function<kb::LoadReport(kb::Database&)>& load) {
  State& s = *state_;
  s.RequireWritable();
  s.Derived();  // from the stored facts, before the new ones join them
  kb::Database& facts = *s.facts;
  const kb::Database::Checkpoint before = facts.MakeCheckpoint();
  try {
    kb::LoadReport report = load(facts);
    // Only the additions are checked: the relations that grew.
    std::vector<std::string> grown;
    for (const std::string& name : facts.RelationNames()) {
      size_t old_size = 0;
      for (const auto& [n, size] : before.sizes)
        if (n == name) old_size = size;
      if (facts.Find(name)->size() > old_size) grown.push_back(name);
    }
    s.CheckNotDerived(grown, "assert");
    s.store->Save(facts, &before);
    s.Invalidate();
    return report;
  } catch (...) {
    facts.Rollback(before);
    s.Invalidate();
    throw;
  }
}

size_t KnowledgeBase::Assert(std::string_view jsonl, const std::string& source) {
  return LoadFacts([&](kb::Database& db) { return kb::LoadJsonLines(db, source, jsonl); })
      .new_tuples();
}

size_t KnowledgeBase::Retract(std::string_view jsonl, const std::string& source) {
  State& s = *state_;
  s.RequireWritable();
  // The facts to retract, typed by the stored declarations.
  kb::Database input;
  for (const std::string& name : s.facts->RelationNames()) {
    const kb::Relation& r = *s.facts->Find(name);
    input.Declare(name, r.types(), r.attribute_names());
  }
  kb::LoadJsonLines(input, source, jsonl);
  std::vector<std::pair<std::string, std::vector<uint32_t>>> present;
  std::vector<std::string> named;
  for (const std::string& name : input.RelationNames()) {
    if (!input.Find(name)->empty()) named.push_back(name);
  }
  s.CheckNotDerived(named, "retract");
  for (const std::string& name : named) {
    if (s.facts->Find(name) == nullptr) {
      ThrowInput(source + ": relation '" + name + "' is not in the knowledge base " + s.path +
                 DidYouMean(name, s.facts->RelationNames()));
    }
  }
  for (const std::string& name : named) {
    const kb::Relation& r = *input.Find(name);
    const kb::Relation& stored = *s.facts->Find(name);
    std::vector<uint32_t> rows;
    std::vector<kb::Word> tuple(r.arity());
    for (uint32_t row = 0; row < r.size(); ++row) {
      bool known = true;
      for (size_t i = 0; i < r.arity(); ++i) {
        tuple[i] = r.Row(row)[i];
        if (r.types()[i] != kb::ColumnType::kSymbol) continue;
        auto id = s.facts->symbols().Find(input.symbols().Text(kb::ToSymbol(tuple[i])));
        known = known && id.has_value();
        if (id) tuple[i] = kb::FromSymbol(*id);
      }
      if (known && stored.Contains(tuple)) rows.push_back(row);
    }
    if (!rows.empty()) present.emplace_back(name, std::move(rows));
  }
  if (present.empty()) return 0;
  const size_t erased = s.store->Erase(input, present);
  // Rows cannot be removed from the middle of a kb::Relation: reread.
  auto reloaded = std::make_unique<kb::Database>();
  s.store->LoadInto(*reloaded);
  s.facts = std::move(reloaded);
  s.Invalidate();
  return erased;
}

void KnowledgeBase::AddRules(const std::string& origin, const std::string& text) {
  State& s = *state_;
  s.RequireWritable();
  DiagnosticList diagnostics;
  Program parsed = ParseProgramText(text, origin, diagnostics);  // includes from disk
  diagnostics.ThrowIfErrors(parsed.sources);
  StoredProgram program{origin, text, {}};
  for (const auto& [file, file_text] : parsed.sources) {
    if (file != origin) program.includes[file] = file_text;
  }
  std::vector<StoredProgram> candidate = s.programs;
  auto same = std::find_if(candidate.begin(), candidate.end(),
                           [&](const StoredProgram& p) { return p.origin == origin; });
  if (same != candidate.end()) {
    *same = program;
  } else {
    candidate.push_back(program);
  }
  std::string warnings;
  AnalyzedProgram analyzed = AnalyzeStored(*s.facts, candidate, &warnings);
  const std::set<std::string> derived = DerivedNames(analyzed);
  kb::Database& facts = *s.facts;
  const kb::Database::Checkpoint before = facts.MakeCheckpoint();
  try {
    for (const RelationInfo& r : analyzed.relations) {
      if (derived.count(r.name) == 0) facts.Declare(r.name, r.types, r.attribute_names);
    }
    const kb::RuleProgramRecord record{program.origin, program.text, program.includes};
    s.store->Save(facts, &before, &record);
  } catch (...) {
    facts.Rollback(before);
    throw;
  }
  s.programs = std::move(candidate);
  s.warnings = std::move(warnings);
  s.Invalidate();
}

}  // namespace semloc::rules
