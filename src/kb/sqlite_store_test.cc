#include "kb/sqlite_store.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>

#include "common/error.h"
#include "support/process.h"

namespace semloc::kb {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

// Runs SQL on a file behind the store's back (to fake other writers).
void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  EXPECT_EQ(rc, SQLITE_OK) << (error ? error : "");
  sqlite3_free(error);
  sqlite3_close(db);
}

// Every relation, tuple by tuple, as display text: equal databases print the
// same, whatever their symbol ids are.
std::string Describe(const Database& db) {
  std::string out;
  for (const std::string& name : db.RelationNames()) {
    const Relation& r = *db.Find(name);
    out += name + "(";
    for (size_t i = 0; i < r.arity(); ++i) {
      out += (i ? ", " : "") + r.attribute_names()[i] + ": " +
             std::string(ColumnTypeName(r.types()[i]));
    }
    out += ")\n";
    for (uint32_t row = 0; row < r.size(); ++row) {
      for (size_t i = 0; i < r.arity(); ++i) out += " " + db.Format(r.Row(row)[i], r.types()[i]);
      out += "\n";
    }
  }
  return out;
}

std::string ExpectInputError(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an input error";
  return "";
}

class SqliteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = MakeTempDir("semloc-kb-store"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
};

TEST_F(SqliteStoreTest, RoundTripsEveryTypeExactly) {
  const std::string path = Path("kb.sqlite");
  Database db;
  auto sym = [&](std::string_view t) { return FromSymbol(db.symbols().Intern(t)); };
  Relation& mixed =
      db.Declare("mixed", {ColumnType::kSymbol, ColumnType::kNumber, ColumnType::kFloat},
                 {"name", "count", "value"});
  const double floats[] = {0.0,
                           -0.0,
                           0.1,
                           1.0 / 3.0,
                           -2.5e-310,  // subnormal
                           std::numeric_limits<double>::max(),
                           std::numeric_limits<double>::lowest(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(),
                           3.0};
  const int64_t numbers[] = {0, -1, 1, std::numeric_limits<int64_t>::min(),
                             std::numeric_limits<int64_t>::max()};
  const char* texts[] = {
      "robot",    "\xe5\xbb\x8a\xe4\xb8\x8b", "\xf0\x9f\xa4\x96", "", "with space", "quote\"'",
      "tab\there"};
  size_t i = 0;
  for (double f : floats) {
    for (int64_t n : numbers) {
      const Word t[] = {sym(texts[i++ % std::size(texts)]), FromNumber(n), FromFloat(f)};
      mixed.Insert(t);
    }
  }
  db.Declare("empty", {ColumnType::kSymbol, ColumnType::kSymbol});
  Relation& flag = db.Declare("flag", {});
  flag.Insert(std::vector<Word>{});
  db.Declare("\xc3\xa9tage", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(3)});
  {
    SqliteStore store = SqliteStore::Create(path);
    EXPECT_EQ(store.Save(db), mixed.size() + 2);
    EXPECT_EQ(store.Save(db), 0u);  // set semantics: saving again adds nothing
  }
  SqliteStore reopened = SqliteStore::Open(path, /*read_only=*/true);
  EXPECT_EQ(reopened.schema_version(), SqliteStore::kSchemaVersion);
  Database back;
  reopened.LoadInto(back);
  EXPECT_EQ(Describe(back), Describe(db));
  // Bit-exact floats, NaN and -0.0 included, in insertion order.
  const Relation& m = *back.Find("mixed");
  ASSERT_EQ(m.size(), mixed.size());
  for (uint32_t r = 0; r < m.size(); ++r) {
    EXPECT_EQ(m.Row(r)[1], mixed.Row(r)[1]);
    EXPECT_EQ(m.Row(r)[2], mixed.Row(r)[2]) << ToFloat(mixed.Row(r)[2]);
    EXPECT_EQ(back.symbols().Text(ToSymbol(m.Row(r)[0])),
              db.symbols().Text(ToSymbol(mixed.Row(r)[0])));
  }
  EXPECT_TRUE(back.Find("empty")->empty());
  EXPECT_EQ(back.Find("flag")->size(), 1u);
  EXPECT_EQ(back.Find("mixed")->attribute_names(),
            (std::vector<std::string>{"name", "count", "value"}));
}

