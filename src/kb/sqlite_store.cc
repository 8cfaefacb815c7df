#include "kb/sqlite_store.h"

#include <sqlite3.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "common/error.h"

namespace semloc::kb {
namespace {

namespace fs = std::filesystem;

// How long a statement waits for another process's lock before it fails.
constexpr int kBusyTimeoutMs = 5000;

// Throws the Error that an SQLite failure means for the user: a file that is
// not a database, one another process holds locked past the busy timeout, or
// one that may not be written is something the user can act on (input);
// anything else is a runtime failure.
[[noreturn]] void Fail(sqlite3* db, int rc, const std::string& path, std::string_view doing) {
  const std::string detail = db ? sqlite3_errmsg(db) : sqlite3_errstr(rc);
  const int primary = rc & 0xff;
  // The connections leave extended codes off; ask for the failed call's.
  const int extended = db ? sqlite3_extended_errcode(db) : rc;
  if (primary == SQLITE_NOTADB) {
    ThrowInput(path + ": not a semloc knowledge base (the file is not an SQLite database)");
  }
  if (primary == SQLITE_CANTOPEN) ThrowInput(path + ": cannot open the file: " + detail);
  // BUSY is another connection's lock (SQLITE_LOCKED, a conflict within one
  // connection, is a bug and stays a runtime failure).
  if (primary == SQLITE_BUSY) {
    throw BusyError(path +
                    ": the knowledge base is locked by another process (after waiting up to " +
                    std::to_string(kBusyTimeoutMs) + " ms while " + std::string(doing) +
                    "); try again when its write has finished");
  }
  if (extended == SQLITE_READONLY_DBMOVED) {
    ThrowInput(path + ": the knowledge base file was replaced or moved while open (" + detail +
               "); run the command again");
  }
  // Permissions (plain READONLY, or a journal that cannot be written beside
  // the file); the other READONLY codes are SQLite's own state, runtime.
  if (primary == SQLITE_READONLY &&
      (extended == SQLITE_READONLY || extended == SQLITE_READONLY_ROLLBACK ||
       extended == SQLITE_READONLY_DIRECTORY || extended == SQLITE_READONLY_CANTINIT)) {
    ThrowInput(path + ": the knowledge base cannot be written (" + detail +
               "); check the permissions of the file and of its folder (SQLite writes a journal "
               "beside it)");
  }
  if (primary == SQLITE_CORRUPT) ThrowRuntime(path + ": the knowledge base is corrupt: " + detail);
  ThrowRuntime(path + ": SQLite failed while " + std::string(doing) + ": " + detail);
}

[[noreturn]] void Corrupt(const std::string& path, const std::string& what) {
  ThrowRuntime(path + ": the knowledge base is corrupt: " + what);
}

bool EqualIgnoringAsciiCase(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) ==
                  std::tolower(static_cast<unsigned char>(y));
         });
}

std::string Quote(std::string_view identifier) {
  std::string q = "\"";
  for (char c : identifier) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

// A prepared statement; finalized when it goes out of scope.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, const std::string& path) : db_(db), path_(path) {
    const int rc =
        sqlite3_prepare_v2(db, sql.c_str(), static_cast<int>(sql.size()), &stmt_, nullptr);
    if (rc != SQLITE_OK) Fail(db, rc, path, "preparing \"" + sql + "\"");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  void Bind(int i, int64_t v) { Check(sqlite3_bind_int64(stmt_, i, v)); }
  void Bind(int i, double v) { Check(sqlite3_bind_double(stmt_, i, v)); }
  void Bind(int i, std::string_view text) {
    Check(sqlite3_bind_text64(stmt_, i, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8));
  }
  void BindBlob(int i, const void* data, size_t size) {
    Check(sqlite3_bind_blob64(stmt_, i, data, size, SQLITE_TRANSIENT));
  }
  // Runs one step: true when a row is available.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail(db_, rc, path_, std::string("running \"") + sqlite3_sql(stmt_) + "\"");
  }
  void Reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  int Type(int col) const { return sqlite3_column_type(stmt_, col); }
  int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  double Double(int col) const { return sqlite3_column_double(stmt_, col); }
  std::string_view Text(int col) const {
    const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, col));
    const int n = sqlite3_column_bytes(stmt_, col);
    return p ? std::string_view(p, static_cast<size_t>(n)) : std::string_view();
  }
  std::string_view Blob(int col) const {
    const auto* p = static_cast<const char*>(sqlite3_column_blob(stmt_, col));
    const int n = sqlite3_column_bytes(stmt_, col);
    return p ? std::string_view(p, static_cast<size_t>(n)) : std::string_view();
  }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) Fail(db_, rc, path_, "binding a value");
  }
  sqlite3* db_;
  const std::string& path_;
  sqlite3_stmt* stmt_ = nullptr;
};

