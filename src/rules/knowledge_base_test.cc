#include "rules/knowledge_base.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>

#include "common/error.h"
#include "common/text.h"
#include "kb/sqlite_store.h"
#include "support/process.h"

namespace semloc::rules {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::WriteFile;

constexpr const char* kPathProgram =
    ".decl edge(a: number, b: number)\n"
    ".decl path(a: number, b: number)\n"
    "path(X, Y) :- edge(X, Y).\n"
    "path(X, Z) :- path(X, Y), edge(Y, Z).\n";

std::string EdgeFacts(std::initializer_list<std::pair<int, int>> edges) {
  std::string s;
  for (auto [a, b] : edges) {
    s += "{\"relation\": \"edge\", \"args\": [" + std::to_string(a) + ", " + std::to_string(b) +
         "]}\n";
  }
  return s;
}

class KnowledgeBaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-kb-facade");
    path_ = dir_ + "/kb.sqlite";
    kb::SqliteStore::Create(path_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Rows of a query as "v1,v2" lines, in result order.
  static std::vector<std::string> Rows(KnowledgeBase& kb, const std::string& query) {
    QueryResult r = kb.Query(query);
    std::vector<std::string> out;
    for (const auto& row : r.rows) {
      std::string line;
      for (size_t i = 0; i < row.size(); ++i) {
        line += i ? "," : "";
        line += r.types[i] == kb::ColumnType::kSymbol
                    ? std::string(r.SymbolText(kb.facts().symbols(), row[i]))
                    : kb.facts().Format(row[i], r.types[i]);
      }
      out.push_back(line);
    }
    std::sort(out.begin(), out.end());
    return out;
  }

  static std::string InputErrorOf(const std::function<void()>& f) {
    try {
      f();
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), Error::Kind::kInput) << e.what();
      return e.what();
    }
    ADD_FAILURE() << "no error";
    return "";
  }

  std::string dir_;
  std::string path_;
};

TEST_F(KnowledgeBaseTest, AWriteByAnotherConnectionIsReadAgainAndOwnWritesAreNot) {
  auto mine = KnowledgeBase::Open(path_);
  mine->AddRules(dir_ + "/path.dl", kPathProgram);
  EXPECT_EQ(mine->Assert(EdgeFacts({{1, 2}})), 1u);
  EXPECT_FALSE(mine->ReloadIfChangedElsewhere());  // its own writes
  auto reader = KnowledgeBase::Open(path_, /*read_only=*/true);
  EXPECT_EQ(Rows(*reader, "path(1, X)"), (std::vector<std::string>{"2"}));
  EXPECT_FALSE(reader->ReloadIfChangedElsewhere());
  {
    auto other = KnowledgeBase::Open(path_);  // as `semloc kb load` would
    EXPECT_EQ(other->Assert(EdgeFacts({{2, 3}})), 1u);
  }
  EXPECT_EQ(Rows(*reader, "path(1, X)"), (std::vector<std::string>{"2"}));  // until asked
  EXPECT_TRUE(reader->ReloadIfChangedElsewhere());
  EXPECT_EQ(Rows(*reader, "path(1, X)"), (std::vector<std::string>{"2", "3"}));
  EXPECT_FALSE(reader->ReloadIfChangedElsewhere());
  EXPECT_TRUE(mine->ReloadIfChangedElsewhere());
  EXPECT_EQ(mine->Retract(EdgeFacts({{2, 3}})), 1u);  // the other's fact, now known
  EXPECT_TRUE(reader->ReloadIfChangedElsewhere());
  EXPECT_EQ(Rows(*reader, "path(1, X)"), (std::vector<std::string>{"2"}));
}

TEST_F(KnowledgeBaseTest, AFileReplacedUnderItsNameIsOpenedAgain) {
  {
    auto kb = KnowledgeBase::Open(path_);
    kb->Assert(EdgeFacts({{1, 2}}));
  }
  auto reader = KnowledgeBase::Open(path_, /*read_only=*/true);
  ASSERT_EQ(reader->facts().Find("edge")->size(), 1u);
  std::filesystem::remove(path_);  // as kb init --force, then a load
  kb::SqliteStore::Create(path_);
  {
    auto kb = KnowledgeBase::Open(path_);
    kb->Assert(EdgeFacts({{5, 6}, {6, 7}}));
  }
  EXPECT_TRUE(reader->ReloadIfChangedElsewhere());
  EXPECT_EQ(reader->facts().Find("edge")->size(), 2u);
  EXPECT_FALSE(reader->ReloadIfChangedElsewhere());
  std::filesystem::remove(path_);  // removed: what was read stays
  EXPECT_FALSE(reader->ReloadIfChangedElsewhere());
  EXPECT_EQ(reader->facts().Find("edge")->size(), 2u);
}