TEST_F(SqliteStoreTest, SaveMatchesSymbolsByTextAndKeepsOldTuples) {
  const std::string path = Path("kb.sqlite");
  SqliteStore store = SqliteStore::Create(path);
  {
    Database a;
    Relation& near = a.Declare("near", {ColumnType::kSymbol, ColumnType::kSymbol});
    near.Insert(std::vector<Word>{a.symbols().Intern("o1"), a.symbols().Intern("robot")});
    store.Save(a);
  }
  {
    // Another database whose ids differ: "robot" is id 0 here.
    Database b;
    Relation& near = b.Declare("near", {ColumnType::kSymbol, ColumnType::kSymbol});
    near.Insert(std::vector<Word>{b.symbols().Intern("robot"), b.symbols().Intern("o2")});
    near.Insert(std::vector<Word>{b.symbols().Intern("o1"), b.symbols().Intern("robot")});
    EXPECT_EQ(store.Save(b), 1u);
  }
  Database back;
  store.LoadInto(back);
  EXPECT_EQ(Describe(back), "near(a0: symbol, a1: symbol)\n o1 robot\n robot o2\n");
}

TEST_F(SqliteStoreTest, SaveSinceACheckpointWritesOnlyNewerTuples) {
  const std::string path = Path("kb.sqlite");
  SqliteStore store = SqliteStore::Create(path);
  Database db;
  Relation& p = db.Declare("p", {ColumnType::kNumber});
  p.Insert(std::vector<Word>{FromNumber(1)});
  const Database::Checkpoint before = db.MakeCheckpoint();
  p.Insert(std::vector<Word>{FromNumber(2)});
  db.Declare("q", {ColumnType::kSymbol}).Insert(std::vector<Word>{db.symbols().Intern("x")});
  EXPECT_EQ(store.Save(db, &before), 2u);
  Database back;
  store.LoadInto(back);
  EXPECT_EQ(Describe(back), "p(a0: number)\n 2\nq(a0: symbol)\n x\n");
}

TEST_F(SqliteStoreTest, SaveRefusesAConflictingDeclarationAndWritesNothing) {
  const std::string path = Path("kb.sqlite");
  SqliteStore store = SqliteStore::Create(path);
  Database a;
  a.Declare("near", {ColumnType::kSymbol, ColumnType::kSymbol});
  store.Save(a);
  Database b;
  b.Declare("fresh", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(1)});
  b.Declare("near", {ColumnType::kSymbol, ColumnType::kNumber});
  const std::string message = ExpectInputError([&] { store.Save(b); });
  EXPECT_NE(message.find("near(symbol, symbol)"), std::string::npos) << message;
  Database back;
  store.LoadInto(back);
  EXPECT_EQ(back.RelationNames(), (std::vector<std::string>{"near"}));  // "fresh" rolled back
}

// Found by tools/fuzz (fuzz_service): POST /facts of a relation whose name
// differs from a stored one only in case answered 500, since SQLite's table
// names ignore case. Relation names do not: both relations are kept, each in
// its own table, across a reopen. Attribute names that differ only in case
// cannot be two SQLite columns: that is a clear input error, nothing written.
TEST_F(SqliteStoreTest, NamesThatDifferOnlyInCase) {
  const std::string path = Path("kb.sqlite");
  {
    SqliteStore store = SqliteStore::Create(path);
    Database a;
    a.Declare("edge", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(1)});
    store.Save(a);
    Database b;
    b.Declare("Edge", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(2)});
    b.Declare("EDGE", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(3)});
    store.Save(b);
  }
  Database back;
  SqliteStore::Open(path).LoadInto(back);
  EXPECT_EQ(Describe(back), "edge(a0: number)\n 1\nEdge(a0: number)\n 2\nEDGE(a0: number)\n 3\n");
  Database c;
  c.Declare("r", {ColumnType::kNumber, ColumnType::kNumber}, {"a", "A"});
  SqliteStore store = SqliteStore::Open(path);
  const std::string message = ExpectInputError([&] { store.Save(c); });
  EXPECT_NE(message.find("relation 'r' has attributes 'a' and 'A', which differ only in case"),
            std::string::npos)
      << message;
  Database again;
  store.LoadInto(again);
  EXPECT_EQ(again.Find("r"), nullptr);
}