// Floats SQLite's REAL cannot hold exactly (it turns -0.0 into 0.0 and NaN
// into NULL) travel as their 8 IEEE bytes, least significant first.
bool NeedsBlob(double v) { return std::isnan(v) || (v == 0 && std::signbit(v)); }

std::string FloatBytes(Word w) {
  std::string bytes(8, '\0');
  for (int i = 0; i < 8; ++i) bytes[i] = static_cast<char>((w >> (8 * i)) & 0xff);
  return bytes;
}

Word FloatFromBytes(std::string_view bytes) {
  Word w = 0;
  for (int i = 0; i < 8; ++i) w |= Word{static_cast<unsigned char>(bytes[i])} << (8 * i);
  return w;
}

void Exec(sqlite3* db, const std::string& path, const std::string& sql, std::string_view doing) {
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  if (rc != SQLITE_OK) Fail(db, rc, path, doing);
}

struct StoredRelation {
  std::string table;
  std::vector<ColumnType> types;
  std::vector<std::string> names;
};

// BEGIN ... COMMIT; rolls back unless Commit() was reached.
class Transaction {
 public:
  Transaction(sqlite3* db, const std::string& path, const char* begin) : db_(db), path_(path) {
    Exec(db_, path_, begin, "starting a transaction");
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void Commit() {
    Exec(db_, path_, "COMMIT", "committing");
    done_ = true;
  }

 private:
  sqlite3* db_;
  const std::string& path_;
  bool done_ = false;
};

// Binds row `row` of `relation` to parameters 1..arity of `statement`;
// symbols through `file_ids` (database id -> file id).
void BindTuple(Statement& statement, const Relation& relation, uint32_t row,
               const std::vector<int64_t>& file_ids) {
  const auto words = relation.Row(row);
  for (size_t i = 0; i < relation.arity(); ++i) {
    const int param = static_cast<int>(i) + 1;
    switch (relation.types()[i]) {
      case ColumnType::kSymbol: {
        const uint32_t id = ToSymbol(words[i]);
        if (id >= file_ids.size() || file_ids[id] < 0) {
          ThrowRuntime("relation '" + relation.name() + "' holds symbol id " + std::to_string(id) +
                       " that its database never interned");
        }
        statement.Bind(param, file_ids[id]);
        break;
      }
      case ColumnType::kNumber:
      case ColumnType::kUnsigned:  // its bits, as SQLite's integers are signed
        statement.Bind(param, ToNumber(words[i]));
        break;
      case ColumnType::kFloat:
        if (NeedsBlob(ToFloat(words[i]))) {
          const std::string bytes = FloatBytes(words[i]);
          statement.BindBlob(param, bytes.data(), bytes.size());
        } else {
          statement.Bind(param, ToFloat(words[i]));
        }
        break;
    }
  }
}

// The CREATE TABLE statement of `table` in schema/kb.sql (used to upgrade
// older files with exactly the statement new files get).
std::string SchemaStatement(const std::string& table) {
  const std::string_view sql = kKbSchemaSql;
  const size_t begin = sql.find("CREATE TABLE " + table + " (");
  const size_t end = sql.find(");", begin);
  if (begin == std::string_view::npos || end == std::string_view::npos) {
    ThrowRuntime("schema/kb.sql has no table " + table);
  }
  return std::string(sql.substr(begin, end + 2 - begin));
}

}  // namespace

struct SqliteStore::Connection {
  sqlite3* db = nullptr;
  std::string path;

