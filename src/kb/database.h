// Database: the in-memory fact store, a set of named relations sharing one
// SymbolTable. Owns its relations; pointers to them stay valid until the
// relation is dropped or the database destroyed.
//
// Persistence to a SQLite file lives in kb/sqlite_store.h; the database itself
// knows nothing of files.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "kb/relation.h"
#include "kb/symbol_table.h"

namespace semloc::kb {

class Database {
 public:
  Database() = default;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  SymbolTable& symbols() { return symbols_; }
  const SymbolTable& symbols() const { return symbols_; }

  // Declares a relation; re-declaring with the same types returns the
  // existing one, with other types throws Error(kInput).
  Relation& Declare(const std::string& name, std::vector<ColumnType> types,
                    std::vector<std::string> attribute_names = {});
  Relation* Find(const std::string& name);
  const Relation* Find(const std::string& name) const;
  // Names of all relations in declaration order.
  std::vector<std::string> RelationNames() const;
  void Drop(const std::string& name);

  // A record of which relations exist and how many tuples each holds, so
  // that a load can be undone (all or nothing): Rollback() truncates every
  // recorded relation to its recorded size and drops relations declared
  // since. Symbols interned since stay (they are harmless and ids are never
  // reused).
  struct Checkpoint {
    std::vector<std::pair<std::string, size_t>> sizes;
  };
  Checkpoint MakeCheckpoint() const;
  void Rollback(const Checkpoint& checkpoint);

  // Renders a cell for display: symbols as their text, numbers and floats
  // in their shortest round-trip decimal form.
  std::string Format(Word w, ColumnType type) const;
  // Every row of relation `name` with its cells rendered by Format(), in
  // insertion order; empty when the relation does not exist.
  std::vector<std::vector<std::string>> FormattedRows(const std::string& name) const;

 private:
  SymbolTable symbols_;
  std::vector<std::unique_ptr<Relation>> relations_;  // declaration order
  std::map<std::string, Relation*, std::less<>> by_name_;
};

}  // namespace semloc::kb
