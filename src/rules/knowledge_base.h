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
//  - Not thread-safe: callers serialize writers; concurrent readers need
//    their own KnowledgeBase (or external locking).
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "kb/database.h"
#include "rules/engine.h"
#include "rules/query.h"

namespace semloc::rules {

struct StoredProgram {
  std::string origin;  // path it was loaded from (for file:line in proofs)
  std::string text;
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
  // Proof trees (text or JSON array) of up to `limit` tuples matching `goal`.
  std::string Explain(std::string_view goal, int depth, size_t limit, bool json);

  // All-or-nothing writes (see the contract). Return the number of facts
  // added / removed (duplicates and absent facts count 0).
  size_t Assert(std::string_view jsonl, const std::string& source = "<request>");
  size_t Retract(std::string_view jsonl, const std::string& source = "<request>");
  void AddRules(const std::string& origin, const std::string& text);

 private:
  KnowledgeBase();
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace semloc::rules