TEST_F(KnowledgeBaseTest, FactsOfARelationNamedContainsDoNotChangeWhatStoredRulesMean) {
  auto kb = KnowledgeBase::Open(path_);
  kb->AddRules(dir_ + "/plates.dl",
               ".decl obj(c: symbol)\n.decl plate(c: symbol)\n"
               "plate(C) :- obj(C), contains(\"plate\", C).\n");
  kb->Assert(R"({"relation": "obj", "args": ["plate_1"]})"
             "\n"
             R"({"relation": "obj", "args": ["cup_1"]})");
  EXPECT_EQ(Rows(*kb, "plate(X)"), (std::vector<std::string>{"plate_1"}));
  kb->Assert(R"({"relation": "contains", "args": ["kitchen", "mug_1"]})");
  EXPECT_EQ(Rows(*kb, "plate(X)"), (std::vector<std::string>{"plate_1"}));  // still the test
  EXPECT_EQ(Rows(*kb, "contains(R, O)"), (std::vector<std::string>{"kitchen,mug_1"}));
}

TEST_F(KnowledgeBaseTest, AQueryForgetsTheSymbolsItMadeAndItsResultKeepsTheirText) {
  auto kb = KnowledgeBase::Open(path_);
  kb->AddRules(dir_ + "/plates.dl",
               ".decl obj(c: symbol)\n.decl plate(c: symbol)\n"
               "plate(C) :- obj(C), contains(\"plate\", C).\n");
  kb->Assert(R"({"relation": "obj", "args": ["plate_1"]})");
  EXPECT_EQ(Rows(*kb, "plate(X)"), (std::vector<std::string>{"plate_1"}));
  const size_t symbols = kb->facts().symbols().size();
  for (int i = 0; i < 200; ++i) {
    const std::string n = std::to_string(i);
    // A symbol the result holds, one it does not, and one of a failed query.
    EXPECT_EQ(Rows(*kb, "plate(X), Y = cat(X, \"_q" + n + "\")"),
              (std::vector<std::string>{"plate_1,plate_1_q" + n}));
    EXPECT_TRUE(Rows(*kb, "obj(\"absent_" + n + "\")").empty());
    EXPECT_FALSE(InputErrorOf([&] { kb->Query("obj(\"bad_" + n + "\", X)"); }).empty());
  }
  EXPECT_EQ(kb->facts().symbols().size(), symbols);
  // The KB's own symbols still render, and a fact added later gets a fresh id.
  kb->Assert(R"({"relation": "obj", "args": ["plate_2"]})");
  EXPECT_EQ(Rows(*kb, "plate(X)"), (std::vector<std::string>{"plate_1", "plate_2"}));
  EXPECT_EQ(Rows(*kb, "obj(X), X = \"plate_2\""), (std::vector<std::string>{"plate_2"}));
}

TEST_F(KnowledgeBaseTest, AnEqrelRelationStoresFactsAndAnswersWithItsClosure) {
  auto kb = KnowledgeBase::Open(path_);
  kb->AddRules(dir_ + "/same.dl", ".decl same(a: symbol, b: symbol) eqrel\n");
  kb->Assert(R"({"relation": "same", "args": ["hall", "corridor"]})"
             "\n"
             R"({"relation": "same", "args": ["corridor", "lobby"]})");
  EXPECT_EQ(Rows(*kb, "same(lobby, X)"), (std::vector<std::string>{"corridor", "hall", "lobby"}));
  EXPECT_EQ(kb->facts().Find("same")->size(), 2u);  // the closure is not stored
  EXPECT_TRUE(kb->DerivedRelations().empty());
  kb->Retract(R"({"relation": "same", "args": ["corridor", "lobby"]})");
  EXPECT_EQ(Rows(*kb, "same(lobby, X)"), (std::vector<std::string>{}));
  EXPECT_EQ(Rows(*kb, "same(hall, X)"), (std::vector<std::string>{"corridor", "hall"}));
}

TEST_F(KnowledgeBaseTest, StoredRulesAnswerQueriesAfterReopening) {
  {
    auto kb = KnowledgeBase::Open(path_);
    EXPECT_EQ(kb->Assert(EdgeFacts({{1, 2}, {2, 3}, {3, 4}})), 3u);
    kb->AddRules(dir_ + "/path.dl", kPathProgram);
    EXPECT_EQ(Rows(*kb, "path(1, X)"), (std::vector<std::string>{"2", "3", "4"}));
  }
  auto kb = KnowledgeBase::Open(path_, /*read_only=*/true);
  ASSERT_EQ(kb->programs().size(), 1u);
  EXPECT_EQ(kb->programs()[0].origin, dir_ + "/path.dl");
  EXPECT_EQ(Rows(*kb, "path(X, 4), X > 1"), (std::vector<std::string>{"2", "3"}));
  EXPECT_EQ(kb->DerivedRelations(), (std::vector<std::string>{"path"}));
  // Derived tuples are not stored: the file holds only the three edges.
  EXPECT_EQ(kb->facts().Find("edge")->size(), 3u);
  EXPECT_EQ(kb->facts().Find("path"), nullptr);
  EXPECT_NE(InputErrorOf([&] {
              kb->Assert(EdgeFacts({{4, 5}}));
            }).find("read-only"),
            std::string::npos);
}

