// SqliteStore: a knowledge base kept in one SQLite file (schema/kb.sql).
//
// Contract:
//  - Create() makes a new file with the fixed tables of the current schema;
//    it refuses a path holding a non-empty file unless `overwrite`.
//  - Open() accepts only an existing semloc knowledge base: a missing file, a
//    file that is not SQLite, an SQLite file without semloc's tables, or one
//    written by a newer schema version each give Error(kInput) with a message
//    naming the path; never a crash.
//  - LoadInto() adds every stored declaration, symbol and tuple to a Database
//    (rows in their insertion order). It reads inside one transaction and is
//    all or nothing for the Database too: on error the database is rolled
//    back to what it held before.
//  - Save() writes a Database's declarations and tuples into the file in one
//    transaction (all or nothing), with set semantics: tuples already stored
//    are kept once, nothing is deleted. Symbols are matched by text, so the
//    Database need not have been loaded from this file.
//  - Erase() deletes given tuples in one transaction (all or nothing).
//  - Rule programs (table semloc_rules, schema version 2) are stored as
//    text with their includes; SaveRuleProgram() adds one, or replaces the
//    one with the same origin, keeping its position.
//  - Version 1 files (facts only) open: read-only they read as a KB without
//    rule programs; opened for writing they are upgraded to version 2 in
//    place (one transaction adding semloc_rules).
//  - A write that was killed leaves a hot journal; Open() rolls it back (a
//    read-only open too, through a short writable connection), so every
//    reader sees the file as it was before that write. Without permission to
//    write the file it throws Error(kInput) saying so.
//
// Each relation R lives in table "rel_R" ("rel_R_2", ... when a table of that
// name up to case exists: SQLite's names ignore ASCII case, relation names do
// not; the relations table records which) with one column per attribute,
// INTEGER for symbols (ids into the symbols table) and numbers, REAL for
// floats (-0.0 and NaN, which SQLite's REAL cannot keep, are stored as their
// 8 IEEE bytes in a BLOB so that every float round-trips bit for bit).
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "kb/database.h"

namespace semloc::kb {

// A rule program as stored: its origin path, text and included files.
struct RuleProgramRecord {
  std::string origin;
  std::string text;
  std::map<std::string, std::string> includes;  // path -> text
};

class SqliteStore {
 public:
  // The schema version this build writes and the newest it reads.
  static constexpr int kSchemaVersion = 3;

  static SqliteStore Create(const std::string& path, bool overwrite = false);
  static SqliteStore Open(const std::string& path, bool read_only = false);

  SqliteStore(SqliteStore&&) noexcept;
  SqliteStore& operator=(SqliteStore&&) noexcept;
  ~SqliteStore();

  const std::string& path() const { return path_; }
  // Version recorded in the file's meta table.
  int schema_version() const;
  // A number that changes when another connection (another process, or
  // another SqliteStore of the file) commits to the file, and stays the same
  // across this store's own writes: SQLite's PRAGMA data_version. It reads
  // the file's header, so another process's exclusive lock makes it wait
  // (up to the busy timeout) or, with !wait, throw BusyError at once.
  int64_t DataVersion(bool wait = true) const;

  void LoadInto(Database& db) const;
  // Returns how many tuples were new to the file. With `since`, only the
  // tuples added to `db` after that checkpoint are written (a load into a
  // database read from this file need not rewrite what the file holds).
  // With `program`, that rule program is stored in the same transaction.
  size_t Save(const Database& db, const Database::Checkpoint* since = nullptr,
              const RuleProgramRecord* program = nullptr);
  // Deletes, in one transaction, the tuples rows[i].second of relation
  // rows[i].first as `db` holds them (symbols matched by text). Returns how
  // many were stored; tuples not in the file count 0.
  size_t Erase(const Database& db,
               const std::vector<std::pair<std::string, std::vector<uint32_t>>>& rows);

  // Stored rule programs in load order (empty for a version-1 file).
  std::vector<RuleProgramRecord> LoadRulePrograms() const;

 private:
  struct Connection;
  SqliteStore(std::string path, std::unique_ptr<Connection> connection);
  std::string path_;
  std::unique_ptr<Connection> connection_;
};

// The text of schema/kb.sql, embedded at build time.
extern const char* const kKbSchemaSql;

}  // namespace semloc::kb
