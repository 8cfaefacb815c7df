// KnowledgeBase: a SQLite knowledge-base file (kb/sqlite_store.h) seen as
// facts plus the rule programs stored with them, so that queries and
// explanations "with the KB's rules" work on the file alone:
//
//   semloc kb load kb.sqlite rules/contextual_map.dl facts.jsonl
//   semloc query --kb kb.sqlite 'instance_of(X, landmark)'
//   semloc explain --kb kb.sqlite 'instance_of(L03, landmark)'
//
// Contract:
//  - Stored facts are the base (input) facts. Stored rule programs (their
//    source text and origin path, in load order, table `semloc_rules`) are
//    evaluated over them on demand; derived tuples are never stored, so
//    asserting or retracting a base fact keeps derived facts consistent by
//    construction. The evaluation is cached until the next change.
//  - Assert/Retract take facts in the fact_loader JSON-lines form
//    ({"relation": ..., "args": [...]}) and are all-or-nothing: one SQLite
//    transaction; on any error (bad fact, type mismatch, a relation that
//    rules derive) nothing changes, in memory or on disk.
//  - AddRules parses and analyses the program together with the facts and
//    every stored program first; a program that does not analyse is refused
//    with Error(kInput) (file:line:col) and nothing is stored.
//  - Rule programs are stored with the text of every file they .include,
//    so evaluation needs only the KB file. Adding a program whose origin is
//    already stored replaces that program (reloading an edited file). A file
//    included by several programs is read once (the first program's copy).
//  - Base relations a program declares but no rule derives are declared in
//    the KB when the program is added, so later facts take their types.
//  - Query results hold symbol ids of the evaluation; those the query made
//    (its constants, cat(...)) are forgotten when it returns and their text
//    kept in QueryResult::query_symbols, so QueryResult::SymbolText with
//    facts().symbols() renders every cell and a reader answering queries
//    for days does not grow with them.
//  - Explain evaluates with provenance: stored facts are "[input fact]"
//    leaves, derived tuples show the stored rule (origin:line and text).
//  - Not thread-safe: callers serialize writers; concurrent readers need
//    their own KnowledgeBase (or external locking).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "kb/database.h"
#include "kb/fact_loader.h"
#include "rules/engine.h"
#include "rules/query.h"

namespace semloc::rules {

struct StoredProgram {
  std::string origin;  // path it was loaded from (for file:line in proofs)
  std::string text;
  std::map<std::string, std::string> includes;  // included path -> text
};

class KnowledgeBase {
 public:
  // Opens an existing KB file (Error(kInput) when missing or not a KB).
  static std::unique_ptr<KnowledgeBase> Open(const std::string& path, bool read_only = false);
  ~KnowledgeBase();

  // Facts as stored (no derived tuples).
  const kb::Database& facts() const;
  const std::vector<StoredProgram>& programs() const;

  // Runs `query` over facts + stored rules. Error(kInput) for a bad query.
  QueryResult Query(std::string_view query, const EngineOptions& options = {});
  // Proof trees (text or JSON array) of up to `limit` tuples matching `goal`,
  // the stored rules evaluated with provenance under `options`' limits (the
  // evaluation Query caches for the same limits; Error(kLimit) when hit).
  std::string Explain(std::string_view goal, int depth, size_t limit, bool json,
                      const EngineOptions& options = {});

  // All-or-nothing writes (see the contract). Return the number of facts
  // added / removed (duplicates and absent facts count 0).
  size_t Assert(std::string_view jsonl, const std::string& source = "<request>");
  size_t Retract(std::string_view jsonl, const std::string& source = "<request>");
  void AddRules(const std::string& origin, const std::string& text);

  // All-or-nothing load of facts by any loader (files, Turtle): `load` adds
  // to the facts database; afterwards facts of derived relations are
  // refused, then the additions are saved in one transaction. On error
  // nothing changes. Returns the loader's report.
  kb::LoadReport LoadFacts(const std::function<kb::LoadReport(kb::Database&)>& load);

  // Another process (or another KnowledgeBase of the file) may write to the
  // file: when one committed since Open or the last call, or the path now
  // names another file (replaced, e.g. `kb init --force`), the facts and
  // programs are read again (the cached evaluation dropped) and this returns
  // true. This object's own writes do not count. A stat and one cheap SQLite
  // query when nothing changed.
  // With !wait, a file another process holds locked is BusyError at once
  // instead of after the busy timeout.
  bool ReloadIfChangedElsewhere(bool wait = true);

  // Warnings (rendered, e.g. singleton variables) of the last AddRules.
  const std::string& warnings() const;
  // Relation names the stored rules derive (sorted).
  std::vector<std::string> DerivedRelations();

 private:
  KnowledgeBase();
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace semloc::rules