TEST_F(KnowledgeBaseTest, RefusesAProgramThatDoesNotAnalyseWithItsLocation) {
  auto kb = KnowledgeBase::Open(path_);
  kb->Assert(EdgeFacts({{1, 2}}));
  const std::string bad =
      ".decl path(a: number, b: number)\n"
      "path(X, Y) :- edeg(X, Y).\n";
  const std::string message = InputErrorOf([&] { kb->AddRules("bad.dl", bad); });
  EXPECT_NE(message.find("bad.dl:2:15"), std::string::npos) << message;
  EXPECT_NE(message.find("edge"), std::string::npos) << message;  // did you mean
  EXPECT_TRUE(kb->programs().empty());
  // Types must agree with the stored facts (edge holds numbers).
  const std::string mistyped =
      ".decl edge(a: symbol, b: symbol)\n.decl p(a: symbol)\np(X) :- edge(X, _).\n";
  EXPECT_NE(InputErrorOf([&] { kb->AddRules("typed.dl", mistyped); }).find("typed.dl:1:"),
            std::string::npos);
  EXPECT_TRUE(KnowledgeBase::Open(path_, true)->programs().empty());
}

TEST_F(KnowledgeBaseTest, AssertIsAllOrNothing) {
  auto kb = KnowledgeBase::Open(path_);
  kb->AddRules("path.dl", kPathProgram);
  const std::string mixed =
      EdgeFacts({{1, 2}}) + "{\"relation\": \"edge\", \"args\": [\"x\", 3]}\n";
  const std::string message = InputErrorOf([&] { kb->Assert(mixed, "req.jsonl"); });
  EXPECT_NE(message.find("req.jsonl:2"), std::string::npos) << message;
  EXPECT_TRUE(kb->facts().Find("edge")->empty());
  EXPECT_TRUE(Rows(*kb, "path(X, Y)").empty());
  // Facts of a derived relation are refused, with the good line beside them.
  const std::string derived = EdgeFacts({{1, 2}}) + "{\"relation\": \"path\", \"args\": [7, 8]}\n";
  EXPECT_NE(InputErrorOf([&] { kb->Assert(derived); }).find("derive"), std::string::npos);
  EXPECT_TRUE(kb->facts().Find("edge")->empty());
  EXPECT_TRUE(KnowledgeBase::Open(path_, true)->facts().Find("edge")->empty());
  // Duplicates count 0.
  EXPECT_EQ(kb->Assert(EdgeFacts({{1, 2}, {1, 2}})), 1u);
  EXPECT_EQ(kb->Assert(EdgeFacts({{1, 2}})), 0u);
}

TEST_F(KnowledgeBaseTest, RetractRemovesConsequencesAndIsAllOrNothing) {
  auto kb = KnowledgeBase::Open(path_);
  kb->Assert(EdgeFacts({{1, 2}, {2, 3}}));
  kb->AddRules("path.dl", kPathProgram);
  EXPECT_EQ(Rows(*kb, "path(1, X)"), (std::vector<std::string>{"2", "3"}));
  EXPECT_EQ(kb->Retract(EdgeFacts({{2, 3}, {9, 9}})), 1u);  // (9, 9) is absent
  EXPECT_EQ(Rows(*kb, "path(1, X)"), (std::vector<std::string>{"2"}));
  EXPECT_EQ(kb->Retract(EdgeFacts({{2, 3}})), 0u);
  // A bad line retracts nothing; so does a derived relation.
  EXPECT_NE(InputErrorOf([&] {
              kb->Retract(EdgeFacts({{1, 2}}) + "{\"relation\": \"edge\", \"args\": [1]}\n");
            }).find("<request>:2"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
              kb->Retract(EdgeFacts({{1, 2}}) + "{\"relation\": \"path\", \"args\": [1, 2]}\n");
            }).find("derive"),
            std::string::npos);
  EXPECT_NE(InputErrorOf([&] {
              kb->Retract("{\"relation\": \"egde\", \"args\": [1, 2]}\n");
            }).find("edge"),
            std::string::npos);
  EXPECT_EQ(KnowledgeBase::Open(path_, true)->facts().Find("edge")->size(), 1u);
}

