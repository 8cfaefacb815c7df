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
//
// Each relation R lives in table "rel_R" with one column per attribute,
// INTEGER for symbols (ids into the symbols table) and numbers, REAL for
// floats (-0.0 and NaN, which SQLite's REAL cannot keep, are stored as their
// 8 IEEE bytes in a BLOB so that every float round-trips bit for bit).
#pragma once

#include <memory>
#include <string>

#include "kb/database.h"

namespace semloc::kb {

class SqliteStore {
 public:
  // The schema version this build writes and the newest it reads.
  static constexpr int kSchemaVersion = 1;

  static SqliteStore Create(const std::string& path, bool overwrite = false);
  static SqliteStore Open(const std::string& path, bool read_only = false);

  SqliteStore(SqliteStore&&) noexcept;
  SqliteStore& operator=(SqliteStore&&) noexcept;
  ~SqliteStore();

  const std::string& path() const { return path_; }
  // Version recorded in the file's meta table.
  int schema_version() const;

  void LoadInto(Database& db) const;
  // Returns how many tuples were new to the file. With `since`, only the
  // tuples added to `db` after that checkpoint are written (a load into a
  // database read from this file need not rewrite what the file holds).
  size_t Save(const Database& db, const Database::Checkpoint* since = nullptr);

  // Name of the SQLite table that stores relation `relation`.
  static std::string TableName(const std::string& relation);

 private:
  struct Connection;
  SqliteStore(std::string path, std::unique_ptr<Connection> connection);
  std::string path_;
  std::unique_ptr<Connection> connection_;
};

// The text of schema/kb.sql, embedded at build time.
extern const char* const kKbSchemaSql;

}  // namespace semloc::kb