TEST_F(SqliteStoreTest, LoadIntoIsAllOrNothingForTheDatabase) {
  const std::string path = Path("kb.sqlite");
  SqliteStore store = SqliteStore::Create(path);
  Database a;
  a.Declare("p", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(1)});
  a.Declare("q", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(2)});
  store.Save(a);
  Database target;
  Relation& p = target.Declare("p", {ColumnType::kNumber});
  p.Insert(std::vector<Word>{FromNumber(7)});
  target.Declare("q", {ColumnType::kFloat});  // clashes with the stored q
  ExpectInputError([&] { store.LoadInto(target); });
  EXPECT_EQ(p.size(), 1u);
  EXPECT_EQ(target.RelationNames(), (std::vector<std::string>{"p", "q"}));
}

TEST_F(SqliteStoreTest, CreateRefusesANonEmptyFileUnlessOverwriting) {
  const std::string path = Path("kb.sqlite");
  WriteFile(path, "precious");
  const std::string message = ExpectInputError([&] { SqliteStore::Create(path); });
  EXPECT_NE(message.find("already exists"), std::string::npos) << message;
  SqliteStore store = SqliteStore::Create(path, /*overwrite=*/true);
  EXPECT_EQ(store.schema_version(), SqliteStore::kSchemaVersion);
  WriteFile(Path("empty.sqlite"), "");
  EXPECT_NO_THROW(SqliteStore::Create(Path("empty.sqlite")));
  ExpectInputError([&] { SqliteStore::Create(Path("no/such/dir/kb.sqlite")); });
  ExpectInputError([&] { SqliteStore::Create(dir_); });
}

// A writer killed mid-transaction leaves a hot journal; a read-only open
// rolls it back (it failed with "attempt to write a readonly database") and
// sees the file as it was before the write.
TEST_F(SqliteStoreTest, AReadOnlyOpenRollsBackAWriteThatWasKilled) {
  const std::string path = Path("kb.sqlite");
  {
    SqliteStore store = SqliteStore::Create(path);
    Database db;
    db.Declare("p", {ColumnType::kNumber}).Insert(std::vector<Word>{FromNumber(1)});
    store.Save(db);
  }
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    // A transaction whose changes spill into the file (a cache of one
    // page), then an exit without commit or rollback: the journal stays hot.
    sqlite3* db = nullptr;
    if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) _exit(2);
    sqlite3_exec(db, "PRAGMA cache_size = 1; BEGIN; CREATE TABLE junk(x);", nullptr, nullptr,
                 nullptr);
    for (int i = 0; i < 2000; ++i)
      sqlite3_exec(db, "INSERT INTO junk VALUES (randomblob(500))", nullptr, nullptr, nullptr);
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  ASSERT_GT(std::filesystem::file_size(path + "-journal"), 0u) << "no hot journal was left";
  SqliteStore reader = SqliteStore::Open(path, /*read_only=*/true);
  Database back;
  reader.LoadInto(back);
  EXPECT_EQ(Describe(back), "p(a0: number)\n 1\n");
  EXPECT_FALSE(std::filesystem::exists(path + "-journal"));
}

TEST_F(SqliteStoreTest, AKnowledgeBaseLockedByAnotherWriterIsAnInputErrorThatSaysSo) {
  const std::string path = Path("kb.sqlite");
  SqliteStore::Create(path);
  // Another connection (as another process would) holds the write lock.
  sqlite3* other = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &other), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(other, "BEGIN EXCLUSIVE", nullptr, nullptr, nullptr), SQLITE_OK);
  const std::string m = ExpectInputError([&] { SqliteStore::Open(path); });
  EXPECT_NE(
      m.find(path +
             ": the knowledge base is locked by another process (after waiting up to 5000 ms"),
      std::string::npos)
      << m;
  EXPECT_NE(m.find("try again"), std::string::npos) << m;
  sqlite3_exec(other, "ROLLBACK", nullptr, nullptr, nullptr);
  sqlite3_close(other);
  SqliteStore::Open(path);  // free again
}

