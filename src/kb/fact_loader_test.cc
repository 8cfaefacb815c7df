#include "kb/fact_loader.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>

#include "common/error.h"
#include "support/process.h"

namespace semloc::kb {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

std::string Cell(const Database& db, const std::string& relation, uint32_t row, size_t column) {
  const Relation& r = *db.Find(relation);
  return db.Format(r.Row(row)[column], r.types()[column]);
}

// Expects an input error whose message starts with `where`; returns it.
std::string ExpectErrorAt(const std::string& where, const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
    EXPECT_EQ(std::string(e.what()).rfind(where, 0), 0u) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "expected an input error at " << where;
  return "";
}

TEST(FactLoaderTest, JsonLinesDeclareFromTheWholeFile) {
  Database db;
  const LoadReport report =
      LoadJsonLines(db, "f.jsonl",
                    "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n"
                    "\n"
                    "{\"relation\": \"height\", \"args\": [\"o2\", 1]}\r\n"
                    "{\"relation\": \"height\", \"args\": [\"o3\", 1.5]}\n"
                    "{\"args\": [\"o2\", \"robot\"], \"relation\": \"near\"}\n"
                    "{\"relation\": \"id\", \"args\": [-9223372036854775808]}\n"
                    "{\"relation\": \"label\", \"args\": [\"\\u5eca\u4e0b\"]}");
  EXPECT_EQ(db.RelationNames(), (std::vector<std::string>{"near", "height", "id", "label"}));
  EXPECT_EQ(db.Find("near")->types(),
            (std::vector<ColumnType>{ColumnType::kSymbol, ColumnType::kSymbol}));
  // 1 and 1.5 in one column: the column is float.
  EXPECT_EQ(db.Find("height")->types(),
            (std::vector<ColumnType>{ColumnType::kSymbol, ColumnType::kFloat}));
  EXPECT_EQ(db.Find("id")->types(), (std::vector<ColumnType>{ColumnType::kNumber}));
  EXPECT_EQ(Cell(db, "height", 0, 1), "1");
  EXPECT_EQ(Cell(db, "height", 1, 1), "1.5");
  EXPECT_EQ(Cell(db, "id", 0, 0), "-9223372036854775808");
  EXPECT_EQ(Cell(db, "label", 0, 0), "\xe5\xbb\x8a\xe4\xb8\x8b");
  ASSERT_EQ(report.relations.size(), 4u);
  EXPECT_EQ(report.relations[0].relation, "near");
  EXPECT_EQ(report.relations[0].new_tuples, 1u);
  EXPECT_EQ(report.relations[0].duplicates, 1u);
  EXPECT_EQ(report.new_tuples(), 5u);
  EXPECT_EQ(report.duplicates(), 1u);
}

TEST(FactLoaderTest, AComponentInstancesRelationTakesItsQualifiedName) {
  Database db;
  LoadJsonLines(db, "f.jsonl", "{\"relation\": \"g.sub.edge\", \"args\": [1, 2]}\n");
  ASSERT_NE(db.Find("g.sub.edge"), nullptr);
  EXPECT_EQ(Cell(db, "g.sub.edge", 0, 1), "2");
}

TEST(FactLoaderTest, JsonIsCheckedAgainstAnExistingDeclaration) {
  Database db;
  db.Declare("pose", {ColumnType::kSymbol, ColumnType::kFloat}, {"id", "x"});
  LoadJsonLines(db, "f.jsonl", "{\"relation\": \"pose\", \"args\": [\"r1\", 2]}\n");
  EXPECT_EQ(ToFloat(db.Find("pose")->Row(0)[1]), 2.0);
  std::string m = ExpectErrorAt("g.jsonl:2: ", [&] {
    LoadJsonLines(db, "g.jsonl",
                  "{\"relation\": \"pose\", \"args\": [\"r2\", 3.5]}\n"
                  "{\"relation\": \"pose\", \"args\": [\"r3\", \"far\"]}\n");
  });
  EXPECT_NE(m.find("column 2 (x: float) of 'pose' expects a float"), std::string::npos) << m;
  EXPECT_EQ(db.Find("pose")->size(), 1u);  // line 1 was not kept either
  m = ExpectErrorAt("h.jsonl:1: ", [&] {
    LoadJsonLines(db, "h.jsonl", "{\"relation\": \"pose\", \"args\": [\"r2\", 3.5, 1]}\n");
  });
  EXPECT_NE(m.find("arity 2, found 3"), std::string::npos) << m;
}

TEST(FactLoaderTest, BadJsonLinesLoadNothingAndNameTheLine) {
  const std::string good = "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n";
  struct Case {
    std::string line;
    std::string where;
    std::string says;
  };
  const Case cases[] = {
      {"{\"relation\": \"near\", \"args\": [\"o3\", robot]}", "f.jsonl:2:37: ", "invalid JSON"},
      {"[1, 2]", "f.jsonl:2:1: ", "expected an object"},
      {"{\"relation\": \"near\"}", "f.jsonl:2: ", "\"args\""},
      {"{\"relation\": 3, \"args\": []}", "f.jsonl:2: ", "\"relation\""},
      {"{\"relation\": \"near\", \"args\": [\"a\", \"b\"], \"x\": 1}",
       "f.jsonl:2: ", "unknown key"},
      {"{\"relation\": \"near\", \"args\": [\"o3\", true]}", "f.jsonl:2: ", "boolean"},
      {"{\"relation\": \"near\", \"args\": [\"o3\", 3]}", "f.jsonl:2: ", "held symbols"},
      {"{\"relation\": \"near\", \"args\": [\"o3\"]}", "f.jsonl:2: ", "2 values on line 1 but 1"},
      {"{\"relation\": \"n ear\", \"args\": [\"o3\"]}", "f.jsonl:2: ", "not a valid relation name"},
      {"{\"relation\": \"g..near\", \"args\": [\"o3\"]}",
       "f.jsonl:2: ", "not a valid relation name"},
      {"{\"relation\": \"g.\", \"args\": [\"o3\"]}", "f.jsonl:2: ", "not a valid relation name"},
      {"{\"relation\": \".near\", \"args\": [\"o3\"]}", "f.jsonl:2: ", "not a valid relation name"},
      {"{\"relation\": \"big\", \"args\": [18446744073709551615]}", "f.jsonl:2: ", "out of range"},
  };
  for (const Case& c : cases) {
    Database db;
    const std::string m =
        ExpectErrorAt(c.where, [&] { LoadJsonLines(db, "f.jsonl", good + c.line); });
    EXPECT_NE(m.find(c.says), std::string::npos) << m;
    EXPECT_TRUE(db.RelationNames().empty()) << c.line;
  }
}

TEST(FactLoaderTest, TsvFactsInferTypesPerColumn) {
  Database db;
  const LoadReport report = LoadTsvFacts(db, "d/seen.facts", "seen",
                                         "o1\t3\t1.5\tinf\n\no2\t-4\t2\tx\r\no1\t3\t1.5\tinf\n");
  const Relation& r = *db.Find("seen");
  EXPECT_EQ(r.types(), (std::vector<ColumnType>{ColumnType::kSymbol, ColumnType::kNumber,
                                                ColumnType::kFloat, ColumnType::kSymbol}));
  EXPECT_EQ(r.size(), 2u);
  EXPECT_EQ(Cell(db, "seen", 1, 1), "-4");
  EXPECT_EQ(Cell(db, "seen", 1, 2), "2");
  EXPECT_EQ(Cell(db, "seen", 0, 3), "inf");  // a symbol: inferred columns must look numeric
  EXPECT_EQ(report.relations[0].duplicates, 1u);
  // A declared relation keeps its types: numbers in a symbol column are symbols.
  Database declared;
  declared.Declare("seen", {ColumnType::kSymbol, ColumnType::kSymbol});
  LoadTsvFacts(declared, "seen.facts", "seen", "1\t2\n");
  EXPECT_EQ(Cell(declared, "seen", 0, 1), "2");
  EXPECT_EQ(declared.Find("seen")->types()[1], ColumnType::kSymbol);
}

TEST(FactLoaderTest, BadTsvLinesLoadNothingAndNameLineAndColumn) {
  Database db;
  db.Declare("edge", {ColumnType::kNumber, ColumnType::kNumber});
  std::string m = ExpectErrorAt(
      "edge.facts:3:3: ", [&] { LoadTsvFacts(db, "edge.facts", "edge", "1\t2\n2\t3\n3\tx\n"); });
  EXPECT_NE(m.find("expects a number"), std::string::npos) << m;
  m = ExpectErrorAt("edge.facts:2: ",
                    [&] { LoadTsvFacts(db, "edge.facts", "edge", "1\t2\n2\t3\t4\n"); });
  EXPECT_NE(m.find("arity 2, found 3"), std::string::npos) << m;
  EXPECT_TRUE(db.Find("edge")->empty());
  m = ExpectErrorAt("new.facts:2: ", [&] { LoadTsvFacts(db, "new.facts", "fresh", "a\tb\nc\n"); });
  EXPECT_EQ(db.Find("fresh"), nullptr);
  ExpectErrorAt("my-rel.facts: ", [&] { LoadTsvFacts(db, "my-rel.facts", "my-rel", "a\n"); });
  // Symbols are UTF-8 text (the KB answers in JSON): a stray byte is an error.
  m = ExpectErrorAt("e.facts:2:2: ",
                    [&] { LoadTsvFacts(db, "e.facts", "e", "caf\xC3\xA9\tb\na\xFF\tb\n"); });
  EXPECT_NE(m.find("not UTF-8 (byte 0xFF)"), std::string::npos) << m;
  EXPECT_EQ(db.Find("e"), nullptr);
}

TEST(FactLoaderTest, FilesAndDirectoriesAllOrNothing) {
  const std::string dir = MakeTempDir("semloc-kb-loader");
  WriteFile(dir + "/facts/edge.facts", "1\t2\n2\t3\n");
  WriteFile(dir + "/facts/node.facts", "a\nb\n");
  WriteFile(dir + "/facts/notes.txt", "ignored: not a .facts file\n");
  WriteFile(dir + "/more.jsonl", "{\"relation\": \"edge\", \"args\": [3, 4]}\n");
  WriteFile(dir + "/bad.jsonl",
            "{\"relation\": \"edge\", \"args\": [4, 5]}\n{\"relation\": \"edge\", \"args\": [4, "
            "\"x\"]}\n");
  Database db;
  const LoadReport report = LoadFactFiles(db, {dir + "/facts", dir + "/more.jsonl"});
  EXPECT_EQ(report.files,
            (std::vector<std::string>{dir + "/facts/edge.facts", dir + "/facts/node.facts",
                                      dir + "/more.jsonl"}));
  EXPECT_EQ(db.Find("edge")->size(), 3u);
  EXPECT_EQ(db.Find("node")->size(), 2u);
  ASSERT_EQ(report.relations.size(), 2u);
  EXPECT_EQ(report.relations[0].new_tuples, 3u);
  // A later bad file undoes the earlier good ones of the same call.
  WriteFile(dir + "/other/extra.facts", "x\n");
  ExpectErrorAt(dir + "/bad.jsonl:2: ", [&] {
    LoadFactFiles(db, {dir + "/other", dir + "/bad.jsonl"});
  });
  EXPECT_EQ(db.Find("extra"), nullptr);
  EXPECT_EQ(db.Find("edge")->size(), 3u);
  ExpectErrorAt(dir + "/missing.jsonl: ", [&] { LoadFactFiles(db, {dir + "/missing.jsonl"}); });
  ExpectErrorAt(dir + "/facts/notes.txt: ", [&] { LoadFactFiles(db, {dir + "/facts/notes.txt"}); });
  std::filesystem::create_directories(dir + "/nothing");
  ExpectErrorAt(dir + "/nothing: ", [&] { LoadFactFiles(db, {dir + "/nothing"}); });
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace semloc::kb