  explicit Connection(std::string p) : path(std::move(p)) {}
  ~Connection() { sqlite3_close_v2(db); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void Exec(const std::string& sql, std::string_view doing) { kb::Exec(db, path, sql, doing); }

  bool HasTable(const char* name) {
    Statement s(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = ?", path);
    s.Bind(1, std::string_view(name));
    s.Step();
    return s.Int(0) > 0;
  }

  // A table name for a new relation: "rel_<relation>", or with "_2", "_3",
  // ... appended when a table already has that name up to ASCII case, the
  // way SQLite compares names — relations "edge" and "Edge" are two
  // relations but cannot be two tables "rel_edge" and "rel_Edge". The
  // relations table records each relation's table.
  std::string NewTableName(const std::string& relation) {
    Statement s(db, "SELECT count(*) FROM sqlite_master WHERE name = ? COLLATE NOCASE", path);
    const std::string base = "rel_" + relation;
    std::string name = base;
    for (int n = 2;; ++n) {
      s.Bind(1, std::string_view(name));
      s.Step();
      const bool taken = s.Int(0) > 0;
      s.Reset();
      if (!taken) return name;
      name = base + "_" + std::to_string(n);
    }
  }

  // Database symbol id -> file symbol id, matched by text. Symbols the file
  // lacks are added when `add_missing`, else mapped to -1.
  std::vector<int64_t> FileSymbolIds(const Database& db, bool add_missing) {
    std::vector<int64_t> file_ids(db.symbols().size(), -1);
    Statement max_id(this->db, "SELECT coalesce(max(id) + 1, 0) FROM symbols", path);
    max_id.Step();
    int64_t next_id = max_id.Int(0);
    Statement find(this->db, "SELECT id FROM symbols WHERE text = ?", path);
    Statement insert(this->db, "INSERT INTO symbols (id, text) VALUES (?, ?)", path);
    for (uint32_t id = 0; id < db.symbols().size(); ++id) {
      const std::string_view text = db.symbols().Text(id);
      find.Bind(1, text);
      if (find.Step()) {
        file_ids[id] = find.Int(0);
      } else if (add_missing) {
        insert.Bind(1, next_id);
        insert.Bind(2, text);
        insert.Step();
        insert.Reset();
        file_ids[id] = next_id++;
      }
      find.Reset();
    }
    return file_ids;
  }

  void SaveRuleProgram(const RuleProgramRecord& program) {
    nlohmann::json includes = nlohmann::json::object();
    for (const auto& [file, text] : program.includes) includes[file] = text;
    Statement update(db, "UPDATE semloc_rules SET text = ?, includes = ? WHERE origin = ?", path);
    update.Bind(1, std::string_view(program.text));
    update.Bind(2, std::string_view(includes.dump()));
    update.Bind(3, std::string_view(program.origin));
    update.Step();
    if (sqlite3_changes(db) > 0) return;
    Statement insert(db,
                     "INSERT INTO semloc_rules (position, origin, text, includes) VALUES "
                     "((SELECT coalesce(max(position) + 1, 0) FROM semloc_rules), ?, ?, ?)",
                     path);
    insert.Bind(1, std::string_view(program.origin));
    insert.Bind(2, std::string_view(program.text));
    insert.Bind(3, std::string_view(includes.dump()));
    insert.Step();
  }

  std::map<std::string, StoredRelation> StoredRelations(std::vector<std::string>* order) {
    std::map<std::string, StoredRelation> stored;
    Statement rel(db, "SELECT name, arity, table_name FROM relations ORDER BY position", path);
    Statement col(
        db, "SELECT name, type FROM relation_columns WHERE relation = ? ORDER BY position", path);
    while (rel.Step()) {
      const std::string name(rel.Text(0));
      StoredRelation r;
      r.table = std::string(rel.Text(2));
      col.Bind(1, std::string_view(name));
      while (col.Step()) {
        const auto type = ParseColumnType(col.Text(1));
        if (!type) Corrupt(path, "relation '" + name + "' has a column of unknown type");
        r.types.push_back(*type);
        r.names.emplace_back(col.Text(0));
      }
      col.Reset();
      if (static_cast<int64_t>(r.types.size()) != rel.Int(1)) {
        Corrupt(path, "relation '" + name + "' declares arity " + std::to_string(rel.Int(1)) +
                          " but has " + std::to_string(r.types.size()) + " columns");
      }
      if (order) order->push_back(name);
      stored.emplace(name, std::move(r));
    }
    return stored;
  }
};

SqliteStore::SqliteStore(std::string path, std::unique_ptr<Connection> connection)
    : path_(std::move(path)), connection_(std::move(connection)) {}
SqliteStore::SqliteStore(SqliteStore&&) noexcept = default;
SqliteStore& SqliteStore::operator=(SqliteStore&&) noexcept = default;
SqliteStore::~SqliteStore() = default;

SqliteStore SqliteStore::Create(const std::string& path, bool overwrite) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) ThrowInput(path + ": is a directory, not a knowledge base file");
  if (fs::exists(path, ec)) {
    if (fs::file_size(path, ec) > 0 && !overwrite) {
      ThrowInput(path +
                 ": already exists and is not empty; refusing to overwrite it (use --force)");
    }
    for (const char* suffix : {"", "-journal", "-wal", "-shm"}) fs::remove(path + suffix, ec);
  }
  auto c = std::make_unique<Connection>(path);
  const int rc =
      sqlite3_open_v2(path.c_str(), &c->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (rc != SQLITE_OK) Fail(c->db, rc, path, "creating the file");
  sqlite3_busy_timeout(c->db, kBusyTimeoutMs);
  {
    Transaction tx(c->db, path, "BEGIN IMMEDIATE");
    c->Exec(kKbSchemaSql, "creating the schema");
    tx.Commit();
  }
  SqliteStore store(path, std::move(c));
  if (store.schema_version() != kSchemaVersion) {
    ThrowRuntime("schema/kb.sql declares version " + std::to_string(store.schema_version()) +
                 " but this semloc writes version " + std::to_string(kSchemaVersion));
  }
  return store;
}

SqliteStore SqliteStore::Open(const std::string& path, bool read_only) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    ThrowInput(path + ": no such knowledge base; create one with `semloc kb init --kb " + path +
               "`");
  }
  if (fs::is_directory(path, ec)) ThrowInput(path + ": is a directory, not a knowledge base file");
  if (fs::file_size(path, ec) == 0) {
    ThrowInput(path +
               ": the file is empty, not a knowledge base; create one with `semloc kb init`");
  }
  // A write that was killed (kill -9 during `kb load`) leaves a hot journal,
  // which SQLite rolls back on the next open that may write; a read-only
  // connection cannot, and every read failed with "attempt to write a
  // readonly database". Roll it back first when the file may be written.
  const std::string journal = path + "-journal";
  const bool hot_journal = read_only && fs::exists(journal, ec) && fs::file_size(journal, ec) > 0;
  if (hot_journal) {
    sqlite3* recover = nullptr;
    if (sqlite3_open_v2(path.c_str(), &recover, SQLITE_OPEN_READWRITE, nullptr) == SQLITE_OK) {
      sqlite3_busy_timeout(recover, kBusyTimeoutMs);
      sqlite3_exec(recover, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr);
    }
    sqlite3_close(recover);
  }
  auto c = std::make_unique<Connection>(path);
  const int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  const int rc = sqlite3_open_v2(path.c_str(), &c->db, flags, nullptr);
  if (rc != SQLITE_OK) Fail(c->db, rc, path, "opening the file");
  sqlite3_busy_timeout(c->db, kBusyTimeoutMs);
  {
    const int read_rc =
        hot_journal && fs::exists(journal, ec) && fs::file_size(journal, ec) > 0
            ? sqlite3_exec(c->db, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr)
            : SQLITE_OK;
    // A journal that is another process's write in progress (it holds the
    // lock) is not one a killed write left: say it is locked.
    if ((read_rc & 0xff) == SQLITE_BUSY) Fail(c->db, read_rc, path, "reading the schema");
    if (read_rc != SQLITE_OK) {
      ThrowInput(path + ": an interrupted write left " + journal +
                 ", which only a process that may write the file can roll back; run a command "
                 "that writes it (e.g. `semloc kb load --kb " +
                 path + " FILE`) as a user who may, then read it again");
    }
    Statement has_meta(
        c->db, "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'meta'", path);
    has_meta.Step();
    if (has_meta.Int(0) == 0) {
      ThrowInput(path +
                 ": an SQLite database but not a semloc knowledge base (it has no 'meta' "
                 "table)");
    }
  }
  SqliteStore store(path, std::move(c));
  const int version = store.schema_version();
  if (version > kSchemaVersion) {
    ThrowInput(path + " was written by semloc schema version " + std::to_string(version) +
               "; this semloc reads up to " + std::to_string(kSchemaVersion) + "; upgrade semloc");
  }
  if (version < kSchemaVersion && !read_only) {
    // Version 1 -> 2 adds the semloc_rules table; 2 -> 3 widens
    // relation_columns' type CHECK to 'unsigned' (SQLite cannot alter a
    // CHECK: the table is rebuilt under the new statement, rows kept).
    Connection& conn = *store.connection_;
    Transaction tx(conn.db, path, "BEGIN IMMEDIATE");
    if (!conn.HasTable("semloc_rules")) conn.Exec(SchemaStatement("semloc_rules"), "upgrading");
    if (version < 3) {
      std::string create = SchemaStatement("relation_columns");
      create.replace(0, std::string_view("CREATE TABLE relation_columns").size(),
                     "CREATE TABLE relation_columns_v3");
      conn.Exec(create, "upgrading");
      conn.Exec(
          "INSERT INTO relation_columns_v3 SELECT relation, position, name, type FROM "
          "relation_columns",
          "upgrading");
      conn.Exec("DROP TABLE relation_columns", "upgrading");
      conn.Exec("ALTER TABLE relation_columns_v3 RENAME TO relation_columns", "upgrading");
    }
    conn.Exec("UPDATE meta SET value = '" + std::to_string(kSchemaVersion) +
                  "' WHERE key = 'schema_version'",
              "upgrading");
    tx.Commit();
  }
  return store;
}

