// End-to-end checks of `semloc kb init | load | dump`, run as a user would.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "support/process.h"

namespace semloc::cli {
namespace {

using semloc::testing::MakeTempDir;
using semloc::testing::RunSemloc;
using semloc::testing::WriteFile;

class KbCommandsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir("semloc-kb-cli");
    kb_ = dir_ + "/kb.sqlite";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  void Init() {
    auto r = RunSemloc({"kb", "init", "--kb", kb_});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }

  std::string dir_;
  std::string kb_;
};

TEST_F(KbCommandsTest, InitLoadDumpRoundTrip) {
  auto r = RunSemloc({"kb", "init", "--kb", kb_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("schema version 3"), std::string::npos) << r.out;
  WriteFile(dir_ + "/facts.jsonl",
            "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n"
            "{\"relation\": \"near\", \"args\": [\"o3\", \"robot\"]}\n"
            "{\"relation\": \"height\", \"args\": [\"o2\", 1.25]}\n");
  WriteFile(dir_ + "/facts/class.facts", "o2\tdoorplate_a\no3\tfire_plug\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/facts.jsonl", dir_ + "/facts"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("2 file(s) into " + kb_ + ": 5 new tuple(s), 0 duplicate(s)"),
            std::string::npos)
      << r.out;
  // Loading again: everything is a duplicate, nothing changes.
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/facts.jsonl", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto report = nlohmann::json::parse(r.out);
  ASSERT_EQ(report.size(), 2u);
  EXPECT_EQ(report[0]["relation"], "near");
  EXPECT_EQ(report[0]["new"], 0);
  EXPECT_EQ(report[0]["duplicate"], 2);

  r = RunSemloc({"kb", "dump", "--kb", kb_, "near", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "a0,a1\no2,robot\no3,robot\n");
  r = RunSemloc({"kb", "dump", "--kb", kb_, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto all = nlohmann::json::parse(r.out);
  EXPECT_EQ(all["height"][0]["a1"], 1.25);
  EXPECT_EQ(all["class"][1]["a1"], "fire_plug");
  EXPECT_EQ(all["near"].size(), 2u);
  r = RunSemloc({"kb", "dump", "--kb", kb_});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("near(a0: symbol, a1: symbol): 2 tuple(s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("doorplate_a"), std::string::npos) << r.out;
}

TEST_F(KbCommandsTest, LoadsTheOntologyFromTurtle) {
  Init();
  auto r = RunSemloc({"kb", "load", "--kb", kb_, semloc::testing::SourcePath("ontology/semloc.ttl"),
                      "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto report = nlohmann::json::parse(r.out);
  ASSERT_FALSE(report.empty());
  EXPECT_EQ(report[0]["relation"], "triple");
  EXPECT_GT(report[0]["new"].get<int>(), 50);
  r = RunSemloc({"kb", "dump", "--kb", kb_, "triple", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rdfs:subClassOf"), std::string::npos);

  // A Turtle syntax error loads nothing, names file:line:col and exits 2.
  WriteFile(dir_ + "/bad.ttl", "@prefix ex: <http://example.org/> .\nex:a ex:b .\n");
  WriteFile(dir_ + "/ok.jsonl", "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/ok.jsonl", dir_ + "/bad.ttl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.ttl:2:"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "dump", "--kb", kb_, "near"});
  EXPECT_EQ(r.exit_code, 2) << "the good file must not have been loaded either";
}

TEST_F(KbCommandsTest, InitRefusesToOverwriteUnlessForced) {
  Init();
  auto r = RunSemloc({"kb", "init", "--kb", kb_});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "init", "--kb", kb_, "--force"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

TEST_F(KbCommandsTest, BadLineLoadsNothingAndNamesFileAndLine) {
  Init();
  const std::string facts = dir_ + "/f.jsonl";
  WriteFile(facts,
            "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n"
            "{\"relation\": \"near\", \"args\": [\"o3\", 7]}\n");
  auto r = RunSemloc({"kb", "load", "--kb", kb_, facts});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(facts + ":2: "), std::string::npos) << r.err;
  r = RunSemloc({"kb", "dump", "--kb", kb_, "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out), nlohmann::json::object());  // nothing was loaded

  WriteFile(dir_ + "/edge.facts", "1\t2\n2\tthree\t4\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/edge.facts"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir_ + "/edge.facts:2: "), std::string::npos) << r.err;

  WriteFile(dir_ + "/broken.jsonl", "{\"relation\": \"near\", \"args\": [\"o2\",]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/broken.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir_ + "/broken.jsonl:1:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("invalid JSON"), std::string::npos) << r.err;
}

TEST_F(KbCommandsTest, TypeClashWithStoredDeclarationIsRefused) {
  Init();
  WriteFile(dir_ + "/a.jsonl", "{\"relation\": \"height\", \"args\": [\"o2\", 1.5]}\n");
  WriteFile(dir_ + "/b.jsonl", "{\"relation\": \"height\", \"args\": [\"o3\", \"tall\"]}\n");
  ASSERT_EQ(RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/a.jsonl"}).exit_code, 0);
  auto r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/b.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir_ + "/b.jsonl:1: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expects a float"), std::string::npos) << r.err;
  // Wrong arity against the stored declaration.
  WriteFile(dir_ + "/c.jsonl", "{\"relation\": \"height\", \"args\": [\"o3\"]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/c.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("arity 2, found 1"), std::string::npos) << r.err;
}

TEST_F(KbCommandsTest, UnknownRelationSuggestsTheClosest) {
  Init();
  WriteFile(dir_ + "/a.jsonl", "{\"relation\": \"near\", \"args\": [\"o2\", \"robot\"]}\n");
  ASSERT_EQ(RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/a.jsonl"}).exit_code, 0);
  auto r = RunSemloc({"kb", "dump", "--kb", kb_, "naer"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown relation 'naer'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did you mean 'near'?"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "dump", "--kb", kb_, "--format", "csv"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("name the RELATION"), std::string::npos) << r.err;
}

TEST_F(KbCommandsTest, MissingForeignAndNewerFilesAreRefused) {
  auto r = RunSemloc({"kb", "dump", "--kb", dir_ + "/missing.sqlite"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no such knowledge base"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "load", "--kb", dir_ + "/missing.sqlite", dir_ + "/x.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  WriteFile(dir_ + "/notes.txt", "just text, not SQLite, but long enough to have a header\n");
  r = RunSemloc({"kb", "dump", "--kb", dir_ + "/notes.txt"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not an SQLite database"), std::string::npos) << r.err;
  Init();
  WriteFile(dir_ + "/a.jsonl", "{\"relation\": \"p\", \"args\": [1]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/a.jsonl", dir_ + "/missing.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("missing.jsonl: no such file"), std::string::npos) << r.err;
  r = RunSemloc({"kb", "load", "--kb", kb_});
  EXPECT_EQ(r.exit_code, 2);  // no inputs: usage error

  // A file from a future semloc.
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(kb_.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE meta SET value = '4' WHERE key = 'schema_version'", nullptr,
                         nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  r = RunSemloc({"kb", "dump", "--kb", kb_});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("was written by semloc schema version 4; this semloc reads up to 3; "
                       "upgrade semloc"),
            std::string::npos)
      << r.err;
}

// Issue 5: the ontology and its rules in one KB answer instance_of through
// the class hierarchy (DoorplateTypeA < Doorplate < ... < Landmark).
TEST_F(KbCommandsTest, StoredOntologyRulesFindLandmarksThroughTheHierarchy) {
  Init();
  WriteFile(dir_ + "/landmarks.jsonl",
            "{\"relation\": \"landmark\", \"args\": [\"d1\", \"doorplate_a\", 1, 2, 1.5]}\n"
            "{\"relation\": \"landmark\", \"args\": [\"f1\", \"fire_plug\", 3, 0.5, 0.4]}\n");
  auto r = RunSemloc({"kb", "load", "--kb", kb_, semloc::testing::SourcePath("ontology/semloc.ttl"),
                      semloc::testing::SourcePath("rules/ontology.dl"), dir_ + "/landmarks.jsonl"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("1 rule program(s)"), std::string::npos) << r.out;
  r = RunSemloc({"query", "--kb", kb_, "instance_of(X, landmark)", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("X\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("d1\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("f1\n"), std::string::npos) << r.out;
  r = RunSemloc({"query", "--kb", kb_, "instance_of(d1, C)", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* c : {"doorplate_a", "doorplate", "wall_mounted_landmark", "landmark"})
    EXPECT_NE(r.out.find(std::string("\n") + c + "\n"), std::string::npos) << c << r.out;
  EXPECT_EQ(r.out.find("fire_plug"), std::string::npos) << r.out;
  r = RunSemloc({"query", "--kb", kb_, "instance_of(f1, doorplate)"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("false"), std::string::npos) << r.out;

  // explain --kb: the proof tree of a stored derivation, down to input facts.
  r = RunSemloc({"explain", "--kb", kb_, "instance_of(d1, landmark)", "--depth", "3"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("instance_of(\"d1\", \"landmark\")  [rule "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ontology.dl:119:1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  ...\n"), std::string::npos) << r.out;  // cut at depth 3
  r = RunSemloc({"explain", "--kb", kb_, "instance_of(d1, doorplate)", "--format", "json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto proof = nlohmann::json::parse(r.out);
  ASSERT_EQ(proof.size(), 1u);
  EXPECT_EQ(proof[0]["relation"], "instance_of");
  EXPECT_FALSE(proof[0]["premises"].empty());
  r = RunSemloc({"explain", "--kb", kb_, "landmark(d1, C, X, Y, Z)"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("[input fact]"), std::string::npos) << r.out;
}

TEST_F(KbCommandsTest, RefusesRulesThatDoNotAnalyseAndFactsOfDerivedRelations) {
  Init();
  WriteFile(dir_ + "/bad.dl", ".decl p(x: symbol)\np(X) :- q(X).\n");
  auto r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/bad.dl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(dir_ + "/bad.dl:2:9"), std::string::npos) << r.err;
  WriteFile(dir_ + "/good.dl", ".decl q(x: symbol)\n.decl p(x: symbol)\np(X) :- q(X).\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/good.dl"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  WriteFile(dir_ + "/p.jsonl", "{\"relation\": \"p\", \"args\": [\"a\"]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/p.jsonl"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("rules derive it"), std::string::npos) << r.err;
  WriteFile(dir_ + "/q.jsonl", "{\"relation\": \"q\", \"args\": [\"a\"]}\n");
  r = RunSemloc({"kb", "load", "--kb", kb_, dir_ + "/q.jsonl"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = RunSemloc({"query", "--kb", kb_, "p(X)", "--format", "csv"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "X\na\n");
}

TEST_F(KbCommandsTest, HelpDescribesEachCommand) {
  for (const char* command : {"init", "load", "dump"}) {
    auto r = RunSemloc({"kb", command, "--help"});
    EXPECT_EQ(r.exit_code, 0) << command;
    EXPECT_NE(r.out.find("--kb"), std::string::npos) << command;
  }
}

}  // namespace
}  // namespace semloc::cli