TEST_F(SqliteStoreTest, OpenRefusesMissingEmptyAndForeignFiles) {
  std::string m = ExpectInputError([&] { SqliteStore::Open(Path("missing.sqlite")); });
  EXPECT_NE(m.find("no such knowledge base"), std::string::npos) << m;
  WriteFile(Path("text.sqlite"), "this is not a database, just some text that is long enough\n");
  m = ExpectInputError([&] { SqliteStore::Open(Path("text.sqlite")); });
  EXPECT_NE(m.find("not an SQLite database"), std::string::npos) << m;
  m = ExpectInputError([&] { SqliteStore::Open(Path("text.sqlite"), /*read_only=*/true); });
  EXPECT_NE(m.find("not an SQLite database"), std::string::npos) << m;
  WriteFile(Path("empty.sqlite"), "");
  m = ExpectInputError([&] { SqliteStore::Open(Path("empty.sqlite")); });
  EXPECT_NE(m.find("empty"), std::string::npos) << m;
  RawExec(Path("other.sqlite"), "CREATE TABLE t(x)");
  m = ExpectInputError([&] { SqliteStore::Open(Path("other.sqlite")); });
  EXPECT_NE(m.find("not a semloc knowledge base"), std::string::npos) << m;
  ExpectInputError([&] { SqliteStore::Open(dir_); });
}

TEST_F(SqliteStoreTest, UnsignedColumnsRoundTripAndAVersion2FileIsUpgradedForThem) {
  const std::string path = Path("kb.sqlite");
  SqliteStore::Create(path);
  // A version-2 file: relation_columns' CHECK knows three types.
  RawExec(path,
          "CREATE TABLE old_columns (relation TEXT NOT NULL REFERENCES relations (name) ON DELETE "
          "CASCADE, position INTEGER NOT NULL, name TEXT NOT NULL, type TEXT NOT NULL CHECK (type "
          "IN ('symbol', 'number', 'float')), PRIMARY KEY (relation, position)); DROP TABLE "
          "relation_columns; ALTER TABLE old_columns RENAME TO relation_columns; UPDATE meta SET "
          "value = '2' WHERE key = 'schema_version'");
  Database db;
  Relation& u = db.Declare("u", {ColumnType::kUnsigned, ColumnType::kNumber}, {"id", "n"});
  const uint64_t values[] = {0, 1, uint64_t{1} << 63, std::numeric_limits<uint64_t>::max()};
  for (uint64_t v : values) u.Insert(std::vector<Word>{FromUnsigned(v), FromNumber(-1)});
  {
    SqliteStore store = SqliteStore::Open(path);
    EXPECT_EQ(store.schema_version(), 3);
    EXPECT_EQ(store.Save(db), std::size(values));
  }
  Database back;
  SqliteStore::Open(path, /*read_only=*/true).LoadInto(back);
  const Relation& b = *back.Find("u");
  EXPECT_EQ(b.types(), (std::vector<ColumnType>{ColumnType::kUnsigned, ColumnType::kNumber}));
  ASSERT_EQ(b.size(), std::size(values));
  for (uint32_t r = 0; r < b.size(); ++r) EXPECT_EQ(ToUnsigned(b.Row(r)[0]), values[r]);
}

TEST_F(SqliteStoreTest, OpenRefusesANewerSchemaVersion) {
  const std::string path = Path("kb.sqlite");
  SqliteStore::Create(path);
  RawExec(path, "UPDATE meta SET value = '7' WHERE key = 'schema_version'");
  const std::string m = ExpectInputError([&] { SqliteStore::Open(path); });
  EXPECT_NE(m.find("was written by semloc schema version 7; this semloc reads up to 3; upgrade "
                   "semloc"),
            std::string::npos)
      << m;
  RawExec(path, "UPDATE meta SET value = 'x' WHERE key = 'schema_version'");
  ExpectInputError([&] { SqliteStore::Open(path); });
}

TEST_F(SqliteStoreTest, CorruptRelationTableIsARuntimeErrorNotACrash) {
  const std::string path = Path("kb.sqlite");
  {
    SqliteStore store = SqliteStore::Create(path);
    Database a;
    a.Declare("p", {ColumnType::kSymbol}).Insert(std::vector<Word>{a.symbols().Intern("x")});
    store.Save(a);
  }
  RawExec(path, "INSERT INTO rel_p (a0) VALUES (99)");  // an id with no symbol
  SqliteStore store = SqliteStore::Open(path);
  Database db;
  try {
    store.LoadInto(db);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kRuntime);
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(db.RelationNames().empty());
}

TEST_F(SqliteStoreTest, SchemaFileMatchesTheEmbeddedSchema) {
  const std::string on_disk = testing::SourcePath("schema/kb.sql");
  std::ifstream in(on_disk);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, kKbSchemaSql);
  EXPECT_NE(text.find("'schema_version', '" + std::to_string(SqliteStore::kSchemaVersion) + "'"),
            std::string::npos);
}

}  // namespace
}  // namespace semloc::kb