int64_t SqliteStore::DataVersion(bool wait) const {
  if (!wait) sqlite3_busy_timeout(connection_->db, 0);
  struct RestoreTimeout {
    sqlite3* db;
    bool restore;
    ~RestoreTimeout() {
      if (restore) sqlite3_busy_timeout(db, kBusyTimeoutMs);
    }
  } restore{connection_->db, !wait};
  Statement s(connection_->db, "PRAGMA data_version", path_);
  if (!s.Step()) ThrowRuntime(path_ + ": PRAGMA data_version returned no row");
  return s.Int(0);
}

int SqliteStore::schema_version() const {
  Statement s(connection_->db, "SELECT value FROM meta WHERE key = 'schema_version'", path_);
  if (!s.Step()) {
    ThrowInput(path_ + ": not a semloc knowledge base (its meta table has no schema_version)");
  }
  const std::string_view text = s.Text(0);
  int version = 0;
  auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), version);
  if (ec != std::errc() || end != text.data() + text.size() || version < 1) {
    ThrowInput(path_ + ": not a semloc knowledge base (schema_version '" + std::string(text) +
               "' is not a version number)");
  }
  return version;
}

void SqliteStore::LoadInto(Database& db) const {
  Connection& c = *connection_;
  const Database::Checkpoint checkpoint = db.MakeCheckpoint();
  try {
    Transaction tx(c.db, path_, "BEGIN");
    // File symbol id -> database symbol id.
    std::vector<uint32_t> symbol_ids;
    {
      Statement s(c.db, "SELECT id, text FROM symbols ORDER BY id", path_);
      while (s.Step()) {
        if (s.Int(0) != static_cast<int64_t>(symbol_ids.size())) {
          Corrupt(path_, "symbol ids are not dense (found id " + std::to_string(s.Int(0)) +
                             " where " + std::to_string(symbol_ids.size()) + " was expected)");
        }
        symbol_ids.push_back(db.symbols().Intern(s.Text(1)));
      }
    }
    std::vector<std::string> order;
    auto stored = c.StoredRelations(&order);
    for (const std::string& name : order) {
      const StoredRelation& sr = stored.at(name);
      Relation& relation = db.Declare(name, sr.types, sr.names);
      const size_t arity = sr.types.size();
      std::string sql = "SELECT ";
      for (size_t i = 0; i < arity; ++i) sql += (i ? ", " : "") + Quote(sr.names[i]);
      if (arity == 0) sql += "1";
      sql += " FROM " + Quote(sr.table) + " ORDER BY rowid";
      Statement rows(c.db, sql, path_);
      std::vector<Word> tuple(arity);
      int64_t row_number = 0;
      while (rows.Step()) {
        ++row_number;
        for (size_t i = 0; i < arity; ++i) {
          const int col = static_cast<int>(i);
          const int type = rows.Type(col);
          auto bad = [&](const char* expected) {
            Corrupt(path_, "table " + sr.table + " row " + std::to_string(row_number) +
                               " column '" + sr.names[i] + "' does not hold " + expected);
          };
          switch (sr.types[i]) {
            case ColumnType::kSymbol: {
              if (type != SQLITE_INTEGER) bad("a symbol id");
              const int64_t id = rows.Int(col);
              if (id < 0 || id >= static_cast<int64_t>(symbol_ids.size())) bad("a known symbol id");
              tuple[i] = FromSymbol(symbol_ids[static_cast<size_t>(id)]);
              break;
            }
            case ColumnType::kNumber:
            case ColumnType::kUnsigned:
              if (type != SQLITE_INTEGER) bad("an integer");
              tuple[i] = FromNumber(rows.Int(col));
              break;
            case ColumnType::kFloat:
              if (type == SQLITE_FLOAT || type == SQLITE_INTEGER) {
                tuple[i] = FromFloat(rows.Double(col));
              } else if (type == SQLITE_BLOB && rows.Blob(col).size() == 8) {
                tuple[i] = FloatFromBytes(rows.Blob(col));
              } else {
                bad("a float");
              }
              break;
          }
        }
        relation.Insert(tuple);
      }
    }
    tx.Commit();
  } catch (...) {
    db.Rollback(checkpoint);
    throw;
  }
}