TEST_F(KnowledgeBaseTest, ExplainPrintsStoredDerivations) {
  auto kb = KnowledgeBase::Open(path_);
  kb->Assert(EdgeFacts({{1, 2}, {2, 3}}));
  kb->AddRules("rules/path.dl", kPathProgram);
  const std::string text = kb->Explain("path(1, 3)", 8, 10, false);
  EXPECT_NE(text.find("path(1, 3)  [rule rules/path.dl:4:1"), std::string::npos) << text;
  EXPECT_NE(text.find("    edge(1, 2)  [input fact]"), std::string::npos) << text;
  EXPECT_NE(text.find("  edge(2, 3)  [input fact]"), std::string::npos) << text;
  const std::string shallow = kb->Explain("path(1, 3)", 1, 10, false);
  EXPECT_EQ(shallow.find("[input fact]"), std::string::npos) << shallow;
  EXPECT_NE(shallow.find("  ...\n"), std::string::npos) << shallow;
  auto json = nlohmann::json::parse(kb->Explain("path(1, X)", 8, 10, true));
  ASSERT_EQ(json.size(), 2u);
  EXPECT_EQ(json[1]["tuple"], "path(1, 3)");
  EXPECT_EQ(json[1]["location"], "rules/path.dl:4:1");
  EXPECT_EQ(json[1]["premises"][1]["input"], true);
  EXPECT_NE(InputErrorOf([&] { kb->Explain("path(3, 1)", 8, 10, false); }).find("no tuple"),
            std::string::npos);
}

TEST_F(KnowledgeBaseTest, ProgramsKeepTheirIncludesAndReloadingReplaces) {
  WriteFile(dir_ + "/base.dl", ".decl edge(a: number, b: number)\n");
  WriteFile(dir_ + "/main.dl",
            ".include \"base.dl\"\n.decl hop(a: number)\nhop(Y) :- edge(_, Y).\n");
  {
    auto kb = KnowledgeBase::Open(path_);
    kb->AddRules(dir_ + "/main.dl", ReadFile(dir_ + "/main.dl"));
    kb->Assert(EdgeFacts({{1, 2}}));
  }
  std::filesystem::remove(dir_ + "/base.dl");  // the KB evaluates from its own copy
  auto kb = KnowledgeBase::Open(path_);
  EXPECT_EQ(Rows(*kb, "hop(X)"), (std::vector<std::string>{"2"}));
  EXPECT_EQ(kb->programs()[0].includes.size(), 1u);
  // The same origin again replaces the program: hop now names sources.
  kb->AddRules(dir_ + "/main.dl",
               ".decl edge(a: number, b: number)\n.decl hop(a: number)\nhop(X) :- edge(X, _).\n");
  ASSERT_EQ(kb->programs().size(), 1u);
  EXPECT_EQ(Rows(*kb, "hop(X)"), (std::vector<std::string>{"1"}));
}

TEST_F(KnowledgeBaseTest, BaseRelationsOfAProgramFixTheTypesOfLaterFacts) {
  auto kb = KnowledgeBase::Open(path_);
  kb->AddRules("h.dl",
               ".decl height(o: symbol, z: float)\n.decl tall(o: symbol)\n"
               "tall(O) :- height(O, Z), Z > 1.5.\n");
  // 2 is an integer in JSON; the declared float column takes it.
  kb->Assert(
      "{\"relation\": \"height\", \"args\": [\"a\", 2]}\n"
      "{\"relation\": \"height\", \"args\": [\"b\", 1.25]}\n");
  EXPECT_EQ(Rows(*kb, "tall(O)"), (std::vector<std::string>{"a"}));
  EXPECT_EQ(kb->facts().Find("height")->types()[1], kb::ColumnType::kFloat);
}

TEST_F(KnowledgeBaseTest, OpensAVersionOneFileAndUpgradesItForWriting) {
  sqlite3* raw = nullptr;
  ASSERT_EQ(sqlite3_open(path_.c_str(), &raw), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(raw,
                         "DROP TABLE semloc_rules; UPDATE meta SET value = '1' WHERE key = "
                         "'schema_version'",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(raw);
  EXPECT_TRUE(KnowledgeBase::Open(path_, true)->programs().empty());
  EXPECT_EQ(kb::SqliteStore::Open(path_, true).schema_version(), 1);
  {
    auto kb = KnowledgeBase::Open(path_);
    kb->AddRules("path.dl", kPathProgram);
  }
  EXPECT_EQ(kb::SqliteStore::Open(path_, true).schema_version(), kb::SqliteStore::kSchemaVersion);
  EXPECT_EQ(KnowledgeBase::Open(path_, true)->programs().size(), 1u);
}

}  // namespace
}  // namespace semloc::rules