size_t SqliteStore::Save(const Database& db, const Database::Checkpoint* since,
                         const RuleProgramRecord* program) {
  Connection& c = *connection_;
  Transaction tx(c.db, path_, "BEGIN IMMEDIATE");
  const std::vector<int64_t> file_ids = c.FileSymbolIds(db, /*add_missing=*/true);
  auto stored = c.StoredRelations(nullptr);
  int64_t position = 0;
  {
    Statement max_pos(c.db, "SELECT coalesce(max(position) + 1, 0) FROM relations", path_);
    max_pos.Step();
    position = max_pos.Int(0);
  }
  size_t written = 0;
  for (const std::string& name : db.RelationNames()) {
    const Relation& relation = *db.Find(name);
    const size_t arity = relation.arity();
    auto it = stored.find(name);
    std::vector<std::string> columns = relation.attribute_names();
    std::string table;
    if (it != stored.end()) {
      if (it->second.types != relation.types()) {
        std::string have, want;
        for (size_t i = 0; i < it->second.types.size(); ++i)
          have += std::string(i ? ", " : "") + std::string(ColumnTypeName(it->second.types[i]));
        for (size_t i = 0; i < arity; ++i)
          want += std::string(i ? ", " : "") + std::string(ColumnTypeName(relation.types()[i]));
        ThrowInput(path_ + ": relation '" + name + "' is stored as " + name + "(" + have +
                   "); it cannot also be " + name + "(" + want + ")");
      }
      table = it->second.table;
      columns = it->second.names;
    } else {
      // SQLite's column names ignore ASCII case; attribute names do not.
      for (size_t i = 0; i < columns.size(); ++i) {
        for (size_t j = 0; j < i; ++j) {
          if (EqualIgnoringAsciiCase(columns[i], columns[j])) {
            ThrowInput(path_ + ": relation '" + name + "' has attributes '" + columns[j] +
                       "' and '" + columns[i] +
                       "', which differ only in case; the knowledge base's tables cannot keep "
                       "them apart: rename one");
          }
        }
      }
      table = c.NewTableName(name);
      Statement decl(
          c.db, "INSERT INTO relations (name, position, arity, table_name) VALUES (?, ?, ?, ?)",
          path_);
      decl.Bind(1, std::string_view(name));
      decl.Bind(2, position++);
      decl.Bind(3, static_cast<int64_t>(arity));
      decl.Bind(4, std::string_view(table));
      decl.Step();
      Statement col(c.db,
                    "INSERT INTO relation_columns (relation, position, name, type) "
                    "VALUES (?, ?, ?, ?)",
                    path_);
      std::string create = "CREATE TABLE " + Quote(table) + " (";
      for (size_t i = 0; i < arity; ++i) {
        col.Bind(1, std::string_view(name));
        col.Bind(2, static_cast<int64_t>(i));
        col.Bind(3, std::string_view(columns[i]));
        col.Bind(4, ColumnTypeName(relation.types()[i]));
        col.Step();
        col.Reset();
        create += Quote(columns[i]) +
                  (relation.types()[i] == ColumnType::kFloat ? " REAL" : " INTEGER") +
                  " NOT NULL, ";
      }
      if (arity == 0) {
        create += "present INTEGER NOT NULL DEFAULT 1 CHECK (present = 1) UNIQUE)";
      } else {
        create += "UNIQUE (";
        for (size_t i = 0; i < arity; ++i) create += (i ? ", " : "") + Quote(columns[i]);
        create += "))";
      }
      c.Exec(create, "creating table " + table);
    }
    std::string sql = "INSERT OR IGNORE INTO " + Quote(table) + " (";
    std::string values;
    for (size_t i = 0; i < arity; ++i) {
      sql += (i ? ", " : "") + Quote(columns[i]);
      values += i ? ", ?" : "?";
    }
    if (arity == 0) {
      sql += "present";
      values = "1";
    }
    sql += ") VALUES (" + values + ")";
    Statement insert(c.db, sql, path_);
    uint32_t first_row = 0;
    if (since != nullptr) {
      for (const auto& [relation_name, size] : since->sizes) {
        if (relation_name == name) first_row = static_cast<uint32_t>(size);
      }
    }
    for (uint32_t r = first_row; r < relation.size(); ++r) {
      BindTuple(insert, relation, r, file_ids);
      insert.Step();
      written += static_cast<size_t>(sqlite3_changes(c.db));
      insert.Reset();
    }
  }
  if (program != nullptr) c.SaveRuleProgram(*program);
  tx.Commit();
  return written;
}

size_t SqliteStore::Erase(const Database& db,
                          const std::vector<std::pair<std::string, std::vector<uint32_t>>>& rows) {
  Connection& c = *connection_;
  Transaction tx(c.db, path_, "BEGIN IMMEDIATE");
  const std::vector<int64_t> file_ids = c.FileSymbolIds(db, /*add_missing=*/false);
  auto stored = c.StoredRelations(nullptr);
  size_t erased = 0;
  for (const auto& [name, relation_rows] : rows) {
    auto it = stored.find(name);
    const Relation* relation = db.Find(name);
    if (it == stored.end() || relation == nullptr || relation_rows.empty()) continue;
    std::string sql = "DELETE FROM " + Quote(it->second.table) + " WHERE ";
    for (size_t i = 0; i < relation->arity(); ++i)
      sql += (i ? " AND " : "") + Quote(it->second.names[i]) + " IS ?";
    if (relation->arity() == 0) sql += "1";
    Statement erase(c.db, sql, path_);
    for (uint32_t r : relation_rows) {
      // A symbol the file never interned: the tuple cannot be stored.
      bool storable = true;
      for (size_t i = 0; i < relation->arity(); ++i) {
        if (relation->types()[i] == ColumnType::kSymbol) {
          const uint32_t id = ToSymbol(relation->Row(r)[i]);
          storable = storable && id < file_ids.size() && file_ids[id] >= 0;
        }
      }
      if (!storable) continue;
      BindTuple(erase, *relation, r, file_ids);
      erase.Step();
      erased += static_cast<size_t>(sqlite3_changes(c.db));
      erase.Reset();
    }
  }
  tx.Commit();
  return erased;
}

std::vector<RuleProgramRecord> SqliteStore::LoadRulePrograms() const {
  Connection& c = *connection_;
  std::vector<RuleProgramRecord> programs;
  if (!c.HasTable("semloc_rules")) return programs;  // a version-1 file
  Statement s(c.db, "SELECT origin, text, includes FROM semloc_rules ORDER BY position", path_);
  while (s.Step()) {
    RuleProgramRecord p;
    p.origin = std::string(s.Text(0));
    p.text = std::string(s.Text(1));
    const auto includes = nlohmann::json::parse(s.Text(2), nullptr, /*allow_exceptions=*/false);
    if (!includes.is_object()) Corrupt(path_, "rule program " + p.origin + " has bad includes");
    for (const auto& [file, text] : includes.items()) {
      if (!text.is_string()) Corrupt(path_, "rule program " + p.origin + " has bad includes");
      p.includes[file] = text.get<std::string>();
    }
    programs.push_back(std::move(p));
  }
  return programs;
}

}  // namespace semloc::kb
